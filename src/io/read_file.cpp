#include "io/read_file.h"

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>

#include "io/user_error.h"

namespace rw {

std::vector<uint8_t> read_file_start(const std::string& path, std::uintmax_t max_bytes, const std::string& what,
                                     std::size_t count) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw file_error(path, "cannot read: " + ec.message());
  if (size > max_bytes)
    throw file_error(path, "file is " + std::to_string(size) + " bytes, over the limit of " +
                               std::to_string(max_bytes) + " for " + what);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw file_error(path, "cannot open for reading");
  const std::size_t n = static_cast<std::size_t>(std::min<std::uintmax_t>(size, count));
  std::vector<uint8_t> bytes(n);
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(n));
  if (in.gcount() != static_cast<std::streamsize>(n)) throw file_error(path, "read failed");
  return bytes;
}

std::vector<uint8_t> read_file(const std::string& path, std::uintmax_t max_bytes, const std::string& what) {
  return read_file_start(path, max_bytes, what, SIZE_MAX);
}

}  // namespace rw
