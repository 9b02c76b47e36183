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

class Context;

struct PlateGpuOptions {
  // Levels with at most this many nodes run inside one workgroup: below ~4k nodes a dispatch
  // on lavapipe (30–90 µs) costs more than the level's work.
  int coarse_nodes = 4096;
};

class PlateSolver {
 public:
  explicit PlateSolver(const Context& ctx, const PlateGpuOptions& options = {});
  ~PlateSolver();

  // u: the warm start when opt.fmg is false; receives the finest level's solution.
  SolveStats solve(const PlateSystem& sys, std::vector<glm::vec2>& u, const MultigridOptions& opt);

  // Dispatches recorded for one cycle in the last solve (the cost lavapipe pays per dispatch).
  int dispatches_per_cycle() const { return dispatches_per_cycle_; }

 private:
  const Context& ctx_;
  PlateGpuOptions options_;
  Pipeline level_, coarse_, maxdiff_;
  int dispatches_per_cycle_ = 0;
};

}  // namespace rw::gpu
