#pragma once
// CPU references of the multigrid kernels (shaders/plate_*.comp) and the multigrid cycle built
// from them: the simplest loops over the same discretisation (plate_system.h), accumulated in
// double. The GPU kernels are held to these; these are held to the direct solve
// (plate_direct.h) and, through it, to the exact thin-plate spline.
#include <glm/vec2.hpp>

#include <vector>

#include "solve/plate_schedule.h"
#include "solve/plate_system.h"

namespace rw {

// A·u and the l1 row norms Σ_m |A_nm| (the l1-Jacobi diagonal: it bounds the spectrum of
// D⁻¹A by 1 whatever the spring stiffness, which is what lets one Chebyshev interval serve
// every level and every constraint set).
void plate_apply_ref(const PlateLevel& L, double membrane, const std::vector<glm::vec2>& u,
                     std::vector<glm::vec2>& Au, std::vector<float>& l1);

// r = f - A u
void plate_residual_ref(const PlateLevel& L, double membrane, const std::vector<glm::vec2>& f,
                        const std::vector<glm::vec2>& u, std::vector<glm::vec2>& r);

// One Chebyshev step: d ← a·d + b·D⁻¹(f − A u_in); u_out = u_in + d.
void plate_smooth_ref(const PlateLevel& L, double membrane, const std::vector<glm::vec2>& f, float a, float b,
                      const std::vector<glm::vec2>& u_in, std::vector<glm::vec2>& d, std::vector<glm::vec2>& u_out);

// f_c = Pᵀ r_f (cubic, cut at tears: TransferWeights in plate_system.h).
void plate_restrict_ref(const PlateLevel& fine, const std::vector<glm::vec2>& r, const PlateLevel& coarse,
                        std::vector<glm::vec2>& f_c);

// u_f = P e_c (add = false) or u_f += P e_c (add = true).
void plate_prolong_ref(const PlateLevel& coarse, const std::vector<glm::vec2>& e, const PlateLevel& fine,
                       std::vector<glm::vec2>& u_f, bool add);

// u = A⁻¹ f on the coarsest level: by its inverse, or by its Cholesky factor where the system
// holds that instead (CoarseSolve in plate_system.h).
void plate_coarse_solve_ref(const PlateSystem& sys, const std::vector<glm::vec2>& f, std::vector<glm::vec2>& u);

struct ChebyshevStep {
  float a, b;
};
// The steps of a Chebyshev smoother of the given degree for a spectrum in [lo, hi].
std::vector<ChebyshevStep> chebyshev_steps(int degree, double lo, double hi);

// The default is a fixed amount of work: full multigrid up to the finest level, then one step
// of conjugate gradients preconditioned by a W-cycle (~21 work units) from a cold start; the
// correction of plan_warm from a warm start (~10; within 0.05 px of the converged solve inside
// the hull when every point moved by up to 1 px). Measured with `rotowarp bench`, 300 constraints moving up
// to 20 px: within 0.045 px of the exact spline inside the hull at every output size and grid
// offered, where full multigrid and three plain W-cycles (53 work units, 81-node coarsest
// level) left 0.04–0.15 px. A fixed schedule gives every frame of an animation the same cost
// and the same result on every run.
struct MultigridOptions {
  ScheduleOptions schedule;
  bool fmg = true;         // start with full multigrid (cold starts); else u is a warm start
  int warm_cycles = 0;     // cycles (or CG steps) after a warm start's correction (plan_warm)
  // After the FMG pass, conjugate gradients preconditioned by one W-cycle per step rather
  // than plain cycles: the cycle alone converges at ~0.6 on the canvas, held back by a few
  // slow modes (the free margin's corners, the jump across a tear) that CG removes. Measured
  // on the CPU prototype, 128² canvas, 300 constraints: error 0.012 px after FMG and one CG
  // step (29 WU) against 0.052 after FMG and one plain cycle (28 WU).
  bool krylov = true;
  int min_cycles = 1;      // cycles (or CG steps) after the FMG pass, at least and at most
  int max_cycles = 1;
  double tolerance = 0.0;  // between the two: stop once a cycle changes no canvas node by more (px)
};

struct SolveStats {
  int cycles = 0;                   // cycles (or CG steps) after the FMG pass
  double work_units = 0;            // one = one smoothing step on the finest grid
  std::vector<double> corrections;  // max |change| of the FMG pass (if any) and of each cycle, px
  bool converged = false;
};

// Whether the last pass met the tolerance, and whether to stop before another cycle: the one
// stopping rule of every solver (CPU, GPU, plain cycles or conjugate gradients).
inline bool met_tolerance(const SolveStats& s, const MultigridOptions& o) {
  return !s.corrections.empty() && s.corrections.back() <= o.tolerance;
}
inline bool done_cycling(const SolveStats& s, const MultigridOptions& o) {
  return s.cycles >= o.max_cycles || (s.cycles >= o.min_cycles && met_tolerance(s, o));
}

// Runs one schedule operation on the CPU. State: per level, u (two halves), d, r and f.
struct PlateState {
  std::vector<std::vector<glm::vec2>> u[2], d, r, f;
  explicit PlateState(const PlateSystem& sys);
};
void run_op_ref(const PlateSystem& sys, PlateState& st, const PlateOp& op);

// Multigrid on the CPU with exactly the schedule of the GPU solver (gpu/kernels/plate.h).
// u holds the initial guess (ignored with fmg) and receives the solution on the finest level.
SolveStats solve_plate_ref(const PlateSystem& sys, std::vector<glm::vec2>& u, const MultigridOptions& opt);

}  // namespace rw
