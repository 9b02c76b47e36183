// The composite grid's plain solve (solve/plate_composite.h): without refinement it is the
// level-0 energy of build_plate_system; refined round two lips that pull apart 3 px from each
// other, it comes near the exact thin-plate spline where the level-0 grid cannot; on the bundled
// drawing at 512² it meets issue 18's bounds.
#include <catch2/catch.hpp>

#include <cmath>

#include <glm/geometric.hpp>

#include "app/bench_drawings.h"
#include "plate_fixtures.h"
#include "solve/field_accuracy.h"
#include "solve/plate_composite.h"
#include "solve/plate_direct.h"
#include "solve/thin_plate.h"
#include "solve/tps_exact.h"

using namespace rw;

namespace {

// Two lips 3 px apart, 40 px wide, at the centre of a size² canvas, parting by `open` px each
// way (a backward field: the output's lip at y takes its pixels from y ∓ open), resampled
// every 2 px, the border pinned.
struct Lips {
  std::vector<PlateConstraint> curves, pins;
};
Lips lips(int size, double open) {
  Lips s;
  const double c = size / 2.0;
  for (double x = -20; x <= 20.001; x += 2) {
    const double bulge = 1 - (x / 20) * (x / 20);
    s.curves.push_back({{c + x, c - 1.5 - open * bulge}, {0, open * bulge}});
    s.curves.push_back({{c + x, c + 1.5 + open * bulge}, {0, -open * bulge}});
  }
  pin_border(s.pins, size, size, 17);
  return s;
}

std::vector<PlateConstraint> all(const Lips& s) {
  std::vector<PlateConstraint> a = s.curves;
  a.insert(a.end(), s.pins.begin(), s.pins.end());
  return a;
}

}  // namespace

TEST_CASE("composite grid: unrefined, it is the direct solve of the level-0 system", "[cpu][solve]") {
  const Lips s = lips(64, 2);
  const PlateGrid grid = choose_plate_grid(64, 64, 33, 0.375, 300);
  PlateOptions po;
  po.beta = 10;
  const PlateSystem sys = build_plate_system(grid, all(s), {}, po);
  const std::vector<glm::dvec2> direct = solve_plate_direct(sys);
  CompositeOptions co;
  co.refine = 0;
  co.beta = 10;
  const CompositePlate cp = CompositePlate::solve(grid, s.curves, s.pins, {}, co);
  REQUIRE(cp.unknowns() == direct.size());
  double worst = 0;
  for (int j = 0; j < grid.ny; ++j)
    for (int i = 0; i < grid.nx; ++i) {
      const glm::dvec2 p(grid.origin_x + i * grid.step, grid.origin_y + j * grid.step);
      worst = std::max(worst, glm::length(cp.at(p) - direct[size_t(j) * grid.nx + i]));
    }
  CHECK(worst < 1e-6);
}

TEST_CASE("composite grid: refined round the curves, it meets the exact spline the coarse grid misses", "[cpu][solve]") {
  const int size = 128;
  const Lips s = lips(size, 2);
  const std::vector<PlateConstraint> cs = all(s);
  std::vector<glm::dvec2> pts, vals;
  for (const PlateConstraint& c : cs) {
    pts.push_back(c.pos);
    vals.push_back(c.value);
  }
  const ThinPlateSpline tps = ThinPlateSpline::fit(pts, vals);
  // A 4 px grid (a 512² canvas' default spacing), then refined twice to 1 px.
  const PlateGrid grid = choose_plate_grid(size, size, 33, 0.375, 300);
  REQUIRE(grid.step == Approx(127.0 / 32));
  const auto measure = [&](int refine, double& miss, double& worst, double& mean) {
    CompositeOptions co;
    co.refine = refine;
    const CompositePlate cp = CompositePlate::solve(grid, s.curves, s.pins, {}, co);
    miss = worst = mean = 0;
    for (const PlateConstraint& c : s.curves) miss = std::max(miss, glm::length(cp.at(c.pos) - c.value));
    const std::vector<glm::dvec2> hull = convex_hull(pts);
    int n = 0;
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        if (!inside_convex(hull, {x, y})) continue;
        const double e = glm::length(cp.at({x, y}) - tps.eval({x, y}));
        worst = std::max(worst, e);
        mean += e;
        ++n;
      }
    mean /= n;
  };
  double miss0, worst0, mean0, miss2, worst2, mean2;
  measure(0, miss0, worst0, mean0);
  measure(2, miss2, worst2, mean2);
  INFO("4 px grid: miss " << miss0 << ", mean " << mean0 << ", max " << worst0 << "; refined to 1 px: miss " << miss2
                          << ", mean " << mean2 << ", max " << worst2);
  CHECK(miss0 > 0.1);  // the coarse grid cannot part lips 3 px apart as drawn
  CHECK(miss2 < 0.05);
  CHECK(worst2 < 0.25);
  CHECK(mean2 < 0.05);
  CHECK(worst2 < worst0 / 4);
}

TEST_CASE("composite grid: the bundled expression at 512² meets the field issue's bounds", "[cpu][solve][slow]") {
  // The astronaut's drawing under astronaut_surprised, as `warp --pin-border` solves it: 431
  // curve constraints 2 px apart, 256 border pins.
  const app::DrawingCase dc = app::real_drawing_cases(ROTOWARP_ASSETS)[0];
  REQUIRE(dc.name == "expression");
  DrawingSolve settings;
  settings.pin_border = true;
  const DrawingProblem all = drawing_problem(dc.from, dc.to, "from", "to", 512, 512, settings);
  REQUIRE(all.pins == 256);
  const CompositeGrid g = composite_grid(512, 512, 1.0);
  CHECK(g.grid.step / (1 << g.options.refine) <= 1.0);
  const CompositePlate cp = CompositePlate::solve(g.grid, all.curve_constraints(), all.pin_constraints(), {}, g.options);

  std::vector<glm::dvec2> pts, vals;
  unique_positions(all.constraints, pts, vals);
  const ThinPlateSpline tps = ThinPlateSpline::fit(pts, vals);
  const AccuracySamples samples = accuracy_samples(512, 512, all.constraints, 2, 1);
  const SampledError ex = sampled_error(cp.at(samples.points), samples, tps.eval_points(samples.points), convex_hull(pts));
  double miss = 0;
  for (const PlateConstraint& c : all.constraints) miss = std::max(miss, glm::length(cp.at(c.pos) - c.value));
  INFO("miss " << miss << " px; against the exact spline mean " << ex.mean_hull << ", max " << ex.max_hull << " ("
               << cp.unknowns() << " unknowns)");
  CHECK(miss <= 0.05);
  CHECK(ex.mean_hull <= 0.05);
  CHECK(ex.max_hull <= 0.25);
}

TEST_CASE("composite grid: a tear lets the two sides move apart on every level", "[cpu][solve]") {
  // The lip seam of the multigrid's tear tests (plate_fixtures.h) on a 4 px grid refined to 1 px:
  // the seam lies on the finest level, whose molecules and transfers it cuts like the coarser ones'.
  test::LipSeam lips = test::lip_seam();
  const PlateGrid g = choose_plate_grid(lips.w, lips.h, 33, 0.375, 300);
  CompositeOptions co;
  co.refine = 2;
  const CompositePlate torn = CompositePlate::solve(g, lips.constraints, {}, {lips.seam}, co);
  const CompositePlate whole = CompositePlate::solve(g, lips.constraints, {}, {}, co);
  CHECK(torn.at({64, 47}).y - torn.at({64, 49}).y > 7.5);
  CHECK(whole.at({64, 47}).y - whole.at({64, 49}).y < 3.0);
  for (const auto& c : lips.constraints) CHECK(glm::length(torn.at(c.pos) - c.value) < 0.05);

  // Constraints that ask for no opening (one affine map): the tear changes nothing, anywhere.
  for (auto& c : lips.constraints) c.value = glm::dvec2(1.5 + 0.02 * c.pos.x - 0.01 * c.pos.y, -0.5 + 0.015 * c.pos.y);
  const CompositePlate affine = CompositePlate::solve(g, lips.constraints, {}, {lips.seam}, co);
  double worst = 0;
  for (int y = 2; y < lips.h; y += 3)
    for (int x = 2; x < lips.w; x += 5) {
      const glm::dvec2 v = affine.at({x, y});
      worst = std::max(worst, glm::length(v - glm::dvec2(1.5 + 0.02 * x - 0.01 * y, -0.5 + 0.015 * y)));
    }
  CHECK(worst < 1e-3);
}

// The finest spacing asked for is reached by halving the outer plate's: at 7680×4320, 1 px asks
// for 0.52 px, a level of 7·10⁹ nodes, whose indices an int does not hold. It is refused, naming
// the finest spacing that canvas takes, before anything is built; that one is solved.
TEST_CASE("composite grid: a finest level too fine for the canvas is refused, naming the finest it takes", "[cpu][solve]") {
  const std::vector<PlateConstraint> pins = {{{0, 0}, {0, 0}}, {{7679, 0}, {0, 0}}, {{0, 4319}, {0, 0}}};
  const CompositeGrid fine = composite_grid(7680, 4320, 1.0);
  try {
    CompositePlate::solve(fine.grid, {}, pins, {}, fine.options);
    FAIL("not refused");
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    CHECK(what.find("too fine for this canvas") != std::string::npos);
    CHECK(what.find("1.03 px is the finest it takes") != std::string::npos);
  }
  const CompositeGrid ok = composite_grid(7680, 4320, 1.1);
  CHECK(ok.grid.step / double(1 << ok.options.refine) == Approx(1.034).epsilon(1e-3));
}

// CompositeOptions::density: a constraint refines only as deep as its nearest neighbour's
// distance asks. Points 40 px apart on a 4 px grid ask for 20 px nodes, none finer: the levels
// under 4 px get no nodes, and the field still meets them; a pair 2 px apart gets the finest.
TEST_CASE("composite grid: scattered points refine only as deep as their spacing asks", "[cpu][solve]") {
  const PlateGrid grid = choose_plate_grid(128, 128, 33, 0.375, 300);
  std::vector<PlateConstraint> sparse;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i)
      sparse.push_back({{24.0 + 40 * i, 24.0 + 40 * j}, {0.5 * i - 0.5, 0.3 * j * (i - 1)}});
  CompositeOptions co;
  co.refine = 2;  // 4, 2 and 1 px
  const CompositePlate coarse = CompositePlate::solve(grid, sparse, {}, {}, co);
  CHECK(coarse.active_nodes(1) == 0);
  CHECK(coarse.active_nodes(2) == 0);
  for (const PlateConstraint& c : sparse) CHECK(glm::length(coarse.at(c.pos) - c.value) < 0.01);
  co.density = 0;  // every point to the finest
  const CompositePlate all = CompositePlate::solve(grid, sparse, {}, {}, co);
  CHECK(all.active_nodes(2) > 0);
  // Two of them 2 px apart: those two refine to the finest.
  co.density = CompositeOptions{}.density;
  std::vector<PlateConstraint> pair = sparse;
  pair.push_back({sparse[4].pos + glm::dvec2(2, 0), sparse[4].value + glm::dvec2(0, 0.5)});
  const CompositePlate near = CompositePlate::solve(grid, pair, {}, {}, co);
  CHECK(near.active_nodes(2) > 0);
  CHECK(near.active_nodes(2) < all.active_nodes(2));
  for (const PlateConstraint& c : pair) CHECK(glm::length(near.at(c.pos) - c.value) < 0.05);
}
