#include <cstdio>

#include "app/commands.h"
#include "snap/snap_job.h"

namespace rw::app {

void add_snap_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("snap", "Move the rough curves of a drawing onto the edges of its image (greedy snake)");
  static SnapJob job;
  static bool quiet = false, no_subpixel = false;
  SnakeOptions& s = job.options.snake;
  cmd->add_option("--image", job.image, "The image the drawing is of (PNG or JPEG)")->required();
  cmd->add_option("--drawing", job.drawing, "Rough drawing (*.drawing.json)")->required();
  cmd->add_option("-o,--output", job.output, "Snapped drawing (*.drawing.json)")->required();
  cmd->add_option("--overlay", job.overlay, "Also write a PNG of the rough (orange) and snapped (green) curves");
  cmd->add_option("--overlay-scale", job.overlay_scale, "Enlarge the overlay this many times")->capture_default_str();
  cmd->add_flag("--fixed-ends", s.fixed_ends, "Hold the end points of open curves where they are");
  cmd->add_option("--spacing", job.options.spacing, "Pixels between the points curves are resampled to")
      ->capture_default_str();
  cmd->add_option("--sigma", job.options.sigma,
                  "Gaussian smoothing of the image before Sobel, px (default: noise/5 within [1, 2], from the image)");
  cmd->add_option("--neighbourhood", s.neighbourhood, "Side of the square each point may move in per pass (odd)")
      ->capture_default_str();
  cmd->add_option("--max-iterations", s.max_iterations, "Passes at most per curve")->capture_default_str();
  cmd->add_option("--alpha", s.alpha, "Weight of the even-spacing term")->capture_default_str();
  cmd->add_option("--beta", s.beta, "Weight of the curvature term (0 at corners)")->capture_default_str();
  cmd->add_option("--gamma", s.gamma, "Weight of the edge term")->capture_default_str();
  cmd->add_flag("--no-subpixel", no_subpixel, "Leave points on whole pixels (the thesis' snake alone)");
  cmd->add_flag("-q,--quiet", quiet, "Print nothing on success");
  cmd->callback([] {
    job.options.snake.subpixel = !no_subpixel;
    const SnapReport r = run_snap_job(job);
    if (quiet) return;
    size_t points = 0, corners = 0, unconverged = 0;
    int passes = 0;
    for (const SnapCurveReport& c : r.curves) {
      points += c.points;
      corners += c.corners;
      passes = std::max(passes, c.iterations);
      unconverged += c.converged ? 0 : 1;
    }
    std::fprintf(stderr,
                 "rotowarp snap: %dx%d (noise %.1f, smoothing %.2f px), %zu curves, %zu points, at most %d passes, "
                 "%zu corners; edges %.1f ms, snake %.1f ms -> %s\n",
                 r.width, r.height, r.noise, r.sigma, r.curves.size(), points, passes, corners, r.edge_ms, r.snake_ms,
                 job.output.c_str());
    for (const SnapCurveReport& c : r.curves)
      if (!c.converged)
        std::fprintf(stderr, "rotowarp snap: warning: %s still moved after %d passes (raise --max-iterations)\n",
                     c.name.c_str(), c.iterations);
  });
}

}  // namespace rw::app
