#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "gpu/kernels/warp.h"
#include "gpu_context.h"
#include "random_image.h"
#include "warp/warp_ref.h"

using namespace rw;
using test::random_image;

namespace {

// A smooth field with displacements up to `amp` px, on a grid of the given step.
Field smooth_field(int w, int h, double step, float amp, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.5f, 2.0f);
  const float a = u(rng), b = u(rng), c = u(rng);
  const int nx = int(std::ceil((w - 1) / step)) + 1, ny = int(std::ceil((h - 1) / step)) + 1;
  Field f(nx, ny, 0, 0, step);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const float x = float(i * step) / w, y = float(j * step) / h;
      f.at(i, j) = amp * glm::vec2(std::sin(6.3f * a * x + c * y), std::cos(5.1f * b * y - 2.0f * x));
    }
  return f;
}

int max_channel_difference(const Image& a, const Image& b) {
  int m = 0;
  for (size_t k = 0; k < a.rgba.size(); ++k) m = std::max(m, std::abs(int(a.rgba[k]) - int(b.rgba[k])));
  return m;
}

}  // namespace

TEST_CASE("warp: GPU matches the CPU reference within 1 LSB", "[gpu][warp]") {
  const auto source = GENERATE(gpu::WarpSource::StorageBuffer, gpu::WarpSource::SampledImage);
  INFO((source == gpu::WarpSource::SampledImage ? "sampled image" : "storage buffer"));
  gpu::WarpKernel kernel(test::gpu_context(), source);
  struct Case {
    int w, h;
    double step;
    float amp;
  };
  // Sizes off the 16×16 workgroup, 1×1, and a grid coarser than the pixels.
  for (const Case c : {Case{1, 1, 1.0, 0.3f}, Case{37, 23, 1.0, 5.0f}, Case{64, 64, 1.0, 12.0f},
                       Case{101, 77, 4.0, 8.0f}, Case{130, 40, 2.5, 30.0f}}) {
    INFO(c.w << "x" << c.h << " step " << c.step);
    const Image in = random_image(c.w, c.h, 7u + c.w);
    const Field f = smooth_field(c.w, c.h, c.step, c.amp, 11u + c.h);
    const Image cpu = warp_ref(in, f, c.w, c.h);
    const Image gpu = kernel.run(in, f, c.w, c.h);
    REQUIRE(gpu.rgba.size() == cpu.rgba.size());
    CHECK(max_channel_difference(cpu, gpu) <= 1);
  }
}

TEST_CASE("warp: zero field is the identity", "[gpu][warp]") {
  const auto source = GENERATE(gpu::WarpSource::StorageBuffer, gpu::WarpSource::SampledImage);
  gpu::WarpKernel kernel(test::gpu_context(), source);
  const Image in = random_image(45, 31, 3);
  const Field f(45, 31, 0, 0, 1);
  CHECK(kernel.run(in, f, 45, 31).rgba == in.rgba);
  CHECK(warp_ref(in, f, 45, 31).rgba == in.rgba);
}

TEST_CASE("warp: integer translation moves pixels exactly", "[cpu][warp]") {
  const Image in = random_image(20, 10, 5);
  Field f(20, 10, 0, 0, 1);
  for (auto& d : f.d) d = glm::vec2(3, -2);
  const Image out = warp_ref(in, f, 20, 10);
  for (int y = 2; y < 10; ++y)
    for (int x = 0; x < 17; ++x)
      for (int k = 0; k < 4; ++k)
        REQUIRE(out.rgba[(size_t(y) * 20 + x) * 4 + k] == in.rgba[(size_t(y - 2) * 20 + x + 3) * 4 + k]);
}

TEST_CASE("warp: tiled equals untiled exactly", "[gpu][warp]") {
  const auto source = GENERATE(gpu::WarpSource::StorageBuffer, gpu::WarpSource::SampledImage);
  gpu::WarpKernel kernel(test::gpu_context(), source);
  const Image in = random_image(96, 120, 9);
  const Field f = smooth_field(96, 120, 3.0, 15.0f, 2);
  const Image whole = kernel.run(in, f, 96, 120);
  CHECK(kernel.last_tile_count() == 1);
  const Image tiled = kernel.run(in, f, 96, 120, 96 * 4 * 48);  // 48 image rows per buffer
  CHECK(kernel.last_tile_count() > 4);
  CHECK(tiled.rgba == whole.rgba);
}

// What the preview shows: the output left on the device is the output brought to the host.
TEST_CASE("warp: the output left on the device is the host's", "[gpu][warp]") {
  gpu::WarpKernel kernel(test::gpu_context());
  const Image in = random_image(97, 61, 4);
  const Field f = smooth_field(97, 61, 3.0, 12.0f, 3);
  const Image host = kernel.run(in, f, 97, 61);
  const gpu::Buffer& device = kernel.run_on_device(in, f, 97, 61);
  std::vector<uint8_t> back(host.rgba.size());
  device.download(test::gpu_context(), back.data(), back.size());
  CHECK(back == host.rgba);
}

TEST_CASE("warp: an 8K image warps within lavapipe's 128 MiB buffers", "[gpu][warp][slow]") {
  gpu::WarpKernel kernel(test::gpu_context());
  const int w = 7680, h = 4320;
  Image in = Image::blank(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      uint8_t* p = in.pixel(x, y);
      p[0] = uint8_t(x);
      p[1] = uint8_t(y);
      p[2] = uint8_t(x ^ y);
      p[3] = 255;
    }
  const Field f = smooth_field(w, h, 60.0, 25.0f, 8);
  const Image gpu = kernel.run(in, f, w, h);
  const Image cpu = warp_ref(in, f, w, h);
  CHECK(max_channel_difference(cpu, gpu) <= 1);
}
