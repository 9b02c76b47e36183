#include <cstdio>
#include <string>
#include <vector>

#include "app/commands.h"
#include "app/progress_bar.h"
#include "io/user_error.h"
#include "track/track_job.h"

namespace rw::app {

Keyframe parse_keyframe(const std::string& k) {
  const size_t eq = k.find('=');
  int index = -1;
  try {
    size_t used = 0;
    if (eq != std::string::npos) index = std::stoi(k.substr(0, eq), &used);
    if (used != eq) index = -1;
  } catch (const std::exception&) {
    index = -1;
  }
  if (index < 0 || eq + 1 >= k.size()) throw UserError("--keyframe " + k + ": expected N=FILE.drawing.json, N a frame index");
  return Keyframe{index, k.substr(eq + 1)};
}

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
  static std::string method = "region";
  cmd->add_option("--method", method,
                  "region: a motion model of the whole region, curves that keep their shape, failure checks; "
                  "thesis: the thesis' block matching and Horn-Schunck flow, for comparison")
      ->check(CLI::IsMember({"region", "thesis"}))
      ->capture_default_str();
  cmd->add_flag("--no-snap", no_snap, "Take the drawing as already on the first frame's edges");
  cmd->add_flag("--refine", refine, "With --method thesis: also run the snake on every frame (the thesis'; measured less accurate, see README)");
  cmd->add_option("--min-confidence", job.options.min_confidence,
                  "Say which frames and curves have a mean confidence under this (region); block matches weaker than "
                  "this fall back to the flow (thesis)")
      ->capture_default_str();
  static std::vector<std::string> keyframes;
  cmd->add_option("--keyframe", keyframes,
                  "N=FILE.drawing.json: your drawing of frame N (repeatable); the motion passes through it exactly and "
                  "the correction reaches the frames on both sides up to the next keyframes")
      ->type_name("N=FILE");
  cmd->add_flag("--stop-at-loss", job.stop_at_loss,
                "End the motion at the first frame where the tracked region is lost (a shot cut, the face gone)");
  cmd->add_flag("--cpu", cpu, "With --method thesis: block-match on the CPU instead of the Vulkan device (the same matches); the region tracker runs on the CPU");
  static bool align_on_device = false;
  cmd->add_flag("--align-on-device", align_on_device,
                "Region tracker: align its windows on the Vulkan device (the same fits within float rounding; on a CPU "
                "device such as lavapipe 4-5x slower than the CPU, see bench track)");
  cmd->add_option("--rigid", job.rigid,
                  "Curves that move with the head, comma-separated, for the head's pose written per frame (default: the "
                  "eyes' corners and the nose's middle, by their names; the brows' ends where those are too few)")
      ->delimiter(',');
  cmd->add_flag("-q,--quiet", quiet, "Print nothing on success");
  cmd->callback([] {
    job.keyframes.clear();
    for (const std::string& k : keyframes) job.keyframes.push_back(parse_keyframe(k));
    job.options.method = method == "thesis" ? TrackMethod::Thesis : TrackMethod::Region;
    if (refine && job.options.method != TrackMethod::Thesis)
      throw UserError("--refine runs the thesis' snake on every frame: use it with --method thesis");
    job.snap_first = !no_snap;
    job.options.refine = refine;
    if (align_on_device && cpu) throw UserError("--align-on-device and --cpu ask for opposite things: give one");
    if (align_on_device && job.options.method != TrackMethod::Region)
      throw UserError("--align-on-device is the region tracker's: the thesis' scheme uses the device already");
    job.options.region.align_on_device = align_on_device;
    job.on_device = !cpu;
    ProgressBar bar("tracking", "frames", quiet);
    const TrackReport r = run_track_job(job, [&](int done, int expected) { bar.update(done, expected); });
    bar.finish();
    if (!quiet) {
      for (const LowConfidence& low : r.low_confidence) {
        std::string curves;
        for (const std::string& c : low.curves) curves += (curves.empty() ? "" : ", ") + c;
        if (low.first == low.last)
          std::fprintf(stderr, "rotowarp track: confidence under %.2f at frame %d (%s)\n", job.options.min_confidence,
                       low.first, curves.c_str());
        else
          std::fprintf(stderr, "rotowarp track: confidence under %.2f in frames %d-%d (%s)\n", job.options.min_confidence,
                       low.first, low.last, curves.c_str());
      }
    }
    if (!r.outliers.empty()) {
      std::string list;
      for (size_t i = 0; i < r.outliers.size() && i < 10; ++i) list += (i ? ", " : "") + std::to_string(r.outliers[i]);
      if (r.outliers.size() > 10) list += ", ...";
      std::fprintf(stderr,
                   "rotowarp track: warning: frame%s %s of %s unlike the frames on both sides (damaged?): the curves "
                   "there are the mean of their neighbours'\n",
                   r.outliers.size() == 1 ? "" : "s", list.c_str(), job.video.c_str());
    }
    if (r.lost_at >= 0) {
      // Said even with --quiet: the motion is not what was asked for from there on.
      if (job.stop_at_loss)
        std::fprintf(stderr, "rotowarp track: lost at frame %d; the motion ends at frame %d (--stop-at-loss)\n", r.lost_at,
                     r.lost_at - 1);
      else if (r.found_again_at >= 0)
        std::fprintf(stderr, "rotowarp track: lost at frame %d, found again at frame %d; the curves are held between\n",
                     r.lost_at, r.found_again_at);
      else
        std::fprintf(stderr, "rotowarp track: lost at frame %d; the curves are held from there to the end\n", r.lost_at);
    }
    if (!quiet && !r.pose)
      std::fprintf(stderr,
                   "rotowarp track: no head pose written: the drawing has no curves named brow..., eye... or nose... "
                   "(--rigid names the curves that move with the head)\n");
    if (!quiet)
      std::fprintf(stderr,
                   "rotowarp track: %dx%d, %d frames at %.3g fps; device %.0f ms, decode %.0f ms, track %.0f ms (%.1f "
                   "frames/s), write %.0f ms -> %s\n",
                   r.width, r.height, r.frames, r.fps, r.device_ms, r.decode_ms, r.track_ms,
                   r.track_ms > 0 ? 1000.0 * r.frames / r.track_ms : 0.0, r.write_ms, job.output.c_str());
  });
}

}  // namespace rw::app
