#include <cstdio>
#include <string>
#include <vector>

#include "app/commands.h"
#include "drawing/drawing_io.h"
#include "io/user_error.h"
#include "retarget/retarget_job.h"

namespace rw::app {

void add_pose_options(CLI::App* cmd, PoseTransfer& transfer, std::string& mode) {
  cmd->add_option("--pose", mode,
                  "still: the driver's expression alone, its head's turns, moves and size taken out (its pose per frame "
                  "from the eyes' corners and nose); follow: that expression, and the target's head moved "
                  "by the driver's pose, fading out before the held border; absolute: the driver's curves as tracked, "
                  "head motion and all")
      ->check(CLI::IsMember({"still", "follow", "absolute"}))
      ->capture_default_str();
  cmd->add_option("--pose-strength", transfer.follow.strength,
                  "With --pose follow: the share of the driver's pose the target's head takes (its turn, its size's "
                  "change, its move; the size is held within 0.8 and 1.25 times)")
      ->capture_default_str();
  cmd->add_option_function<std::string>(
      "--reference",
      [&transfer](const std::string& v) {
        if (v == "auto") {
          transfer.auto_reference = true;
          return;
        }
        size_t used = 0;
        int n = -1;
        try {
          n = std::stoi(v, &used);
        } catch (const std::exception&) {
        }
        if (n < 0 || used != v.size()) throw UserError("--reference " + v + ": a frame index, or auto");
        transfer.reference = n;
      },
      "N: the driver frame (its index) that stands for the rest, its expression the target's drawing (default: the "
      "first); auto: the frame whose curves, their pose taken out, are most like the target drawing's");
  cmd->add_option("--rigid", transfer.head.rigid,
                  "Curves that move with the driver's head, comma-separated, to find its pose from instead (every point "
                  "of them)")
      ->delimiter(',');
}

void apply_pose_mode(const std::string& mode, PoseTransfer& transfer) {
  transfer.mode = mode == "absolute" ? PoseMode::Absolute : mode == "follow" ? PoseMode::Follow : PoseMode::Still;
  if (transfer.mode == PoseMode::Absolute && (transfer.reference >= 0 || transfer.auto_reference || !transfer.head.rigid.empty()))
    throw UserError("--reference and --rigid are for --pose still or follow: --pose absolute takes the driver's curves "
                    "as they are");
  const double f = transfer.follow.strength;
  if (!(f >= 0 && f <= 2))
    throw UserError("--pose-strength must be a number from 0 to 2 (1: the driver's whole pose)");
  if (f != 1 && transfer.mode != PoseMode::Follow) throw UserError("--pose-strength is for --pose follow");
}

void say_pose_not_removed(const char* command) {
  std::fprintf(stderr,
               "rotowarp %s: the driver's curves go through as they are, head motion and all: none is named brow..., "
               "eye... or nose... to find its pose from (--rigid names the curves that move with the head)\n",
               command);
}

void add_retarget_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "retarget", "Map a motion tracked on one face onto another face's drawing of the same features (cross map, MBA)");
  static RetargetJob job;
  static bool quiet = false;
  static std::string pose_mode = "still";
  MbaOptions& m = job.options.mba;
  cmd->add_option("--motion", job.motion, "Motion tracked on the source (*.motion.json)")->required();
  cmd->add_option("--source", job.source, "Drawing of the motion's frame 0 (*.drawing.json)")->required();
  cmd->add_option("--target", job.target, "Drawing of the same features on the target (*.drawing.json)")->required();
  cmd->add_option("-o,--output", job.output, "Motion to write, on the target's canvas (*.motion.json)")->required();
  cmd->add_flag("--ignore-unmatched", job.options.ignore_unmatched,
                "Leave out curves that only one of the files has instead of refusing them");
  cmd->add_option("--spacing", job.options.spacing, "Pixels between corresponding points, along the longer curve")
      ->capture_default_str();
  cmd->add_option("--coarsest", m.coarsest_spacing,
                  "Spacing of the coarsest B-spline lattice, px (default: the source canvas' larger side / 4)");
  cmd->add_option("--finest", m.finest_spacing, "Finest lattice spacing allowed, px (default 1)");
  cmd->add_option("--threshold", m.threshold, "Stop adding levels once every pair is this close, px")
      ->capture_default_str();
  add_pose_options(cmd, job.pose, pose_mode);
  cmd->add_flag("-q,--quiet", quiet, "Print nothing on success");
  cmd->callback([] {
    apply_pose_mode(pose_mode, job.pose);
    const RetargetReport r = run_retarget_job(job);
    if (quiet) return;
    std::fprintf(stderr,
                 "rotowarp retarget: map from %zu point pairs, %d levels (spacing %.3g to %.3g px), largest miss "
                 "%.3g px; %d frames, %d curves, %zu points a frame onto %dx%d; fit %.1f ms, map %.1f ms -> %s\n",
                 r.pairs, r.levels, r.coarsest_spacing, r.finest_spacing, r.max_residual, r.frames, r.curves,
                 r.points_per_frame, r.width, r.height, r.fit_ms, r.map_ms, job.output.c_str());
    if (job.pose.takes_pose_out() && !r.pose_removed) say_pose_not_removed("retarget");
    if (job.pose.auto_reference) std::fprintf(stderr, "rotowarp retarget: --reference auto: frame %d\n", r.reference);
    if (!r.reversed.empty())
      std::fprintf(stderr, "rotowarp retarget: drawn the other way round in %s, paired end to end: %s\n",
                   job.target.c_str(), quote_names(r.reversed).c_str());
    if (!r.unmatched.empty())
      std::fprintf(stderr, "rotowarp retarget: left out of the map (in one drawing only): %s\n",
                   quote_names(r.unmatched).c_str());
    if (!r.dropped.empty())
      std::fprintf(stderr, "rotowarp retarget: left out of the output (not in both drawings): %s\n",
                   quote_names(r.dropped).c_str());
    if (r.max_residual > job.options.mba.threshold)
      std::fprintf(stderr,
                   "rotowarp retarget: warning: the map misses a pair by %.3g px, over --threshold (a lower --finest "
                   "brings it down at 4 times the memory per halving; a small source feature drawn large on the "
                   "target, or curves that meet in one drawing and not the other, need fine lattices)\n",
                   r.max_residual);
    if (r.outside > 0)
      std::fprintf(stderr, "rotowarp retarget: warning: %zu mapped points fall outside the %dx%d target canvas\n",
                   r.outside, r.width, r.height);
  });
}

}  // namespace rw::app
