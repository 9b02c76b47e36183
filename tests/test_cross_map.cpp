// The cross map (src/retarget/cross_map.h): curves paired by name, M(p) = p + D(p) fitted on
// the pairs; the thesis' claim that a feature added to both drawings leaves the others' mapping
// alone, measured.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "drawing/drawing_io.h"
#include "drawing/resample.h"
#include "retarget/cross_map.h"
#include "retarget/retarget_job.h"
#include "user_error_check.h"

using namespace rw;

namespace {

Drawing astronaut() { return read_drawing(ROTOWARP_ASSETS "/astronaut.drawing.json"); }

Drawing mapped(Drawing d, int width, int height, glm::dvec2 (*f)(glm::dvec2)) {
  d.width = width;
  d.height = height;
  for (Curve& c : d.curves)
    for (glm::dvec2& p : c.points) p = f(p);
  return d;
}

// A smooth map that is not affine: the face shrunk and moved, with a bend in each direction.
glm::dvec2 bend(glm::dvec2 p) {
  return {0.8 * p.x + 30 + 6 * std::sin(p.y / 40), 0.7 * p.y + 20 + 4 * std::cos(p.x / 50)};
}

// Where the points of the curves are in frame k of a made-up motion: moved by a smooth field,
// up to 5 px at k = 5, so that they sit between the map's data points, not on them.
glm::dvec2 tracked(glm::dvec2 p, int k) {
  return p + double(k) * glm::dvec2(0.8 * std::sin(p.y / 30), 0.6 * std::cos(p.x / 25));
}

}  // namespace

TEST_CASE("cross map: the same drawing on both sides is the identity", "[cpu][cross_map]") {
  const Drawing d = astronaut();
  const CrossMap m = fit_cross_map(d, d, "a.json", "b.json");
  CHECK(m.paired.size() == d.curves.size());
  CHECK(m.unmatched.empty());
  for (double y = -10; y < 520; y += 13)
    for (double x = -10; x < 520; x += 13) CHECK(glm::length(m(glm::dvec2(x, y)) - glm::dvec2(x, y)) < 1e-12);
}

TEST_CASE("cross map: a target that is an affine image of the source maps every tracked point by it",
          "[cpu][cross_map]") {
  static glm::dvec2 (*const affine)(glm::dvec2) = [](glm::dvec2 p) {
    const double a = 0.1, s = 0.75;
    const glm::dvec2 q = p - glm::dvec2(230, 120);
    return s * glm::dvec2(std::cos(a) * q.x - std::sin(a) * q.y, std::sin(a) * q.x + std::cos(a) * q.y) +
           glm::dvec2(220, 150);
  };
  const Drawing s = astronaut();
  const Drawing t = mapped(s, 451, 300, affine);
  const CrossMap m = fit_cross_map(s, t, "s.json", "t.json");
  // Pairs resampled at one point every 2 px of the longer curve: the source's curves here.
  std::size_t expected = 0;
  for (const Curve& c : s.curves) expected += std::size_t(point_count_for_length(curve_length(c.points, c.closed), c.closed));
  CHECK(m.points == expected);
  double worst = 0;
  for (int k = 0; k <= 5; ++k)
    for (const Curve& c : s.curves)
      for (const glm::dvec2& p : c.points) worst = std::max(worst, glm::length(m(tracked(p, k)) - affine(tracked(p, k))));
  CHECK(worst <= 0.1);
}

// Megamind's lower lip is drawn right to left (dlib's order), the astronaut's left to right:
// paired as drawn, the corners crossed over and the map missed by 21.5 px. A target open curve
// that runs the other way is paired end to end, and the map is the one of the curve drawn alike.
TEST_CASE("cross map: an open curve drawn the other way round is paired end to end", "[cpu][cross_map]") {
  const Drawing s = astronaut();
  const Drawing alike = mapped(s, 451, 300, bend);
  Drawing other = alike;
  for (Curve& c : other.curves)
    if (c.name == "mouth_lower" || c.name == "brow_right") std::reverse(c.points.begin(), c.points.end());
  const CrossMap a = fit_cross_map(s, alike, "s.json", "t.json");
  const CrossMap b = fit_cross_map(s, other, "s.json", "t.json");
  CHECK(a.reversed.empty());
  CHECK(b.reversed == std::vector<std::string>{"brow_right", "mouth_lower"});
  CHECK(b.displacement.max_residual() == Approx(a.displacement.max_residual()).margin(1e-12));
  for (const Curve& c : s.curves)
    for (const glm::dvec2& p : c.points) CHECK(glm::length(a(tracked(p, 3)) - b(tracked(p, 3))) < 1e-9);
}

TEST_CASE("cross map: a curve in one drawing only is named, or left out when asked", "[cpu][cross_map]") {
  const Drawing s = astronaut();
  Drawing t = s;
  t.curves.erase(std::remove_if(t.curves.begin(), t.curves.end(),
                                [](const Curve& c) { return c.name == "jaw" || c.name == "nose"; }),
                 t.curves.end());
  Curve whisker;
  whisker.name = "whisker";
  whisker.points = {{10, 10}, {40, 12}};
  t.curves.push_back(whisker);
  test::require_user_error([&] { fit_cross_map(s, t, "s.json", "t.json"); }, "t.json", "no curves \"nose\", \"jaw\"");
  Drawing t2 = s;
  t2.curves.push_back(whisker);
  test::require_user_error([&] { fit_cross_map(s, t2, "s.json", "t.json"); }, "s.json",
                           "no curve \"whisker\" (it is in t.json)");
  CrossMapOptions o;
  o.ignore_unmatched = true;
  const CrossMap m = fit_cross_map(s, t, "s.json", "t.json", o);
  CHECK(m.unmatched == std::vector<std::string>{"nose", "jaw", "whisker"});
  CHECK(m.paired.size() == s.curves.size() - 2);
  Drawing none = t;
  none.curves = {whisker};
  test::require_user_error([&] { fit_cross_map(s, none, "s.json", "t.json", o); }, "t.json", "no curve of it");
}

// The thesis' claim (ch. 7, fig. 7.4: brows and a nose side added to an existing set): a curve
// pair added far from the others, 29 px out of line with the map they make, moves the others'
// tracked points by under 0.3 px when it is 150 px or more from every other curve (measured
// 0.22-0.24 px at 150-300 px; with the new curve 5 px higher, 0.46 px at 100 px and 1.07 at
// 40, where it is no longer far). The change is global because of the affine part and the
// coarsest lattice, which spans the canvas (4 cells): with the paper's MBA alone and a 64 px
// coarsest lattice the B-splines' compact support makes it vanish (6.5e-5 px at 200 px, 0 at 300).
TEST_CASE("cross map: a feature added far from the others leaves their mapping alone", "[cpu][cross_map]") {
  const Drawing s = astronaut();
  const Drawing t = mapped(s, 512, 512, bend);
  const double below = GENERATE(150.0, 200.0, 300.0);
  Drawing s2 = s, t2 = t;
  Curve ear;
  ear.name = "ear";
  ear.points = {{210, 200 + below}, {230, 196 + below}, {250, 200 + below}};
  Curve ear_t = ear;
  for (glm::dvec2& p : ear_t.points) p = bend(p) + glm::dvec2(25, -15);
  s2.curves.push_back(ear);
  t2.curves.push_back(ear_t);
  double nearest = 1e9;
  for (const Curve& c : s.curves)
    for (const glm::dvec2& p : c.points)
      for (const glm::dvec2& q : ear.points) nearest = std::min(nearest, glm::distance(p, q));
  REQUIRE(nearest >= 150 - 1e-9);

  const auto change = [&](const CrossMapOptions& o) {
    const CrossMap before = fit_cross_map(s, t, "s.json", "t.json", o);
    const CrossMap after = fit_cross_map(s2, t2, "s.json", "t.json", o);
    double worst = 0;
    for (int k = 0; k <= 5; ++k)
      for (const Curve& c : s.curves)
        for (const glm::dvec2& p : c.points) worst = std::max(worst, glm::distance(after(tracked(p, k)), before(tracked(p, k))));
    return worst;
  };
  const double by_default = change({});
  INFO(below << " px below the face: the others move by " << by_default << " px");
  CHECK(by_default < 0.3);
  if (below >= 200) {
    CrossMapOptions local;
    local.mba.affine_first = false;
    local.mba.coarsest_spacing = 64;
    const double paper = change(local);
    INFO("the paper's MBA, 64 px coarsest: " << paper << " px");
    CHECK(paper < 1e-3);
  }
}

TEST_CASE("retarget: every frame through the map, with the motion's names and counts", "[cpu][cross_map][retarget]") {
  const Drawing s = astronaut();
  const Drawing t = mapped(s, 451, 300, bend);
  Motion motion;
  motion.width = 512;
  motion.height = 512;
  motion.fps = 12.5;
  for (int k = 0; k < 3; ++k) {
    MotionFrame f;
    f.index = 10 + k;
    for (const Curve& c : s.curves) {
      Curve m;
      m.name = c.name;
      for (const glm::dvec2& p : c.points) m.points.push_back(tracked(p, k));
      f.curves.push_back(m);
    }
    motion.frames.push_back(f);
  }
  const CrossMap map = fit_cross_map(s, t, "s.json", "t.json");
  const Motion out = retarget_motion(motion, map, t, {"eye_left", "nose", "mouth_upper"});
  CHECK(out.width == 451);
  CHECK(out.height == 300);
  CHECK(out.fps == 12.5);
  REQUIRE(out.frames.size() == 3);
  for (int k = 0; k < 3; ++k) {
    const MotionFrame& f = out.frames[std::size_t(k)];
    CHECK(f.index == 10 + k);
    REQUIRE(f.curves.size() == 3);
    CHECK(f.curves[0].name == "eye_left");  // in the motion's order, not the list's
    CHECK(f.curves[1].name == "nose");
    CHECK(f.curves[2].name == "mouth_upper");
    for (const Curve& c : f.curves) {
      const Curve& src = *s.find(c.name);
      REQUIRE(c.points.size() == src.points.size());
      for (std::size_t i = 0; i < c.points.size(); ++i) CHECK(glm::distance(c.points[i], map(tracked(src.points[i], k))) == 0.0);
    }
  }
}
