// Curves read as smooth curves through their points (drawing/smooth_curve.h): through every
// point, sharp at corners, the polyline's own points for curves too short to bend; and the
// reason they exist: the exact spline through them settles as the resampling gets denser.
#include <catch2/catch.hpp>

#include <cmath>

#include <glm/geometric.hpp>

#include "drawing/resample.h"
#include "drawing/smooth_curve.h"
#include "solve/thin_plate.h"
#include "solve/tps_exact.h"

using namespace rw;

TEST_CASE("smooth curve: passes through every point, sharp at corners", "[cpu]") {
  Curve arc{"arc", false, false, {{0, 0}, {10, 8}, {20, 10}, {30, 8}, {40, 0}}, {}};
  const std::vector<glm::dvec2> s = smooth_curve_points(arc, 8);
  REQUIRE(s.size() == 4 * 8 + 1);
  for (size_t k = 0; k < arc.points.size(); ++k) CHECK(s[k * 8] == arc.points[k]);
  // A circle's points: the smooth curve keeps close to the circle between them, the polyline
  // cuts its chords (sagitta of 30° chords on a 20 px circle: 0.68 px).
  Curve circle{"circle", true, false, {}, {}};
  for (int k = 0; k < 12; ++k) circle.points.push_back(20.0 * glm::dvec2(std::cos(k * M_PI / 6), std::sin(k * M_PI / 6)));
  const std::vector<glm::dvec2> c = smooth_curve_points(circle, 10);
  REQUIRE(c.size() == 120);
  double worst = 0;
  for (const glm::dvec2& p : c) worst = std::max(worst, std::abs(glm::length(p) - 20.0));
  CHECK(worst < 0.05);
  // A corner: the curve leaves it along the chord to each neighbour.
  Curve vee{"vee", false, false, {{0, 0}, {10, 10}, {20, 0}, {30, 10}}, {2}};
  const std::vector<glm::dvec2> v = smooth_curve_points(vee, 64);
  const glm::dvec2 in = glm::normalize(v[128] - v[127]), out = glm::normalize(v[129] - v[128]);
  CHECK(glm::dot(in, glm::normalize(glm::dvec2(10, -10))) > 0.999);
  CHECK(glm::dot(out, glm::normalize(glm::dvec2(10, 10))) > 0.999);
  Drawing d{64, 64, {vee}};
  CHECK(smoothed(d, 8).curves[0].corners == std::vector<int>{16});
  // Two points, or one: as they are.
  Curve line{"line", false, false, {{0, 0}, {5, 5}}, {}};
  CHECK(smooth_curve_points(line, 8) == line.points);
}

namespace {
// The exact spline through a drawing's closed outline moved by a smooth field, its curves
// resampled every `spacing` px, at the pixels of a ring around it.
std::vector<glm::dvec2> outline_spline(bool smooth, double spacing) {
  Drawing from{128, 128, {}};
  Curve c{"outline", true, false, {}, {}};
  for (int k = 0; k < 9; ++k) {
    const double a = k * 2 * M_PI / 9;
    c.points.push_back({64 + 30 * std::cos(a) + 4 * std::cos(3 * a), 64 + 26 * std::sin(a)});
  }
  from.curves.push_back(c);
  Drawing to = from;
  for (glm::dvec2& p : to.curves[0].points) p += glm::dvec2(3 + 0.05 * (p.y - 64), 0.04 * (p.x - 64));
  DrawingSolve s;
  s.polylines = !smooth;  // the solve reads curves smooth unless told
  s.spacing = spacing;
  s.pin_border = true;
  const DrawingProblem p = drawing_problem(from, to, "a", "b", 128, 128, s);
  std::vector<glm::dvec2> pts, vals;
  for (const PlateConstraint& k : p.constraints) {
    pts.push_back(k.pos);
    vals.push_back(k.value);
  }
  const ThinPlateSpline tps = ThinPlateSpline::fit(pts, vals);
  std::vector<glm::dvec2> at;
  for (int y = 4; y < 124; y += 6)
    for (int x = 4; x < 124; x += 6) at.push_back(tps.eval({x, y}));
  return at;
}

double largest_gap(const std::vector<glm::dvec2>& a, const std::vector<glm::dvec2>& b) {
  double m = 0;
  for (size_t k = 0; k < a.size(); ++k) m = std::max(m, glm::length(a[k] - b[k]));
  return m;
}
}  // namespace

TEST_CASE("smooth curve: the exact spline through it settles as the samples get denser", "[cpu][solve]") {
  const double polyline = largest_gap(outline_spline(false, 2), outline_spline(false, 1));
  const double smooth = largest_gap(outline_spline(true, 2), outline_spline(true, 1));
  INFO("polyline " << polyline << " px, smooth " << smooth << " px");
  CHECK(smooth < 0.05);
  CHECK(polyline > 4 * smooth);
}
