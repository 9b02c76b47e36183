// The device edge image (gpu/kernels/edge.h) held to the CPU's snap/edge_image.h: within one
// gray level at every pixel (the two may contract a multiply-add differently and round a .5
// the other way), on sizes off the kernel's tiles and workgroups.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "gpu/context.h"
#include "gpu/kernels/edge.h"
#include "gpu_context.h"
#include "io/user_error.h"
#include "random_image.h"
#include "snap/edge_image.h"

using namespace rw;
using test::random_image;

namespace {

// Soft blobs and a ramp in each channel: gradients of every direction and size, few saturated.
Image smooth_image(int w, int h) {
  Image im = Image::blank(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double u = x / 9.0, v = y / 7.0;
      uint8_t* p = im.pixel(x, y);
      p[0] = uint8_t(std::lround(127.5 + 120 * std::sin(u) * std::cos(v)));
      p[1] = uint8_t(std::lround(127.5 + 120 * std::sin(0.7 * u + 0.4 * v)));
      p[2] = uint8_t(std::lround(255.0 * (x + y) / double(w + h)));
      p[3] = 255;
    }
  return im;
}

int max_difference(const EdgeImage& a, const EdgeImage& b) {
  int m = 0;
  for (size_t k = 0; k < a.mag.size(); ++k) m = std::max(m, std::abs(int(a.mag[k]) - int(b.mag[k])));
  return m;
}

void check_matches(gpu::EdgeKernel& kernel, const Image& im, double sigma) {
  INFO(im.width << "x" << im.height << " sigma " << sigma);
  const EdgeImage cpu = edge_image(im, sigma), gpu = kernel.run(im, sigma);
  CHECK(gpu.width == cpu.width);
  CHECK(gpu.height == cpu.height);
  REQUIRE(gpu.mag.size() == cpu.mag.size());
  CHECK(max_difference(cpu, gpu) <= 1);
}

struct Size {
  int w, h;
};
// Off the 16×64 tiles (the rows padded to 16 pixels) and the 8×4 workgroups of them; one row
// and one column; wider than tall.
constexpr Size kSizes[] = {{1, 1}, {7, 5}, {1, 9}, {13, 1}, {67, 43}, {130, 17}, {256, 256}};

}  // namespace

TEST_CASE("edge image on the device: random images match the CPU within 1 level", "[gpu][snap]") {
  gpu::EdgeKernel kernel(test::gpu_context());
  for (double sigma : {0.0, 1.0, 2.0})
    for (const Size s : kSizes) check_matches(kernel, random_image(s.w, s.h, 17u + s.w * 31u + s.h), sigma);
}

TEST_CASE("edge image on the device: a smooth image matches the CPU within 1 level", "[gpu][snap]") {
  gpu::EdgeKernel kernel(test::gpu_context());
  for (double sigma : {0.0, 1.0, 2.0, 1.37})
    for (const Size s : kSizes) check_matches(kernel, smooth_image(s.w, s.h), sigma);
}

TEST_CASE("edge image on the device: the largest smoothing, 10 px, and over it refused", "[gpu][snap]") {
  gpu::EdgeKernel kernel(test::gpu_context());
  check_matches(kernel, random_image(75, 70, 5), 10.0);
  CHECK_THROWS_AS(kernel.run(random_image(8, 8, 1), 10.5), UserError);
}

TEST_CASE("edge image on the device: one kernel and one result reused across sizes and smoothings", "[gpu][snap]") {
  // Growing, shrinking and growing again: buffers are kept at the largest size, so a smaller
  // image runs in a larger buffer and must not read the rows the previous one left there; and
  // the result passed back in is resized, not trusted.
  gpu::EdgeKernel kernel(test::gpu_context());
  const Size sizes[] = {{20, 10}, {256, 256}, {7, 5}, {67, 43}, {300, 270}, {1, 1}, {67, 43}};
  double sigma = 0.0;
  EdgeImage out;
  for (const Size s : sizes) {
    INFO(s.w << "x" << s.h);
    check_matches(kernel, random_image(s.w, s.h, uint32_t(s.w * s.h)), sigma);
    const Image smooth = smooth_image(s.w, s.h);
    kernel.run(smooth, 2.0 - sigma, out);
    const EdgeImage cpu = edge_image(smooth, 2.0 - sigma);
    CHECK(out.width == s.w);
    CHECK(out.height == s.h);
    REQUIRE(out.mag.size() == cpu.mag.size());
    CHECK(max_difference(cpu, out) <= 1);
    sigma = sigma < 2.0 ? sigma + 1.0 : 0.0;
  }
  CHECK(kernel.run(Image{}, 1.0).mag.empty());
  kernel.run(Image{}, 1.0, out);
  CHECK(out.mag.empty());
}

TEST_CASE("edge image on the device: an image over the storage-buffer limit is refused", "[gpu][snap]") {
  const uint64_t limit = test::gpu_context().properties().limits.maxStorageBufferRange;
  if (limit > (uint64_t(256) << 20)) {
    WARN("the device's storage buffers take " << (limit >> 20) << " MiB; not allocating an image that large");
    return;
  }
  // One float per pixel just over the limit, the width a multiple of the row padding.
  const int w = 4096, h = int(limit / (4 * uint64_t(w))) + 1;
  gpu::EdgeKernel kernel(test::gpu_context());
  CHECK_THROWS_WITH(kernel.run(Image::blank(w, h), 1.0), Catch::Contains("storage-buffer limit"));
}
