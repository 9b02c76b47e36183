#include <cstdio>

#include "app/commands.h"
#include "gpu/context.h"
#include "warp/warp_job.h"

namespace rw::app {

void add_warp_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "warp", "Warp an image so that the curves of one drawing of it move onto the curves of another");
  static WarpJob job;
  static bool quiet = false;
  cmd->add_option("--image", job.image, "Input image (PNG or JPEG)")->required();
  cmd->add_option("--from", job.from, "Drawing of the image as it is (*.drawing.json)")->required();
  cmd->add_option("--to", job.to, "Drawing of where its curves should go (same curve names)")->required();
  cmd->add_option("-o,--output", job.output, "Output image (PNG)")->required();
  cmd->add_option("--flow-out", job.flow_out, "Also write the backward displacement field (Middlebury .flo)");
  add_solve_options(cmd, job.solve);
  cmd->add_flag("--pin-border", job.solve.pin_border, "Hold the image's border still (as `animate` does by default)");
  cmd->add_flag("-q,--quiet", quiet, "Print nothing on success");
  cmd->callback([] {
    gpu::Context ctx;
    const WarpReport r = run_warp_job(ctx, job);
    SolveTally tally;
    tally.add(r.stats, job.solve.tolerance > 0);
    if (!quiet && job.solve.composite > 0)
      std::fprintf(stderr,
                   "rotowarp warp: %dx%d, %zu constraints, composite grid of %d levels to %.2f px per node, %zu "
                   "unknowns, solved directly; load %.0f ms, solve %.0f ms, warp %.0f ms, write %.0f ms -> %s\n",
                   r.width, r.height, r.constraints, r.composite.levels, r.composite.finest_step, r.composite.unknowns,
                   r.load_ms, r.solve_ms, r.warp_ms, r.write_ms, job.output.c_str());
    else if (!quiet)
      std::fprintf(stderr,
                   "rotowarp warp: %dx%d, %zu constraints, solve grid %dx%d (%.2f px per node, %d levels), "
                   "%s; load %.0f ms, solve %.0f ms, warp %.0f ms, write %.0f ms -> %s\n",
                   r.width, r.height, r.constraints, r.grid.nx, r.grid.ny, r.grid.step, r.grid.levels,
                   tally.text(job.solve.tolerance).c_str(), r.load_ms, r.solve_ms, r.warp_ms, r.write_ms,
                   job.output.c_str());
  });
}

}  // namespace rw::app
