#include "app/commands.h"

namespace rw::app {

void add_solve_options(CLI::App* cmd, DrawingSolve& solve) {
  cmd->add_option("--grid", solve.grid, "Solve grid: at most N nodes along the long side (0: default, 129)")
      ->capture_default_str();
  cmd->add_option("--beta", solve.beta, "Spring stiffness pulling the field onto the drawn points")->capture_default_str();
  cmd->add_option("--spacing", solve.spacing, "Pixels between the points curves are resampled to")->capture_default_str();
  cmd->add_option("--tolerance", solve.tolerance,
                  "Solve until a cycle changes the field by no more than this many px (0: a fixed schedule)")
      ->capture_default_str();
  cmd->add_option("--composite", solve.composite,
                  "Solve on a grid refined round the curves to at most PX px a node, directly on the host: the field "
                  "honours the drawing (within 0.05 px of it, 0.25 px of the exact spline) but takes about half a second a "
                  "512² frame, 15 s at 8K (0: the device's multigrid)")
      ->capture_default_str();
  cmd->add_flag("--polylines", solve.polylines,
                "Read curves as the straight lines between their points, not smooth curves through them");
}

}  // namespace rw::app
