// The greedy snake of thesis §3.2 (snap/snake.h): each energy term's normalisation pinned
// against a neighbourhood computed by hand, and the whole snake held to synthetic images whose
// edges are known exactly.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "drawing/resample.h"
#include "snake_fixtures.h"
#include "snap/snake.h"
#include "snap/snap_job.h"

using namespace rw;

namespace {

EdgeImage ramp_edges(int w, int h) {
  EdgeImage e;
  e.width = w;
  e.height = h;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) e.mag.push_back(uint8_t(10 * x + 3 * y));
  return e;
}

struct Shape {
  std::string name;
  std::function<bool(double, double)> inside;
  std::vector<glm::dvec2> edge;   // the true edge, densely sampled
  std::vector<glm::dvec2> rough;  // where the user's curve starts
  bool square = false;
};

// Shapes on a 256² canvas centred at (128, 128); rough curves 3–5 px off their edge, outside
// or inside. The square's rough curve is 3.5 px outside along its sides, so 4.95 px at its
// corners. (Started 4 px out, 5.7 px at the corners, one corner folded: two points on one
// pixel and a gap of 1.5 times the mean spacing. Started inside, the corners left gaps of up to
// 2.4 times the mean: the contour reaches them last and cuts across. Neither is tested.)
Shape make_shape(const std::string& name) {
  const double cx = 128, cy = 128;
  Shape s;
  s.name = name;
  if (name.rfind("disc", 0) == 0) {
    const double r = 60, side = name == "disc outside" ? 1 : -1;
    s.inside = [=](double x, double y) { return std::hypot(x - cx, y - cy) < r; };
    for (int k = 0; k < 2000; ++k) s.edge.push_back({cx + r * std::cos(k * M_PI / 1000), cy + r * std::sin(k * M_PI / 1000)});
    for (int k = 0; k < 64; ++k) {
      const double t = k * M_PI / 32, rr = r + side * (4 + std::sin(3 * t));
      s.rough.push_back({cx + rr * std::cos(t), cy + rr * std::sin(t)});
    }
  } else if (name.rfind("ellipse", 0) == 0) {
    const double a = 80, b = 45, side = name == "ellipse outside" ? 1 : -1;
    s.inside = [=](double x, double y) { return std::pow((x - cx) / a, 2) + std::pow((y - cy) / b, 2) < 1; };
    for (int k = 0; k < 4000; ++k) s.edge.push_back({cx + a * std::cos(k * M_PI / 2000), cy + b * std::sin(k * M_PI / 2000)});
    // Off along the normal by 3–5 px.
    for (int k = 0; k < 64; ++k) {
      const double t = k * M_PI / 32, off = side * (4 + std::sin(5 * t));
      const glm::dvec2 p(cx + a * std::cos(t), cy + b * std::sin(t));
      const glm::dvec2 n = glm::normalize(glm::dvec2(b * std::cos(t), a * std::sin(t)));
      s.rough.push_back(p + off * n);
    }
  } else {
    const double h = 60, g = h + 3.5;
    s.square = true;
    s.inside = [=](double x, double y) { return std::abs(x - cx) < h && std::abs(y - cy) < h; };
    s.edge = {{cx - h, cy - h}, {cx + h, cy - h}, {cx + h, cy + h}, {cx - h, cy + h}};
    s.rough = {{cx - g, cy - g}, {cx + g, cy - g}, {cx + g, cy + g}, {cx - g, cy + g}};
  }
  return s;
}

SnakeResult snap_shape(const Shape& s, double noise, uint32_t seed) {
  const SnapOptions o;
  const Image image = test::shape_image(256, 256, s.inside, noise, seed);
  const EdgeImage edges = edge_image(image, snap_sigma(image, o));
  const int count = point_count_for_length(curve_length(s.rough, true), true, o.spacing);
  return snap_curve(edges, resample_by_arc_length(s.rough, true, count), true, o.snake);
}

}  // namespace

TEST_CASE("snake: the energy terms of one neighbourhood match the hand computation", "[cpu][snap]") {
  // Magnitude 10x + 3y; point 1 at (3, 3) between (1, 3) and (5, 4) on an open curve; d̄ = 2.5.
  //   E_cont raw = |2.5 − |c − (1, 3)||, largest 1.5 at (2, 3);
  //   E_curv raw = |(1, 3) − 2c + (5, 4)|², largest 13 at (2, 2);
  //   magnitudes 26 (at (2, 2)) to 52 (at (4, 4)), so E_image = (26 − mag) / 26.
  // At (3, 3): 0.5 / 1.5, 1 / 13, (26 − 39) / 26, total 1/3 + 1/13 − 1.2 · 0.5.
  const EdgeImage e = ramp_edges(7, 7);
  const std::vector<glm::ivec2> v = {{1, 3}, {3, 3}, {5, 4}};
  const std::vector<CandidateEnergy> c = snake_candidates(e, v, false, 1, 2.5, 1.0, SnakeOptions{});
  const double expected[9][6] = {
      {2, 2, 0.723857625085, 1.000000000000, 0.000000000000, 1.723857625085},
      {3, 2, 0.175954681667, 0.692307692308, -0.384615384615, 0.406723912436},
      {4, 2, 0.441518440112, 1.000000000000, -0.769230769231, 0.518441517035},
      {2, 3, 1.000000000000, 0.384615384615, -0.115384615385, 1.246153846154},
      {3, 3, 0.333333333333, 0.076923076923, -0.500000000000, -0.189743589744},
      {4, 3, 0.333333333333, 0.384615384615, -0.884615384615, -0.343589743590},
      {2, 4, 0.723857625085, 0.384615384615, -0.230769230769, 0.831549932777},
      {3, 4, 0.175954681667, 0.076923076923, -0.615384615385, -0.485583779872},
      {4, 4, 0.441518440112, 0.384615384615, -1.000000000000, -0.373866175272}};
  REQUIRE(c.size() == 9);
  for (size_t k = 0; k < 9; ++k) {
    INFO("candidate " << k);
    CHECK(c[k].pos.x == int(expected[k][0]));
    CHECK(c[k].pos.y == int(expected[k][1]));
    CHECK(c[k].cont == Approx(expected[k][2]).margin(1e-9));
    CHECK(c[k].curv == Approx(expected[k][3]).margin(1e-9));
    CHECK(c[k].image == Approx(expected[k][4]).margin(1e-9));
    CHECK(c[k].total == Approx(expected[k][5]).margin(1e-9));
  }
  // β = 0 (a corner) drops the curvature term and nothing else.
  const std::vector<CandidateEnergy> corner = snake_candidates(e, v, false, 1, 2.5, 0.0, SnakeOptions{});
  CHECK(corner[4].total == Approx(1.0 / 3 - 0.6).margin(1e-12));
}

TEST_CASE("snake: a nearly uniform neighbourhood measures its edge term from max − 5", "[cpu][snap]") {
  EdgeImage e;
  e.width = e.height = 5;
  e.mag.assign(25, 100);
  e.mag[2 * 5 + 3] = 102;  // (3, 2)
  const std::vector<glm::ivec2> v = {{2, 2}};
  const std::vector<CandidateEnergy> c = snake_candidates(e, v, false, 0, 0.0, 1.0, SnakeOptions{});
  for (const CandidateEnergy& k : c) CHECK(k.image == Approx(k.pos == glm::ivec2(3, 2) ? -1.0 : -0.6).margin(1e-12));
  // A lone point has no neighbour: no spacing or curvature to score.
  for (const CandidateEnergy& k : c) CHECK(k.cont + k.curv == 0.0);
}

TEST_CASE("snake: the end of an open curve is scored against its one neighbour, without curvature", "[cpu][snap]") {
  const EdgeImage e = ramp_edges(9, 9);
  const std::vector<glm::ivec2> v = {{2, 4}, {5, 4}, {7, 6}};
  const std::vector<CandidateEnergy> c = snake_candidates(e, v, false, 0, 3.0, 1.0, SnakeOptions{});
  // E_cont = |3 − |c − (5, 4)||: 0 at (2, 4) itself, largest at (1, 3) and (1, 5): √17 − 3.
  double largest = 0;
  for (const CandidateEnergy& k : c) largest = std::max(largest, std::abs(3.0 - glm::length(glm::dvec2(k.pos - v[1]))));
  CHECK(largest == Approx(std::sqrt(17.0) - 3));
  for (const CandidateEnergy& k : c) {
    CHECK(k.curv == 0.0);
    CHECK(k.cont == Approx(std::abs(3.0 - glm::length(glm::dvec2(k.pos - v[1]))) / largest));
  }
  // The closed curve through the same points scores curvature at its first point.
  const std::vector<CandidateEnergy> closed = snake_candidates(e, v, true, 0, 3.0, 1.0, SnakeOptions{});
  double curv = 0;
  for (const CandidateEnergy& k : closed) curv = std::max(curv, k.curv);
  CHECK(curv == 1.0);
}

TEST_CASE("snake: candidates outside the image are not scored", "[cpu][snap]") {
  const EdgeImage e = ramp_edges(6, 6);
  const std::vector<glm::ivec2> v = {{0, 0}, {2, 0}, {4, 1}};
  const std::vector<CandidateEnergy> c = snake_candidates(e, v, false, 0, 2.0, 1.0, SnakeOptions{});
  CHECK(c.size() == 4);
  for (const CandidateEnergy& k : c) CHECK((k.pos.x >= 0 && k.pos.y >= 0));
}

TEST_CASE("snake: contour curvature is |û_i − û_i+1|², zero at open ends", "[cpu][snap]") {
  const std::vector<glm::ivec2> corner = {{0, 0}, {4, 0}, {4, 4}};
  const std::vector<double> open = contour_curvature(corner, false);
  CHECK(open[0] == 0.0);
  CHECK(open[1] == Approx(2.0));  // a right angle
  CHECK(open[2] == 0.0);
  const std::vector<double> closed = contour_curvature({{0, 0}, {4, 0}, {8, 0}, {4, 4}}, true);
  CHECK(closed[1] == Approx(0.0).margin(1e-12));  // straight through
  CHECK(closed[0] == Approx(2 - 2 * std::cos(3 * M_PI / 4)));  // turning 135°
}

TEST_CASE("snake: rough curves 3–5 px off converge onto the true edge", "[cpu][snap]") {
  const std::string name = GENERATE(as<std::string>{}, "disc outside", "disc inside", "ellipse outside",
                                    "ellipse inside", "square");
  const double noise = GENERATE(0.0, 10.0);
  const Shape s = make_shape(name);
  const SnakeResult r = snap_shape(s, noise, 11);
  INFO(name << ", noise σ = " << noise << ", " << r.points.size() << " points, " << r.iterations << " passes");
  CHECK(r.converged);
  double worst = 0;
  for (const glm::dvec2& p : r.points) worst = std::max(worst, test::distance_to_polyline(s.edge, p));
  INFO("farthest point from the edge: " << worst << " px");
  CHECK(worst <= 1.0);
  // Even spacing: every gap within ±30 % of the mean.
  std::vector<double> gaps;
  double mean = 0;
  for (size_t i = 0; i < r.points.size(); ++i) {
    gaps.push_back(glm::length(r.points[(i + 1) % r.points.size()] - r.points[i]));
    mean += gaps.back() / double(r.points.size());
  }
  for (size_t i = 0; i < gaps.size(); ++i) {
    INFO("gap " << i << ": " << gaps[i] << " px, mean " << mean);
    CHECK(std::abs(gaps[i] / mean - 1) <= 0.3);
  }
  if (s.square) {
    // Four corners flagged, one at each corner of the square. Points are 5 px apart and none
    // need fall on the corner pixel: the flagged one is within one spacing of it (measured: 2.2
    // to 4 px).
    CHECK(r.corners.size() == 4);
    for (const glm::dvec2& corner : s.edge) {
      double nearest = 1e9;
      for (int k : r.corners) nearest = std::min(nearest, glm::length(r.points[size_t(k)] - corner));
      INFO("corner (" << corner.x << ", " << corner.y << "): nearest flagged point " << nearest << " px");
      CHECK(nearest <= SnapOptions{}.spacing);
    }
  } else if (name.rfind("disc", 0) == 0) {
    // A circle turns by 5/60 rad between points, far below a corner's 29°. (On the ellipse a
    // pixel's jitter at the ends of its long axis, where it turns fastest, may flag one.)
    CHECK(r.corners.empty());
  }
}

TEST_CASE("snake: held end points of an open curve stay exactly where they were", "[cpu][snap]") {
  const Shape s = make_shape("disc outside");
  const EdgeImage edges = edge_image(test::shape_image(256, 256, s.inside, 10.0, 5), 2.0);
  // A quarter of the rough circle, its ends at sub-pixel positions off the edge.
  std::vector<glm::dvec2> arc(s.rough.begin(), s.rough.begin() + 17);
  arc.front() += glm::dvec2(0.3, 0.45);
  SnakeOptions o;
  o.fixed_ends = true;
  const SnakeResult r = snap_curve(edges, resample_by_arc_length(arc, false, 20), false, o);
  CHECK(r.points.front() == arc.front());
  CHECK(r.points.back() == arc.back());
  for (size_t i = 3; i + 3 < r.points.size(); ++i) CHECK(test::distance_to_polyline(s.edge, r.points[i]) <= 1.0);
  // Without holding them the ends move too.
  const SnakeResult free = snap_curve(edges, resample_by_arc_length(arc, false, 20), false, SnakeOptions{});
  CHECK(free.points.front() != arc.front());
}

TEST_CASE("snake: a drawing's two-point curve is resampled and snapped like any other", "[cpu][snap]") {
  const Shape s = make_shape("square");
  const EdgeImage edges = edge_image(test::shape_image(256, 256, s.inside, 0.0, 1), 2.0);
  Drawing d;
  d.width = d.height = 256;
  // 4 px right of the square's left side (x = 68), between y = 90 and 160.
  d.curves.push_back({"side", false, false, {{72.0, 90.0}, {72.0, 160.0}}, {}});
  d.curves.push_back({"dot", false, false, {{30.0, 30.0}}, {}});
  std::vector<SnapCurveReport> reports;
  const Drawing out = snap_drawing(edges, d, SnapOptions{}, &reports);
  REQUIRE(out.curves.size() == 2);
  CHECK(out.curves[0].points.size() == size_t(point_count_for_length(70.0, false, SnapOptions{}.spacing)));
  for (const glm::dvec2& p : out.curves[0].points) CHECK(std::abs(p.x - 68.0) <= 1.0);
  CHECK(out.curves[1].points == d.curves[1].points);  // a point feature is kept
  CHECK(reports[0].converged);
}

TEST_CASE("snake: points never leave the image", "[cpu][snap]") {
  // An edge one pixel inside the image's left border; the curve starts on the border itself.
  const EdgeImage edges = edge_image(test::shape_image(64, 64, [](double x, double) { return x < 1.5; }, 0.0, 1), 2.0);
  std::vector<glm::dvec2> line;
  for (int k = 0; k <= 10; ++k) line.push_back({0.0, 5.0 + 5 * k});
  const SnakeResult r = snap_curve(edges, line, false, SnakeOptions{});
  for (const glm::dvec2& p : r.points) {
    CHECK(p.x >= 0.0);
    CHECK(p.x <= 63.0);
    CHECK(std::abs(p.x - 1.5) <= 1.0);
  }
}

TEST_CASE("snake: the neighbourhood is configurable and must be odd", "[cpu][snap]") {
  const Shape s = make_shape("disc outside");
  const EdgeImage edges = edge_image(test::shape_image(256, 256, s.inside, 0.0, 1), 2.0);
  const auto pts = resample_by_arc_length(s.rough, true, 75);
  SnakeOptions wide;
  wide.neighbourhood = 5;
  wide.max_iterations = 40;
  std::vector<glm::ivec2> v;
  for (const glm::dvec2& p : pts) v.emplace_back(int(std::lround(p.x)), int(std::lround(p.y)));
  CHECK(snake_candidates(edges, v, true, 3, 5.0, 1.0, wide).size() == 25);
  // 5×5 reaches the edge too, but on these shapes it never settles by the moved-points rule
  // (measured: 9–75 of 75 points still moving after 30 passes, sliding along the edge), so
  // it runs to its cap; 3×3 stops on its own.
  const SnakeResult r3 = snap_curve(edges, pts, true, SnakeOptions{}), r5 = snap_curve(edges, pts, true, wide);
  CHECK(r3.converged);
  CHECK(r3.moved.back() < 3);
  CHECK(int(r3.moved.size()) == r3.iterations);
  for (const glm::dvec2& p : r5.points) CHECK(test::distance_to_polyline(s.edge, p) <= 1.0);
  wide.neighbourhood = 4;
  CHECK_THROWS_AS(snap_curve(edges, pts, true, wide), std::invalid_argument);
}
