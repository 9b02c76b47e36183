#pragma once
#include <CLI/CLI.hpp>

#include <string>
#include <vector>

#include "gpu/context.h"
#include "retarget/head_pose.h"
#include "solve/plate_composite.h"
#include "solve/thin_plate.h"
#include "track/track_job.h"

namespace rw::app {
// `--keyframe N=FILE.drawing.json` of track and animate; a UserError naming the option if not.
Keyframe parse_keyframe(const std::string& text);

// `--pose still|follow|absolute`, `--pose-strength F`, `--reference N|auto` and `--rigid NAME,...`
// of animate, retarget and the preview, into
// `transfer` (the mode once the command line is parsed: apply_pose_mode in the callback).
void add_pose_options(CLI::App* cmd, PoseTransfer& transfer, std::string& mode);
void apply_pose_mode(const std::string& mode, PoseTransfer& transfer);
// The line `command` says where --pose still found no head to take out.
void say_pose_not_removed(const char* command);

// Each adds one subcommand whose callback does the work.
void add_info_command(CLI::App& app);
void add_warp_command(CLI::App& app);
void add_snap_command(CLI::App& app);
void add_track_command(CLI::App& app);
void add_retarget_command(CLI::App& app);
void add_animate_command(CLI::App& app);
void add_demo_command(CLI::App& app);
void add_encode_command(CLI::App& app);
#ifdef ROTOWARP_HAVE_PREVIEW
void add_preview_command(CLI::App& app);
#endif
void add_bench_command(CLI::App& app);
// --grid, --beta, --spacing and --tolerance of `warp`, `animate` and `preview` (solve_options.cpp).
void add_solve_options(CLI::App* cmd, DrawingSolve& solve);
// `rotowarp bench snap`, a subcommand of bench.
void add_bench_snap_command(CLI::App& bench);
void add_bench_track_command(CLI::App& bench);
void add_bench_retarget_command(CLI::App& bench);
void add_bench_preview_command(CLI::App& bench);
void add_bench_animate_command(CLI::App& bench);
// `rotowarp bench`'s table of real drawings (cmd_bench_drawing.cpp): sizes as --drawing-sizes
// takes them; the solve's settings where they are not 0 (the defaults otherwise).
struct DrawingBench {
  std::vector<std::string> sizes = {"512", "2048", "7680x4320"};  // N or WxH
  int repeat = 5, grid = 0;
  double beta = 0, spacing = 0;
  bool polylines = false;  // the curves read as polylines, not smooth curves (DrawingSolve::polylines)
  // The composite grid's direct solve (solve/plate_composite.h) beside them: refined round the
  // curves down to about `fine` px a node (0: not solved), `band` px wide (0: composite_grid's rule), springs `composite_beta`.
  double fine = 0, band = 0, composite_beta = 100;
  double density = CompositeOptions{}.density;  // CompositeOptions::density, of both tables' composite rows
};
void bench_drawings(const gpu::Context& ctx, const DrawingBench& bench);
}  // namespace rw::app
