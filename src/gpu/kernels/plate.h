#pragma once
// Multigrid for the thin-plate energy on the device (shaders/plate_*.comp): the schedule of
// solve/plate_schedule.h recorded into command buffers, fine levels one dispatch per
// operation, coarse levels in one single-workgroup dispatch per run of operations. Held to
// solve_plate_ref, which runs the same schedule on the CPU.
#include <glm/vec2.hpp>

#include <memory>
#include <vector>

#include "gpu/buffer.h"
#include "gpu/pipeline.h"
#include "solve/plate_ref.h"
#include "solve/plate_system.h"

namespace rw::gpu {

class Commands;
class Context;

struct PlateGpuOptions {
  // Levels with at most this many nodes run inside one workgroup (plate_coarse.comp), which
  // saves the dispatches of the many small steps of a W-cycle. -1: 4096 on GPUs, none on CPU
  // devices: lavapipe runs a workgroup's invocations as coroutines switched at every barrier,
  // which measured 1.9× slower at 225² than dispatching each level, and its loop limiter
  // (65535 iterations per loop and invocation) silently cuts such long kernels short.
  int coarse_nodes = -1;
};

class PlateSolver {
 public:
  explicit PlateSolver(const Context& ctx, const PlateGpuOptions& options = {});
  ~PlateSolver();

  // u: the warm start when opt.fmg is false; receives the finest level's solution.
  SolveStats solve(const PlateSystem& sys, std::vector<glm::vec2>& u, const MultigridOptions& opt);

  // Dispatches recorded for one cycle in the last solve (the cost lavapipe pays per dispatch).
  int dispatches_per_cycle() const { return dispatches_per_cycle_; }

  // Milliseconds per dispatch of `count` back-to-back operations of one kind on one level of
  // the last system solved (for the benchmark: what each kernel costs on this device).
  double time_operation(int kind, int level, int count);

 private:
  const Context& ctx_;
  PlateGpuOptions options_;
  // plate_level specialised for each PLATE_OP_* kind; their descriptor set layouts are
  // identical, so a set allocated from the first binds with any of them.
  std::vector<Pipeline> level_;
  std::unique_ptr<Pipeline> coarse_;  // made on first use: it is the largest shader to compile
  Pipeline maxdiff_, vector_;
  const Pipeline& level(int kind) const { return level_[size_t(kind)]; }
  // Records one operation of the last system uploaded as a dispatch of plate_level.
  void record_op(Commands& cmd, const PlateOp& op) const;
  int dispatches_per_cycle_ = 0;
  struct DeviceSystem;
  std::unique_ptr<DeviceSystem> dev_;
};

}  // namespace rw::gpu
