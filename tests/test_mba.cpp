// The multilevel B-spline approximation (src/retarget/mba.h) held to what the issue asks of it:
// through every data point within the threshold, affine maps exact, bounded and smooth between
// sparse points, its distance from the exact thin-plate spline measured; and the collapsed
// lattice held to the paper's hierarchy of levels evaluated one by one.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include <glm/geometric.hpp>

#include "app/bench_data.h"
#include "retarget/mba.h"
#include "solve/field_accuracy.h"
#include "solve/tps_exact.h"

using namespace rw;

namespace {

using Data = app::ScatteredData;

// Values drawn at random in [-20, 20]²: nothing ties one point to the next, the hardest data
// for an interpolant's behaviour between points.
Data random_value_data(int size, int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.1, 0.9), v(-20, 20);
  Data d;
  for (int k = 0; k < n; ++k) {
    d.points.push_back(glm::dvec2{u(rng) * (size - 1), u(rng) * (size - 1)});
    d.values.push_back(glm::dvec2{v(rng), v(rng)});
  }
  return d;
}

MultilevelBspline fit_on(const Data& d, int size, const MbaOptions& o = {}) {
  return MultilevelBspline::fit(d.points, d.values, glm::dvec2(0.0), glm::dvec2(size - 1.0), o);
}

// The paper's algorithm as written, without refinement: every level a lattice of its own,
// fitted by eq. 2-4 on the residual of the levels above, and the function the sum of the levels
// (thesis §5.2), each evaluated by eq. 1. Dense arrays, plain loops.
struct ReferenceMba {
  struct Level {
    double h;
    int cells_x, cells_y;
    std::vector<glm::dvec2> phi;  // (cells_x + 3) x (cells_y + 3), row-major
  };
  glm::dvec2 origin;
  std::vector<Level> levels;

  static void where(double u, int cells, int& i, double& s) {
    u = std::clamp(u, 0.0, double(cells));
    i = std::min(int(std::floor(u)), cells - 1);
    s = u - i;
  }
  glm::dvec2 eval_level(const Level& L, glm::dvec2 p) const {
    int i, j;
    double s, t, bs[4], bt[4];
    where((p.x - origin.x) / L.h, L.cells_x, i, s);
    where((p.y - origin.y) / L.h, L.cells_y, j, t);
    bspline_basis(s, bs);
    bspline_basis(t, bt);
    glm::dvec2 v(0.0);
    for (int k = 0; k < 4; ++k)
      for (int l = 0; l < 4; ++l) v += bs[k] * bt[l] * L.phi[std::size_t(j + l) * (L.cells_x + 3) + (i + k)];
    return v;
  }
  glm::dvec2 eval(glm::dvec2 p) const {
    glm::dvec2 v(0.0);
    for (const Level& L : levels) v += eval_level(L, p);
    return v;
  }

  ReferenceMba(const Data& d, glm::dvec2 o, double h0, int cells_x0, int cells_y0, int count) : origin(o) {
    std::vector<glm::dvec2> r = d.values;
    for (int k = 0; k < count; ++k) {
      Level L{h0 / std::pow(2.0, k), cells_x0 << k, cells_y0 << k, {}};
      const int cols = L.cells_x + 3, rows = L.cells_y + 3;
      std::vector<glm::dvec2> delta(std::size_t(cols) * rows, glm::dvec2(0.0));
      std::vector<double> omega(delta.size(), 0.0);
      for (std::size_t c = 0; c < d.points.size(); ++c) {
        int i, j;
        double s, t, bs[4], bt[4];
        where((d.points[c].x - origin.x) / L.h, L.cells_x, i, s);
        where((d.points[c].y - origin.y) / L.h, L.cells_y, j, t);
        bspline_basis(s, bs);
        bspline_basis(t, bt);
        double sum2 = 0;
        for (int a = 0; a < 4; ++a)
          for (int b = 0; b < 4; ++b) sum2 += (bs[a] * bt[b]) * (bs[a] * bt[b]);
        for (int a = 0; a < 4; ++a)
          for (int b = 0; b < 4; ++b) {
            const double w = bs[a] * bt[b];
            const glm::dvec2 phi_c = w * r[c] / sum2;  // eq. 2
            const std::size_t idx = std::size_t(j + b) * cols + (i + a);
            delta[idx] += w * w * phi_c;  // eq. 4, numerator
            omega[idx] += w * w;          // eq. 4, denominator
          }
      }
      L.phi.assign(delta.size(), glm::dvec2(0.0));
      for (std::size_t idx = 0; idx < delta.size(); ++idx)
        if (omega[idx] > 0) L.phi[idx] = delta[idx] / omega[idx];
      levels.push_back(std::move(L));
      for (std::size_t c = 0; c < d.points.size(); ++c) r[c] -= eval_level(levels.back(), d.points[c]);
    }
  }
};

double max_miss(const MultilevelBspline& f, const Data& d) {
  double m = 0;
  for (std::size_t c = 0; c < d.points.size(); ++c) m = std::max(m, glm::length(f.eval(d.points[c]) - d.values[c]));
  return m;
}

}  // namespace

TEST_CASE("mba: the collapsed lattice is the sum of the paper's levels", "[cpu][mba]") {
  const int size = 300;
  const int n = GENERATE(1, 40, 700);
  const Data d = app::smooth_scattered(size, n, 11u + n);
  MbaOptions plain;
  plain.affine_first = false;
  plain.threshold = 0.0;  // every level down to the finest, so that refinement runs 8 times
  const MultilevelBspline f = fit_on(d, size, plain);
  INFO("n " << n << ", levels " << f.levels());
  // A lone point is met exactly by the coarsest level already, so the fit stops there.
  REQUIRE(f.levels() >= (n == 1 ? 1 : 6));
  const int cells_x = (f.lattice_columns() - 3) >> (f.levels() - 1);
  const int cells_y = (f.lattice_rows() - 3) >> (f.levels() - 1);
  const ReferenceMba ref(d, glm::dvec2(0.0), f.coarsest_spacing(), cells_x, cells_y, f.levels());
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-20, size + 20);  // outside the box too
  double worst = 0;
  for (int k = 0; k < 2000; ++k) {
    const glm::dvec2 p(u(rng), u(rng));
    worst = std::max(worst, glm::length(f.eval(p) - ref.eval(p)));
  }
  for (const glm::dvec2& p : d.points) worst = std::max(worst, glm::length(f.eval(p) - ref.eval(p)));
  CHECK(worst < 1e-9);
  if (n == 1) CHECK(glm::length(f.eval(d.points[0]) - d.values[0]) < 1e-12);
}

TEST_CASE("mba: passes within the threshold of every data point, 10 to 5000 points", "[cpu][mba]") {
  const int size = 512;
  const int n = GENERATE(10, 100, 1000, 5000);
  const Data d = app::smooth_scattered(size, n, 5u + n);
  const MultilevelBspline f = fit_on(d, size);
  INFO("n " << n << ": " << f.levels() << " levels down to " << f.finest_spacing() << " px, miss "
            << f.max_residual());
  CHECK(f.max_residual() <= 0.05);
  // The fit's own figure is what the points give.
  CHECK(max_miss(f, d) == Approx(f.max_residual()).margin(1e-9));
  // A tighter threshold is met too, by more levels.
  MbaOptions tight;
  tight.threshold = 0.005;
  const MultilevelBspline g = fit_on(d, size, tight);
  CHECK(max_miss(g, d) <= 0.005);
}

TEST_CASE("mba: reproduces an affine map everywhere inside the data's hull", "[cpu][mba]") {
  const int size = 512;
  const int n = GENERATE(3, 12, 300);
  std::mt19937 rng(40u + n);
  std::uniform_real_distribution<double> u(0.1, 0.9);
  // Rotation by 8 degrees, scale 1.15 about the centre, then a shift: as a displacement
  // D(p) = A (p - c) + b - (p - c).
  const double a = 0.14, s = 1.15;
  const glm::dvec2 c(256.0, 256.0), b(12.0, -7.0);
  const auto affine = [&](glm::dvec2 p) {
    const glm::dvec2 q = p - c;
    return s * glm::dvec2(std::cos(a) * q.x - std::sin(a) * q.y, std::sin(a) * q.x + std::cos(a) * q.y) + b - q;
  };
  Data d;
  for (int k = 0; k < n; ++k) {
    d.points.push_back(glm::dvec2{u(rng) * (size - 1), u(rng) * (size - 1)});
    d.values.push_back(affine(d.points.back()));
  }
  const MultilevelBspline f = fit_on(d, size);
  const std::vector<glm::dvec2> hull = convex_hull(d.points);
  double worst = 0;
  int inside = 0;
  for (int y = 0; y < size; y += 3)
    for (int x = 0; x < size; x += 3) {
      const glm::dvec2 p(x, y);
      if (!inside_convex(hull, p)) continue;
      ++inside;
      worst = std::max(worst, glm::length(f.eval(p) - affine(p)));
    }
  INFO("n " << n << ", " << inside << " positions inside the hull");
  REQUIRE(inside > 100);
  CHECK(worst <= 0.1);
}

// Sparse points with values at random. Inside their hull each component stays within the
// data's range widened by 15 % of it (measured over these 12 cases: at most 3.6 px on a 39 px
// range, 9.2 %; the exact thin-plate spline of the same data overshoots by up to 33 px), and
// the discrete bending energy (xx² + 2xy² + yy² on the pixel grid) is at most 3 times the
// thin-plate spline's, the least any interpolant has (measured 1.35-2.15 times).
TEST_CASE("mba: bounded and smooth between sparse points", "[cpu][mba]") {
  const int size = 512;
  const int n = GENERATE(6, 12, 20, 40);
  const uint32_t seed = GENERATE(0u, 1u, 2u);
  const Data d = random_value_data(size, n, 100u * n + seed);
  const MultilevelBspline f = fit_on(d, size);
  const ThinPlateSpline tps = ThinPlateSpline::fit(d.points, d.values);
  std::vector<float> mf, tf;
  f.eval_grid(size, size, 0, 0, 1, mf);
  tps.eval_grid(size, size, 0, 0, 1, tf, 1);
  glm::dvec2 lo(1e9), hi(-1e9);
  for (const glm::dvec2& v : d.values) {
    lo = glm::min(lo, v);
    hi = glm::max(hi, v);
  }
  const double range = std::max(hi.x - lo.x, hi.y - lo.y);
  const std::vector<glm::dvec2> hull = convex_hull(d.points);
  double over = 0, tps_over = 0, energy = 0, tps_energy = 0;
  for (int y = 1; y + 1 < size; ++y)
    for (int x = 1; x + 1 < size; ++x) {
      if (!inside_convex(hull, glm::dvec2(x, y))) continue;
      for (int c = 0; c < 2; ++c) {
        for (const std::vector<float>* g : {&mf, &tf}) {
          const auto at = [&](int i, int j) { return double((*g)[2 * (std::size_t(j) * size + i) + c]); };
          const double v = at(x, y), xx = at(x + 1, y) - 2 * v + at(x - 1, y), yy = at(x, y + 1) - 2 * v + at(x, y - 1);
          const double xy = (at(x + 1, y + 1) - at(x - 1, y + 1) - at(x + 1, y - 1) + at(x - 1, y - 1)) / 4;
          (g == &mf ? energy : tps_energy) += xx * xx + 2 * xy * xy + yy * yy;
          double& o = g == &mf ? over : tps_over;
          o = std::max({o, v - hi[c], lo[c] - v});
        }
      }
    }
  INFO("n " << n << " seed " << seed << ": range " << range << " px, overshoot " << over << " px (thin plate "
            << tps_over << "), energy " << energy / tps_energy << " x the thin-plate spline's");
  CHECK(max_miss(f, d) <= 0.05);
  CHECK(over <= 0.15 * range);
  CHECK(energy <= 3.0 * tps_energy);
}

// Against the exact thin-plate spline on the same smooth data: a different interpolant, so not
// zero. Measured at 512² inside the hull, every 4 px: 300 points max 1.01 px, RMS 0.108; 2000
// points max 0.46, RMS 0.029 (rotowarp bench retarget prints the same at 1024²). The bounds
// are about 1.5 and 2.5 times the larger of those.
TEST_CASE("mba: its distance from the exact thin-plate spline, measured", "[cpu][mba]") {
  const int size = 512;
  const int n = GENERATE(300, 2000);
  const Data d = app::smooth_scattered(size, n, 77u + n);
  const MultilevelBspline f = fit_on(d, size);
  const ThinPlateSpline tps = ThinPlateSpline::fit(d.points, d.values);
  const std::vector<glm::dvec2> hull = convex_hull(d.points);
  double worst = 0, sum2 = 0;
  int count = 0;
  for (int y = 0; y < size; y += 4)
    for (int x = 0; x < size; x += 4) {
      const glm::dvec2 p(x, y);
      if (!inside_convex(hull, p)) continue;
      const double e = glm::length(f.eval(p) - tps.eval(p));
      worst = std::max(worst, e);
      sum2 += e * e;
      ++count;
    }
  const double rms = std::sqrt(sum2 / count);
  INFO("n " << n << ": max " << worst << " px, rms " << rms << " px");
  CHECK(worst < 1.5);
  CHECK(rms < 0.25);
  CHECK(rms > 0.0);
}

TEST_CASE("mba: the grid is the point evaluation, and outside the box the nearest edge", "[cpu][mba]") {
  const int size = 200;
  const Data d = app::smooth_scattered(size, 150, 9);
  const MultilevelBspline f = fit_on(d, size);
  std::vector<float> g;
  f.eval_grid(37, 23, -30.5, 12.25, 6.5, g);  // from off the left edge to past the right one
  REQUIRE(g.size() == 2u * 37 * 23);
  double worst = 0;
  for (int j = 0; j < 23; ++j)
    for (int i = 0; i < 37; ++i) {
      const glm::dvec2 v = f.eval(glm::dvec2(-30.5 + 6.5 * i, 12.25 + 6.5 * j));
      const std::size_t k = 2 * (std::size_t(j) * 37 + i);
      worst = std::max(worst, glm::length(v - glm::dvec2(g[k], g[k + 1])));
    }
  CHECK(worst < 1e-4);  // float output of values up to 20 px
  CHECK(glm::length(f.eval(glm::dvec2(-50.0, 80.0)) - f.eval(glm::dvec2(0.0, 80.0))) == 0.0);
  CHECK(glm::length(f.eval(glm::dvec2(400.0, 500.0)) - f.eval(glm::dvec2(size - 1.0, size - 1.0))) == 0.0);
}

TEST_CASE("mba: no data is the zero map, and bad input is refused", "[cpu][mba]") {
  const MultilevelBspline zero = MultilevelBspline::fit({}, {}, glm::dvec2(0.0), glm::dvec2(99.0));
  CHECK(glm::length(zero.eval(glm::dvec2(40.0, 50.0))) == 0.0);
  const std::vector<glm::dvec2> p = {{1, 2}, {3, 4}}, v = {{0, 0}};
  CHECK_THROWS_AS(MultilevelBspline::fit(p, v, glm::dvec2(0.0), glm::dvec2(9.0)), std::invalid_argument);
  const std::vector<glm::dvec2> nan = {{1, 2}, {NAN, 4}};
  CHECK_THROWS_AS(MultilevelBspline::fit(nan, p, glm::dvec2(0.0), glm::dvec2(9.0)), std::invalid_argument);
  MbaOptions o;
  o.coarsest_spacing = 2;
  o.finest_spacing = 4;
  CHECK_THROWS_AS(MultilevelBspline::fit(p, p, glm::dvec2(0.0), glm::dvec2(9.0), o), std::invalid_argument);
}
