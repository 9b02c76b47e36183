#include "image/flo.h"

#include <bit>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>

#include "io/atomic_file.h"
#include "io/user_error.h"

namespace rw {
namespace {

constexpr float flo_tag = 202021.25f;
constexpr std::size_t header_bytes = 12;

static_assert(sizeof(float) == 4 && std::numeric_limits<float>::is_iec559, ".flo stores IEEE-754 float32");

uint32_t byteswap32(uint32_t v) { return (v >> 24) | ((v >> 8) & 0xFF00u) | ((v << 8) & 0xFF0000u) | (v << 24); }

// The file is little-endian whatever the host is.
void put_u32(uint8_t* out, uint32_t v) {
  if constexpr (std::endian::native == std::endian::big) v = byteswap32(v);
  std::memcpy(out, &v, 4);
}

uint32_t get_u32(const uint8_t* in) {
  uint32_t v;
  std::memcpy(&v, in, 4);
  if constexpr (std::endian::native == std::endian::big) v = byteswap32(v);
  return v;
}

bool size_ok(long long w, long long h) {
  return w >= 1 && h >= 1 && w <= max_flo_side && h <= max_flo_side && w * h <= max_flo_pixels;
}

std::string size_text(long long w, long long h) { return std::to_string(w) + "x" + std::to_string(h); }

}  // namespace

void write_flo(const std::string& path, int width, int height, const std::vector<float>& uv) {
  if (!size_ok(width, height))
    throw std::invalid_argument("write_flo: a " + size_text(width, height) + " flow is out of range");
  const std::size_t values = std::size_t(width) * std::size_t(height) * 2;
  if (uv.size() != values) {
    throw std::invalid_argument("write_flo: a " + size_text(width, height) + " flow needs " + std::to_string(values) +
                                " floats, not " + std::to_string(uv.size()));
  }
  std::vector<uint8_t> bytes(header_bytes + values * 4);
  put_u32(bytes.data(), std::bit_cast<uint32_t>(flo_tag));
  put_u32(bytes.data() + 4, static_cast<uint32_t>(width));
  put_u32(bytes.data() + 8, static_cast<uint32_t>(height));
  if constexpr (std::endian::native == std::endian::little) {
    std::memcpy(bytes.data() + header_bytes, uv.data(), values * 4);
  } else {
    for (std::size_t i = 0; i < values; ++i)
      put_u32(bytes.data() + header_bytes + 4 * i, std::bit_cast<uint32_t>(uv[i]));
  }
  write_file_atomically(path, bytes);
}

std::vector<float> read_flo(const std::string& path, int& width, int& height) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw file_error(path, "cannot read: " + ec.message());
  if (size < header_bytes)
    throw file_error(path, "not a .flo file: " + std::to_string(size) + " bytes, shorter than its header");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw file_error(path, "cannot open for reading");

  uint8_t header[header_bytes];
  in.read(reinterpret_cast<char*>(header), header_bytes);
  if (in.gcount() != static_cast<std::streamsize>(header_bytes)) throw file_error(path, "read failed");
  // Compared as bits: the tag is a byte signature that happens to be a float.
  if (get_u32(header) != std::bit_cast<uint32_t>(flo_tag))
    throw file_error(path, "not a .flo file (it does not start with \"PIEH\")");
  const auto w = static_cast<int32_t>(get_u32(header + 4));
  const auto h = static_cast<int32_t>(get_u32(header + 8));
  if (!size_ok(w, h)) {
    throw file_error(path, "flow is " + size_text(w, h) + ", not in 1.." + std::to_string(max_flo_side) +
                               " a side and at most " + std::to_string(max_flo_pixels) + " pixels");
  }
  // The exact size is checked before allocating, so a header claiming a huge flow cannot make
  // the reader allocate it.
  const std::size_t values = std::size_t(w) * std::size_t(h) * 2;
  const std::uintmax_t expected = header_bytes + values * 4;
  if (size != expected) {
    throw file_error(path, "file is " + std::to_string(size) + " bytes but a " + size_text(w, h) + " flow takes " +
                               std::to_string(expected));
  }
  std::vector<float> uv(values);
  in.read(reinterpret_cast<char*>(uv.data()), static_cast<std::streamsize>(values * 4));
  if (in.gcount() != static_cast<std::streamsize>(values * 4)) throw file_error(path, "read failed");
  if constexpr (std::endian::native == std::endian::big) {
    for (float& f : uv) f = std::bit_cast<float>(byteswap32(std::bit_cast<uint32_t>(f)));
  }
  width = w;
  height = h;
  return uv;
}

}  // namespace rw
