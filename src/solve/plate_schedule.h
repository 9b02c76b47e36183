#pragma once
// A multigrid solve written out as a list of operations (PLATE_OP_* in plate_params.h): the
// CPU reference runs it op by op, the GPU records it into one command buffer. Writing the
// schedule once keeps the two solvers doing exactly the same arithmetic.
//
// Cycles are W-cycles below the finest level: measured on the prototype (64² canvas, 100
// constraints, β = 10), V-cycles converged at only ~0.7 per cycle because the coarse levels,
// where the Galerkin springs are much stiffer than the rediscretised plate, are solved too
// roughly; W-cycles at ~0.3, and full multigrid with W-cycles got within 0.04 px of the
// discrete solution in ~16 work units.
#include <vector>

#include "plate_params.h"
#include "solve/plate_system.h"

namespace rw {

using PlateOp = gpu::glsl::PlateOp;

struct ScheduleOptions {
  int smooth = 2;               // Chebyshev degree before and after each coarse correction (even)
  double lambda_lo = 1.0 / 16;  // lower end of the smoothed part of D⁻¹A's spectrum (top is 1)
  int gamma = 2;                // coarse visits per cycle below the finest level (2: W-cycle)
  int gamma_levels = 99;        // ... on levels 1..gamma_levels; deeper levels are visited once
};

// Full multigrid from scratch: right-hand sides restricted to every level, a direct solve on
// the coarsest, then up level by level with one cycle each; without the finest level's cycle
// when `finest_cycle` is false (conjugate gradients take over there).
std::vector<PlateOp> plan_fmg(const PlateSystem& sys, const ScheduleOptions& o, bool finest_cycle = true);
// A warm start's correction: the residual of u restricted to the next coarser level, that
// level's correction found by full multigrid, added to u by prolongation, then one smoothing.
// It never touches the finest right-hand side, so conjugate-gradient steps may follow.
std::vector<PlateOp> plan_warm(const PlateSystem& sys, const ScheduleOptions& o);
// One cycle on the finest level, from whatever u holds.
std::vector<PlateOp> plan_cycle(const PlateSystem& sys, const ScheduleOptions& o);

// Work of a schedule in work units: one unit is one smoothing step on the finest grid; a
// residual or operator product costs the same, a transfer half (it touches about half as many
// taps per node), a dot product or vector update over the finest level a quarter, a copy of it
// a tenth.
double schedule_work(const PlateSystem& sys, const std::vector<PlateOp>& ops);
inline constexpr double kVectorWork = 0.25, kCopyWork = 0.1;
// One step of conjugate gradients preconditioned by `cycle`: the cycle, one operator
// product, two dot products, two vector updates and two copies.
double krylov_step_work(const PlateSystem& sys, const std::vector<PlateOp>& cycle);
// Starting conjugate gradients: the residual of the initial guess and two copies.
inline constexpr double kKrylovStartWork = 1.0 + 2 * kCopyWork;

}  // namespace rw
