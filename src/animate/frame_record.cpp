#include "animate/frame_record.h"

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <signal.h>
#include <vector>

#include <nlohmann/json.hpp>
#include <xxhash.h>

#include "io/atomic_file.h"
#include "io/user_error.h"

namespace rw {

namespace fs = std::filesystem;

struct RecipeHash::State {
  XXH3_state_t* xxh;
};

RecipeHash::RecipeHash() : s_(new State{XXH3_createState()}) { XXH3_128bits_reset(s_->xxh); }
RecipeHash::~RecipeHash() {
  XXH3_freeState(s_->xxh);
  delete s_;
}
RecipeHash::RecipeHash(const RecipeHash& o) : s_(new State{XXH3_createState()}) { XXH3_copyState(s_->xxh, o.s_->xxh); }
RecipeHash& RecipeHash::operator=(const RecipeHash& o) {
  if (this != &o) XXH3_copyState(s_->xxh, o.s_->xxh);
  return *this;
}

void RecipeHash::add(std::span<const uint8_t> bytes) { XXH3_128bits_update(s_->xxh, bytes.data(), bytes.size()); }
void RecipeHash::add(const std::string& text) {
  add(int64_t(text.size()));  // so that "ab"+"c" and "a"+"bc" differ
  add(std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(text.data()), text.size()));
}
void RecipeHash::add(double v) { add(std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(&v), sizeof v)); }
void RecipeHash::add(int64_t v) { add(std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(&v), sizeof v)); }

std::string RecipeHash::hex() const {
  const XXH128_hash_t h = XXH3_128bits_digest(s_->xxh);
  char out[33];
  std::snprintf(out, sizeof out, "%016llx%016llx", static_cast<unsigned long long>(h.high64),
                static_cast<unsigned long long>(h.low64));
  return out;
}

namespace {

std::string numbered(int frame, const char* extension) {
  char name[32];
  std::snprintf(name, sizeof name, "%06d%s", frame, extension);
  return name;
}

// XXH3-64 of a file's bytes, and its size; false when it cannot be read.
bool hash_file(const std::string& path, std::string& hash, uint64_t& bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  XXH3_state_t* st = XXH3_createState();
  XXH3_64bits_reset(st);
  std::vector<char> buf(1 << 20);
  bytes = 0;
  while (in) {
    in.read(buf.data(), std::streamsize(buf.size()));
    const std::streamsize n = in.gcount();
    if (n <= 0) break;
    XXH3_64bits_update(st, buf.data(), size_t(n));
    bytes += uint64_t(n);
  }
  const bool ok = in.eof();
  char out[17];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(XXH3_64bits_digest(st)));
  XXH3_freeState(st);
  hash = out;
  return ok;
}

}  // namespace

std::string frame_png_path(const std::string& dir, int frame) { return (fs::path(dir) / numbered(frame, ".png")).string(); }

std::string frame_flo_path(const std::string& dir, int frame) { return (fs::path(dir) / numbered(frame, ".flo")).string(); }

std::string frame_record_path(const std::string& dir, int frame) {
  return (fs::path(dir) / ".rotowarp" / numbered(frame, ".json")).string();
}

bool frame_is_done(const std::string& dir, int frame, const std::string& recipe) {
  std::ifstream in(frame_record_path(dir, frame));
  if (!in) return false;
  // A record that does not parse is one a crash cut short (it cannot be: records are renamed
  // into place whole) or that someone edited: the frame is rendered again either way.
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return false;
  const auto field = [&](const char* key) { return j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : std::string(); };
  if (field("recipe") != recipe || !j.contains("bytes") || !j["bytes"].is_number_unsigned()) return false;
  std::string hash;
  uint64_t bytes = 0;
  if (!hash_file(frame_png_path(dir, frame), hash, bytes)) return false;
  return hash == field("png_xxh3") && bytes == j["bytes"].get<uint64_t>();
}

void record_frame(const std::string& dir, int frame, const std::string& recipe) {
  const std::string png = frame_png_path(dir, frame);
  std::string hash;
  uint64_t bytes = 0;
  if (!hash_file(png, hash, bytes)) throw file_error(png, "cannot read back the frame just written");
  const fs::path records = fs::path(dir) / ".rotowarp";
  std::error_code ec;
  fs::create_directories(records, ec);
  if (ec) throw file_error(records.string(), "cannot make the folder of frame records: " + ec.message());
  const nlohmann::json j = {{"frame", frame}, {"recipe", recipe}, {"png_xxh3", hash}, {"bytes", bytes}};
  write_file_atomically(frame_record_path(dir, frame), j.dump() + "\n");
}

int remove_stale_temporaries(const std::string& dir) {
  int removed = 0;
  for (const fs::path& folder : {fs::path(dir), fs::path(dir) / ".rotowarp"}) {
    std::error_code ec;
    if (!fs::is_directory(folder, ec)) continue;
    for (const fs::directory_entry& e : fs::directory_iterator(folder, ec)) {
      const std::string name = e.path().filename().string();
      const size_t tmp = name.rfind(".tmp");
      if (name.empty() || name[0] != '.' || tmp == std::string::npos || tmp + 4 >= name.size()) continue;
      const std::string pid = name.substr(tmp + 4);
      if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
      // Another render still writing into this folder (a shard) owns its temporaries.
      if (::kill(pid_t(std::stol(pid)), 0) == 0) continue;
      if (fs::remove(e.path(), ec)) ++removed;
    }
  }
  return removed;
}

}  // namespace rw
