#include <catch2/catch.hpp>

#include <array>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <stb_image_write.h>

#include "temp_dir.h"
#include "image/image_io.h"
#include "io/user_error.h"
#include "png_crc.h"

namespace fs = std::filesystem;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

using rw::test::TempDir;

namespace {

std::vector<uint8_t> read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

rw::Image noise(int w, int h, unsigned seed) {
  rw::Image image = rw::Image::blank(w, h);
  std::mt19937 rng(seed);
  for (uint8_t& v : image.rgba) v = static_cast<uint8_t>(rng());
  return image;
}

void append_u32be(std::vector<uint8_t>& out, uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<uint8_t>(v >> shift));
}

// A PNG signature and IHDR chunk declaring w x h RGBA8, with no pixel data after it: all the
// loader may read before it decides whether to decode.
std::vector<uint8_t> png_header(uint32_t w, uint32_t h) {
  std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  append_u32be(png, 13);
  const std::size_t chunk = png.size();
  for (char c : std::string("IHDR")) png.push_back(static_cast<uint8_t>(c));
  append_u32be(png, w);
  append_u32be(png, h);
  for (uint8_t b : {8, 6, 0, 0, 0}) png.push_back(b);  // depth, RGBA, deflate, filter, no interlace
  append_u32be(png, rw::test::png_crc32(png.data() + chunk, png.size() - chunk));
  return png;
}

// SOI, an APP0 segment to walk past, and a baseline frame header (SOF0) declaring w x h with
// three components: all the loader may read before it decides whether to decode.
std::vector<uint8_t> jpeg_header(uint16_t w, uint16_t h) {
  std::vector<uint8_t> jpeg = {0xFF, 0xD8, 0xFF, 0xE0, 0, 16, 'J', 'F', 'I', 'F', 0, 1, 1, 0, 0, 1, 0, 1, 0, 0};
  for (int v : {0xFF, 0xFF, 0xC0, 0, 17, 8, h >> 8, h & 0xFF, w >> 8, w & 0xFF, 3}) jpeg.push_back(uint8_t(v));
  for (int c = 1; c <= 3; ++c) {
    for (int v : {c, 0x11, 0}) jpeg.push_back(uint8_t(v));
  }
  return jpeg;
}

std::vector<uint8_t> encode_jpeg(int w, int h, int channels, const std::vector<uint8_t>& pixels) {
  std::vector<uint8_t> out;
  const auto append = [](void* context, void* data, int size) {
    auto* v = static_cast<std::vector<uint8_t>*>(context);
    v->insert(v->end(), static_cast<uint8_t*>(data), static_cast<uint8_t*>(data) + size);
  };
  REQUIRE(stbi_write_jpg_to_func(append, &out, w, h, channels, pixels.data(), 95));
  return out;
}

void require_rejected(const std::string& path, const std::string& what, const rw::ImageLimits& limits = {}) {
  REQUIRE_THROWS_AS(rw::load_image(path, limits), rw::UserError);
  REQUIRE_THROWS_WITH(rw::load_image(path, limits), StartsWith(path + ": ") && Contains(what));
}

}  // namespace

TEST_CASE("PNG round trip is exact", "[cpu]") {
  TempDir dir;
  const std::string path = dir.file("noise.png");
  const rw::Image image = noise(37, 21, 7);
  rw::save_png(path, image);
  const rw::Image back = rw::load_image(path);
  CHECK(back.width == 37);
  CHECK(back.height == 21);
  CHECK(back.rgba == image.rgba);
  CHECK(back.pixel(36, 20)[3] == image.pixel(36, 20)[3]);
  CHECK(dir.entries() == 1);
}

TEST_CASE("a PNG of one channel loads as RGBA", "[cpu]") {
  TempDir dir;
  const std::vector<uint8_t> gray = {0, 64, 128, 255, 10, 20};
  std::vector<uint8_t> png;
  const auto append = [](void* context, void* data, int size) {
    auto* v = static_cast<std::vector<uint8_t>*>(context);
    v->insert(v->end(), static_cast<uint8_t*>(data), static_cast<uint8_t*>(data) + size);
  };
  REQUIRE(stbi_write_png_to_func(append, &png, 3, 2, 1, gray.data(), 3));
  const rw::Image image = rw::load_image(dir.write("gray.png", png));
  REQUIRE(image.rgba.size() == 3 * 2 * 4);
  const uint8_t* p = image.pixel(1, 0);
  CHECK((p[0] == 64 && p[1] == 64 && p[2] == 64 && p[3] == 255));
}

TEST_CASE("JPEG loads as RGBA", "[cpu]") {
  TempDir dir;
  const int w = 16, h = 8;
  std::vector<uint8_t> rgb;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      for (int v : {x * 16, y * 32, 128}) rgb.push_back(static_cast<uint8_t>(v));
    }
  }
  const std::string path = dir.write("grad.jpg", encode_jpeg(w, h, 3, rgb));
  require_rejected(path, "image is 16x8, over the limit of 15 pixels a side", rw::ImageLimits{15, 1000});
  const rw::Image image = rw::load_image(path);
  REQUIRE(image.width == w);
  REQUIRE(image.height == h);
  REQUIRE(image.rgba.size() == std::size_t(w * h * 4));
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const uint8_t* p = image.pixel(x, y);
      CHECK(p[3] == 255);
      CHECK(std::abs(int(p[0]) - x * 16) < 24);  // lossy, but near
      CHECK(std::abs(int(p[1]) - y * 32) < 24);
    }
  }
}

TEST_CASE("image loader rejects what is not a PNG or JPEG", "[cpu]") {
  TempDir dir;
  require_rejected(dir.file("missing.png"), "cannot read");
  require_rejected(dir.write("empty.png", std::vector<uint8_t>{}), "file is empty");
  require_rejected(dir.write("text.png", {'h', 'e', 'l', 'l', 'o'}), "not a PNG or JPEG image");
  require_rejected(dir.write("a.gif", {'G', 'I', 'F', '8', '9', 'a', 1, 0, 1, 0, 0, 0, 0}), "not a PNG or JPEG image");
  require_rejected(dir.write("short.jpg", {0xFF, 0xD8}), "not a PNG or JPEG image");
  const std::string big = dir.file("big.png");
  { std::ofstream(big) << " "; }
  fs::resize_file(big, rw::max_image_file_bytes + 1);  // sparse: costs no disk or time
  require_rejected(big, "over the limit of 1073741824");
}

TEST_CASE("image loader rejects truncated and corrupt files", "[cpu]") {
  TempDir dir;
  const std::string good = dir.file("good.png");
  rw::save_png(good, noise(64, 64, 3));
  const std::vector<uint8_t> bytes = read_all(good);
  require_rejected(dir.write("half.png", {bytes.begin(), bytes.begin() + std::ptrdiff_t(bytes.size() / 2)}),
                   "cannot decode PNG");
  require_rejected(dir.write("cut.png", {bytes.begin(), bytes.begin() + 20}),
                   "corrupt PNG: it does not start with an IHDR");
  require_rejected(dir.write("no_pixels.png", png_header(8, 8)), "cannot decode PNG");
  require_rejected(dir.write("bad.jpg", {0xFF, 0xD8, 0xFF, 0xE0, 0, 16, 'J', 'F', 'I', 'F'}),
                   "corrupt JPEG: no frame header");
  require_rejected(dir.write("header_only.jpg", jpeg_header(8, 8)), "cannot decode JPEG");
}

TEST_CASE("image loader checks declared dimensions before decoding", "[cpu]") {
  TempDir dir;
  require_rejected(dir.write("huge.png", png_header(40000, 40000)),
                   "image is 40000x40000, over the limit of 32768 pixels a side");
  require_rejected(dir.write("wide.png", png_header(32769, 1)), "over the limit of 32768 pixels a side");
  require_rejected(dir.write("many.png", png_header(32768, 16385)),
                   "image is 32768x16385 (536903680 pixels), over the limit of 268435456 pixels");
  require_rejected(dir.write("zero.png", png_header(0, 10)), "image is 0x10, it has no pixels");
  require_rejected(dir.write("tall.jpg", jpeg_header(50, 40000)),
                   "image is 50x40000, over the limit of 32768 pixels a side");
  require_rejected(dir.write("flat.jpg", jpeg_header(50, 0)), "image is 50x0, it has no pixels");

  const std::string small = dir.file("small.png");
  rw::save_png(small, noise(40, 30, 1));
  require_rejected(small, "over the limit of 1000 pixels", rw::ImageLimits{32768, 1000});
  require_rejected(small, "over the limit of 32 pixels a side", rw::ImageLimits{32, 1 << 20});
  CHECK(rw::load_image(small, rw::ImageLimits{40, 1200}).width == 40);
}

TEST_CASE("save_png leaves no file when it fails", "[cpu]") {
  TempDir dir;
  const std::string nowhere = (dir.path / "no_such_dir" / "x.png").string();
  REQUIRE_THROWS_WITH(rw::save_png(nowhere, noise(4, 4, 1)), StartsWith(nowhere + ": "));
  CHECK_FALSE(fs::exists(nowhere));
  rw::Image bad = noise(4, 4, 1);
  bad.rgba.pop_back();
  CHECK_THROWS_AS(rw::save_png(dir.file("bad.png"), bad), std::invalid_argument);
  CHECK_THROWS_AS(rw::save_png(dir.file("empty.png"), rw::Image{}), std::invalid_argument);
  CHECK(dir.entries() == 0);
}
