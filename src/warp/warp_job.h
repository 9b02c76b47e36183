#pragma once
// `rotowarp warp` as a library call: an image and two drawings of it in, the image warped so
// that the curves of the first drawing move onto those of the second, out. Every input is
// checked before any work, and outputs are written atomically, so a failure leaves no file.
#include <string>

#include "solve/composite_solve.h"
#include "solve/plate_ref.h"
#include "solve/plate_system.h"
#include "solve/thin_plate.h"

namespace rw {
namespace gpu {
class Context;
}

struct WarpJob {
  std::string image, from, to, output;
  std::string flow_out;     // optional Middlebury .flo of the backward displacement
  DrawingSolve solve;
};

struct WarpReport {
  int width = 0, height = 0;
  size_t constraints = 0;
  PlateGrid grid;
  SolveStats stats;
  CompositeReport composite;  // with DrawingSolve::composite
  double load_ms = 0, solve_ms = 0, warp_ms = 0, write_ms = 0;
};

WarpReport run_warp_job(const gpu::Context& ctx, const WarpJob& job);

}  // namespace rw
