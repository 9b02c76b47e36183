// Curves that keep their shape (track/curve_shape.h).
#include <catch2/catch.hpp>

#include <glm/geometric.hpp>

#include <cmath>

#include "track/curve_shape.h"

using namespace rw;

namespace {

std::vector<glm::dvec2> eye() {  // a closed curve of 8 points, 40 × 16 px
  std::vector<glm::dvec2> p;
  for (int i = 0; i < 8; ++i) p.emplace_back(100 + 20 * std::cos(i * M_PI / 4), 50 + 8 * std::sin(i * M_PI / 4));
  return p;
}

}  // namespace

TEST_CASE("fit_curve_shape: an affine motion is kept exactly, a point without a measurement follows it",
          "[cpu][track]") {
  const auto key = eye();
  const Affine2 motion{glm::dmat2(1.1, 0.1, -0.05, 0.9), {5, -3}};
  std::vector<glm::dvec2> measured;
  for (const auto& p : key) measured.push_back(motion(p));
  std::vector<double> w(key.size(), 1.0);
  w[3] = 0;
  measured[3] = {0, 0};  // no measurement: its value is never read
  // With the region's rotation and scale the curve's own, exact; with the region still, the ridge
  // that holds the curve's map towards it costs a little (measured 0.03 px).
  const CurveShape s = fit_curve_shape(key, measured, w, true, Affine2{motion.linear, {}}, CurveShapeOptions{});
  for (size_t i = 0; i < key.size(); ++i) CHECK(glm::length(s.points[i] - motion(key[i])) < 1e-3);
  CHECK(s.residual_scale == 1.0);
  const CurveShape still = fit_curve_shape(key, measured, w, true, Affine2{}, CurveShapeOptions{});
  for (size_t i = 0; i < key.size(); ++i) CHECK(glm::length(still.points[i] - motion(key[i])) < 0.1);
}

TEST_CASE("fit_curve_shape: a blink is kept, a wrong point that would cross the curve is not", "[cpu][track]") {
  const auto key = eye();
  // The upper lid (points 5, 6, 7 at y < 50) comes down to 2 px above the lower: a blink.
  std::vector<glm::dvec2> blink = key;
  for (size_t i = 5; i <= 7; ++i) blink[i].y = 50 - 1.0;
  for (size_t i = 1; i <= 3; ++i) blink[i].y = 50 + 1.0;
  const std::vector<double> w(key.size(), 1.0);
  const CurveShape closed = fit_curve_shape(key, blink, w, true, Affine2{}, CurveShapeOptions{});
  CHECK(self_crossings(closed.points, true) == 0);
  CHECK(closed.points[6].y < closed.points[2].y);
  CHECK(std::abs(closed.points[6].y - closed.points[2].y) < 4.0);
  // One point measured on the far side of the curve (a wrong match): no crossing comes of it.
  std::vector<glm::dvec2> wrong = key;
  wrong[6].y = 70;
  REQUIRE(self_crossings(wrong, true) > 0);
  const CurveShape kept = fit_curve_shape(key, wrong, w, true, Affine2{}, CurveShapeOptions{});
  CHECK(self_crossings(kept.points, true) == 0);
  CHECK(gaps_within(key, kept.points, true, 0.4, 2.5));
}
