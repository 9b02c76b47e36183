#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "gpu_context.h"
#include "plate_fixtures.h"
#include "solve/field_accuracy.h"
#include "solve/plate_direct.h"
#include "solve/thin_plate.h"
#include "solve/tps_exact.h"

using namespace rw;

namespace {

std::vector<float> exact_tps(const std::vector<PlateConstraint>& cs, int w, int h) {
  std::vector<glm::dvec2> p, v;
  for (const auto& c : cs) {
    p.push_back(c.pos);
    v.push_back(c.value);
  }
  std::vector<float> out;
  ThinPlateSpline::fit(p, v).eval_grid(w, h, 0, 0, 1, out);
  return out;
}

bool finite(const Field& f) {
  for (const glm::vec2& v : f.d)
    if (!std::isfinite(v.x) || !std::isfinite(v.y)) return false;
  return true;
}

}  // namespace

TEST_CASE("thin plate: default solve matches the exact spline at 512²", "[gpu][solve]") {
  ThinPlateSolver solver(test::gpu_context());
  for (const int n : {100, 300}) {
    INFO(n << " constraints");
    const auto cs = test::scattered_constraints(512, 512, n, 20.0, 41u + n);
    const Field f = solver.solve(512, 512, cs, {}, ThinPlateOptions{});
    const FieldAccuracy acc = field_accuracy(f, exact_tps(cs, 512, 512), 512, 512, cs);
    CHECK(acc.rms_central <= 0.05);
    CHECK(acc.max_hull <= 0.1);
    CHECK(acc.max_constraint <= 0.05);
  }
}

TEST_CASE("thin plate: constraints of a backward warp point from the output back to the input", "[cpu][solve]") {
  CurvePair p;
  p.name = "c";
  p.from = {{10, 10}, {20, 10}};
  p.to = {{12, 13}, {22, 14}};
  const auto cs = constraints_from_pairs({p});
  REQUIRE(cs.size() == 2);
  CHECK(cs[0].pos == glm::dvec2(12, 13));
  CHECK(cs[0].value == glm::dvec2(-2, -3));
  CHECK(cs[1].value == glm::dvec2(-2, -4));
}

TEST_CASE("thin plate: fewer than three non-collinear constraints give a finite, flat field", "[gpu][solve]") {
  ThinPlateSolver solver(test::gpu_context());
  ThinPlateOptions opt;
  const Field none = solver.solve(64, 48, {}, {}, opt);
  for (const glm::vec2& v : none.d) REQUIRE(v == glm::vec2(0));

  // One point: a translation everywhere.
  const Field one = solver.solve(64, 48, {{{20.3, 17.6}, {3.0, -2.0}}}, {}, opt);
  REQUIRE(finite(one));
  for (int y = 0; y < 48; y += 5)
    for (int x = 0; x < 64; x += 5) {
      const glm::vec2 v = one.sample(float(x), float(y));
      REQUIRE(v.x == Approx(3.0).margin(0.02));
      REQUIRE(v.y == Approx(-2.0).margin(0.02));
    }

  // Two points: met at both, varying along the line through them only.
  const Field two = solver.solve(64, 48, {{{20, 24}, {2, 0}}, {{44, 24}, {-2, 1}}}, {}, opt);
  REQUIRE(finite(two));
  CHECK(two.sample(20, 24).x == Approx(2).margin(0.05));
  CHECK(two.sample(44, 24).x == Approx(-2).margin(0.05));
  CHECK(two.sample(44, 24).y == Approx(1).margin(0.05));
  for (int x = 0; x < 64; x += 7) {
    const glm::vec2 a = two.sample(float(x), 4), b = two.sample(float(x), 44);
    CHECK(std::abs(a.x - b.x) < 0.05);
    CHECK(std::abs(a.y - b.y) < 0.05);
  }

  // Collinear points: finite, and met.
  std::vector<PlateConstraint> line;
  for (int k = 0; k < 5; ++k) line.push_back({{10.0 + 10 * k, 10.0 + 5 * k}, {1.0, 0.5 * k}});
  const Field col = solver.solve(64, 48, line, {}, opt);
  REQUIRE(finite(col));
  for (const auto& c : line) CHECK(glm::length(glm::dvec2(col.sample(float(c.pos.x), float(c.pos.y))) - c.value) < 0.05);
}

TEST_CASE("thin plate: a tear lets the two sides move apart (direct solve of the energy)", "[cpu][solve]") {
  // The field is solved on the canvas' own pixels. This holds the discrete energy itself to the
  // behaviour a tear must have; the GPU multigrid is held to this solve below.
  test::LipSeam lips = test::lip_seam();
  const int w = lips.w, h = lips.h;
  std::vector<PlateConstraint>& cs = lips.constraints;
  const Polyline& seam = lips.seam;
  const PlateGrid g = choose_plate_grid(w, h, w, 0.25, 300);
  const auto solve = [&](const std::vector<Polyline>& tears) {
    Field f(g.nx, g.ny, g.origin_x, g.origin_y, g.step);
    const std::vector<glm::dvec2> u = solve_plate_direct(build_plate_system(g, cs, tears, PlateOptions{}));
    for (size_t k = 0; k < u.size(); ++k) f.d[k] = glm::vec2(u[k]);
    return f;
  };
  const Field torn = solve({seam}), whole = solve({});
  // Across the seam the torn field jumps by what the constraints ask (8 px); the untorn plate
  // has to bend through it.
  CHECK(torn.sample(64, 47).y - torn.sample(64, 49).y > 7.5f);
  CHECK(whole.sample(64, 47).y - whole.sample(64, 49).y < 3.0f);
  for (const auto& c : cs) CHECK(glm::length(glm::dvec2(torn.sample(float(c.pos.x), float(c.pos.y))) - c.value) < 0.05);

  // Where the constraints ask for no opening (all move by one affine map) the tear changes
  // nothing: torn and whole plates give that map everywhere, across the seam too.
  for (auto& c : cs) c.value = glm::dvec2(1.5 + 0.02 * c.pos.x - 0.01 * c.pos.y, -0.5 + 0.015 * c.pos.y);
  const Field torn_affine = solve({seam});
  for (int y = 2; y < h; y += 3)
    for (int x = 2; x < w; x += 5) {
      const glm::vec2 v = torn_affine.sample(float(x), float(y));
      REQUIRE(v.x == Approx(1.5 + 0.02 * x - 0.01 * y).margin(1e-3));
      REQUIRE(v.y == Approx(-0.5 + 0.015 * y).margin(1e-3));
    }
}

TEST_CASE("thin plate: the GPU solve opens a tear as the direct solve does", "[gpu][solve]") {
  const test::LipSeam lips = test::lip_seam();
  const int w = lips.w, h = lips.h;
  const std::vector<PlateConstraint>& cs = lips.constraints;
  const Polyline& seam = lips.seam;
  ThinPlateSolver solver(test::gpu_context());
  ThinPlateOptions opt;
  opt.grid = w;
  const Field torn = solver.solve(w, h, cs, {seam}, opt);
  INFO(solver.last_stats().cycles << " steps");
  CHECK(solver.last_stats().converged);
  const PlateGrid g = solver.last_grid();
  const std::vector<glm::dvec2> exact = solve_plate_direct(build_plate_system(g, cs, {seam}, PlateOptions{}));
  double worst = 0;
  for (int j = g.j0(); j <= g.j1(); ++j)
    for (int i = g.i0(); i <= g.i1(); ++i) {
      const size_t k = size_t(j) * g.nx + i;
      worst = std::max(worst, glm::length(glm::dvec2(torn.d[k]) - exact[k]));
    }
  CHECK(worst < 0.1);
  CHECK(torn.sample(64, 47).y - torn.sample(64, 49).y > 7.5f);
}

TEST_CASE("thin plate: a warm start from the last frame converges to the same field", "[gpu][solve]") {
  ThinPlateSolver solver(test::gpu_context());
  const auto a = test::scattered_constraints(256, 200, 150, 15.0, 3);
  auto b = a;
  for (auto& c : b) c.pos += glm::dvec2(0.6, -0.4);
  ThinPlateOptions opt;
  const Field fa = solver.solve(256, 200, a, {}, opt);
  const Field cold = solver.solve(256, 200, b, {}, opt);
  const Field warm = solver.solve(256, 200, b, {}, opt, &fa);
  CHECK(solver.last_stats().cycles == opt.multigrid.warm_cycles);
  CHECK(solver.last_stats().work_units < 10.0);
  const auto tps = exact_tps(b, 256, 200);
  const FieldAccuracy acc_cold = field_accuracy(cold, tps, 256, 200, b);
  const FieldAccuracy acc_warm = field_accuracy(warm, tps, 256, 200, b);
  CHECK(acc_warm.max_hull <= 0.1);
  CHECK(acc_warm.max_constraint <= 0.05);
  CHECK(acc_warm.rms_central <= acc_cold.rms_central + 0.01);
}

// The host solve (the CPU reference multigrid on the device solve's grid and schedule) is the
// device's field, cold and warm-started, tears included; and, through it, the exact spline's.
TEST_CASE("thin plate: the host solve gives the device's field, cold and warm", "[gpu][solve]") {
  ThinPlateSolver solver(test::gpu_context());
  const auto a = test::scattered_constraints(256, 200, 150, 15.0, 3);
  auto b = a;
  for (auto& c : b) c.pos += glm::dvec2(0.6, -0.4);
  ThinPlateOptions opt;
  opt.margin = 0.2;
  const auto max_gap = [](const Field& x, const Field& y) {
    REQUIRE(x.nx == y.nx);
    REQUIRE(x.ny == y.ny);
    REQUIRE(x.origin_x == y.origin_x);
    float worst = 0;
    for (size_t i = 0; i < x.d.size(); ++i) worst = std::max(worst, glm::length(x.d[i] - y.d[i]));
    return worst;
  };
  const Field device_a = solver.solve(256, 200, a, {}, opt);
  const Field host_a = solve_on_host(256, 200, a, {}, opt);
  CHECK(max_gap(device_a, host_a) < 1e-3f);
  const Field device_b = solver.solve(256, 200, b, {}, opt, &device_a);
  const Field host_b = solve_on_host(256, 200, b, {}, opt, &host_a);
  CHECK(max_gap(device_b, host_b) < 1e-3f);
  const FieldAccuracy acc = field_accuracy(host_b, exact_tps(b, 256, 200), 256, 200, b);
  CHECK(acc.max_hull <= 0.1);

  // A tear: the torn solve's extra steps on both.
  const std::vector<Polyline> tear{{glm::dvec2(60, 100), glm::dvec2(190, 100)}};
  CHECK(max_gap(solver.solve(256, 200, a, tear, opt), solve_on_host(256, 200, a, tear, opt)) < 1e-3f);
  // No constraints: the identity, on the same grid.
  const Field none = solve_on_host(256, 200, {}, {}, opt);
  CHECK(none.nx == device_a.nx);
  CHECK(std::all_of(none.d.begin(), none.d.end(), [](const glm::vec2& v) { return v == glm::vec2(0); }));
}

namespace {
// Two drawings of a face on a 96 × 72 canvas: the mouth opened 3 px and moved, an eye closed a
// little; curves resampled at the default spacing.
Drawing small_face(double open) {
  Drawing d;
  d.width = 96;
  d.height = 72;
  d.curves.push_back({"mouth_upper", false, false, {{30, 48 - open}, {48, 46 - open}, {66, 48 - open}}});
  d.curves.push_back({"mouth_lower", false, false, {{30, 48}, {48, 51 + open}, {66, 48}}});
  d.curves.push_back({"eye", true, false, {{30, 22}, {38, 18 + open / 2}, {46, 22}, {38, 25}}});
  return d;
}

float max_node_gap(const Field& f, const std::vector<glm::dvec2>& u) {
  float worst = 0;
  for (size_t k = 0; k < u.size(); ++k) worst = std::max(worst, glm::length(f.d[k] - glm::vec2(u[k])));
  return worst;
}
}  // namespace

// --tolerance (DrawingSolve::tolerance): the solve cycles until one changes no canvas node by
// more, says so, and lands within a few tolerances of the direct solve of the same energy; the
// fixed schedule (0) takes its one step after full multigrid whatever the drawing.
TEST_CASE("thin plate: a tolerance cycles to the converged field, the default does not", "[gpu][solve]") {
  ThinPlateSolver solver(test::gpu_context());
  DrawingSolve settings;
  settings.pin_border = true;
  const Drawing from = small_face(0), to = small_face(3);
  const DrawingProblem fixed = drawing_problem(from, to, "a", "b", 96, 72, settings);
  CHECK(fixed.options.multigrid.max_cycles == 1);
  const Field f_fixed = solver.solve(96, 72, fixed.constraints, fixed.tears, fixed.options);
  CHECK(solver.last_stats().cycles == 1);

  settings.tolerance = 1e-4;
  const DrawingProblem tight = drawing_problem(from, to, "a", "b", 96, 72, settings);
  const Field f_tight = solver.solve(96, 72, tight.constraints, tight.tears, tight.options);
  const SolveStats s = solver.last_stats();
  CHECK(s.converged);
  CHECK(s.cycles > 1);
  CHECK(s.cycles < DrawingSolve::kToleranceCycles);
  REQUIRE(!s.corrections.empty());
  CHECK(s.corrections.back() <= 1e-4);
  SolveTally tally;
  tally.add(s, true);
  CHECK(tally.text(1e-4).find("converged to 0.0001 px") != std::string::npos);

  const PlateSystem sys = build_plate_system(solver.last_grid(), tight.constraints, tight.tears, tight.options.plate,
                                             CoarseSolve::factor);
  const std::vector<glm::dvec2> direct = solve_plate_direct(sys);
  CHECK(max_node_gap(f_tight, direct) < 2e-3f);
  // The fixed schedule is measurably off here: the converged field is not what it gives for free.
  CHECK(max_node_gap(f_fixed, direct) > 10 * max_node_gap(f_tight, direct));

  // A warm start held to the same tolerance ends there too.
  const Field warm = solver.solve(96, 72, tight.constraints, tight.tears, tight.options, &f_fixed);
  CHECK(solver.last_stats().converged);
  CHECK(max_node_gap(warm, direct) < 2e-3f);

  // A torn mouth: the tolerance replaces the torn plate's own.
  Drawing tf = from, tt = to;
  for (Drawing* d : {&tf, &tt}) d->curves[0].tear = true;
  const DrawingProblem torn = drawing_problem(tf, tt, "a", "b", 96, 72, settings);
  REQUIRE(!torn.tears.empty());
  solver.solve(96, 72, torn.constraints, torn.tears, torn.options);
  CHECK(solver.last_stats().converged);
  CHECK(solver.last_stats().corrections.back() <= 1e-4);
}

TEST_CASE("thin plate: --tolerance out of range is refused naming the flag", "[cpu][solve]") {
  for (const double t : {-1.0, std::nan(""), double(INFINITY)}) {
    DrawingSolve s;
    s.tolerance = t;
    CHECK_THROWS_WITH(s.check(), Catch::Contains("--tolerance"));
  }
}

// The samples a big canvas is compared at: the lattice first, then every pixel near a curve
// point (not the border's pins), each once.
TEST_CASE("field accuracy: samples of a lattice and around the constraints", "[cpu][solve]") {
  std::vector<PlateConstraint> cs{{{50.3, 40.6}, {1, 0}}, {{0, 10}, {0, 0}}};
  const AccuracySamples s = accuracy_samples(100, 80, cs, 8, 2);
  CHECK(s.lattice == size_t(13 * 10));
  // 5 × 5 pixels around (50, 41), less the lattice's own (48, 40): 24; none around the pin.
  CHECK(s.points.size() == s.lattice + 24);
  for (size_t k = s.lattice; k < s.points.size(); ++k) {
    CHECK(std::abs(s.points[k].x - 50) <= 2);
    CHECK(std::abs(s.points[k].y - 41) <= 2);
  }
  CHECK(accuracy_samples(100, 80, cs, 1, 2).points.size() == size_t(100 * 80));

  // Errors: a field of (1, 0) everywhere against a truth of (1, 0) but 0.5 px off at one sample.
  Field f(11, 9, 0, 0, 10);
  for (auto& v : f.d) v = glm::vec2(1, 0);
  std::vector<glm::dvec2> truth(s.points.size(), glm::dvec2(1, 0));
  truth[s.lattice + 3] = glm::dvec2(1, 0.5);
  const std::vector<glm::dvec2> hull{{0, 0}, {99, 0}, {99, 79}, {0, 79}};
  const SampledError e = sampled_error(f, s, truth, hull);
  CHECK(e.max_hull == Approx(0.5));
  CHECK(e.mean_hull == Approx(0.0));  // the mean is the lattice's
  CHECK(constraint_miss(f, cs) == Approx(1.0));
}

// DrawingSolve::leave_out (the fold guard's relaxation): the curve constraints whose point lies
// in one of its discs are left out and counted; the border's pins stay, even inside a disc.
TEST_CASE("thin plate: leave_out takes out the curve constraints in its discs, never the pins", "[cpu][solve][folds]") {
  DrawingSolve settings;
  settings.pin_border = true;
  const Drawing from = small_face(0), to = small_face(3);
  const DrawingProblem all = drawing_problem(from, to, "a", "b", 96, 72, settings);
  const std::vector<PlateConstraint> curves = all.curve_constraints();
  REQUIRE(curves.size() > 10);
  const glm::dvec2 centre = curves[curves.size() / 2].pos;
  settings.leave_out = {{centre, 4.0}, {glm::dvec2(0, 0), 10.0}};  // the second round the corner's pins
  size_t inside = 0;
  for (const PlateConstraint& c : curves) inside += glm::length(c.pos - centre) <= 4.0;
  REQUIRE(inside > 0);
  REQUIRE(inside < curves.size());
  const DrawingProblem some = drawing_problem(from, to, "a", "b", 96, 72, settings);
  CHECK(some.left_out == inside);
  CHECK(some.pins == all.pins);
  CHECK(some.constraints.size() == all.constraints.size() - inside);
  for (const PlateConstraint& c : some.curve_constraints()) CHECK(glm::length(c.pos - centre) > 4.0);
  CHECK(all.left_out == 0);
}
