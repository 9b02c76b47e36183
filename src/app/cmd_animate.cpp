#include <cmath>
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "animate/animate_job.h"
#include "app/commands.h"
#include "app/progress_bar.h"
#include "gpu/context.h"
#include "gpu/vk_error.h"
#include "io/output_path.h"
#include "io/user_error.h"

namespace rw::app {

namespace {

// A whole number of the option's text, or a UserError naming the option.
int whole_number(const std::string& text, const std::string& option) {
  size_t used = 0;
  int v = 0;
  try {
    v = std::stoi(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size()) throw UserError(option + ": \"" + text + "\" is not a whole number");
  return v;
}

// "A:B" (both included), "A:" (to the end), ":B", or "A" (that frame alone).
void parse_frames(const std::string& text, int& first, int& last) {
  const size_t colon = text.find(':');
  if (colon == std::string::npos) {
    first = last = whole_number(text, "--frames");
    return;
  }
  const std::string a = text.substr(0, colon), b = text.substr(colon + 1);
  first = a.empty() ? 0 : whole_number(a, "--frames");
  last = b.empty() ? -1 : whole_number(b, "--frames");
}

void parse_size(const std::string& text, int& w, int& h) {
  const size_t x = text.find_first_of("xX");
  if (x == std::string::npos) throw UserError("--size " + text + ": expected WIDTHxHEIGHT, e.g. 3840x2160");
  w = whole_number(text.substr(0, x), "--size");
  h = whole_number(text.substr(x + 1), "--size");
  if (w < 1 || h < 1) throw UserError("--size " + text + ": both sides must be at least 1 px");
}

}  // namespace

void add_animate_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "animate", "Animate a target image with the expressions of a driving video (or a stored motion)");
  static AnimateJob job;
  static std::string frames, size;
  static std::vector<std::string> gains, locks, keyframes;
  static bool quiet = false, no_snap = false, free_border = false;
  cmd->add_option("--video", job.video, "Driving video (mp4, avi, mov, mkv), frames/%04d.png, or a folder of images");
  cmd->add_option("--source-drawing", job.source_drawing, "Drawing of the driving video's first frame");
  cmd->add_option("--motion", job.motion, "A tracked motion (*.motion.json) instead of --video and --source-drawing");
  cmd->add_option("--target", job.target, "Image to animate (PNG or JPEG)")->required();
  cmd->add_option("--target-drawing", job.target_drawing, "Drawing of the target (the same curve names)")->required();
  cmd->add_option("-o,--output", job.output, "A video (.mp4, H.264) or a folder for numbered PNG frames")->required();
  cmd->add_option("--frames", frames, "Frames to render: A:B (both included), A:, :B or A; default all");
  cmd->add_option("--size", size, "Output size WIDTHxHEIGHT (default: the target's)");
  cmd->add_option("--scale", job.scale, "Output size as a factor of the target's");
  cmd->add_option("--gain", gains, "NAME=F: the curve's motion from frame 0 times F (0 holds it, 1.5 exaggerates)");
  cmd->add_option("--lock", locks, "NAME: hold the curve where it is in frame 0");
  cmd->add_option("--contact-sheet", job.contact_sheet, "Also write a contact sheet (PNG): driver, target curves, result");
  cmd->add_option("--sheet-frames", job.sheet_frames, "Frames on the contact sheet (default: 6 evenly spaced)")
      ->delimiter(',');
  cmd->add_flag("--resume", job.resume, "Skip frames of the output folder already rendered from the same inputs");
  cmd->add_option("--keyframe", keyframes,
                  "N=FILE.drawing.json: your drawing of the video's frame N (repeatable), as track --keyframe: the "
                  "driver's motion passes through it and the correction reaches the frames on both sides (the range is "
                  "then tracked whole before rendering)")
      ->type_name("N=FILE");
  cmd->add_flag("--no-snap", no_snap, "Take the source drawing as already on the first frame's edges");
  cmd->add_flag("--ignore-unmatched", job.ignore_unmatched, "Leave out curves that only one drawing has");
  add_solve_options(cmd, job.solve);
  cmd->add_flag("--free-border", free_border, "Let the image's border move with the curves (default: held still)");
  static std::string pose_mode = "still";
  add_pose_options(cmd, job.pose, pose_mode);
  cmd->add_flag("--smooth", job.smooth,
                "Smooth the driver's curves over time (One-Euro filter): less jitter, a little lag on fast moves");
  cmd->add_option("--smooth-cutoff", job.smoothing.min_cutoff, "With --smooth: the cutoff of a point at rest, Hz")
      ->capture_default_str();
  cmd->add_option("--smooth-beta", job.smoothing.beta, "With --smooth: how much the cutoff rises with speed, Hz per px/s")
      ->capture_default_str();
  cmd->add_option("--motion-out", job.motion_out,
                  "Also write the target's curves of every frame, as each frame's solve was given them (*.motion.json)");
  cmd->add_option("--flow-out", job.flow_out,
                  "Also write each frame's backward field into this folder (000123.flo, Middlebury: output pixel q "
                  "samples the target at q + (u, v))");
  cmd->add_flag("--allow-folds", job.allow_folds,
                "Render each field as solved, even where it folds the picture over itself (by default the curve points "
                "round a fold are left out, where they carry at most half the frame's motion, else the frame's motion "
                "is scaled back, until the field's Jacobian determinant stays above 0.1)");
  cmd->add_flag("-q,--quiet", quiet, "Print nothing on success");
  cmd->callback([] {
    apply_pose_mode(pose_mode, job.pose);
    if (!frames.empty()) parse_frames(frames, job.first, job.last);
    if (!size.empty()) parse_size(size, job.out_width, job.out_height);
    for (const std::string& g : gains) job.controls.gain.insert(parse_gain(g));
    for (const std::string& l : locks) job.controls.lock.insert(l);
    job.keyframes.clear();
    for (const std::string& k : keyframes) job.keyframes.push_back(parse_keyframe(k));
    job.snap_first = !no_snap;
    job.solve.pin_border = !free_border;
    gpu::Context ctx;
    std::optional<ProgressBar> tracking;
    if (!job.keyframes.empty() ||
        (job.pose.takes_pose_out() && (job.pose.reference >= 0 || job.pose.auto_reference) && job.motion.empty()))
      tracking.emplace("tracking", "frames", quiet);
    std::optional<ProgressBar> bar;  // made at the first frame rendered, so that its rate is the rendering's
    int finished = 0;
    AnimateReport r;
    try {
      r = run_animate_job(
          ctx, job,
          [&](int done, int total) {
            if (!bar) {
              tracking.reset();  // its line ends as rendering starts
              bar.emplace("animating", "frames", quiet);
            }
            finished = done;
            bar->update(done, total);
          },
          [&](int done, int total) {
            if (tracking) tracking->update(done, total);
          });
    } catch (const gpu::VkError& e) {
      // A device lost or out of memory mid-render: the frames written before it are whole and
      // recorded, so the user need not start again.
      if (finished == 0 || lower_extension(job.output) == ".mp4") throw;
      throw std::runtime_error(std::string("GPU error: ") + e.what() + "; the frames finished before it (" +
                               std::to_string(finished) + ") are kept in " + job.output +
                               ": --resume renders the rest");
    }
    if (bar) bar->finish();
    if (quiet) return;
    for (const std::string& name : r.dropped) std::fprintf(stderr, "rotowarp animate: left out the curve %s\n", name.c_str());
    if (job.pose.auto_reference && r.reference >= 0)
      std::fprintf(stderr, "rotowarp animate: --reference auto: frame %d stands for the rest\n", r.reference);
    if (r.relaxed > 0)
      std::fprintf(stderr,
                   "rotowarp animate: fold guard: %d frame%s asked for a fold at %s curves (tracked curves crossing or "
                   "doubling back); the curve points round each fold were left out, %zu at most in a frame\n",
                   r.relaxed, r.relaxed == 1 ? "" : "s", r.relaxed == 1 ? "its" : "their", r.most_left_out);
    if (r.limited > 0) {
      const std::string head = job.pose.mode == PoseMode::Follow
                                   ? ", and the head's move to " + std::to_string(int(std::lround(100 * r.least_head_limit))) + " %"
                                   : "";
      std::fprintf(stderr,
                   "rotowarp animate: fold guard: %d frame%s would have folded or stretched the picture over 10 times "
                   "(least Jacobian determinant %.3g); their motion was scaled back, to %.0f %% at least%s (--allow-folds "
                   "renders them as solved)\n",
                   r.limited, r.limited == 1 ? "" : "s", r.least_det, 100 * r.least_limit, head.c_str());
    }
    if (job.allow_folds && r.under_margin > 0)
      std::fprintf(stderr, "rotowarp animate: warning: %d frame%s fold%s the picture over itself or nearly (least Jacobian "
                   "determinant %.3g; %d at or under 0)\n",
                   r.under_margin, r.under_margin == 1 ? "" : "s", r.under_margin == 1 ? "s" : "", r.least_det, r.folded);
    if (job.pose.takes_pose_out() && !r.pose_removed) say_pose_not_removed("animate");
    const int n = r.rendered + r.skipped;
    std::fprintf(stderr,
                 "rotowarp animate: %d frames of %dx%d at %.3g fps (%d rendered, %d already done) in %.1f s, %.1f "
                 "frames/s\n  decode %.0f ms, track %.0f ms, retarget %.0f ms, pose %.0f ms, solve %.0f ms, fold guard %.0f ms, "
                 "warp %.0f ms, encode %.0f ms -> %s\n  solve: %s\n",
                 n, r.width, r.height, r.fps, r.rendered, r.skipped, r.total_ms / 1000,
                 r.total_ms > 0 ? 1000.0 * n / r.total_ms : 0.0, r.decode_ms, r.track_ms, r.retarget_ms, r.pose_ms,
                 r.solve_ms, r.guard_ms, r.warp_ms, r.encode_ms, job.output.c_str(), r.solves.text(job.solve.tolerance).c_str());
    if (!job.contact_sheet.empty() && r.sheet_written)
      std::fprintf(stderr, "  contact sheet -> %s\n", job.contact_sheet.c_str());
    else if (!job.contact_sheet.empty())
      std::fprintf(stderr, "  contact sheet: none of its frames was rendered, nothing written\n");
  });
}

}  // namespace rw::app
