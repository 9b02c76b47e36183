#include "solve/plate_schedule.h"

#include <stdexcept>

#include "solve/plate_ref.h"

namespace rw {

namespace {

PlateOp op(int kind, int level, int u_in = 0, int u_out = 0, int arg = 0, float a = 0, float b = 0) {
  return PlateOp{kind, level, u_in, u_out, arg, a, b, 0};
}

void plan_smooth(std::vector<PlateOp>& ops, int level, const ScheduleOptions& o) {
  int h = 0;
  for (const ChebyshevStep& s : chebyshev_steps(o.smooth, o.lambda_lo, 1.0)) {
    ops.push_back(op(PLATE_OP_SMOOTH, level, h, 1 - h, 0, s.a, s.b));
    h = 1 - h;
  }
}

void plan_level(std::vector<PlateOp>& ops, const PlateSystem& sys, int level, const ScheduleOptions& o) {
  const int last = int(sys.levels.size()) - 1;
  if (level == last) {
    ops.push_back(op(PLATE_OP_DIRECT, level));
    return;
  }
  plan_smooth(ops, level, o);
  ops.push_back(op(PLATE_OP_RESIDUAL, level));
  ops.push_back(op(PLATE_OP_RESTRICT, level));
  ops.push_back(op(PLATE_OP_ZERO, level + 1));
  // The direct solve needs no second visit.
  const int visits = (level + 1 == last || level + 1 > o.gamma_levels) ? 1 : o.gamma;
  for (int k = 0; k < visits; ++k) plan_level(ops, sys, level + 1, o);
  ops.push_back(op(PLATE_OP_PROLONG, level, 0, 0, 1));
  plan_smooth(ops, level, o);
}

}  // namespace

std::vector<PlateOp> plan_cycle(const PlateSystem& sys, const ScheduleOptions& o) {
  if (o.smooth < 2 || o.smooth % 2) throw std::invalid_argument("plan_cycle: smoothing degree must be even");
  std::vector<PlateOp> ops;
  plan_level(ops, sys, 0, o);
  return ops;
}

std::vector<PlateOp> plan_fmg(const PlateSystem& sys, const ScheduleOptions& o, bool finest_cycle) {
  if (o.smooth < 2 || o.smooth % 2) throw std::invalid_argument("plan_fmg: smoothing degree must be even");
  std::vector<PlateOp> ops;
  const int last = int(sys.levels.size()) - 1;
  for (int l = 0; l < last; ++l) ops.push_back(op(PLATE_OP_RESTRICT, l, 0, 0, 1));
  ops.push_back(op(PLATE_OP_DIRECT, last));
  for (int l = last - 1; l >= 0; --l) {
    ops.push_back(op(PLATE_OP_PROLONG, l, 0, 0, 0));
    if (l > 0 || finest_cycle) plan_level(ops, sys, l, o);
  }
  return ops;
}

std::vector<PlateOp> plan_warm(const PlateSystem& sys, const ScheduleOptions& o) {
  if (o.smooth < 2 || o.smooth % 2) throw std::invalid_argument("plan_warm: smoothing degree must be even");
  std::vector<PlateOp> ops;
  const int last = int(sys.levels.size()) - 1;
  if (last == 0) {
    ops.push_back(op(PLATE_OP_DIRECT, 0));
    return ops;
  }
  ops.push_back(op(PLATE_OP_RESIDUAL, 0));
  ops.push_back(op(PLATE_OP_RESTRICT, 0, 0, 0, 0));
  for (int l = 1; l < last; ++l) ops.push_back(op(PLATE_OP_RESTRICT, l, 0, 0, 1));
  ops.push_back(op(PLATE_OP_DIRECT, last));
  for (int l = last - 1; l >= 1; --l) {
    ops.push_back(op(PLATE_OP_PROLONG, l, 0, 0, 0));
    plan_level(ops, sys, l, o);
  }
  ops.push_back(op(PLATE_OP_PROLONG, 0, 0, 0, 1));
  // Measured without this smoothing: 7.6 instead of 9.6 work units and the same accuracy for
  // one frame, but then nothing would ever damp the finest level's rough error, which frame
  // after frame of an animation could only pile up.
  plan_smooth(ops, 0, o);
  return ops;
}

double schedule_work(const PlateSystem& sys, const std::vector<PlateOp>& ops) {
  const double n0 = double(sys.levels[0].nodes());
  double w = 0;
  for (const PlateOp& p : ops) {
    const double n = double(sys.levels[p.level].nodes());
    switch (p.kind) {
      case PLATE_OP_SMOOTH:
      case PLATE_OP_RESIDUAL:
      case PLATE_OP_APPLY: w += n / n0; break;
      case PLATE_OP_RESTRICT:
      case PLATE_OP_PROLONG: w += 0.5 * n / n0; break;
      case PLATE_OP_DIRECT: w += n * n / (13.0 * n0); break;  // a dense product, in stencil-sized units
      default: break;
    }
  }
  return w;
}

double krylov_step_work(const PlateSystem& sys, const std::vector<PlateOp>& cycle) {
  return schedule_work(sys, cycle) + 1.0 + 4 * kVectorWork + 2 * kCopyWork;
}

}  // namespace rw
