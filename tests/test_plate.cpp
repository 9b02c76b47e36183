#include <catch2/catch.hpp>

#include <cmath>

#include "gpu/kernels/plate.h"
#include "gpu_context.h"
#include "plate_fixtures.h"
#include "solve/plate_direct.h"
#include "solve/plate_ref.h"

using namespace rw;

namespace {

double max_diff(const std::vector<glm::vec2>& a, const std::vector<glm::dvec2>& b) {
  double m = 0;
  for (size_t k = 0; k < a.size(); ++k)
    m = std::max({m, std::abs(a[k].x - b[k].x), std::abs(a[k].y - b[k].y)});
  return m;
}

double max_diff(const std::vector<glm::vec2>& a, const std::vector<glm::vec2>& b) {
  double m = 0;
  for (size_t k = 0; k < a.size(); ++k)
    m = std::max<double>({m, std::abs(a[k].x - b[k].x), std::abs(a[k].y - b[k].y)});
  return m;
}

// Bilinear value of the finest level at pixel p, as the constraints see it.
glm::dvec2 sample(const PlateGrid& g, const std::vector<glm::dvec2>& u, glm::dvec2 p) {
  const double gx = (p.x - g.origin_x) / g.step, gy = (p.y - g.origin_y) / g.step;
  const int i = int(std::floor(gx)), j = int(std::floor(gy));
  const double fx = gx - i, fy = gy - j;
  const auto at = [&](int a, int b) { return u[size_t(b) * g.nx + a]; };
  return (1 - fx) * (1 - fy) * at(i, j) + fx * (1 - fy) * at(i + 1, j) + (1 - fx) * fy * at(i, j + 1) +
         fx * fy * at(i + 1, j + 1);
}

}  // namespace

TEST_CASE("plate: interior molecule is the thesis' 13-point stencil", "[cpu][plate]") {
  // Thesis §6.3.3, Fig. 6.6: 20 at the centre, -8 at the four neighbours, 2 at the diagonals,
  // 1 two steps away (with the diagonal OCR error fixed as DESIGN.md says).
  const PlateGrid g = choose_plate_grid(9, 9, 9, 0.0, 300);
  PlateOptions o;
  o.membrane = 0;
  const PlateSystem sys = build_plate_system(g, {}, {}, o);
  const PlateLevel& L = sys.levels[0];
  std::vector<glm::vec2> delta(L.nodes(), glm::vec2(0)), Au;
  std::vector<float> l1;
  const int c = (L.ny / 2) * L.nx + L.nx / 2;
  delta[size_t(c)] = glm::vec2(1, -1);
  plate_apply_ref(L, 0, delta, Au, l1);
  const auto at = [&](int di, int dj) { return Au[size_t(c + dj * L.nx + di)].x; };
  CHECK(at(0, 0) == Approx(20));
  CHECK(at(1, 0) == Approx(-8));
  CHECK(at(0, -1) == Approx(-8));
  CHECK(at(1, 1) == Approx(2));
  CHECK(at(-1, 1) == Approx(2));
  CHECK(at(2, 0) == Approx(1));
  CHECK(at(0, -2) == Approx(1));
  CHECK(at(2, 1) == Approx(0).margin(1e-12));
  CHECK(l1[size_t(c)] == Approx(64));
  // Free borders: the operator kills affine functions everywhere, borders included.
  std::vector<glm::vec2> affine(L.nodes());
  for (int j = 0; j < L.ny; ++j)
    for (int i = 0; i < L.nx; ++i) affine[size_t(j) * L.nx + i] = glm::vec2(3 + 2 * i - j, 0.5f * j);
  plate_apply_ref(L, 0, affine, Au, l1);
  for (const glm::vec2& v : Au) REQUIRE(std::abs(v.x) + std::abs(v.y) < 1e-4);
}

TEST_CASE("plate: transfers are adjoint and reproduce affine fields", "[cpu][plate]") {
  std::mt19937 rng(3);
  std::normal_distribution<float> n(0, 1);
  for (const auto [cnx, cny] : {std::pair{2, 2}, std::pair{3, 5}, std::pair{9, 7}, std::pair{17, 4}}) {
    const int fnx = 2 * cnx - 1, fny = 2 * cny - 1;
    PlateLevel fine, coarse;
    fine.nx = fnx;
    fine.ny = fny;
    fine.taps.assign(size_t(fnx) * fny, kAllTaps);
    coarse.nx = cnx;
    coarse.ny = cny;
    std::vector<glm::vec2> x(size_t(cnx) * cny), y(size_t(fnx) * fny), Px, Pty;
    for (auto& v : x) v = {n(rng), n(rng)};
    for (auto& v : y) v = {n(rng), n(rng)};
    plate_prolong_ref(coarse, x, fine, Px, false);
    plate_restrict_ref(fine, y, coarse, Pty);
    double a = 0, b = 0;
    for (size_t k = 0; k < y.size(); ++k) a += Px[k].x * y[k].x + Px[k].y * y[k].y;
    for (size_t k = 0; k < x.size(); ++k) b += x[k].x * Pty[k].x + x[k].y * Pty[k].y;
    CHECK(a == Approx(b).epsilon(1e-5));
    for (int j = 0; j < cny; ++j)
      for (int i = 0; i < cnx; ++i) x[size_t(j) * cnx + i] = glm::vec2(1 + 2 * i - 3 * j, 0.5f * i);
    plate_prolong_ref(coarse, x, fine, Px, false);
    for (int j = 0; j < fny; ++j)
      for (int i = 0; i < fnx; ++i) {
        REQUIRE(Px[size_t(j) * fnx + i].x == Approx(1 + i - 1.5 * j).margin(1e-5));
        REQUIRE(Px[size_t(j) * fnx + i].y == Approx(0.25 * i).margin(1e-5));
      }
  }
}

TEST_CASE("plate: CPU multigrid converges to the direct solve", "[cpu][plate]") {
  const int w = 61, h = 45;
  const auto cs = test::scattered_constraints(w, h, 60, 8.0, 5);
  const PlateGrid g = choose_plate_grid(w, h, 1000, 0.25, 300);
  const PlateSystem sys = build_plate_system(g, cs, {}, PlateOptions{});
  const std::vector<glm::dvec2> exact = solve_plate_direct(sys);
  MultigridOptions mo;
  mo.tolerance = 1e-5;
  mo.max_cycles = 40;
  std::vector<glm::vec2> u;
  const SolveStats st = solve_plate_ref(sys, u, mo);
  CHECK(st.converged);
  CHECK(max_diff(u, exact) <= 1e-3);
  // The default β keeps the field on its constraints.
  double miss = 0;
  for (const auto& c : cs) miss = std::max(miss, glm::length(sample(g, exact, c.pos) - c.value));
  CHECK(miss < 0.05);
}

// The host's coarsest solve by the Cholesky factor (CoarseSolve::factor, what solve_on_host
// builds) is the inverse's, and so is the whole multigrid solve made with it; where the level
// is singular (no spring) the factor is not made and the pseudo-inverse serves instead.
TEST_CASE("plate: the coarsest level solved by its Cholesky factor is solved by its inverse", "[cpu][plate]") {
  const int w = 61, h = 45;
  const auto cs = test::scattered_constraints(w, h, 60, 8.0, 7);
  const PlateGrid g = choose_plate_grid(w, h, 1000, 0.25, 300);
  const PlateSystem inv = build_plate_system(g, cs, {}, PlateOptions{}, CoarseSolve::inverse);
  const PlateSystem fac = build_plate_system(g, cs, {}, PlateOptions{}, CoarseSolve::factor);
  REQUIRE(inv.coarse_factor.empty());
  REQUIRE(fac.coarse_inverse.empty());
  const size_t n = fac.levels.back().nodes();
  REQUIRE(fac.coarse_factor.size() == n * n);
  std::vector<glm::vec2> f(n), u_inv, u_fac;
  for (size_t k = 0; k < n; ++k) f[k] = glm::vec2(std::sin(0.37 * double(k)), std::cos(0.21 * double(k)));
  plate_coarse_solve_ref(inv, f, u_inv);
  plate_coarse_solve_ref(fac, f, u_fac);
  double scale = 0;
  for (const glm::vec2& v : u_inv) scale = std::max<double>({scale, std::abs(v.x), std::abs(v.y)});
  REQUIRE(scale > 0);
  CHECK(max_diff(u_fac, u_inv) <= 1e-4 * scale);

  std::vector<glm::vec2> a, b;
  solve_plate_ref(inv, a, MultigridOptions{});
  solve_plate_ref(fac, b, MultigridOptions{});
  CHECK(max_diff(a, b) <= 1e-4);

  const PlateSystem none = build_plate_system(g, {}, {}, PlateOptions{}, CoarseSolve::factor);
  CHECK(none.coarse_factor.empty());
  CHECK(none.coarse_inverse.size() == n * n);
}

TEST_CASE("plate: GPU multigrid matches the CPU multigrid and the direct solve", "[gpu][plate]") {
  gpu::PlateSolver solver(test::gpu_context());
  struct Case {
    int w, h, points, coarse_nodes;
  };
  // Odd sizes, levels that do not fill a workgroup, all levels in the one-workgroup kernel
  // and none of them there.
  for (const Case c : {Case{61, 45, 60, 4096}, Case{33, 70, 30, 0}, Case{50, 50, 40, 1 << 30}}) {
    INFO(c.w << "x" << c.h << " coarse_nodes " << c.coarse_nodes);
    const auto cs = test::scattered_constraints(c.w, c.h, c.points, 10.0, 7u + c.w);
    const PlateGrid g = choose_plate_grid(c.w, c.h, 1000, 0.25, 300);
    const PlateSystem sys = build_plate_system(g, cs, {}, PlateOptions{});
    MultigridOptions mo;
    mo.min_cycles = mo.max_cycles = 2;
    std::vector<glm::vec2> cpu, gpu;
    solve_plate_ref(sys, cpu, mo);
    gpu::PlateSolver s(test::gpu_context(), gpu::PlateGpuOptions{c.coarse_nodes});
    s.solve(sys, gpu, mo);
    CHECK(max_diff(cpu, gpu) <= 1e-4);
    // The plain W-cycles (no conjugate gradients) take the other path through both solvers.
    MultigridOptions plain = mo;
    plain.krylov = false;
    solve_plate_ref(sys, cpu, plain);
    s.solve(sys, gpu, plain);
    CHECK(max_diff(cpu, gpu) <= 1e-4);

    mo.min_cycles = 0;
    mo.max_cycles = 40;
    mo.tolerance = 1e-5;
    const SolveStats st = s.solve(sys, gpu, mo);
    CHECK(st.converged);
    CHECK(max_diff(gpu, solve_plate_direct(sys)) <= 1e-3);
  }
}
