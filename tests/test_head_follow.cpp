// `--pose follow` (retarget/head_follow.h): the driver's pose carried onto the target against the
// conjugate of a known pose by a known map, the region's weight and fit, and the followed field
// against the inverse of the region's move.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <random>

#include <glm/geometric.hpp>

#include "drawing/drawing_io.h"
#include "similarity_fixture.h"
#include "retarget/head_follow.h"

using namespace rw;
using test::similarity;

namespace {

// The astronaut's drawing and the same drawing twice the size, moved (40, 10): a map M(p) = 2p + (40, 10).
struct Doubled {
  Drawing small = read_drawing(ROTOWARP_ASSETS "/astronaut.drawing.json");
  Drawing large = small;
  CrossMap map;
  Doubled() {
    large.width *= 2;
    large.height *= 2;
    for (Curve& c : large.curves)
      for (glm::dvec2& p : c.points) p = 2.0 * p + glm::dvec2(40, 10);
    map = fit_cross_map(small, large, "small", "large");
  }
  glm::dvec2 m(glm::dvec2 p) const { return 2.0 * p + glm::dvec2(40, 10); }
  glm::dvec2 m_inverse(glm::dvec2 y) const { return (y - glm::dvec2(40, 10)) * 0.5; }
};

}  // namespace

TEST_CASE("head follow: a pose carried through a scaling map is its conjugate", "[cpu][pose]") {
  const Doubled d;
  const std::vector<RigidPoint> rigid = rigid_points(d.small.curves, {});
  const HeadCarry carry = head_carry(d.small.curves, rigid, d.map);
  CHECK(carry.size_ratio == Approx(2).margin(1e-3));
  CHECK(glm::distance(carry.target_centre, d.m(carry.driver_centre)) < 0.01);
  // Reference the first frame: S = M·Q·M⁻¹ exactly, a turn of 12°, 10 % larger, moved (20, −10).
  const Affine2 q = similarity(12, 1.1, {225, 120}, {20, -10});
  const HeadMove move = carry_pose(carry, q, Affine2{}, {});
  CHECK(move.angle == Approx(12).margin(1e-9));
  CHECK(move.scale == Approx(1.1).margin(1e-9));
  const Affine2 s = move.similarity();
  double worst = 0;
  for (const Curve& c : d.large.curves)
    for (const glm::dvec2& y : c.points) worst = std::max(worst, glm::distance(s(y), d.m(q(d.m_inverse(y)))));
  CHECK(worst < 0.02);
  // Another reference: the pose from it to now, about where the head is at the reference.
  const Affine2 r = similarity(-5, 0.95, {225, 120}, {-30, 15});
  const HeadMove from_r = carry_pose(carry, r.then(q), r, {});
  CHECK(from_r.angle == Approx(12).margin(1e-9));
  CHECK(from_r.scale == Approx(1.1).margin(1e-9));
  const glm::dvec2 c = r(carry.driver_centre);
  CHECK(glm::distance(from_r.shift, 2.0 * (q(c) - c)) < 0.02);
  // The share and the clamp: half the turn, the scale held at 1.25.
  const HeadMove half = carry_pose(carry, q, Affine2{}, {.strength = 0.5});
  CHECK(half.angle == Approx(6));
  CHECK(half.scale == Approx(std::sqrt(1.1)));
  const HeadMove big = carry_pose(carry, similarity(0, 1.6, {225, 120}, {}), Affine2{}, {});
  CHECK(big.scale == Approx(1.25));
  // At 0 the move is nothing; at 1 it moves the centre by its shift.
  const glm::dvec2 p(300, 200);
  CHECK(glm::distance(move.similarity(0)(p), p) < 1e-9);
  CHECK(glm::distance(move.similarity(1)(move.centre), move.centre + move.shift) < 1e-9);
}

TEST_CASE("head follow: the region holds the drawing, fades out and stays inside the canvas", "[cpu][pose]") {
  const Drawing d = read_drawing(ROTOWARP_ASSETS "/cat.drawing.json");
  const HeadRegion r = head_region(d.curves, d.width, d.height);
  // The eyes' and the nose's middles are inside; the canvas' border is beyond the band.
  for (const Curve& c : d.curves) {
    glm::dvec2 mid(0.0);
    for (const glm::dvec2& p : c.points) mid += p / double(c.points.size());
    CHECK(r.weight(mid) == 1);
  }
  for (int x = 0; x < d.width; ++x) {
    CHECK(r.weight({x, 0}) == 0);
    CHECK(r.weight({x, 1}) == 0);
    CHECK(r.weight({x, d.height - 2}) == 0);
  }
  for (int y = 0; y < d.height; ++y) {
    CHECK(r.weight({1, y}) == 0);
    CHECK(r.weight({d.width - 2, y}) == 0);
  }
  // Along every ray from the centre the weight falls from 1 to 0, never rising, over at least
  // 0.3 of the radii.
  for (int k = 0; k < 16; ++k) {
    const glm::dvec2 u(std::cos(k * std::numbers::pi / 8), std::sin(k * std::numbers::pi / 8));
    double last = 1, first_below = 0, last_above = 0;
    for (double t = 0; t <= 3; t += 0.005) {
      const double w = r.weight(r.centre + t * u * r.radii);
      CHECK(w <= last + 1e-12);
      if (w < 1 && first_below == 0) first_below = t;
      if (w > 0) last_above = t;
      last = w;
    }
    CHECK(last == 0);
    CHECK(first_below >= 1);
    CHECK(last_above - first_below >= 0.3 - 0.015);  // the steps of 0.005
  }
}

TEST_CASE("head follow: the followed field samples where the expression's takes T⁻¹(q)", "[cpu][pose]") {
  const Drawing d = read_drawing(ROTOWARP_ASSETS "/astronaut.drawing.json");
  const HeadRegion region = head_region(d.curves, d.width, d.height);
  // A move the band takes without folding (the astronaut's head is 35 px from the top, its band
  // there 26 px: a larger one folds it, and follow_field says so: below).
  const Affine2 s = similarity(5, 1.04, region.centre, {10, -4});
  // A smooth expression field on a grid of step 4 over the canvas and a margin.
  Field e(133, 133, -8, -8, 4);
  for (int j = 0; j < e.ny; ++j)
    for (int i = 0; i < e.nx; ++i)
      e.at(i, j) = glm::vec2(3 * std::sin(0.02 * i * 4), 2 * std::cos(0.015 * j * 4));
  std::size_t unresolved = 0;
  const Field f = follow_field(e, s, region, &unresolved);
  CHECK(unresolved == 0);
  double worst_inverse = 0, worst_inside = 0;
  int inside = 0;
  for (int j = 0; j < f.ny; ++j)
    for (int i = 0; i < f.nx; ++i) {
      const glm::dvec2 q(f.origin_x + i * f.step, f.origin_y + j * f.step);
      // q samples x + e(x), x = T⁻¹(q): x found again from it by fixed-point steps (e is small
      // and smooth), then T(x) must be q.
      const glm::dvec2 sampled = q + glm::dvec2(f.at(i, j));
      glm::dvec2 y = sampled;
      for (int k = 0; k < 50; ++k) y = sampled - glm::dvec2(e.sample(float(y.x), float(y.y)));
      worst_inverse = std::max(worst_inverse, glm::distance(follow_point(y, s, region), q));
      // Inside the moved region, T⁻¹ is S⁻¹.
      const glm::dvec2 back = s.inverse()(q);
      if (region.weight(back) == 1) {
        ++inside;
        worst_inside = std::max(worst_inside, glm::distance(y, back));
      }
    }
  CHECK(worst_inverse < 1e-3);
  CHECK(worst_inside < 1e-3);
  CHECK(inside > 1000);
  // The head grown a third and moved 40 px up folds the band at the top: nodes with no inverse.
  follow_field(e, similarity(0, 1.25, region.centre, {0, -40}), region, &unresolved);
  CHECK(unresolved > 0);
  // With no move the field is the expression's.
  const Field same = follow_field(e, Affine2{}, region);
  for (size_t n = 0; n < e.d.size(); ++n) CHECK(same.d[n] == e.d[n]);
}
