#pragma once
// `rotowarp warp` as a library call: an image and two drawings of it in, the image warped so
// that the curves of the first drawing move onto those of the second, out. Every input is
// checked before any work, and outputs are written atomically, so a failure leaves no file.
#include <string>

#include "solve/plate_ref.h"
#include "solve/plate_system.h"

namespace rw {
namespace gpu {
class Context;
}

struct WarpJob {
  std::string image, from, to, output;
  std::string flow_out;     // optional Middlebury .flo of the backward displacement
  int grid = 0;             // solve grid cap (nodes along the long side); 0: the default
  double beta = 10.0;       // spring stiffness (plate_system.h)
  double spacing = 2.0;     // px between resampled curve points
  bool pin_border = false;  // hold the image's border still (thin_plate.h, pin_border)
};

struct WarpReport {
  int width = 0, height = 0;
  size_t constraints = 0;
  PlateGrid grid;
  SolveStats stats;
  double load_ms = 0, solve_ms = 0, warp_ms = 0, write_ms = 0;
};

WarpReport run_warp_job(const gpu::Context& ctx, const WarpJob& job);

// The solve's settings as --grid, --beta and --spacing give them (warp and animate): a UserError
// for a value out of range.
void check_solve_settings(int grid, double beta, double spacing);

}  // namespace rw
