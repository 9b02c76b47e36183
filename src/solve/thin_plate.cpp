#include "solve/thin_plate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "gpu/kernels/plate.h"
#include "io/user_error.h"
#include "solve/plate_ref.h"

namespace rw {

int default_solve_grid(int width, int height) { return std::min(std::max(width, height), 129); }

std::vector<PlateConstraint> constraints_from_pairs(const std::vector<CurvePair>& pairs) {
  std::vector<PlateConstraint> out;
  for (const CurvePair& p : pairs)
    for (size_t k = 0; k < p.to.size(); ++k) out.push_back({p.to[k], p.from[k] - p.to[k]});
  return out;
}

void DrawingSolve::check() const {
  if (grid < 0 || grid == 1) throw UserError("--grid must be at least 2 nodes (or 0 for the default)");
  if (!(beta > 0) || !std::isfinite(beta)) throw UserError("--beta must be a positive number");
  if (!(spacing > 0) || !std::isfinite(spacing)) throw UserError("--spacing must be a positive number");
  if (!(tolerance >= 0) || !std::isfinite(tolerance))
    throw UserError("--tolerance must be a number of px, at least 0 (0: the fixed schedule)");
  if (!(composite >= 0) || !std::isfinite(composite))
    throw UserError("--composite must be a number of px a node, above 0 (or 0: the device's multigrid)");
}

bool DrawingSolve::leaves_out(glm::dvec2 p) const {
  return std::any_of(leave_out.begin(), leave_out.end(), [&](const Disc& d) {
    const glm::dvec2 v = p - d.centre;
    return v.x * v.x + v.y * v.y <= d.radius * d.radius;
  });
}

DrawingProblem drawing_problem(const Drawing& from, const Drawing& to, const std::string& from_path,
                               const std::string& to_path, int width, int height, const DrawingSolve& settings) {
  const std::vector<CurvePair> pairs =
      pair_curves(from, to, from_path, to_path, settings.spacing, !settings.polylines);
  DrawingProblem p{constraints_from_pairs(pairs), tears_from_pairs(pairs), {}};
  if (!settings.leave_out.empty()) {
    const size_t before = p.constraints.size();
    p.constraints.erase(std::remove_if(p.constraints.begin(), p.constraints.end(),
                                       [&](const PlateConstraint& c) { return settings.leaves_out(c.pos); }),
                        p.constraints.end());
    p.left_out = before - p.constraints.size();
  }
  if (settings.pin_border) {
    const size_t curves = p.constraints.size();
    pin_border(p.constraints, width, height);
    p.pins = p.constraints.size() - curves;
  }
  p.options.grid = settings.grid;
  p.options.plate.beta = settings.beta;
  if (settings.tolerance > 0) {
    MultigridOptions& mg = p.options.multigrid;
    mg.min_cycles = 1;
    mg.max_cycles = DrawingSolve::kToleranceCycles;
    mg.tolerance = settings.tolerance;
    // The tolerance asked for replaces the torn plate's own (ThinPlateOptions).
    p.options.tear_steps = DrawingSolve::kToleranceCycles;
    p.options.tear_tolerance = settings.tolerance;
  }
  return p;
}

PlateGrid solve_grid(int width, int height, const ThinPlateOptions& options) {
  const int nodes = options.grid > 0 ? options.grid : default_solve_grid(width, height);
  return choose_plate_grid(width, height, nodes, options.margin, options.plate.coarsest_nodes);
}

namespace {

// The grid, the system and the multigrid settings of one solve, and its initial guess: `warm`
// where it lies on the same grid (then it replaces full multigrid), else empty.
struct PlateProblem {
  PlateGrid grid;
  PlateSystem sys;
  MultigridOptions mg;
  std::vector<glm::vec2> u;
};

PlateProblem plate_problem(const PlateGrid& grid, const std::vector<PlateConstraint>& constraints,
                           const std::vector<Polyline>& tears, const ThinPlateOptions& options, const Field* warm,
                           CoarseSolve coarse) {
  PlateProblem p{grid, build_plate_system(grid, constraints, tears, options.plate, coarse), options.multigrid, {}};
  if (warm && warm->nx == grid.nx && warm->ny == grid.ny && warm->step == grid.step && warm->origin_x == grid.origin_x &&
      warm->origin_y == grid.origin_y) {
    p.u = warm->d;
    p.mg.fmg = false;
    p.mg.min_cycles = p.mg.warm_cycles;
    // A tolerance asked for (DrawingSolve::tolerance) holds a warm start too.
    if (!(options.multigrid.tolerance > 0)) p.mg.max_cycles = p.mg.warm_cycles;
  }
  if (!tears.empty()) {
    p.mg.max_cycles = std::max(p.mg.max_cycles, options.tear_steps);
    p.mg.tolerance = std::max(p.mg.tolerance, options.tear_tolerance);
  }
  return p;
}

}  // namespace

Field solve_drawings(ThinPlateSolver& solver, const Drawing& from, const Drawing& to, const std::string& from_path,
                     const std::string& to_path, int width, int height, const DrawingSolve& settings,
                     const Field* warm, size_t* constraints) {
  const DrawingProblem p = drawing_problem(from, to, from_path, to_path, width, height, settings);
  if (constraints) *constraints = p.constraints.size();
  return solver.solve(width, height, p.constraints, p.tears, p.options, warm);
}

Field solve_on_host(int width, int height, const std::vector<PlateConstraint>& constraints,
                    const std::vector<Polyline>& tears, const ThinPlateOptions& options, const Field* warm) {
  const PlateGrid grid = solve_grid(width, height, options);
  Field field(grid.nx, grid.ny, grid.origin_x, grid.origin_y, grid.step);
  if (constraints.empty()) return field;
  PlateProblem p = plate_problem(grid, constraints, tears, options, warm, CoarseSolve::factor);
  solve_plate_ref(p.sys, p.u, p.mg);
  field.d = std::move(p.u);
  return field;
}

Field solve_drawings_on_host(const Drawing& from, const Drawing& to, const std::string& from_path,
                             const std::string& to_path, int width, int height, const DrawingSolve& settings,
                             const Field* warm) {
  const DrawingProblem p = drawing_problem(from, to, from_path, to_path, width, height, settings);
  return solve_on_host(width, height, p.constraints, p.tears, p.options, warm);
}

void SolveTally::add(const SolveStats& s, bool tolerance) {
  ++solves;
  cycles += s.cycles;
  most_cycles = std::max(most_cycles, s.cycles);
  work_units += s.work_units;
  if (tolerance && !s.converged) ++unconverged;
}

void SolveTally::add_composite(double finest_step, size_t unknowns) {
  ++composite;
  composite_step = finest_step;
  composite_unknowns = std::max(composite_unknowns, unknowns);
}

std::string SolveTally::text(double tolerance) const {
  char buf[256];
  if (composite > 0 && solves == 0) {
    std::snprintf(buf, sizeof buf, "%s on the composite grid to %.2f px a node, %zu unknowns%s, solved directly",
                  composite == 1 ? "one solve" : (std::to_string(composite) + " solves").c_str(), composite_step,
                  composite_unknowns, composite == 1 ? "" : " at most");
    return buf;
  }
  if (solves <= 1)
    std::snprintf(buf, sizeof buf, "%ld cycle%s, %.1f work units", cycles, cycles == 1 ? "" : "s", work_units);
  else
    std::snprintf(buf, sizeof buf, "%.1f cycles (at most %d), %.1f work units a solve", double(cycles) / solves,
                  most_cycles, work_units / solves);
  std::string t = buf;
  if (tolerance > 0) {
    if (unconverged == 0)
      std::snprintf(buf, sizeof buf, " (converged to %g px)", tolerance);
    else
      std::snprintf(buf, sizeof buf, " (%d of %d solves not converged to %g px within %d cycles)", unconverged, solves,
                    tolerance, DrawingSolve::kToleranceCycles);
    t += buf;
  } else {
    t += " (the fixed schedule)";
  }
  return t;
}

void pin_border(std::vector<PlateConstraint>& constraints, int width, int height, int per_side) {
  if (width < 1 || height < 1 || per_side < 2) return;
  const double x1 = width - 1.0, y1 = height - 1.0;
  for (int k = 0; k < per_side - 1; ++k) {
    const double t = double(k) / (per_side - 1);
    for (const glm::dvec2 p : {glm::dvec2(t * x1, 0), glm::dvec2(x1, t * y1), glm::dvec2(x1 - t * x1, y1), glm::dvec2(0, y1 - t * y1)})
      constraints.push_back({p, glm::dvec2(0)});
  }
}

std::vector<Polyline> tears_from_pairs(const std::vector<CurvePair>& pairs) {
  std::vector<Polyline> out;
  for (const CurvePair& p : pairs) {
    if (!p.tear || p.to.size() < 2) continue;
    Polyline t = p.to;
    if (p.closed) t.push_back(p.to.front());
    out.push_back(std::move(t));
  }
  return out;
}

ThinPlateSolver::ThinPlateSolver(const gpu::Context& ctx) : solver_(std::make_unique<gpu::PlateSolver>(ctx)) {}
ThinPlateSolver::~ThinPlateSolver() = default;

Field ThinPlateSolver::solve(int width, int height, const std::vector<PlateConstraint>& constraints,
                             const std::vector<Polyline>& tears, const ThinPlateOptions& options, const Field* warm) {
  grid_ = solve_grid(width, height, options);
  Field field(grid_.nx, grid_.ny, grid_.origin_x, grid_.origin_y, grid_.step);
  stats_ = SolveStats{};
  if (constraints.empty()) return field;  // nothing asks for motion: the identity
  PlateProblem p = plate_problem(grid_, constraints, tears, options, warm, CoarseSolve::inverse);
  stats_ = solver_->solve(p.sys, p.u, p.mg);
  field.d = std::move(p.u);
  return field;
}

}  // namespace rw
