// The solve on real drawings (issue 18), beside `rotowarp bench`'s scattered points: the bundled
// astronaut's drawing under an expression, under the demo's peak frame, and with the lips torn,
// at several canvas sizes (the drawings scaled, bench_drawings.h), the border pinned and the
// curves resampled at the default spacing, as `animate` solves a frame. Each row is held to
// the exact thin-plate spline of its constraints (without tears) and to the converged solve of
// the same energy, at every pixel of a 512² canvas and, beyond, at a lattice and every pixel
// near a constraint (field_accuracy.h).
#include <algorithm>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "app/bench_drawings.h"
#include "app/bench_timing.h"
#include "app/commands.h"
#include "io/user_error.h"
#include "gpu/context.h"
#include "solve/field_accuracy.h"
#include "solve/plate_composite.h"
#include "solve/thin_plate.h"
#include "solve/tps_exact.h"

namespace rw::app {

namespace {

struct CanvasSize {
  int width, height;
};

std::vector<CanvasSize> parse_canvases(const std::vector<std::string>& items) {
  std::vector<CanvasSize> out;
  for (const std::string& item : items) {
    const size_t x = item.find('x');
    const int w = std::stoi(item.substr(0, x));
    const int h = x == std::string::npos ? w : std::stoi(item.substr(x + 1));
    if (w < 16 || h < 16) throw UserError("--drawing-sizes: each size must be at least 16 px: " + item);
    out.push_back({w, h});
  }
  return out;
}

std::string canvas_text(CanvasSize c) {
  return c.width == c.height ? std::to_string(c.width) : std::to_string(c.width) + "x" + std::to_string(c.height);
}

// A lattice fine enough for the mean, and every pixel within 1 px of a constraint for the max.
AccuracySamples samples_for(CanvasSize c, const std::vector<PlateConstraint>& cs) {
  const int stride = std::max(1, std::max(c.width, c.height) / 512);
  return accuracy_samples(c.width, c.height, cs, stride, 1);
}

std::vector<glm::dvec2> field_at(const Field& f, const AccuracySamples& s) {
  std::vector<glm::dvec2> out;
  out.reserve(s.points.size());
  for (const glm::dvec2 p : s.points) out.push_back(glm::dvec2(f.sample(float(p.x), float(p.y))));
  return out;
}

struct SolveRow {
  Field field;
  SolveStats stats;
  PlateGrid grid;
  double ms = 0;
};

SolveRow timed_solve(ThinPlateSolver& solver, CanvasSize c, const DrawingProblem& p, const ThinPlateOptions& o,
                     int repeat) {
  SolveRow r;
  r.ms = median_ms(repeat, [&] { r.field = solver.solve(c.width, c.height, p.constraints, p.tears, o); });
  r.stats = solver.last_stats();
  r.grid = solver.last_grid();
  return r;
}

ThinPlateOptions converged_options(ThinPlateOptions o) {
  o.multigrid.min_cycles = 1;
  o.multigrid.max_cycles = 200;
  o.multigrid.tolerance = 1e-4;
  o.tear_steps = 200;
  o.tear_tolerance = 1e-4;
  return o;
}

// The composite grid's direct solve of the same drawing (composite_grid's levels), refined
// round the curves (not the pins) until a node is at most bench.fine px.
CompositePlate composite_row(const DrawingCase& dc, CanvasSize c, const DrawingProblem& p,
                             const AccuracySamples& samples, const std::vector<glm::dvec2>& exact,
                             const std::vector<glm::dvec2>& hull, const DrawingBench& bench) {
  const std::vector<PlateConstraint> curves = p.curve_constraints(), pins = p.pin_constraints();
  CompositeGrid g = composite_grid(c.width, c.height, bench.fine, bench.band, bench.composite_beta);
  g.options.density = bench.density;
  const auto t0 = BenchClock::now();
  const CompositePlate cp = CompositePlate::solve(g.grid, curves, pins, p.tears, g.options);
  const double ms = ms_since(t0);
  double miss = 0;
  for (const PlateConstraint& k : p.constraints) miss = std::max(miss, glm::length(cp.at(k.pos) - k.value));
  char ex_mean[16] = "-", ex_max[16] = "-";
  if (!exact.empty()) {
    const SampledError ex = sampled_error(cp.at(samples.points), samples, exact, hull);
    std::snprintf(ex_mean, sizeof ex_mean, "%.3f", ex.mean_hull);
    std::snprintf(ex_max, sizeof ex_max, "%.3f", ex.max_hull);
  }
  std::printf("%-22s %-9s %6zu %-9s %-5.2f | %-9s %8.1f %6s %6s | %7.3f %7s %7s %7s\n", dc.name.c_str(),
              canvas_text(c).c_str(), p.constraints.size(), "composite", cp.step(cp.levels() - 1), "direct", ms, "-", "-",
              miss, ex_mean, ex_max, "-");
  if (!p.tears.empty()) {
    // Away from the seam the torn field is the untorn one: the largest difference at the
    // samples by distance from the nearest tear.
    const CompositePlate whole = CompositePlate::solve(g.grid, curves, pins, {}, g.options);
    const std::vector<glm::dvec2> a = cp.at(samples.points), b = whole.at(samples.points);
    const double scale = canvas_scale(dc.from, c.width, c.height);
    const double bands[3] = {16 * scale, 64 * scale, 1e30};
    double worst[3] = {0, 0, 0};
    for (size_t k = 0; k < samples.points.size(); ++k) {
      double d = 1e30;
      for (const Polyline& t : p.tears)
        for (size_t s = 0; s + 1 < t.size(); ++s) {
          const glm::dvec2 e = t[s + 1] - t[s], q = samples.points[k] - t[s];
          const double u = std::clamp(glm::dot(q, e) / std::max(1e-12, glm::dot(e, e)), 0.0, 1.0);
          d = std::min(d, glm::length(q - u * e));
        }
      for (int band = 0; band < 3; ++band)
        if (d >= (band ? bands[band - 1] : 0) && d < bands[band]) worst[band] = std::max(worst[band], glm::length(a[k] - b[k]));
    }
    std::printf("%-22s %-9s composite, torn against untorn: max %.3f px within %g px of a tear, %.3f to %g px, %.3f beyond\n",
                "", canvas_text(c).c_str(), worst[0], bands[0], worst[1], bands[1], worst[2]);
  }
  std::string nodes;
  for (int l = 0; l < cp.levels(); ++l)
    nodes += (l ? ", " : "") + std::to_string(cp.active_nodes(l)) + " at " + std::to_string(cp.step(l)).substr(0, 4) + " px";
  std::printf("%-22s %-9s composite: band %g px, beta %g, %zu unknowns (nodes: %s)\n", "", canvas_text(c).c_str(),
              g.options.band, g.options.beta, cp.unknowns(), nodes.c_str());
  return cp;
}

}  // namespace

void bench_drawings(const gpu::Context& ctx, const DrawingBench& bench) {
  const std::vector<CanvasSize> canvases = parse_canvases(bench.sizes);
  const int repeat = bench.repeat;
  ThinPlateSolver solver(ctx);
  std::printf("\nthin-plate solve of real drawings: the astronaut's drawing (assets/) warped onto another, the border\n"
              "pinned, curves (%s) resampled every %g px; against the exact spline (ex) and the converged solve of the same\n"
              "energy (cv, tolerance 1e-4 px); mean over a lattice inside the hull, max there and within 1 px of\n"
              "every constraint; cons: the largest miss at a constraint. Medians of %d runs.\n",
              bench.polylines ? "polylines" : "read smooth", bench.spacing > 0 ? bench.spacing : DrawingSolve{}.spacing, repeat);
  std::printf("%-22s %-9s %6s %-9s %-5s | %-9s %8s %6s %6s | %7s %7s %7s %7s\n", "drawing", "canvas", "cons", "grid",
              "step", "solve", "ms", "WU", "cycles", "cons", "ex mean", "ex max", "cv max");
  for (const DrawingCase& dc : real_drawing_cases(ROTOWARP_ASSETS_DIR)) {
    // The first canvas is the one the others are held to, scaled.
    std::optional<Field> first;
    std::optional<CompositePlate> first_composite;
    double first_scale = 0;
    CanvasSize first_canvas{0, 0};
    for (const CanvasSize c : canvases) {
      const Drawing from = drawing_on_canvas(dc.from, c.width, c.height);
      const Drawing to = drawing_on_canvas(dc.to, c.width, c.height);
      DrawingSolve settings;
      settings.pin_border = true;
      settings.grid = bench.grid;
      settings.polylines = bench.polylines;
      if (bench.beta > 0) settings.beta = bench.beta;
      if (bench.spacing > 0) settings.spacing = bench.spacing;
      const DrawingProblem p = drawing_problem(from, to, "from", "to", c.width, c.height, settings);
      const AccuracySamples samples = samples_for(c, p.constraints);
      std::vector<glm::dvec2> pts;
      for (const auto& k : p.constraints) pts.push_back(k.pos);
      const std::vector<glm::dvec2> hull = convex_hull(pts);

      std::vector<glm::dvec2> exact;
      double exact_ms = 0;
      if (!dc.tears) {
        std::vector<glm::dvec2> unique, vals;
        unique_positions(p.constraints, unique, vals);
        const auto t0 = BenchClock::now();
        const ThinPlateSpline tps = ThinPlateSpline::fit(unique, vals);
        exact = tps.eval_points(samples.points);
        exact_ms = ms_since(t0);
      }
      const SolveRow converged = timed_solve(solver, c, p, converged_options(p.options), 1);
      const std::vector<glm::dvec2> conv_at = field_at(converged.field, samples);
      const SolveRow def = timed_solve(solver, c, p, p.options, repeat);

      const auto row = [&](const char* what, const SolveRow& r) {
        const SampledError ex = exact.empty() ? SampledError{} : sampled_error(r.field, samples, exact, hull);
        const SampledError cv = sampled_error(r.field, samples, conv_at, hull);
        char grid[24];
        std::snprintf(grid, sizeof grid, "%dx%d", r.grid.nx, r.grid.ny);
        char ex_mean[16] = "-", ex_max[16] = "-";
        if (!exact.empty()) {
          std::snprintf(ex_mean, sizeof ex_mean, "%.3f", ex.mean_hull);
          std::snprintf(ex_max, sizeof ex_max, "%.3f", ex.max_hull);
        }
        std::printf("%-22s %-9s %6zu %-9s %-5.2f | %-9s %8.1f %6.1f %6d | %7.3f %7s %7s %7.3f\n", dc.name.c_str(),
                    canvas_text(c).c_str(), p.constraints.size(), grid, r.grid.step, what, r.ms, r.stats.work_units,
                    r.stats.cycles, constraint_miss(r.field, p.constraints), ex_mean, ex_max, cv.max_hull);
      };
      row("default", def);
      row("converged", converged);
      if (!exact.empty()) std::printf("%-22s %-9s exact spline: fit and %zu samples in %.0f ms\n", "", canvas_text(c).c_str(),
                                      samples.points.size(), exact_ms);
      std::optional<CompositePlate> composite;
      if (bench.fine > 0) composite = composite_row(dc, c, p, samples, exact, hull, bench);

      // The same picture at two sizes: this field, scaled back, against the first canvas' inside
      // the hull of the curves there (the default solve, and the composite grid's).
      const double s = canvas_scale(dc.from, c.width, c.height);
      if (!first) {
        first = def.field;
        first_composite = std::move(composite);
        first_scale = s;
        first_canvas = c;
      } else {
        const Drawing small = drawing_on_canvas(dc.to, first_canvas.width, first_canvas.height);
        std::vector<glm::dvec2> small_pts;
        for (const Curve& cv : small.curves) small_pts.insert(small_pts.end(), cv.points.begin(), cv.points.end());
        const std::vector<glm::dvec2> small_hull = convex_hull(small_pts);
        const double k = s / first_scale;
        const glm::dvec2 shift = glm::dvec2(c.width - s * dc.from.width, c.height - s * dc.from.height) / 2.0 -
                                 k * glm::dvec2(first_canvas.width - first_scale * dc.from.width,
                                                first_canvas.height - first_scale * dc.from.height) / 2.0;
        const auto gap = [&](auto&& small_at, auto&& big_at) {
          double worst = 0;
          for (int y = 0; y < first_canvas.height; ++y)
            for (int x = 0; x < first_canvas.width; ++x) {
              if (!inside_convex(small_hull, {x, y})) continue;
              const glm::dvec2 a = big_at(shift + k * glm::dvec2(x, y)) / k;
              worst = std::max(worst, glm::length(a - small_at(glm::dvec2(x, y))));
            }
          return worst;
        };
        const auto sampler = [](const Field& f) {
          return [&f](glm::dvec2 q) { return glm::dvec2(f.sample(float(q.x), float(q.y))); };
        };
        std::printf("%-22s %-9s default against %s scaled, inside the curves' hull: max %.3f px of the %s field\n", "",
                    canvas_text(c).c_str(), canvas_text(first_canvas).c_str(), gap(sampler(*first), sampler(def.field)),
                    canvas_text(first_canvas).c_str());
        if (composite && first_composite) {
          const auto at = [](const CompositePlate& cp) { return [&cp](glm::dvec2 q) { return cp.at(q); }; };
          std::printf("%-22s %-9s composite against %s scaled, inside the curves' hull: max %.3f px of the %s field\n",
                      "", canvas_text(c).c_str(), canvas_text(first_canvas).c_str(),
                      gap(at(*first_composite), at(*composite)), canvas_text(first_canvas).c_str());
        }
      }
    }
  }
}

}  // namespace rw::app
