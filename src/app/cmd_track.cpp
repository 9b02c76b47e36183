#include <cstdio>
#include <map>
#include <string>

#include "app/commands.h"
#include "app/progress_bar.h"
#include "track/track_job.h"

namespace rw::app {

void add_track_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("track", "Track the curves of a drawing through a driving video into a motion file");
  static TrackJob job;
  static bool quiet = false, no_snap = false, refine = false, cpu = false;
  cmd->add_option("--video", job.video, "Driving video (mp4, avi, mov, mkv), frames/%04d.png, or a folder of images")
      ->required();
  cmd->add_option("--drawing", job.drawing, "Drawing of its first frame (*.drawing.json)")->required();
  cmd->add_option("-o,--output", job.output, "Motion to write (*.motion.json)")->required();
  cmd->add_option("--first", job.range.first, "First frame to track (counted from 0)")->capture_default_str();
  cmd->add_option("--last", job.range.last, "Last frame to track (default: the end)");
  cmd->add_option("--overlay", job.overlay, "Also write each frame with its tracked curves: a video (.mp4) or a folder (%06d.png)");
  static std::map<std::string, TrackMethod> methods{{"region", TrackMethod::Region}, {"thesis", TrackMethod::Thesis}};
  cmd->add_option("--method", job.options.method,
                  "region: a motion model of the whole region, curves that keep their shape, failure checks; "
                  "thesis: the thesis' block matching and Horn-Schunck flow, for comparison")
      ->transform(CLI::CheckedTransformer(methods, CLI::ignore_case))
      ->default_str("region");
  cmd->add_flag("--no-snap", no_snap, "Take the drawing as already on the first frame's edges");
  cmd->add_flag("--refine", refine, "Also run the snake on every frame (the thesis'; measured less accurate, see README)");
  cmd->add_option("--min-confidence", job.options.min_confidence,
                  "Block matches weaker than this fall back to the flow")->capture_default_str();
  cmd->add_flag("--cpu", cpu, "Block-match on the CPU instead of the Vulkan device (the same matches)");
  cmd->add_flag("-q,--quiet", quiet, "Print nothing on success");
  cmd->callback([] {
    job.snap_first = !no_snap;
    job.options.refine = refine;
    job.on_device = !cpu;
    ProgressBar bar("tracking", "frames", quiet);
    const TrackReport r = run_track_job(job, [&](int done, int expected) { bar.update(done, expected); });
    bar.finish();
    if (!quiet)
      std::fprintf(stderr,
                   "rotowarp track: %dx%d, %d frames at %.3g fps; device %.0f ms, decode %.0f ms, track %.0f ms (%.1f "
                   "frames/s), write %.0f ms -> %s\n",
                   r.width, r.height, r.frames, r.fps, r.device_ms, r.decode_ms, r.track_ms,
                   r.track_ms > 0 ? 1000.0 * r.frames / r.track_ms : 0.0, r.write_ms, job.output.c_str());
  });
}

}  // namespace rw::app
