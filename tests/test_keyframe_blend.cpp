// The blend of the two passes between keyframes (track/keyframe_tracking.h, blend_passes).
#include <catch2/catch.hpp>

#include <glm/geometric.hpp>

#include "track/curve_shape.h"
#include "track/keyframe_tracking.h"

using namespace rw;

namespace {

TrackedFrame frame_of(std::vector<std::vector<glm::dvec2>> points, std::vector<std::vector<double>> confidence) {
  TrackedFrame f;
  for (size_t c = 0; c < points.size(); ++c) {
    Curve curve;
    curve.name = "curve" + std::to_string(c);
    curve.points = std::move(points[c]);
    f.source.emplace_back(curve.points.size(), PointSource::Keyframe);
    f.curves.push_back(std::move(curve));
  }
  f.confidence = std::move(confidence);
  return f;
}

}  // namespace

TEST_CASE("blend_passes: weighted by nearness and confidence", "[cpu][track]") {
  const TrackedFrame fwd = frame_of({{{0, 0}, {10, 0}}}, {{1.0, 1.0}}), bwd = frame_of({{{4, 0}, {10, 8}}}, {{1.0, 0.0}});
  const TrackedFrame out = blend_passes(fwd, bwd, 0.75, fwd.curves);
  CHECK(out.curves[0].points[0].x == Approx(1.0));  // 0.75 · 0 + 0.25 · 4
  // The backward pass lost the second point (confidence 0, floored at 0.05): nearly the forward's.
  CHECK(out.curves[0].points[1].y == Approx(0.25 * 0.05 * 8 / (0.75 + 0.25 * 0.05)));
}

// A lower lip whose blend would cross itself takes the nearer pass' shape; the upper lip, which
// shares its corner, is blended from both and would leave the corner if it did not do the same.
TEST_CASE("blend_passes: a curve that takes the nearer pass takes the curves sharing its ends along", "[cpu][track]") {
  // Each pass' lower lip does not cross itself; its first three points from the forward pass and
  // its last from the backward one do.
  const std::vector<glm::dvec2> lower_fwd = {{0, 0}, {10, 0}, {10, 10}, {0, 10}}, lower_bwd = {{0, -6}, {10, 0}, {20, -10}, {5, -5}};
  const std::vector<glm::dvec2> upper_fwd = {{0, 0}, {-10, 5}, {-20, 0}}, upper_bwd = {{0, -6}, {-10, -1}, {-20, -6}};
  REQUIRE(self_crossings(lower_fwd, false) == 0);
  REQUIRE(self_crossings(lower_bwd, false) == 0);
  const TrackedFrame fwd = frame_of({lower_fwd, upper_fwd}, {{1, 1, 1, 0}, {1, 1, 1}});
  const TrackedFrame bwd = frame_of({lower_bwd, upper_bwd}, {{0, 0, 0, 1}, {1, 1, 1}});
  const TrackedFrame out = blend_passes(fwd, bwd, 0.5, fwd.curves);
  CHECK(out.curves[0].points == lower_fwd);  // w = 0.5: the forward pass is the nearer
  CHECK(out.curves[1].points == upper_fwd);
  CHECK(glm::length(out.curves[0].points[0] - out.curves[1].points[0]) < 1e-12);
  // A curve that shares no end with it is blended as ever.
  const TrackedFrame fwd3 = frame_of({lower_fwd, {{50, 0}, {60, 0}}}, {{1, 1, 1, 0}, {1, 1}});
  const TrackedFrame bwd3 = frame_of({lower_bwd, {{50, 4}, {60, 4}}}, {{0, 0, 0, 1}, {1, 1}});
  CHECK(blend_passes(fwd3, bwd3, 0.5, fwd3.curves).curves[1].points[0].y == Approx(2.0));
}
