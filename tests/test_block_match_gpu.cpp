// Block matching on the device (gpu/kernels/block_match.h) against block_match_ref.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include "gpu/kernels/block_match.h"
#include "gpu_context.h"
#include "track/block_match.h"

using namespace rw;

namespace {

// A smooth random texture (sum of sines, as in test_block_match.cpp) sampled at (x − sx, y − sy),
// with Gaussian noise of σ `noise` added, and a flat patch (100 ± 0.5, under min_std = 2) over
// [fx0, fx1) × [fy0, fy1) so that some blocks are untrackable and some candidates flat.
struct Texture {
  int w, h;
  uint32_t seed;
  double noise = 0;
  int fx0 = 0, fx1 = 0, fy0 = 0, fy1 = 0;

  GrayFrame at(double sx, double sy, uint32_t noise_seed) const {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> f(0.2, 1.0), ph(0, 6.283), a(3, 8);
    double kx[30], ky[30], p[30], amp[30];
    for (int k = 0; k < 30; ++k) {
      const double r = f(rng), t = ph(rng);
      kx[k] = r * std::cos(t);
      ky[k] = r * std::sin(t);
      p[k] = ph(rng);
      amp[k] = a(rng);
    }
    std::mt19937 nrng(noise_seed);
    std::normal_distribution<double> n(0, 1);
    GrayFrame g;
    g.width = w;
    g.height = h;
    g.v.reserve(size_t(w) * h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        double v = 128;
        if (x >= fx0 && x < fx1 && y >= fy0 && y < fy1) {
          v = 100 + 0.5 * n(nrng);
        } else {
          for (int k = 0; k < 30; ++k) v += amp[k] * std::sin(kx[k] * (x - sx) + ky[k] * (y - sy) + p[k]);
          v += noise * n(nrng);
        }
        g.v.push_back(float(v));
      }
    return g;
  }
};

// Random points over the frame and up to 4 px beyond it, then the corners and one point far
// outside (its blocks all lie beyond the edge: every candidate the same, a tie throughout).
std::vector<glm::dvec2> points_over(int w, int h, int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(-4, w + 3), uy(-4, h + 3);
  std::vector<glm::dvec2> pts;
  for (int k = 0; k < n; ++k) pts.push_back({ux(rng), uy(rng)});
  if (n > 1)
    for (const glm::dvec2 p : {glm::dvec2(0, 0), glm::dvec2(w - 1, h - 1), glm::dvec2(w - 0.5, -0.5),
                               glm::dvec2(0.4, h - 1.6), glm::dvec2(-30, h + 25)})
      pts.push_back(p);
  return pts;
}

struct Worst {
  double confidence = 0, offset = 0;
  int compared = 0;
};

void compare(const std::vector<BlockMatch>& gpu, const std::vector<BlockMatch>& cpu,
             const std::vector<glm::dvec2>& pts, Worst& worst) {
  REQUIRE(gpu.size() == cpu.size());
  for (size_t i = 0; i < gpu.size(); ++i) {
    INFO("point " << i << " at (" << pts[i].x << ", " << pts[i].y << ")");
    REQUIRE(gpu[i].trackable == cpu[i].trackable);
    if (!cpu[i].trackable) continue;
    CHECK(gpu[i].peak == cpu[i].peak);
    const double dc = std::abs(gpu[i].confidence - cpu[i].confidence);
    const double doff =
        std::max(std::abs(gpu[i].offset.x - cpu[i].offset.x), std::abs(gpu[i].offset.y - cpu[i].offset.y));
    CHECK(dc <= 1e-4);
    CHECK(doff <= 1e-3);
    worst.confidence = std::max(worst.confidence, dc);
    worst.offset = std::max(worst.offset, doff);
    ++worst.compared;
  }
}

}  // namespace

TEST_CASE("block matching on the device: the reference's peaks on every point", "[gpu][track]") {
  gpu::BlockMatchKernel kernel(test::gpu_context());
  struct Case {
    int w, h, block, search, points;
    double sx, sy, noise;
  };
  // Sizes off any workgroup or window multiple; 1 point and ~200; motions whole and fractional.
  const Case cases[] = {
      {97, 61, 13, 9, 200, 1.3, -0.4, 1.0},   {97, 61, 13, 9, 1, 2.0, 1.0, 0.0},
      {131, 89, 7, 13, 200, -2.6, 3.2, 2.0},  {53, 47, 5, 5, 200, 0.5, 0.7, 1.0},
      {61, 59, 13, 9, 40, -0.5, 0.5, 0.0},    {131, 89, 7, 13, 1, 4.0, -5.0, 0.0},
      {29, 23, 5, 5, 1, 0.0, 0.0, 3.0},       {97, 61, 13, 9, 200, 4.6, 4.4, 4.0},
  };
  Worst worst;
  int rescored = 0, untrackable = 0;
  uint32_t seed = 1;
  for (const Case& c : cases) {
    INFO(c.w << "x" << c.h << ", block " << c.block << ", search " << c.search << ", " << c.points << " points");
    // A flat patch in the frame's upper left, big enough for whole blocks.
    const Texture t{c.w, c.h, seed, c.noise, 2, c.w / 3, 3, c.h / 2};
    const GrayFrame prev = t.at(0, 0, seed + 100), next = t.at(c.sx, c.sy, seed + 200);
    const std::vector<glm::dvec2> pts = points_over(c.w, c.h, c.points, seed + 300);
    BlockMatchOptions o;
    o.block = c.block;
    o.search = c.search;
    const std::vector<BlockMatch> gpu = kernel.run(prev, next, pts, o);
    const std::vector<BlockMatch> cpu = block_match_ref(prev, next, pts, o);
    compare(gpu, cpu, pts, worst);
    for (const BlockMatch& m : cpu) untrackable += !m.trackable;
    rescored += kernel.last_rescored();
    const bool any = std::any_of(cpu.begin(), cpu.end(), [](const BlockMatch& m) { return m.trackable; });
    CHECK(kernel.last_dispatches() == (any ? 1 : 0));  // all points in one dispatch
    ++seed;
  }
  INFO("largest differences: confidence " << worst.confidence << ", offset " << worst.offset << " px over "
                                          << worst.compared << " points; " << rescored << " rescored on the host");
  CHECK(worst.compared > 500);
  CHECK(untrackable > 10);  // the flat patches
  // The device does the work: the host rescores only the odd doubtful point (most of them here
  // points beyond the edge, whose outermost offsets see the same clamped block and tie exactly).
  CHECK(rescored <= worst.compared / 10);
}

// The tracker's call: the first frame's blocks, searched for around guesses that are off by up to
// 3 px and not on the blocks' centres.
TEST_CASE("block matching on the device: blocks of one frame around guesses in another", "[gpu][track]") {
  gpu::BlockMatchKernel kernel(test::gpu_context());
  Worst worst;
  uint32_t seed = 40;
  for (const glm::ivec2 size : {glm::ivec2(97, 61), glm::ivec2(131, 89)}) {
    const Texture t{size.x, size.y, seed, 1.0, 2, size.x / 3, 3, size.y / 2};
    const GrayFrame ref = t.at(0, 0, seed + 100), next = t.at(5.4, -6.2, seed + 200);
    const std::vector<glm::dvec2> pts = points_over(size.x, size.y, 150, seed + 300);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> off(-3, 3);
    std::vector<glm::dvec2> guesses;
    for (const glm::dvec2 p : pts) guesses.push_back(p + glm::dvec2(5.4 + off(rng), -6.2 + off(rng)));
    const std::vector<BlockMatch> gpu = kernel.run(ref, pts, next, guesses, BlockMatchOptions{});
    const std::vector<BlockMatch> cpu = block_match_ref(ref, pts, next, guesses, BlockMatchOptions{});
    compare(gpu, cpu, pts, worst);
    ++seed;
  }
  INFO("largest differences: confidence " << worst.confidence << ", offset " << worst.offset << " px over "
                                          << worst.compared << " points");
  CHECK(worst.compared > 150);
  CHECK_THROWS_AS(kernel.run(GrayFrame{}, {glm::dvec2(0)}, GrayFrame{}, {}, BlockMatchOptions{}), std::invalid_argument);
}

TEST_CASE("block matching on the device: flat blocks and flat frames", "[gpu][track]") {
  gpu::BlockMatchKernel kernel(test::gpu_context());
  GrayFrame flat;
  flat.width = 45;
  flat.height = 38;
  std::mt19937 rng(4);
  std::normal_distribution<float> noise(0, 0.5f);
  for (int k = 0; k < flat.width * flat.height; ++k) flat.v.push_back(100 + noise(rng));
  const GrayFrame textured = Texture{45, 38, 9}.at(0, 0, 1);
  const std::vector<glm::dvec2> pts = points_over(45, 38, 60, 5);
  for (const int side : {5, 9}) {
    BlockMatchOptions o;
    o.search = side;
    // Nothing to track: no point is trackable, and no dispatch is made.
    const std::vector<BlockMatch> none = kernel.run(flat, textured, pts, o);
    for (const BlockMatch& m : none) CHECK_FALSE(m.trackable);
    CHECK(kernel.last_dispatches() == 0);
    // A textured template against a flat frame: every candidate scores 0, the peak is the
    // first offset in scan order, as the reference has it.
    const std::vector<BlockMatch> gpu = kernel.run(textured, flat, pts, o);
    const std::vector<BlockMatch> cpu = block_match_ref(textured, flat, pts, o);
    Worst worst;
    compare(gpu, cpu, pts, worst);
    CHECK(worst.compared > 50);  // all but the point far outside, whose template is one pixel
    for (const BlockMatch& m : gpu)
      if (m.trackable) {
        CHECK(m.confidence == 0.0);
        CHECK(m.peak == glm::ivec2(-side / 2));
      }
  }
  CHECK(kernel.run(textured, flat, {}, BlockMatchOptions{}).empty());
  BlockMatchOptions even;
  even.block = 8;
  CHECK_THROWS_AS(kernel.run(textured, textured, pts, even), std::invalid_argument);
}

TEST_CASE("block matching on the device: candidates on the flatness threshold", "[gpu][track]") {
  // A checkerboard 100 ± a: every whole 13×13 block holds 85 of one sign and 84 of the other, so
  // Σ(h − h̄)² = a²(169 − 1/169); a puts that 1e-6 to 3e-5 above or below min_std²·169, about
  // as close as float rounding goes. The device flags those candidates and the host scores
  // them (without the flag the count below fails).
  gpu::BlockMatchKernel kernel(test::gpu_context());
  const int w = 71, h = 53;
  const GrayFrame prev = Texture{w, h, 12}.at(0, 0, 1);
  std::vector<glm::dvec2> pts;
  for (int k = 0; k < 12; ++k) pts.push_back({12.3 + 4.1 * k, 14.0 + 2.2 * k});
  pts.push_back({1, 2});  // the edge: clamped blocks, off the threshold
  for (const double rel : {3e-5, -3e-5, 1e-6, -1e-6}) {
    INFO("Σ(h − h̄)² / threshold − 1 = " << rel);
    const double a = std::sqrt(4.0 * 169 * (1 + rel) / (169 - 1.0 / 169));
    GrayFrame next;
    next.width = w;
    next.height = h;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) next.v.push_back(float(100 + ((x + y) % 2 ? a : -a)));
    const std::vector<BlockMatch> gpu = kernel.run(prev, next, pts, BlockMatchOptions{});
    const std::vector<BlockMatch> cpu = block_match_ref(prev, next, pts, BlockMatchOptions{});
    Worst worst;
    compare(gpu, cpu, pts, worst);
    CHECK(worst.compared == int(pts.size()));
    CHECK(kernel.last_rescored() >= 12);
  }
}

