#include "solve/tps_exact.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include <Eigen/Dense>
#include <catch2/catch.hpp>

namespace {

using rw::ThinPlateSpline;

struct Samples {
  std::vector<glm::dvec2> points;
  std::vector<glm::dvec2> values;
};

// Scattered points over a 4096 px square with values up to `amplitude` px per component:
// uncorrelated values are the hard case, they make the kernel terms cancel the most.
Samples random_samples(std::size_t n, unsigned seed, double amplitude = 50.0, double extent = 4096.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(0.0, extent);
  std::uniform_real_distribution<double> val(-amplitude, amplitude);
  Samples s;
  for (std::size_t i = 0; i < n; ++i) {
    s.points.push_back({pos(rng), pos(rng)});
    s.values.push_back({val(rng), val(rng)});
  }
  return s;
}

double max_abs(const std::vector<glm::dvec2>& v) {
  double m = 0.0;
  for (const glm::dvec2& x : v) m = std::max({m, std::abs(x.x), std::abs(x.y)});
  return m;
}

double distance(glm::dvec2 a, glm::dvec2 b) { return std::hypot(a.x - b.x, a.y - b.y); }

double max_diff(glm::dvec2 a, glm::dvec2 b) { return std::max(std::abs(a.x - b.x), std::abs(a.y - b.y)); }

}  // namespace

TEST_CASE("tps interpolates every data point", "[cpu]") {
  for (std::size_t n : {3u, 10u, 300u}) {
    const Samples s = random_samples(n, 1000u + unsigned(n));
    const ThinPlateSpline tps = ThinPlateSpline::fit(s.points, s.values);
    REQUIRE(tps.size() == n);
    const double tol = 1e-9 * max_abs(s.values);
    double worst = 0.0;
    for (std::size_t i = 0; i < n; ++i) worst = std::max(worst, max_diff(tps.eval(s.points[i]), s.values[i]));
    INFO("n = " << n << ", worst residual " << worst);
    CHECK(worst <= tol);
  }
}

TEST_CASE("tps reproduces an affine map exactly", "[cpu]") {
  const Samples s = random_samples(40, 7);
  const glm::dvec2 col0(0.93, -0.21), col1(0.17, 1.08), b(12.5, -30.25);
  std::vector<glm::dvec2> values;
  for (const glm::dvec2& p : s.points) values.push_back(col0 * p.x + col1 * p.y + b);
  const ThinPlateSpline tps = ThinPlateSpline::fit(s.points, values);
  const double tol = 1e-9 * max_abs(values);

  std::mt19937 rng(8);
  std::uniform_real_distribution<double> pos(-2000.0, 6000.0);
  for (int i = 0; i < 200; ++i) {
    const glm::dvec2 p(pos(rng), pos(rng));
    CHECK(max_diff(tps.eval(p), col0 * p.x + col1 * p.y + b) <= tol);
  }
  double weight_sum = 0.0;
  for (const glm::dvec2& w : tps.weights()) weight_sum = std::max({weight_sum, std::abs(w.x), std::abs(w.y)});
  CHECK(weight_sum <= 1e-9 * max_abs(values));
}

TEST_CASE("tps kernel weights satisfy the side conditions", "[cpu]") {
  const Samples s = random_samples(300, 11);
  const ThinPlateSpline tps = ThinPlateSpline::fit(s.points, s.values);
  const auto w = tps.weights();
  REQUIRE(w.size() == s.points.size());
  glm::dvec2 sum(0.0), sum_x(0.0), sum_y(0.0);
  double abs_sum = 0.0, abs_sum_x = 0.0, abs_sum_y = 0.0;
  for (std::size_t i = 0; i < w.size(); ++i) {
    sum += w[i];
    sum_x += w[i] * s.points[i].x;
    sum_y += w[i] * s.points[i].y;
    abs_sum += std::abs(w[i].x) + std::abs(w[i].y);
    abs_sum_x += (std::abs(w[i].x) + std::abs(w[i].y)) * std::abs(s.points[i].x);
    abs_sum_y += (std::abs(w[i].x) + std::abs(w[i].y)) * std::abs(s.points[i].y);
  }
  CHECK(std::abs(sum.x) + std::abs(sum.y) <= 1e-12 * abs_sum);
  CHECK(std::abs(sum_x.x) + std::abs(sum_x.y) <= 1e-12 * abs_sum_x);
  CHECK(std::abs(sum_y.x) + std::abs(sum_y.y) <= 1e-12 * abs_sum_y);
}

TEST_CASE("tps commutes with similarity transforms of the domain", "[cpu]") {
  const Samples s = random_samples(60, 21);
  const ThinPlateSpline tps = ThinPlateSpline::fit(s.points, s.values);
  const double tol = 1e-9 * max_abs(s.values);
  for (double zoom : {0.003, 1.0, 250.0}) {
    const double angle = 0.7;
    const glm::dvec2 shift(-1234.5, 987.0);
    auto transform = [&](glm::dvec2 p) {
      return zoom * glm::dvec2(std::cos(angle) * p.x - std::sin(angle) * p.y,
                               std::sin(angle) * p.x + std::cos(angle) * p.y) +
             shift;
    };
    std::vector<glm::dvec2> moved;
    for (const glm::dvec2& p : s.points) moved.push_back(transform(p));
    const ThinPlateSpline tps_moved = ThinPlateSpline::fit(moved, s.values);

    std::mt19937 rng(22);
    std::uniform_real_distribution<double> pos(-1000.0, 5000.0);
    double worst = 0.0;
    for (int i = 0; i < 200; ++i) {
      const glm::dvec2 p(pos(rng), pos(rng));
      worst = std::max(worst, max_diff(tps_moved.eval(transform(p)), tps.eval(p)));
    }
    INFO("zoom " << zoom << ", worst " << worst);
    CHECK(worst <= tol);
  }
}

TEST_CASE("tps agrees with a plain unscaled solve of the Bookstein system", "[cpu]") {
  const std::vector<glm::dvec2> points = {{10.0, 20.0}, {300.0, 40.0}, {150.0, 260.0}, {420.0, 310.0}, {60.0, 400.0}};
  const std::vector<glm::dvec2> values = {{3.0, -1.0}, {-7.5, 2.0}, {1.25, 9.0}, {0.0, -4.0}, {5.0, 5.5}};
  const int n = int(points.size());
  auto u = [](double r) { return r > 0.0 ? r * r * std::log(r) : 0.0; };
  Eigen::MatrixXd l = Eigen::MatrixXd::Zero(n + 3, n + 3);
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n + 3, 2);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) l(i, j) = u(distance(points[std::size_t(i)], points[std::size_t(j)]));
    l(i, n) = l(n, i) = 1.0;
    l(i, n + 1) = l(n + 1, i) = points[std::size_t(i)].x;
    l(i, n + 2) = l(n + 2, i) = points[std::size_t(i)].y;
    rhs(i, 0) = values[std::size_t(i)].x;
    rhs(i, 1) = values[std::size_t(i)].y;
  }
  const Eigen::MatrixXd coef = l.fullPivLu().solve(rhs);
  auto reference = [&](glm::dvec2 p) {
    glm::dvec2 f(coef(n, 0) + coef(n + 1, 0) * p.x + coef(n + 2, 0) * p.y,
                 coef(n, 1) + coef(n + 1, 1) * p.x + coef(n + 2, 1) * p.y);
    for (int i = 0; i < n; ++i) f += glm::dvec2(coef(i, 0), coef(i, 1)) * u(distance(p, points[std::size_t(i)]));
    return f;
  };

  const ThinPlateSpline tps = ThinPlateSpline::fit(points, values);
  const double tol = 1e-9 * max_abs(values);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> pos(-100.0, 600.0);
  for (int i = 0; i < 100; ++i) {
    const glm::dvec2 p(pos(rng), pos(rng));
    CHECK(max_diff(tps.eval(p), reference(p)) <= tol);
  }
}

TEST_CASE("tps eval_grid matches eval at every grid point", "[cpu]") {
  // Integer centres put some grid points exactly on a centre in the pixel-step grid.
  Samples s = random_samples(120, 31);
  for (glm::dvec2& p : s.points) p = {std::round(p.x), std::round(p.y)};
  const ThinPlateSpline tps = ThinPlateSpline::fit(s.points, s.values);

  struct Grid {
    int width, height;
    double origin_x, origin_y, step;
  };
  const Grid grids[] = {{97, 61, -13.5, 7.25, 43.0}, {97, 61, s.points[0].x - 40.0, s.points[0].y - 30.0, 1.0},
                        {5, 3, 4000.0, -50.0, 2.5}};
  for (const Grid& g : grids) {
    std::vector<float> one, two;
    tps.eval_grid(g.width, g.height, g.origin_x, g.origin_y, g.step, one, 1);
    tps.eval_grid(g.width, g.height, g.origin_x, g.origin_y, g.step, two, 2);
    REQUIRE(one.size() == std::size_t(g.width) * std::size_t(g.height) * 2);
    CHECK(one == two);
    double worst = 0.0;
    for (int j = 0; j < g.height; ++j) {
      for (int i = 0; i < g.width; ++i) {
        const glm::dvec2 e = tps.eval({g.origin_x + i * g.step, g.origin_y + j * g.step});
        const std::size_t k = (std::size_t(j) * std::size_t(g.width) + std::size_t(i)) * 2;
        worst = std::max(worst, max_diff(e, glm::dvec2(one[k], one[k + 1])));
      }
    }
    INFO("grid step " << g.step << ", worst " << worst);
    CHECK(worst <= 1e-4);
  }

  std::vector<float> empty(3, 1.0f);
  tps.eval_grid(0, 10, 0.0, 0.0, 1.0, empty);
  CHECK(empty.empty());
  CHECK_THROWS_AS(tps.eval_grid(-1, 10, 0.0, 0.0, 1.0, empty), std::invalid_argument);
}

TEST_CASE("tps rejects degenerate input", "[cpu]") {
  using V = std::vector<glm::dvec2>;
  auto fit = [](const V& p, const V& v) { return ThinPlateSpline::fit(p, v); };
  const V none;
  CHECK_THROWS_AS(fit(none, none), std::invalid_argument);
  CHECK_THROWS_AS(fit(V{{0, 0}, {1, 1}}, V{{0, 0}, {1, 1}}), std::invalid_argument);
  CHECK_THROWS_AS(fit(V{{0, 0}, {1, 0}, {0, 1}}, V{{0, 0}, {1, 1}}), std::invalid_argument);

  const V three_values = {{1, 0}, {0, 1}, {2, 2}};
  const V five_values = {{1, 0}, {0, 1}, {2, 2}, {3, 1}, {-1, 4}};
  CHECK_THROWS_AS(fit(V{{0, 0}, {1000, 2000}, {3000, 6000}}, three_values), std::invalid_argument);
  CHECK_THROWS_AS(fit(V{{10, 10}, {20, 10}, {30, 10}, {40, 10.0 + 1e-7}, {50, 10}}, five_values),
                  std::invalid_argument);
  CHECK_NOTHROW(fit(V{{10, 10}, {20, 10}, {30, 10}, {40, 10.5}, {50, 10}}, five_values));

  CHECK_THROWS_AS(fit(V{{5, 5}, {5, 5}, {5, 5}}, three_values), std::invalid_argument);
  CHECK_THROWS_AS(fit(V{{0, 0}, {1000, 0}, {0, 1000}, {1000, 1000}, {0, 0}}, five_values), std::invalid_argument);
  CHECK_THROWS_AS(fit(V{{0, 0}, {1000, 0}, {0, 1000}, {1000, 1000}, {1000, 1000 + 1e-7}}, five_values),
                  std::invalid_argument);
  CHECK_NOTHROW(fit(V{{0, 0}, {1000, 0}, {0, 1000}, {1000, 1000}, {1000, 1000.5}}, five_values));

  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS(fit(V{{0, 0}, {1, 0}, {0, nan}}, three_values), std::invalid_argument);
  CHECK_THROWS_AS(fit(V{{0, 0}, {1, 0}, {0, 1}}, V{{0, 0}, {nan, 1}, {2, 2}}), std::invalid_argument);
}

TEST_CASE("tps eval_points is eval at each point, on any number of threads", "[cpu]") {
  const Samples s = random_samples(50, 77u);
  const ThinPlateSpline tps = ThinPlateSpline::fit(s.points, s.values);
  std::vector<glm::dvec2> at;
  for (int k = 0; k < 1000; ++k) at.push_back({std::fmod(k * 7.3, 500.0), std::fmod(k * 3.1, 400.0)});
  for (const int threads : {1, 3}) {
    const std::vector<glm::dvec2> out = tps.eval_points(at, threads);
    REQUIRE(out.size() == at.size());
    for (size_t k = 0; k < at.size(); k += 37) CHECK(out[k] == tps.eval(at[k]));
  }
}
