#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include <glm/geometric.hpp>

#include "drawing/resample.h"
#include "io/user_error.h"

using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;
using Pts = std::vector<glm::dvec2>;

namespace {

constexpr double tol = 1e-9;

// Arc length at which `p` lies on the polyline, found from the nearest segment; also returns
// the distance from p to the polyline, which a resampled point should have zero of.
double arc_position(const Pts& pts, bool closed, glm::dvec2 p, double* off = nullptr) {
  Pts path(pts);
  if (closed) path.push_back(pts.front());
  double best = INFINITY, best_s = 0, s = 0;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const glm::dvec2 a = path[i], d = path[i + 1] - a;
    const double len = glm::length(d);
    const double t = len > 0 ? std::clamp(glm::dot(p - a, d) / (len * len), 0.0, 1.0) : 0.0;
    const double dist = glm::distance(a + t * d, p);
    if (dist < best - 1e-12) {
      best = dist;
      best_s = s + t * len;
    }
    s += len;
  }
  if (off != nullptr) *off = best;
  return best_s;
}

void require_even(const Pts& in, bool closed, const Pts& out) {
  const double length = rw::curve_length(in, closed);
  const double step = closed ? length / double(out.size()) : length / double(out.size() - 1);
  for (std::size_t k = 0; k < out.size(); ++k) {
    double off = 0;
    const double s = arc_position(in, closed, out[k], &off);
    INFO("point " << k << " of " << out.size());
    CHECK(off < tol);
    // The last point of a closed curve is step short of the first, which sits at 0 and at L.
    CHECK(std::abs(s - k * step) < tol);
  }
}

}  // namespace

TEST_CASE("curve_length of open and closed polylines", "[cpu]") {
  const Pts square = {{0, 0}, {4, 0}, {4, 4}, {0, 4}};
  CHECK(rw::curve_length(square, false) == Approx(12));
  CHECK(rw::curve_length(square, true) == Approx(16));
  CHECK(rw::curve_length({{1, 1}}, true) == 0);
  CHECK(rw::curve_length({}, false) == 0);
}

TEST_CASE("open resampling is evenly spaced and keeps its endpoints", "[cpu]") {
  // Collinear but unevenly spaced input: chords equal arc length, so spacing is checked directly.
  const Pts line = {{0, 0}, {1, 0}, {1.5, 0}, {10, 0}};
  const Pts out = rw::resample_by_arc_length(line, false, 7);
  REQUIRE(out.size() == 7);
  CHECK(out.front() == line.front());
  CHECK(out.back() == line.back());
  for (std::size_t k = 1; k < out.size(); ++k) CHECK(std::abs(glm::distance(out[k - 1], out[k]) - 10.0 / 6.0) < tol);

  const Pts corner = {{0, 0}, {10, 0}, {10, 5}, {3, 9}};
  const Pts bent = rw::resample_by_arc_length(corner, false, 13);
  REQUIRE(bent.size() == 13);
  CHECK(bent.front() == corner.front());
  CHECK(bent.back() == corner.back());
  require_even(corner, false, bent);
}

TEST_CASE("resampling seeded random polylines", "[cpu]") {
  std::mt19937 rng(1234);
  std::uniform_real_distribution<double> coord(-50, 550);
  std::uniform_int_distribution<int> size(2, 40), count(3, 200);
  for (int trial = 0; trial < 50; ++trial) {
    Pts pts(static_cast<std::size_t>(size(rng)));
    for (auto& p : pts) p = {coord(rng), coord(rng)};
    const bool closed = trial % 2 == 1;
    const int n = count(rng);
    const Pts out = rw::resample_by_arc_length(pts, closed, n);
    REQUIRE(out.size() == std::size_t(n));
    CHECK(out.front() == pts.front());
    if (!closed) CHECK(out.back() == pts.back());
    require_even(pts, closed, out);
  }
}

TEST_CASE("closed resampling spaces L/count round the loop", "[cpu]") {
  const Pts square = {{0, 0}, {4, 0}, {4, 4}, {0, 4}};
  const Pts out = rw::resample_by_arc_length(square, true, 8);
  const Pts expected = {{0, 0}, {2, 0}, {4, 0}, {4, 2}, {4, 4}, {2, 4}, {0, 4}, {0, 2}};
  REQUIRE(out.size() == expected.size());
  for (std::size_t k = 0; k < out.size(); ++k) CHECK(glm::distance(out[k], expected[k]) < tol);
  CHECK(out.front() == square.front());
  // No copy of the first point at the end: the loop closes from the last point back to it.
  CHECK(std::abs(glm::distance(out.back(), out.front()) - 2.0) < tol);
  require_even(square, true, rw::resample_by_arc_length(square, true, 7));
}

TEST_CASE("two-point curves are segments", "[cpu]") {
  const Pts seg = {{0, 0}, {3, 4}};
  const Pts out = rw::resample_by_arc_length(seg, false, 6);
  REQUIRE(out.size() == 6);
  for (std::size_t k = 0; k < out.size(); ++k) CHECK(glm::distance(out[k], glm::dvec2(0.6, 0.8) * double(k)) < tol);
  CHECK(out.back() == seg.back());
  const Pts two = rw::resample_by_arc_length(seg, false, 2);
  CHECK(two == seg);
}

TEST_CASE("repeated points do not disturb resampling", "[cpu]") {
  const Pts pts = {{0, 0}, {0, 0}, {5, 0}, {5, 0}, {5, 0}, {10, 0}, {10, 0}};
  const Pts out = rw::resample_by_arc_length(pts, false, 11);
  REQUIRE(out.size() == 11);
  for (std::size_t k = 0; k < out.size(); ++k) CHECK(glm::distance(out[k], glm::dvec2(double(k), 0)) < tol);
  const Pts loop = {{0, 0}, {0, 0}, {4, 0}, {4, 4}, {4, 4}, {0, 4}, {0, 0}};
  require_even(loop, true, rw::resample_by_arc_length(loop, true, 9));
}

TEST_CASE("degenerate curves resample to copies of their point", "[cpu]") {
  const Pts same = {{2, 3}, {2, 3}, {2, 3}};
  CHECK(rw::resample_by_arc_length(same, false, 4) == Pts(4, {2, 3}));
  CHECK(rw::resample_by_arc_length(same, true, 5) == Pts(5, {2, 3}));
  CHECK(rw::resample_by_arc_length({{7, 8}}, false, 1) == Pts{{7, 8}});
  CHECK(rw::resample_by_arc_length({{7, 8}}, true, 1) == Pts{{7, 8}});
}

TEST_CASE("resampling rejects counts it cannot meet", "[cpu]") {
  CHECK_THROWS_AS(rw::resample_by_arc_length({{7, 8}}, false, 2), std::invalid_argument);
  CHECK_THROWS_AS(rw::resample_by_arc_length({}, false, 2), std::invalid_argument);
  CHECK_THROWS_AS(rw::resample_by_arc_length({{0, 0}, {1, 0}}, false, 1), std::invalid_argument);
  CHECK_THROWS_AS(rw::resample_by_arc_length({{0, 0}, {1, 0}, {0, 1}}, true, 0), std::invalid_argument);
}

TEST_CASE("point_count_for_length", "[cpu]") {
  CHECK(rw::point_count_for_length(0, false) == 2);
  CHECK(rw::point_count_for_length(1, false) == 2);
  CHECK(rw::point_count_for_length(10, false) == 6);
  CHECK(rw::point_count_for_length(10.1, false) == 7);
  CHECK(rw::point_count_for_length(0, true) == 3);
  CHECK(rw::point_count_for_length(4, true) == 3);
  CHECK(rw::point_count_for_length(10, true) == 5);
  CHECK(rw::point_count_for_length(100, true) == 50);
  CHECK(rw::point_count_for_length(10, false, 0.5) == 21);
  CHECK(rw::point_count_for_length(10, true, 3) == 4);
  CHECK_THROWS_AS(rw::point_count_for_length(10, true, 0), std::invalid_argument);
  CHECK_THROWS_AS(rw::point_count_for_length(-1, true), std::invalid_argument);
  CHECK_THROWS_AS(rw::point_count_for_length(1e300, true), std::invalid_argument);
}

namespace {

rw::Drawing drawing(std::vector<rw::Curve> curves) {
  rw::Drawing d;
  d.width = d.height = 512;
  d.curves = std::move(curves);
  return d;
}

}  // namespace

TEST_CASE("pair_curves resamples each pair to one count set by the longer curve", "[cpu]") {
  const rw::Drawing a = drawing({{"brow", false, false, {{0, 0}, {10, 0}}},
                                 {"mouth", true, false, {{0, 0}, {4, 0}, {4, 4}, {0, 4}}},
                                 {"mole", false, false, {{5, 5}}}});
  const rw::Drawing b = drawing({{"mole", false, false, {{6, 7}}},
                                 {"mouth", true, true, {{0, 0}, {20, 0}, {20, 20}, {0, 20}}},
                                 {"brow", false, false, {{0, 0}, {3, 0}, {3, 4}}}});
  const auto pairs = rw::pair_curves(a, b, "a.json", "b.json");
  REQUIRE(pairs.size() == 3);
  CHECK(pairs[0].name == "brow");
  CHECK(pairs[1].name == "mouth");
  CHECK(pairs[2].name == "mole");

  // brow: 10 px against 7 px, so ceil(10 / 2) + 1 = 6 points on both sides.
  REQUIRE(pairs[0].from.size() == 6);
  REQUIRE(pairs[0].to.size() == 6);
  CHECK(pairs[0].from.back() == glm::dvec2(10, 0));
  CHECK(pairs[0].to.back() == glm::dvec2(3, 4));
  CHECK_FALSE(pairs[0].closed);

  // mouth: 16 px against 80 px, so 40 points, taken from the longer one in `to`.
  CHECK(pairs[1].from.size() == 40);
  CHECK(pairs[1].to.size() == 40);
  CHECK(pairs[1].closed);
  CHECK(pairs[1].tear);  // from `to`

  CHECK(pairs[2].from == Pts{{5, 5}});
  CHECK(pairs[2].to == Pts{{6, 7}});

  const auto finer = rw::pair_curves(a, b, "a.json", "b.json", 1.0);
  CHECK(finer[0].from.size() == 11);
}

TEST_CASE("pair_curves takes tear from the output drawing", "[cpu]") {
  const rw::Drawing a = drawing({{"seam", false, true, {{0, 0}, {10, 0}}}});
  const rw::Drawing b = drawing({{"seam", false, false, {{0, 0}, {10, 0}}}});
  CHECK_FALSE(rw::pair_curves(a, b, "a", "b")[0].tear);
  CHECK(rw::pair_curves(b, a, "b", "a")[0].tear);
}

TEST_CASE("pair_curves names the file that lacks a curve", "[cpu]") {
  const rw::Drawing a = drawing({{"brow_left", false, false, {{0, 0}, {1, 0}}}, {"x", false, false, {{1, 1}}}});
  const rw::Drawing b = drawing({{"x", false, false, {{1, 1}}}});
  REQUIRE_THROWS_WITH(rw::pair_curves(a, b, "a.drawing.json", "b.drawing.json"),
                      R"(b.drawing.json: no curve "brow_left" (it is in a.drawing.json))");
  REQUIRE_THROWS_WITH(rw::pair_curves(b, a, "b.drawing.json", "a.drawing.json"),
                      R"(b.drawing.json: no curve "brow_left" (it is in a.drawing.json))");
  const rw::Drawing c = drawing({{"p", false, false, {{1, 1}}}, {"q", false, false, {{1, 1}}}});
  REQUIRE_THROWS_WITH(rw::pair_curves(c, b, "c.json", "b.json"), R"(b.json: no curves "p", "q" (they are in c.json))");
}

TEST_CASE("pair_curves rejects pairs that cannot correspond", "[cpu]") {
  const rw::Drawing open = drawing({{"m", false, false, {{0, 0}, {4, 0}, {4, 4}}}});
  const rw::Drawing closed = drawing({{"m", true, false, {{0, 0}, {4, 0}, {4, 4}}}});
  REQUIRE_THROWS_WITH(rw::pair_curves(open, closed, "a.json", "b.json"),
                      R"(b.json: curve "m" is closed but in a.json it is open)");
  const rw::Drawing point = drawing({{"m", false, false, {{1, 1}}}});
  REQUIRE_THROWS_WITH(rw::pair_curves(point, open, "a.json", "b.json"),
                      StartsWith(R"(b.json: curve "m" has 3 points but in a.json it has 1)"));
  REQUIRE_THROWS_WITH(rw::pair_curves(open, point, "a.json", "b.json"),
                      StartsWith(R"(b.json: curve "m" has 1 point but in a.json it has 3)"));
}

TEST_CASE("pair_curves refuses more points than the solver can take", "[cpu]") {
  const rw::Drawing a = drawing({{"long", false, false, {{0, 0}, {1000, 0}}}});
  const rw::Drawing b = drawing({{"long", false, false, {{0, 0}, {10, 0}}}});
  REQUIRE_THROWS_WITH(rw::pair_curves(a, b, "a.json", "b.json", 0.0005),
                      StartsWith(R"(a.json: curve "long" is 1000 px long)") && Contains("at most 1000000 points"));
  std::vector<rw::Curve> many;
  // append: gcc 12 at -O3 warns falsely on "c" + std::string.
  for (int i = 0; i < 3; ++i) many.push_back({std::string("c").append(std::to_string(i)), false, false, {{0, 0}, {1000, 0}}});
  const rw::Drawing m = drawing(many);
  REQUIRE_THROWS_WITH(rw::pair_curves(m, m, "a.json", "b.json", 0.0025),
                      StartsWith(R"(a.json: curve "c2" brings the paired curves to 1200003 points)"));
}
