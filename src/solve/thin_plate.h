#pragma once
// The solve stage (DESIGN.md, 4): from paired curves to the backward displacement field of the
// output image, Δ(b_i) = a_i − b_i at every point b_i of the output drawing, by multigrid on
// the device. The field lives on a grid that covers the canvas plus a margin: a plate with
// free borders on the canvas alone bends toward its borders and parts from the plane's
// thin-plate spline by up to 0.2 px inside the constraints' hull (measured, 512² canvas);
// a margin of a quarter of the canvas on each side, solved and discarded, brings that to
// ~0.06 px for 2.25× the nodes.
#include <memory>
#include <string>
#include <vector>

#include "drawing/resample.h"
#include "solve/field.h"
#include "solve/plate_ref.h"
#include "solve/plate_system.h"

namespace rw {
namespace gpu {
class Context;
class PlateSolver;
}  // namespace gpu

struct ThinPlateOptions {
  int grid = 0;           // at most this many nodes along the canvas' long side; 0: default_solve_grid
  double margin = 0.375;  // of the canvas, on every side (see the header comment)
  PlateOptions plate;
  MultigridOptions multigrid;
  // A torn plate converges slower (the cut-aware transfers open a 68 px seam to 98 % of its
  // 8.24 px in one step, but the rest took 11 steps to settle within 0.01 px): it is solved
  // until a step changes no canvas node by more than tear_tolerance px, or tear_steps steps.
  int tear_steps = 40;
  double tear_tolerance = 0.01;
};

// The default solve grid: the canvas' own pixels up to 129 a side, capped there beyond
// (see README: what a coarser grid costs in accuracy).
int default_solve_grid(int width, int height);

// Constraints of a backward warp: at each point of the output drawing (`to`) the displacement
// back to the same point of the input drawing (`from`).
std::vector<PlateConstraint> constraints_from_pairs(const std::vector<CurvePair>& pairs);
// Constraints that hold the canvas' border still (Δ = 0), `per_side` points along each of its
// four sides, corners included once: without them the plate carries the affine part of the
// curves' motion out to the whole image (a turn of the head turns the background and the body),
// and the warp reads past the image's edge where it moves inward.
void pin_border(std::vector<PlateConstraint>& constraints, int width, int height, int per_side = 65);
// Tear curves of the output drawing, as polylines (a closed tear comes back to its start).
std::vector<Polyline> tears_from_pairs(const std::vector<CurvePair>& pairs);

// How `warp` and `animate` solve one image's field from two drawings of it, as their flags set it.
struct DrawingSolve {
  int grid = 0;             // solve grid cap (nodes along the long side); 0: default_solve_grid
  double beta = 10.0;       // spring stiffness (plate_system.h)
  double spacing = 2.0;     // px between resampled curve points
  bool pin_border = false;  // hold the canvas' border still (pin_border above)
  // Curves read as smooth curves through their points (drawing/smooth_curve.h), or as the
  // polylines through them. The displacement along a polyline paired by arc length has a kink
  // at every vertex, and the exact spline through such data does not settle as the resampling
  // gets denser (issue 18: 1.3–3.6 px between 2 px and 1 px on the bundled drawings), so no
  // solve, however fine, can be held to it; read smooth, the same drawings settle to 0.004–0.3 px.
  bool polylines = false;
  // 0: the fixed schedule (MultigridOptions' default: the same work every frame). Above 0: cycles
  // until one changes no canvas node by more than this many px, at most kToleranceCycles; the
  // solve's stats say how many it took and whether it got there.
  double tolerance = 0;
  static constexpr int kToleranceCycles = 200;
  // Above 0: solved on the composite grid refined round the curves to at most this many px a
  // node, directly on the host (solve/composite_solve.h), instead of the device's multigrid;
  // grid, beta and tolerance do not apply to it.
  double composite = 0;

  // Curve constraints whose point on the output drawing lies in one of these discs (px) are left
  // out of the solve: the fold guard's relaxation round a fold (animate/frame_renderer.h), where
  // tracked curves ask for one. Not a flag; the border's pins are never left out.
  struct Disc {
    glm::dvec2 centre;
    double radius;
  };
  std::vector<Disc> leave_out;
  bool leaves_out(glm::dvec2 p) const;  // p lies in one of them

  // UserError for a value out of range, naming its flag (--grid, --beta, --spacing, --tolerance,
  // --composite).
  void check() const;
};

// What solve_drawings and solve_drawings_on_host hand their solver: the constraints, the tears
// and the options of two drawings' solve (the curves paired by name and resampled, pair_curves,
// whose errors name the paths; the border pinned if asked).
struct DrawingProblem {
  std::vector<PlateConstraint> constraints;
  std::vector<Polyline> tears;
  ThinPlateOptions options;
  size_t pins = 0;  // the last `pins` constraints hold the border (pin_border); the others are the curves'
  size_t left_out = 0;  // curve constraints settings.leave_out took out

  std::vector<PlateConstraint> curve_constraints() const {
    return {constraints.begin(), constraints.end() - long(pins)};
  }
  std::vector<PlateConstraint> pin_constraints() const { return {constraints.end() - long(pins), constraints.end()}; }
};
DrawingProblem drawing_problem(const Drawing& from, const Drawing& to, const std::string& from_path,
                               const std::string& to_path, int width, int height, const DrawingSolve& settings);

// The grid a width × height canvas is solved on under `options` (its grid cap, margin and
// coarsest level), by ThinPlateSolver::solve and solve_on_host alike.
PlateGrid solve_grid(int width, int height, const ThinPlateOptions& options);

// What the solves of a run took, for the commands' summaries: their cycles after full multigrid
// and work units (SolveStats), and, under a tolerance, how many stopped short of it.
struct SolveTally {
  int solves = 0, unconverged = 0, most_cycles = 0;
  long cycles = 0;
  double work_units = 0;
  int composite = 0;            // solves on the composite grid (DrawingSolve::composite), not counted above
  double composite_step = 0;    // ... its finest level's spacing, px
  size_t composite_unknowns = 0;  // ... the most unknowns of one
  void add(const SolveStats& s, bool tolerance);
  void add_composite(double finest_step, size_t unknowns);
  // "N cycles, W work units (converged to T px)", or per solve for several; "did not converge
  // within ..." where some stopped at kToleranceCycles.
  std::string text(double tolerance) const;
};

class ThinPlateSolver;

// The backward field over a width × height canvas that carries the curves of `from` onto those
// of `to`: the curves paired by name and resampled (pair_curves, whose errors name the paths),
// their constraints and tears, the border pinned if asked. `constraints`, if given, gets their
// count; `warm` as ThinPlateSolver::solve takes it.
Field solve_drawings(ThinPlateSolver& solver, const Drawing& from, const Drawing& to, const std::string& from_path,
                     const std::string& to_path, int width, int height, const DrawingSolve& settings,
                     const Field* warm = nullptr, size_t* constraints = nullptr);

// The same fields solved on the host by the CPU reference multigrid (solve_plate_ref, held to the
// device's kernels), the coarsest level by its Cholesky factor (CoarseSolve::factor, where the
// device takes the inverse): for a thread of its own while the device is busy, as when the
// preview solves its next frame on a CPU device while the last one is presented. Neither touches
// a ThinPlateSolver or the device.
Field solve_on_host(int width, int height, const std::vector<PlateConstraint>& constraints,
                    const std::vector<Polyline>& tears, const ThinPlateOptions& options, const Field* warm = nullptr);
Field solve_drawings_on_host(const Drawing& from, const Drawing& to, const std::string& from_path,
                             const std::string& to_path, int width, int height, const DrawingSolve& settings,
                             const Field* warm = nullptr);

class ThinPlateSolver {
 public:
  explicit ThinPlateSolver(const gpu::Context& ctx);
  ~ThinPlateSolver();

  // The field over a width × height canvas. `warm`, if given and on the same grid, is the
  // initial guess (the previous frame of an animation) and replaces full multigrid.
  Field solve(int width, int height, const std::vector<PlateConstraint>& constraints,
              const std::vector<Polyline>& tears, const ThinPlateOptions& options, const Field* warm = nullptr);

  const SolveStats& last_stats() const { return stats_; }
  // The device solver, for the benchmark's per-kernel timings of the last solve.
  gpu::PlateSolver& device_solver() { return *solver_; }
  const PlateGrid& last_grid() const { return grid_; }

 private:
  std::unique_ptr<gpu::PlateSolver> solver_;
  SolveStats stats_;
  PlateGrid grid_;
};

}  // namespace rw
