// The affine, brightness-normalised patch alignment of the region tracker (track/patch_align.h):
// a window of a textured frame found again under a known rotation, scale, shift, gain and offset.
#include <catch2/catch.hpp>

#include <glm/geometric.hpp>

#include <cmath>
#include <random>

#include "track/patch_align.h"

using namespace rw;

namespace {

// Smooth texture: a sum of sinusoids, defined everywhere so that any warp of it is exact.
double pattern(glm::dvec2 p) {
  return 120 + 40 * std::sin(0.31 * p.x + 0.17 * p.y) + 30 * std::cos(0.23 * p.y - 0.11 * p.x) +
         20 * std::sin(0.41 * p.x * 0.5 + 0.37 * p.y * 0.5 + 1.0);
}

GrayFrame frame_of(int w, int h, const glm::dmat2& inv_linear, glm::dvec2 centre, glm::dvec2 moved_to, double gain,
                   double offset) {
  GrayFrame f{w, h, std::vector<float>(size_t(w) * size_t(h))};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      // The frame shows the pattern moved so that `centre` lands on `moved_to` under the linear map.
      const glm::dvec2 src = centre + inv_linear * (glm::dvec2(x, y) - moved_to);
      f.v[size_t(y) * size_t(w) + size_t(x)] = float(gain * pattern(src) + offset);
    }
  return f;
}

}  // namespace

TEST_CASE("align_patch: a window found again under rotation, scale, gain and offset", "[cpu][track]") {
  const glm::dvec2 c0(60, 50), c1(66.4, 45.3);
  const double a = 12 * M_PI / 180, s = 1.12;
  const glm::dmat2 linear(s * std::cos(a), s * std::sin(a), -s * std::sin(a), s * std::cos(a));
  const GrayFrame ref = frame_of(120, 100, glm::dmat2(1.0), c0, c0, 1.0, 0.0);
  const GrayFrame now = frame_of(120, 100, glm::inverse(linear), c0, c1, 0.7, 35.0);
  const GrayPyramid p = make_pyramid(now, 1);
  // Started 1.5 px off with the similarity a few degrees and per cent wrong.
  const double a2 = 9 * M_PI / 180, s2 = 1.08;
  const glm::dmat2 guess(s2 * std::cos(a2), s2 * std::sin(a2), -s2 * std::sin(a2), s2 * std::cos(a2));
  PatchAlignOptions o;
  o.stiffness = 0.01;  // the truth is away from the guess: let the data move A
  o.iterations = 30;
  const PatchFit fit = align_patch(ref, c0, p, c1 + glm::dvec2(1.0, -1.0), guess, o);
  REQUIRE(fit.aligned);
  INFO("position off by " << glm::length(fit.position - c1) << " px, zncc " << fit.zncc);
  CHECK(glm::length(fit.position - c1) < 0.05);
  CHECK(fit.zncc > 0.999);
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) CHECK(std::abs(fit.linear[i][j] - linear[i][j]) < 0.02);
  // Held to the guess by the default ridge, the position is still found.
  const PatchFit held = align_patch(ref, c0, p, c1 + glm::dvec2(1.0, -1.0), linear, PatchAlignOptions{});
  CHECK(glm::length(held.position - c1) < 0.05);
}

TEST_CASE("align_patch: a flat reference is not aligned, another pattern scores low", "[cpu][track]") {
  GrayFrame flat{40, 40, std::vector<float>(1600, 80.f)};
  const GrayPyramid p = make_pyramid(flat, 1);
  CHECK_FALSE(align_patch(flat, {20, 20}, p, {20, 20}, glm::dmat2(1.0), PatchAlignOptions{}).aligned);
  const GrayFrame ref = frame_of(80, 80, glm::dmat2(1.0), {40, 40}, {40, 40}, 1, 0);
  GrayFrame noise{80, 80, std::vector<float>(6400)};
  std::mt19937 rng(4);
  for (float& v : noise.v) v = float(rng() % 256);
  const PatchFit f = align_patch(ref, {40, 40}, make_pyramid(noise, 1), {40, 40}, glm::dmat2(1.0), PatchAlignOptions{});
  CHECK(f.zncc < 0.6);
}
