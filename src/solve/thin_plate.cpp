#include "solve/thin_plate.h"

#include <cmath>

#include "io/user_error.h"

#include <algorithm>
#include <cmath>

#include "gpu/kernels/plate.h"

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
}

Field solve_drawings(ThinPlateSolver& solver, const Drawing& from, const Drawing& to, const std::string& from_path,
                     const std::string& to_path, int width, int height, const DrawingSolve& settings,
                     const Field* warm, size_t* constraints) {
  const std::vector<CurvePair> pairs = pair_curves(from, to, from_path, to_path, settings.spacing);
  std::vector<PlateConstraint> c = constraints_from_pairs(pairs);
  if (settings.pin_border) pin_border(c, width, height);
  if (constraints) *constraints = c.size();
  ThinPlateOptions opt;
  opt.grid = settings.grid;
  opt.plate.beta = settings.beta;
  return solver.solve(width, height, c, tears_from_pairs(pairs), opt, warm);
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
  const int nodes = options.grid > 0 ? options.grid : default_solve_grid(width, height);
  grid_ = choose_plate_grid(width, height, nodes, options.margin, options.plate.coarsest_nodes);
  Field field(grid_.nx, grid_.ny, grid_.origin_x, grid_.origin_y, grid_.step);
  stats_ = SolveStats{};
  if (constraints.empty()) return field;  // nothing asks for motion: the identity

  const PlateSystem sys = build_plate_system(grid_, constraints, tears, options.plate);
  MultigridOptions mg = options.multigrid;
  std::vector<glm::vec2> u;
  if (warm && warm->nx == field.nx && warm->ny == field.ny && warm->step == field.step &&
      warm->origin_x == field.origin_x && warm->origin_y == field.origin_y) {
    u = warm->d;
    mg.fmg = false;
    mg.min_cycles = mg.max_cycles = mg.warm_cycles;
  }
  if (!tears.empty()) {
    mg.max_cycles = std::max(mg.max_cycles, options.tear_steps);
    mg.tolerance = std::max(mg.tolerance, options.tear_tolerance);
  }
  stats_ = solver_->solve(sys, u, mg);
  field.d = std::move(u);
  return field;
}

}  // namespace rw
