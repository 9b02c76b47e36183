// Block matching's CPU reference (track/block_match.h) against motions known exactly, and
// against OpenCV's implementation of the same measure.
#include <catch2/catch.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "track/block_match.h"

using namespace rw;

namespace {

// A smooth random texture (sum of sines), sampled at (x − sx, y − sy): the frame moved by s.
GrayFrame texture(int w, int h, double sx, double sy, uint32_t seed) {
  std::mt19937 rng(seed);
  // 40 waves of random direction, 6–30 px long: a pattern with a sharp, round correlation peak.
  std::uniform_real_distribution<double> f(0.2, 1.0), ph(0, 6.283), a(3, 8);
  double fx[40], fy[40], p[40], amp[40];
  for (int k = 0; k < 40; ++k) {
    const double r = f(rng), t = ph(rng);
    fx[k] = r * std::cos(t);
    fy[k] = r * std::sin(t);
    p[k] = ph(rng);
    amp[k] = a(rng);
  }
  GrayFrame g;
  g.width = w;
  g.height = h;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double v = 128;
      for (int k = 0; k < 40; ++k) v += amp[k] * std::sin(fx[k] * (x - sx) + fy[k] * (y - sy) + p[k]);
      g.v.push_back(float(v));
    }
  return g;
}

}  // namespace

TEST_CASE("block matching: whole-pixel motions are found exactly, with confidence 1", "[cpu][track]") {
  const GrayFrame a = texture(80, 60, 0, 0, 1);
  for (const glm::ivec2 shift : {glm::ivec2(0, 0), glm::ivec2(3, -2), glm::ivec2(-4, 4), glm::ivec2(1, 0)}) {
    const GrayFrame b = texture(80, 60, shift.x, shift.y, 1);
    const std::vector<BlockMatch> m = block_match_ref(a, b, {{40, 30}, {20.4, 25.6}, {60, 40}}, BlockMatchOptions{});
    for (const BlockMatch& k : m) {
      CHECK(k.trackable);
      CHECK(k.peak == shift);
      CHECK(k.confidence == Approx(1.0).margin(1e-9));
      // The correlation peak is not a symmetric parabola: the sub-pixel step moves an exact
      // match by up to 0.07 px here.
      CHECK(std::abs(k.offset.x - shift.x) <= 0.1);
      CHECK(std::abs(k.offset.y - shift.y) <= 0.1);
    }
  }
}

TEST_CASE("block matching: sub-pixel motions are found to about a sixth of a pixel", "[cpu][track]") {
  // A parabola through whole-pixel correlations is biased toward the pixels ("pixel locking"):
  // measured over 315 points of five textures moved by (1.3, −0.4), mean error 0.156 px, at
  // most 0.486, the whole-pixel peak at (1, −1) or (2, 0) instead of (1, 0) for 73 of them.
  double sum = 0, worst = 0;
  int n = 0;
  for (uint32_t seed = 1; seed < 6; ++seed) {
    const GrayFrame a = texture(120, 100, 0, 0, seed), b = texture(120, 100, 1.3, -0.4, seed);
    std::vector<glm::dvec2> pts;
    for (int y = 20; y <= 80; y += 10)
      for (int x = 20; x <= 100; x += 10) pts.push_back({double(x), double(y)});
    for (const BlockMatch& k : block_match_ref(a, b, pts, BlockMatchOptions{})) {
      const double e = glm::length(k.offset - glm::dvec2(1.3, -0.4));
      sum += e;
      worst = std::max(worst, e);
      ++n;
      CHECK(k.confidence > 0.9);
    }
  }
  INFO("mean " << sum / n << " px, max " << worst << " px over " << n << " points");
  CHECK(sum / n <= 0.2);
  CHECK(worst <= 0.5);
}

TEST_CASE("block matching: the measure is invariant to brightness and contrast, and signed", "[cpu][track]") {
  const GrayFrame a = texture(40, 40, 0, 0, 3);
  GrayFrame brighter = a, negative = a;
  for (float& v : brighter.v) v = 1.2f * v + 8;
  for (float& v : negative.v) v = 255 - v;
  const std::vector<double> c = correlation_window(a, brighter, {20, 20}, BlockMatchOptions{});
  CHECK(c[c.size() / 2] == Approx(1.0).margin(1e-9));
  const std::vector<double> n = correlation_window(a, negative, {20, 20}, BlockMatchOptions{});
  CHECK(n[n.size() / 2] == Approx(-1.0).margin(1e-9));
  for (double v : c) CHECK(std::abs(v) <= 1.0 + 1e-12);
}

TEST_CASE("block matching: flat blocks are untrackable, not matched at random", "[cpu][track]") {
  GrayFrame flat;
  flat.width = flat.height = 40;
  flat.v.assign(1600, 100.0f);
  std::mt19937 rng(4);
  std::normal_distribution<float> noise(0, 0.5f);
  for (float& v : flat.v) v += noise(rng);  // under min_std = 2
  const std::vector<BlockMatch> m = block_match_ref(flat, flat, {{20, 20}}, BlockMatchOptions{});
  CHECK_FALSE(m[0].trackable);
  // A textured template against a flat frame scores 0 everywhere.
  const std::vector<double> c = correlation_window(texture(40, 40, 0, 0, 5), flat, {20, 20}, BlockMatchOptions{});
  for (double v : c) CHECK(v == 0.0);
}

TEST_CASE("block matching: sizes are configurable; blocks at the frame border repeat its edge", "[cpu][track]") {
  const GrayFrame a = texture(50, 50, 0, 0, 6), b = texture(50, 50, 2, 1, 6);
  BlockMatchOptions o;
  o.block = 7;
  o.search = 13;
  CHECK(correlation_window(a, b, {25, 25}, o).size() == 169);
  CHECK(block_match_ref(a, b, {{25, 25}}, o)[0].peak == glm::ivec2(2, 1));
  const std::vector<BlockMatch> edge = block_match_ref(a, b, {{0, 0}, {49, 49}, {0, 49}}, BlockMatchOptions{});
  for (const BlockMatch& k : edge) CHECK(std::isfinite(k.confidence));
  o.block = 8;
  CHECK_THROWS_AS(block_match_ref(a, b, {{25, 25}}, o), std::invalid_argument);
  CHECK(parabola_peak(0.5, 1.0, 0.5) == 0.0);
  CHECK(parabola_peak(0.0, 1.0, 0.5) == Approx(1.0 / 6));
}

TEST_CASE("block matching: the same best offset as OpenCV's TM_CCOEFF_NORMED", "[cpu][track]") {
  // cv::matchTemplate on the point's window (block + search − 1 pixels a side) against its
  // block, for points whose windows lie inside the frame (OpenCV does not repeat edges).
  const BlockMatchOptions o;
  const int r = o.block / 2, s = o.search / 2;
  int same = 0, total = 0;
  double worst = 0;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> shift(-4.4, 4.4);
  for (uint32_t seed = 1; seed <= 10; ++seed) {
    const glm::dvec2 motion(shift(rng), shift(rng));
    const GrayFrame a = texture(96, 80, 0, 0, seed), b = texture(96, 80, motion.x, motion.y, seed);
    cv::Mat ma(a.height, a.width, CV_32F, const_cast<float*>(a.v.data()));
    cv::Mat mb(b.height, b.width, CV_32F, const_cast<float*>(b.v.data()));
    std::vector<glm::dvec2> pts;
    for (int k = 0; k < 30; ++k)
      pts.push_back({std::uniform_real_distribution<double>(r + s + 1, a.width - r - s - 2)(rng),
                     std::uniform_real_distribution<double>(r + s + 1, a.height - r - s - 2)(rng)});
    const std::vector<BlockMatch> m = block_match_ref(a, b, pts, o);
    for (size_t k = 0; k < pts.size(); ++k) {
      const int cx = int(std::lround(pts[k].x)), cy = int(std::lround(pts[k].y));
      cv::Mat result;
      cv::matchTemplate(mb(cv::Rect(cx - r - s, cy - r - s, o.block + o.search - 1, o.block + o.search - 1)),
                        ma(cv::Rect(cx - r, cy - r, o.block, o.block)), result, cv::TM_CCOEFF_NORMED);
      cv::Point best;
      double peak;
      cv::minMaxLoc(result, nullptr, &peak, nullptr, &best);
      ++total;
      if (glm::ivec2(best.x - s, best.y - s) == m[k].peak) ++same;
      worst = std::max(worst, std::abs(peak - m[k].confidence));
    }
  }
  INFO(same << " of " << total << " points agree; peak values differ by at most " << worst);
  CHECK(same >= 0.99 * total);
  CHECK(worst < 1e-4);
}
