// Horn–Schunck on the device (gpu/kernels/horn_schunck.h) held to the CPU horn_schunck(), on
// seeded random smooth textures moved by known amounts: sizes off the sweep's 8 × 64 tiles and
// the workgroups, 1×1 and single rows, one level and pyramids, regions, initial flows.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "gpu/kernels/horn_schunck.h"
#include "gpu_context.h"
#include "track/horn_schunck.h"

using namespace rw;

namespace {

// The tolerance. Every expression of the kernels is the reference's, in its order and
// uncontracted (precise), so a device with correctly rounded arithmetic gives the CPU's floats
// exactly, and lavapipe does (differences 0 on every case below). A device whose division and
// square root are a few ulps off (Vulkan allows 2.5 and 3 ulps) changes the terms by ~1e-7
// relative; the Jacobi iteration is a contraction, so that stays a ~1e-6 px difference, except
// where a coarser flow sits within that of a half pixel and its rounded shift goes the other way:
// there the level is linearised about another whole pixel and its flow differs by up to a few
// hundredths of a pixel over a few cells around it. Hence a bound on all but a fraction of the
// cubes, and one on the mean. What a one-ulp change of α² does to the CPU's own result is the
// model for such a device; the last test case holds it within these bounds.
constexpr double kFlowTolerance = 1e-4;   // px, on all cubes but kOutlierFraction of them
constexpr double kOutlierFraction = 0.01;  // cubes past kFlowTolerance: rounded shifts that flipped
constexpr double kMeanTolerance = 1e-4;    // px, the mean over all cubes

// A smooth random texture: 30 sines of wavelengths 6–30 px and random directions (amplitudes
// 3–8 gray levels around 128), sampled at (x − dx, y − dy), plus Gaussian noise of σ `noise`.
GrayFrame texture(int w, int h, uint32_t seed, double dx, double dy, double noise, uint32_t noise_seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> f(0.2, 1.0), ph(0, 6.283), amp(3, 8);
  double kx[30], ky[30], p[30], a[30];
  for (int k = 0; k < 30; ++k) {
    const double r = f(rng), t = ph(rng);
    kx[k] = r * std::cos(t);
    ky[k] = r * std::sin(t);
    p[k] = ph(rng);
    a[k] = amp(rng);
  }
  std::mt19937 nrng(noise_seed);
  std::normal_distribution<double> n(0, 1);
  GrayFrame g{w, h, {}};
  g.v.reserve(size_t(w) * size_t(h));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double v = 128 + noise * n(nrng);
      for (int k = 0; k < 30; ++k) v += a[k] * std::sin(kx[k] * (x - dx) + ky[k] * (y - dy) + p[k]);
      g.v.push_back(float(v));
    }
  return g;
}

// A smooth flow near (dx, dy), for an initial flow that is close but not right.
FlowField smooth_flow(int w, int h, double dx, double dy, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ph(0, 6.283);
  const double pu = ph(rng), pv = ph(rng);
  FlowField f{w, h, {}};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      f.uv.push_back(glm::vec2(float(dx + 0.6 * std::sin(0.05 * x + pu)), float(dy + 0.6 * std::cos(0.04 * y + pv))));
  return f;
}

struct Difference {
  double max = 0, mean = 0, outlier_fraction = 0;
  int identical = 0, cubes = 0;
};

// |Δu| and |Δv| over every cube, as one list.
Difference difference(const FlowField& g, const FlowField& c) {
  REQUIRE(g.width == c.width);
  REQUIRE(g.height == c.height);
  Difference d;
  d.cubes = int(c.uv.size());
  int outliers = 0;
  for (size_t k = 0; k < c.uv.size(); ++k) {
    const double e = std::max(std::abs(double(g.uv[k].x) - c.uv[k].x), std::abs(double(g.uv[k].y) - c.uv[k].y));
    d.max = std::max(d.max, e);
    d.mean += e;
    outliers += e > kFlowTolerance;
    d.identical += g.uv[k] == c.uv[k];
  }
  if (d.cubes) {
    d.mean /= d.cubes;
    d.outlier_fraction = double(outliers) / d.cubes;
  }
  return d;
}

void check_within_tolerance(const Difference& d) {
  INFO("max " << d.max << " px, mean " << d.mean << " px, " << d.outlier_fraction * 100 << "% of " << d.cubes
              << " cubes past " << kFlowTolerance << " px, " << d.identical << " bit for bit");
  CHECK(d.outlier_fraction <= kOutlierFraction);
  CHECK(d.mean <= kMeanTolerance);
}

// A CPU device (lavapipe: LLVM's IEEE division and square root, no contraction where the shader
// says precise) computes what the reference does, so there any difference is a change in the
// order of operations, a real departure from the reference that the tolerance would hide.
void check_device(const Difference& d) {
  check_within_tolerance(d);
  if (test::gpu_context().properties().deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU) CHECK(d.identical == d.cubes);
}

struct Case {
  int w, h;
  double dx, dy;
  bool pyramid;
  int levels, iterations;
};

HornSchunckOptions options_of(const Case& c) {
  HornSchunckOptions o;
  o.pyramid = c.pyramid;
  o.levels = c.levels;
  o.iterations = c.iterations;
  return o;
}

}  // namespace

TEST_CASE("horn-schunck on the device: the reference's flow on odd sizes, one level and pyramids", "[gpu][flow]") {
  gpu::HornSchunckKernel kernel(test::gpu_context());
  // Widths off 4 (the float4 rows) and 8 (a sweep's columns), heights off 64 (its rows), and
  // iteration counts off its 4 sweeps a dispatch.
  const Case cases[] = {
      {1, 1, 0.3, 0.2, true, 0, 7},     {1, 9, 0.0, 0.6, false, 0, 10},  {11, 1, 0.5, 0.0, true, 2, 9},
      {37, 29, 0.4, -0.3, false, 0, 30}, {97, 61, 2.5, -1.5, true, 3, 30}, {130, 67, 3.3, 1.7, true, 0, 17},
      {75, 133, -1.2, 2.6, true, 4, 22}, {64, 64, 0.5, 0.5, true, 3, 0},   {9, 70, 1.0, -0.5, true, 2, 13},
  };
  uint32_t seed = 1;
  for (const Case& c : cases) {
    INFO(c.w << "x" << c.h << ", motion (" << c.dx << ", " << c.dy << "), " << (c.pyramid ? "pyramid" : "one level")
              << ", levels " << c.levels << ", " << c.iterations << " iterations");
    const GrayFrame a = texture(c.w, c.h, seed, 0, 0, 1.0, seed + 100);
    const GrayFrame b = texture(c.w, c.h, seed, c.dx, c.dy, 1.0, seed + 200);
    const HornSchunckOptions o = options_of(c);
    check_device(difference(kernel.run(a, b, o), horn_schunck(a, b, o)));
    ++seed;
  }
}

TEST_CASE("horn-schunck on the device: the sweep's schedule does not change the flow", "[gpu][flow]") {
  // Tiles of other sizes, and sweeps a dispatch below, at and above the 4 columns one float4
  // load gives either side: each tile's overlap must carry exactly the sweeps' own values.
  const Case c{83, 71, 1.8, -2.2, true, 2, 17};
  const GrayFrame a = texture(c.w, c.h, 11, 0, 0, 1.0, 12), b = texture(c.w, c.h, 11, c.dx, c.dy, 1.0, 13);
  const HornSchunckOptions o = options_of(c);
  const FlowField cpu = horn_schunck(a, b, o);
  for (const gpu::HornSchunckSchedule s : {gpu::HornSchunckSchedule{1, 4, 16}, gpu::HornSchunckSchedule{3, 12, 8},
                                           gpu::HornSchunckSchedule{6, 8, 32}}) {
    INFO(s.sweeps << " sweeps a dispatch, tiles of " << s.cols << " x " << s.rows);
    gpu::HornSchunckKernel kernel(test::gpu_context(), s);
    check_device(difference(kernel.run(a, b, o), cpu));
  }
}

TEST_CASE("horn-schunck on the device: one submit holds every level and sweep", "[gpu][flow]") {
  gpu::HornSchunckKernel kernel(test::gpu_context());
  const GrayFrame a = texture(97, 61, 3, 0, 0, 0.5, 4), b = texture(97, 61, 3, 1.5, 0.5, 0.5, 5);
  HornSchunckOptions o;
  o.levels = 3;
  o.iterations = 22;  // five dispatches of 4 sweeps and one of 2 a level
  (void)kernel.run(a, b, o);
  CHECK(kernel.last_dispatches() == 2 + 3 * (1 + 6));  // reduce ×2, then terms + sweeps per level
  const FlowField initial = smooth_flow(97, 61, 1.5, 0.5, 6);
  (void)kernel.run(a, b, o, nullptr, &initial);
  CHECK(kernel.last_dispatches() == 2 + 2 + 3 * (1 + 6));  // and the initial flow shrunk twice
}

TEST_CASE("horn-schunck on the device: regions and initial flows as the reference cuts and starts them",
          "[gpu][flow]") {
  gpu::HornSchunckKernel kernel(test::gpu_context());
  const int w = 150, h = 110;
  const GrayFrame a = texture(w, h, 7, 0, 0, 1.0, 8), b = texture(w, h, 7, 2.2, -1.4, 1.0, 9);
  const FlowField initial = smooth_flow(w, h, 2.0, -1.2, 10);
  struct RegionCase {
    Region region;
    bool pyramid;
    int levels;
    bool from_initial;
  };
  const RegionCase cases[] = {
      {{40, 30, 90, 70, 8}, true, 3, false},     // inside, the cut moved onto even multiples of 4
      {{40, 30, 90, 70, 8}, true, 3, true},      // the same from an initial flow
      {{-10, 95, 60, 140, 32}, true, 0, false},  // clipped at two edges, auto levels
      {{120, 5, 149, 33, 3}, false, 0, true},    // one level, from an initial flow
      {{0, 0, w, h, 0}, true, 2, true},          // the whole frame as a region
      {{200, 10, 260, 40, 16}, true, 3, false},  // wholly outside: zero flow
  };
  FlowField reused;
  for (const RegionCase& c : cases) {
    INFO("region [" << c.region.x0 << ", " << c.region.x1 << ") x [" << c.region.y0 << ", " << c.region.y1
                    << "), margin " << c.region.margin << (c.from_initial ? ", from an initial flow" : ""));
    HornSchunckOptions o;
    o.pyramid = c.pyramid;
    o.levels = c.levels;
    o.iterations = 25;
    const FlowField* from = c.from_initial ? &initial : nullptr;
    const FlowField g = kernel.run(a, b, o, &c.region, from);
    const FlowField r = horn_schunck(a, b, o, &c.region, from);
    check_device(difference(g, r));
    // Into a field kept from the case before: its old flow outside this region is cleared.
    kernel.run(a, b, o, &c.region, from, reused);
    check_device(difference(reused, r));
  }
  // No region, from an initial flow, with and without the pyramid.
  for (const bool pyramid : {true, false}) {
    HornSchunckOptions o;
    o.pyramid = pyramid;
    o.iterations = 21;
    check_device(difference(kernel.run(a, b, o, nullptr, &initial), horn_schunck(a, b, o, nullptr, &initial)));
  }
}

TEST_CASE("horn-schunck on the device: the reference's errors", "[gpu][flow]") {
  gpu::HornSchunckKernel kernel(test::gpu_context());
  const GrayFrame a = texture(20, 15, 1, 0, 0, 0, 1), b = texture(20, 15, 1, 0.5, 0, 0, 1);
  const GrayFrame other = texture(21, 15, 1, 0, 0, 0, 1);
  HornSchunckOptions o;
  CHECK_THROWS_AS(kernel.run(a, other, o), std::invalid_argument);
  GrayFrame short_frame = a;
  short_frame.v.pop_back();
  CHECK_THROWS_AS(kernel.run(short_frame, short_frame, o), std::invalid_argument);
  HornSchunckOptions bad = o;
  bad.alpha = 0;
  CHECK_THROWS_AS(kernel.run(a, b, bad), std::invalid_argument);
  bad = o;
  bad.iterations = -1;
  CHECK_THROWS_AS(kernel.run(a, b, bad), std::invalid_argument);
  const FlowField wrong{19, 15, std::vector<glm::vec2>(19 * 15)};
  CHECK_THROWS_AS(kernel.run(a, b, o, nullptr, &wrong), std::invalid_argument);
  const GrayFrame empty{0, 0, {}};
  const FlowField none = kernel.run(empty, empty, o);
  CHECK(none.width == 0);
  CHECK(none.uv.empty());
}

TEST_CASE("horn-schunck on the device: the tolerance covers a one-ulp change of the terms", "[cpu][flow]") {
  // The model of a device whose division or square root rounds otherwise: the CPU itself with α²
  // one ulp larger, which moves every term by about an ulp. Most cubes move by ~1e-6 px; the
  // few whose rounded shift flipped, more. Both must stay within the bounds the device is held
  // to, or the tolerance would fail a correct device.
  const int w = 180, h = 140;
  const GrayFrame a = texture(w, h, 21, 0, 0, 1.0, 22), b = texture(w, h, 21, 3.4, -2.5, 1.0, 23);
  HornSchunckOptions o;
  o.levels = 3;
  o.iterations = 40;
  HornSchunckOptions nudged = o;
  nudged.alpha = std::sqrt(double(std::nextafter(float(o.alpha * o.alpha), 1e9f)));
  const Difference d = difference(horn_schunck(a, b, nudged), horn_schunck(a, b, o));
  check_within_tolerance(d);
  CHECK(d.identical < d.cubes);  // the nudge did change the result
}
