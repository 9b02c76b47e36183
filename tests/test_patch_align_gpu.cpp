// Patch alignment on the device (gpu/kernels/patch_align.h) against align_patch, request by
// request: textures moved by known small affine motions, with gain, offset and noise.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <random>

#include "gpu/kernels/patch_align.h"
#include "gpu_context.h"
#include "track/patch_align.h"

using namespace rw;

namespace {

// The tolerances of the device against align_patch's doubles, from the largest differences
// measured on lavapipe over these tests' ~1150 requests: position 5.2e-6 px, A 3.3e-7, ZNCC
// 6.6e-7 (the tolerances 6–15× these). A ridge 0.1 % stiffer on the device, its weights' sum
// 0.01 % off, failed 601 of the 4662 checks.
constexpr double kPositionTolerance = 5e-5;  // px
constexpr double kLinearTolerance = 5e-6;
constexpr double kZnccTolerance = 4e-6;

// A smooth random texture (a sum of sines, as in test_block_match_gpu.cpp), defined everywhere,
// with a flat patch (100 ± 0.3, under min_std = 2) over [fx0, fx1) × [fy0, fy1) of the
// reference's coordinates.
struct Texture {
  uint32_t seed;
  double fx0 = 0, fx1 = 0, fy0 = 0, fy1 = 0;
  double kx[24], ky[24], ph[24], amp[24];

  explicit Texture(uint32_t s, double x0 = 0, double x1 = 0, double y0 = 0, double y1 = 0)
      : seed(s), fx0(x0), fx1(x1), fy0(y0), fy1(y1) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> f(0.1, 0.6), p(0, 6.283), a(4, 10);
    for (int k = 0; k < 24; ++k) {
      const double r = f(rng), t = p(rng);
      kx[k] = r * std::cos(t);
      ky[k] = r * std::sin(t);
      ph[k] = p(rng);
      amp[k] = a(rng);
    }
  }

  double at(glm::dvec2 q, double flat_noise) const {
    if (q.x >= fx0 && q.x < fx1 && q.y >= fy0 && q.y < fy1) return 100 + flat_noise;
    double v = 128;
    for (int k = 0; k < 24; ++k) v += amp[k] * std::sin(kx[k] * q.x + ky[k] * q.y + ph[k]);
    return v;
  }

  // The texture moved by x ↦ centre + M (x − centre) + shift, then gain, offset and noise σ.
  GrayFrame frame(int w, int h, const glm::dmat2& m, glm::dvec2 shift, double gain, double offset, double noise,
                  uint32_t noise_seed) const {
    const glm::dvec2 centre(w / 2.0, h / 2.0);
    const glm::dmat2 inv = glm::inverse(m);
    std::mt19937 rng(noise_seed);
    std::normal_distribution<double> n(0, 1);
    GrayFrame g{w, h, std::vector<float>(size_t(w) * size_t(h))};
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const glm::dvec2 src = centre + inv * (glm::dvec2(x, y) - centre - shift);
        g.v[size_t(y) * size_t(w) + size_t(x)] = float(gain * at(src, 0.3 * n(rng)) + offset + noise * n(rng));
      }
    return g;
  }
};

glm::dmat2 similarity(double degrees, double scale) {
  const double a = degrees * M_PI / 180;
  return glm::dmat2(scale * std::cos(a), scale * std::sin(a), -scale * std::sin(a), scale * std::cos(a));
}

// Requests at random reference points over the frame and up to `beyond` px outside it, their
// guesses the true motion's plus up to `off` px, A's guess the motion's a little wrong.
std::vector<PatchRequest> requests_over(int w, int h, int count, const glm::dmat2& m, glm::dvec2 shift,
                                             double off, double beyond, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(-beyond, w - 1 + beyond), uy(-beyond, h - 1 + beyond), u(-off, off),
      e(-0.03, 0.03);
  const glm::dvec2 centre(w / 2.0, h / 2.0);
  std::vector<PatchRequest> out;
  for (int k = 0; k < count; ++k) {
    PatchRequest q;
    q.ref_point = {ux(rng), uy(rng)};
    q.guess = centre + m * (q.ref_point - centre) + shift + glm::dvec2(u(rng), u(rng));
    q.linear_guess = m + glm::dmat2(e(rng), e(rng), e(rng), e(rng));
    out.push_back(q);
  }
  return out;
}

struct Worst {
  double position = 0, linear = 0, zncc = 0;
  int compared = 0, aligned = 0, not_aligned = 0, realigned = 0;
};

void compare(const std::vector<PatchFit>& gpu, const std::vector<PatchFit>& cpu,
             const std::vector<PatchRequest>& requests, Worst& worst) {
  REQUIRE(gpu.size() == cpu.size());
  for (size_t i = 0; i < gpu.size(); ++i) {
    INFO("request " << i << ": reference point (" << requests[i].ref_point.x << ", " << requests[i].ref_point.y
                    << "), guess (" << requests[i].guess.x << ", " << requests[i].guess.y << ")");
    CHECK(gpu[i].aligned == cpu[i].aligned);
    // Unaligned fits are compared too: where the window left the frame, they hold where it was.
    const double dp = std::max(std::abs(gpu[i].position.x - cpu[i].position.x),
                               std::abs(gpu[i].position.y - cpu[i].position.y));
    double da = 0;
    for (int c = 0; c < 2; ++c)
      for (int r = 0; r < 2; ++r) da = std::max(da, std::abs(gpu[i].linear[c][r] - cpu[i].linear[c][r]));
    const double dz = std::abs(gpu[i].zncc - cpu[i].zncc);
    CHECK(dp <= kPositionTolerance);
    CHECK(da <= kLinearTolerance);
    CHECK(dz <= kZnccTolerance);
    worst.position = std::max(worst.position, dp);
    worst.linear = std::max(worst.linear, da);
    worst.zncc = std::max(worst.zncc, dz);
    ++worst.compared;
    (cpu[i].aligned ? worst.aligned : worst.not_aligned) += 1;
  }
}

}  // namespace

TEST_CASE("patch alignment on the device: align_patch's fits, request by request", "[gpu][patch_align_gpu]") {
  // A workgroup of the device's subgroup (8 on lavapipe: no barrier), and of several subgroups
  // (24, 64), whose sums go through shared memory as on devices with smaller subgroups.
  const uint32_t local = GENERATE(0u, 24u, 64u);
  INFO("workgroup " << (local ? std::to_string(local) : std::string("the subgroup")));
  gpu::PatchAlignKernel kernel(test::gpu_context(), local);
  struct Case {
    int w, h, radius, count;
    double degrees, scale, sx, sy, noise;
    bool translation_only;
  };
  // Sizes off any multiple; radii whose windows are not multiples of the workgroup (the device's
  // subgroup, 8 on lavapipe; 7: 225 samples, 10: 441); one request alone.
  const Case cases[] = {
      {160, 120, 7, 200, 0.0, 1.0, 1.3, -0.8, 1.0, true},  {160, 120, 7, 100, 3.0, 1.03, 1.3, -0.8, 1.0, false},
      {131, 97, 5, 150, -4.0, 0.97, -2.2, 1.4, 2.0, false}, {131, 97, 5, 150, 2.0, 1.0, -2.2, 1.4, 2.0, true},
      {97, 61, 10, 80, 1.5, 1.02, 0.4, 0.6, 0.5, false},    {97, 61, 3, 120, 0.0, 1.0, 3.1, 2.4, 1.0, true},
      {97, 61, 7, 1, 2.0, 1.01, 0.5, 0.5, 0.0, false},      {53, 47, 7, 150, 5.0, 1.05, 1.0, -1.0, 1.0, false},
  };
  Worst worst;
  uint32_t seed = 1;
  for (const Case& c : cases) {
    INFO(c.w << "x" << c.h << ", radius " << c.radius << ", " << c.count << " requests"
             << (c.translation_only ? ", translation only" : ""));
    // A flat patch in the reference's upper left: flat windows there, and windows half on it.
    const Texture tex(seed, 3, c.w / 3.0, 2, c.h / 2.5);
    const glm::dmat2 m = similarity(c.degrees, c.scale);
    const GrayFrame ref = tex.frame(c.w, c.h, glm::dmat2(1.0), {0, 0}, 1.0, 0.0, c.noise, seed + 100);
    const GrayFrame now = tex.frame(c.w, c.h, m, {c.sx, c.sy}, 0.8, 20.0, c.noise, seed + 200);
    const GrayPyramid pyramid = make_pyramid(now, 1);
    // Reference points up to 6 px beyond the frame: guesses outside it, windows leaving it.
    const std::vector<PatchRequest> requests = requests_over(c.w, c.h, c.count, m, {c.sx, c.sy}, 1.5, 6, seed + 300);
    PatchAlignOptions o;
    o.radius = c.radius;
    o.translation_only = c.translation_only;
    const std::vector<PatchFit> gpu = kernel.run(ref, requests, pyramid, o);
    const std::vector<PatchFit> cpu = gpu::align_patch_ref(ref, requests, pyramid, o);
    compare(gpu, cpu, requests, worst);
    worst.realigned += kernel.last_realigned();
    ++seed;
  }
  INFO("largest differences: position " << worst.position << " px, linear " << worst.linear << ", zncc "
                                        << worst.zncc << " over " << worst.compared << " requests ("
                                        << worst.aligned << " aligned); " << worst.realigned
                                        << " aligned again on the host");
  WARN("largest differences: position " << worst.position << " px, linear " << worst.linear << ", zncc "
                                        << worst.zncc << " over " << worst.compared << " requests ("
                                        << worst.aligned << " aligned); " << worst.realigned
                                        << " aligned again on the host");
  CHECK(worst.aligned > 600);
  CHECK(worst.not_aligned > 30);  // flat windows, guesses outside, windows that left the frame
  // The device does the work: the host aligns again only the odd request in doubt.
  CHECK(worst.realigned <= worst.compared / 10);
}

TEST_CASE("patch alignment on the device: flat references, guesses outside and windows leaving the frame",
          "[gpu][patch_align_gpu]") {
  gpu::PatchAlignKernel kernel(test::gpu_context());
  const int w = 80, h = 64;
  const Texture tex(21, 0, 30, 0, 30);  // the upper left flat
  const GrayFrame ref = tex.frame(w, h, glm::dmat2(1.0), {0, 0}, 1.0, 0.0, 0.5, 7);
  // A shift towards the upper left: windows at the left and top edges are pushed out of the
  // frame, those at the right and bottom edges come in.
  const glm::dmat2 a = similarity(2, 1.0);
  const glm::dvec2 shift(-3.5, -2.5);
  const GrayFrame now = tex.frame(w, h, a, shift, 1.0, 0.0, 0.5, 8);
  const GrayPyramid pyramid = make_pyramid(now, 1);
  std::vector<PatchRequest> requests;
  auto add = [&](glm::dvec2 ref_point, glm::dvec2 guess) {
    PatchRequest q;
    q.ref_point = ref_point;
    q.guess = guess;
    q.linear_guess = a;
    requests.push_back(q);
  };
  add({12, 12}, {16, 15});        // flat reference: not aligned, at the guess
  add({40, 30}, {-0.6, 20});      // guess beyond the left edge: not aligned
  add({40, 30}, {20, h - 0.4});   // beyond the bottom edge
  add({40, 30}, {-0.5001, 20});   // just beyond the in-frame bound
  add({40, 30}, {w - 0.4999, 20});
  add({40, 30}, {-0.5, -0.5});    // on the bound itself: in the frame
  add({40, 30}, {w - 0.5, h - 0.5});
  // Along each edge, the guesses on the edge's pixels and half a pixel beyond them.
  const glm::dvec2 centre(w / 2.0, h / 2.0);
  auto moved = [&](glm::dvec2 p) { return centre + a * (p - centre) + shift; };
  for (int k = 0; k < 24; ++k) {
    const double u = 0.04 * k;
    for (const glm::dvec2 p : {glm::dvec2(u, 32 + 1.2 * k), glm::dvec2(w - 1 - u, 3 + 1.2 * k),
                               glm::dvec2(33 + 1.8 * k, u), glm::dvec2(3 + 1.8 * k, h - 1 - u)}) {
      const glm::dvec2 g = moved(p);
      add(p, {std::clamp(g.x, -0.5 + 0.02 * k, w - 0.5 - 0.02 * k), std::clamp(g.y, -0.5 + 0.02 * k, h - 0.5 - 0.02 * k)});
    }
  }
  Worst worst;
  for (const bool translation_only : {true, false}) {
    PatchAlignOptions o;
    o.translation_only = translation_only;
    const std::vector<PatchFit> gpu = kernel.run(ref, requests, pyramid, o);
    const std::vector<PatchFit> cpu = gpu::align_patch_ref(ref, requests, pyramid, o);
    for (int k = 0; k < 5; ++k) CHECK_FALSE(cpu[size_t(k)].aligned);
    CHECK(gpu[0].position == requests[0].guess);
    compare(gpu, cpu, requests, worst);
    worst.realigned += kernel.last_realigned();
  }
  WARN("edges: largest differences: position " << worst.position << " px, linear " << worst.linear << ", zncc "
                                                << worst.zncc << " over " << worst.compared << " requests ("
                                                << worst.not_aligned << " not aligned); " << worst.realigned
                                                << " aligned again on the host");
  CHECK(worst.not_aligned > 10);
  CHECK(worst.aligned > 10);
  // The host's share stays small here too (6 of 206 measured): the kernel decides the edges.
  CHECK(worst.realigned <= worst.compared / 10);
}

TEST_CASE("patch alignment on the device: no requests, none to align", "[gpu][patch_align_gpu]") {
  gpu::PatchAlignKernel kernel(test::gpu_context());
  const Texture tex(5);
  const GrayFrame ref = tex.frame(40, 30, glm::dmat2(1.0), {0, 0}, 1.0, 0.0, 0.0, 1);
  const GrayPyramid pyramid = make_pyramid(ref, 1);
  CHECK(kernel.run(ref, {}, pyramid, PatchAlignOptions{}).empty());
  // Every guess outside: nothing goes to the device, every fit the guess, unaligned.
  std::vector<PatchRequest> outside(3);
  for (PatchRequest& q : outside) q.guess = {-5, 3};
  for (const PatchFit& f : kernel.run(ref, outside, pyramid, PatchAlignOptions{})) {
    CHECK_FALSE(f.aligned);
    CHECK(f.position == glm::dvec2(-5, 3));
  }
}

// The figures in patch_align.cpp: the tracker's batch on a 720 × 528 frame. Hidden ([.]):
// a measurement, not a check.
TEST_CASE("patch alignment on the device: timing against the CPU loop", "[.][gpu][bench][patch_align_gpu_bench]") {
  const int w = 720, h = 528;
  const Texture tex(77);
  const glm::dmat2 m = similarity(1.5, 1.01);
  const glm::dvec2 shift(2.3, -1.7);
  const GrayFrame ref = tex.frame(w, h, glm::dmat2(1.0), {0, 0}, 1.0, 0.0, 1.0, 1);
  const GrayPyramid pyramid = make_pyramid(tex.frame(w, h, m, shift, 0.9, 10.0, 1.0, 2), 1);
  std::vector<PatchRequest> corners = requests_over(w, h, 200, m, shift, 1.0, 0, 3);
  std::vector<PatchRequest> points = requests_over(w, h, 100, m, shift, 1.0, 0, 4);
  PatchAlignOptions o;
  o.translation_only = true;
  const gpu::PatchAlignTiming tc = gpu::time_patch_align(test::gpu_context(), ref, corners, pyramid, o);
  o.translation_only = false;
  const gpu::PatchAlignTiming tp = gpu::time_patch_align(test::gpu_context(), ref, points, pyramid, o);
  WARN("200 translation-only requests: CPU " << tc.cpu_ms << " ms, device " << tc.device_ms << " ms ("
                                             << tc.realigned << " aligned again); 100 affine: CPU " << tp.cpu_ms
                                             << " ms, device " << tp.device_ms << " ms (" << tp.realigned << ")");
}
