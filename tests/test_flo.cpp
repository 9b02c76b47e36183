#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "temp_dir.h"
#include "image/flo.h"
#include "io/user_error.h"

namespace fs = std::filesystem;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

using rw::test::TempDir;

namespace {

std::vector<uint8_t> read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

int32_t le_i32(const std::vector<uint8_t>& b, std::size_t at) {
  return static_cast<int32_t>(uint32_t(b[at]) | uint32_t(b[at + 1]) << 8 | uint32_t(b[at + 2]) << 16 |
                              uint32_t(b[at + 3]) << 24);
}

std::vector<uint8_t> flo_header(int32_t w, int32_t h) {
  std::vector<uint8_t> b = {'P', 'I', 'E', 'H'};
  for (int32_t v : {w, h}) {
    for (int shift = 0; shift < 32; shift += 8) b.push_back(static_cast<uint8_t>(uint32_t(v) >> shift));
  }
  return b;
}

void require_rejected(const std::string& path, const std::string& what) {
  int w = -1, h = -1;
  REQUIRE_THROWS_AS(rw::read_flo(path, w, h), rw::UserError);
  REQUIRE_THROWS_WITH(rw::read_flo(path, w, h), StartsWith(path + ": ") && Contains(what));
}

}  // namespace

TEST_CASE("flo round trip is exact", "[cpu]") {
  TempDir dir;
  const std::string path = dir.file("flow.flo");
  const int w = 5, h = 3;
  std::vector<float> uv(w * h * 2);
  std::mt19937 rng(5);
  std::normal_distribution<float> value(0.0f, 20.0f);
  for (float& v : uv) v = value(rng);
  uv[0] = 1e10f;  // Middlebury's "unknown flow"
  uv[1] = -0.0f;
  uv[2] = std::numeric_limits<float>::quiet_NaN();
  uv[3] = std::numeric_limits<float>::denorm_min();
  rw::write_flo(path, w, h, uv);
  int rw_ = 0, rh = 0;
  const std::vector<float> back = rw::read_flo(path, rw_, rh);
  CHECK(rw_ == w);
  CHECK(rh == h);
  REQUIRE(back.size() == uv.size());
  CHECK(std::memcmp(back.data(), uv.data(), uv.size() * sizeof(float)) == 0);
}

TEST_CASE("flo header is PIEH then little-endian width and height", "[cpu]") {
  TempDir dir;
  const std::string path = dir.file("flow.flo");
  std::vector<float> uv(7 * 2 * 2, 0.0f);
  uv[2] = 1.0f;  // u of pixel (1, 0)
  rw::write_flo(path, 7, 2, uv);
  const std::vector<uint8_t> b = read_all(path);
  REQUIRE(b.size() == 12 + 7 * 2 * 8);
  CHECK(std::string(b.begin(), b.begin() + 4) == "PIEH");
  CHECK(le_i32(b, 4) == 7);
  CHECK(le_i32(b, 8) == 2);
  CHECK(le_i32(b, 12 + 8) == 0x3F800000);  // 1.0f
}

TEST_CASE("flo reader rejects what is not a valid flow", "[cpu]") {
  TempDir dir;
  require_rejected(dir.file("missing.flo"), "cannot read");
  require_rejected(dir.write("short.flo", {'P', 'I', 'E', 'H', 1}), "shorter than its header");
  std::vector<uint8_t> tag = flo_header(1, 1);
  tag[3] = 'X';
  tag.resize(12 + 8);
  require_rejected(dir.write("tag.flo", tag), "not a .flo file");

  const auto sized = [](int32_t w, int32_t h, std::size_t body) {
    std::vector<uint8_t> b = flo_header(w, h);
    b.resize(b.size() + body);
    return b;
  };
  require_rejected(dir.write("zero.flo", sized(0, 4, 0)), "flow is 0x4, not in 1..32768");
  require_rejected(dir.write("neg.flo", sized(-2, 4, 0)), "flow is -2x4");
  require_rejected(dir.write("wide.flo", sized(40000, 1, 0)), "flow is 40000x1");
  require_rejected(dir.write("many.flo", sized(32768, 16385, 0)), "at most 268435456 pixels");
  require_rejected(dir.write("cut.flo", sized(3, 2, 3 * 2 * 8 - 1)), "file is 59 bytes but a 3x2 flow takes 60");
  require_rejected(dir.write("long.flo", sized(3, 2, 3 * 2 * 8 + 1)), "file is 61 bytes but a 3x2 flow takes 60");
  int w = 0, h = 0;
  CHECK(rw::read_flo(dir.write("ok.flo", sized(3, 2, 3 * 2 * 8)), w, h).size() == 12);
}

TEST_CASE("flo writer refuses bad sizes and leaves no file", "[cpu]") {
  TempDir dir;
  CHECK_THROWS_AS(rw::write_flo(dir.file("a.flo"), 2, 2, std::vector<float>(7)), std::invalid_argument);
  CHECK_THROWS_AS(rw::write_flo(dir.file("b.flo"), 0, 2, {}), std::invalid_argument);
  CHECK_THROWS_AS(rw::write_flo(dir.file("c.flo"), 40000, 1, std::vector<float>(80000)), std::invalid_argument);
  const std::string nowhere = (dir.path / "no_such_dir" / "x.flo").string();
  REQUIRE_THROWS_WITH(rw::write_flo(nowhere, 1, 1, {0.0f, 0.0f}), StartsWith(nowhere + ": "));
  CHECK(dir.entries() == 0);
}
