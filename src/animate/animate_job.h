#pragma once
// `rotowarp animate` as a library call, the whole pipeline per frame, streaming (DESIGN.md):
// the driver's curves of frame k (tracked from a video, or read from a motion), carried onto the
// target by the cross map (aᵏ = M(sᵏ)), the per-curve controls, the thin-plate solve and the
// warp of the target, written as a PNG in a folder or as a frame of an H.264 video.
//
// Each frame is the single-frame `rotowarp warp --pin-border` of the target from a⁰ to aᵏ: the target's
// features are taken where the map puts the driver's frame 0 (within the map's residual of the
// target drawing), so that a frame whose curves have not moved is the target itself. Every
// frame is solved cold, from nothing (no warm start from the frame before): a frame then
// depends on its own inputs alone, which is what makes --resume and shards give the bytes of
// an uninterrupted run.
#include <functional>
#include <string>
#include <vector>

#include "animate/curve_controls.h"
#include "retarget/cross_map.h"
#include "retarget/head_pose.h"
#include "retarget/one_euro.h"
#include "solve/thin_plate.h"
#include "track/track_job.h"
#include "track/tracker.h"

namespace rw {
namespace gpu {
class Context;
}

struct AnimateJob {
  // The driver: a video and the drawing of its first frame, or a motion (the motion library).
  std::string video, source_drawing, motion;
  std::string target, target_drawing;
  std::string output;  // a .mp4, or a folder for numbered PNG frames (made if missing)
  // Frames to render, by their index in the video or motion, both included; last −1: to the end.
  int first = 0, last = -1;
  int out_width = 0, out_height = 0;  // 0: the target's size (times `scale`)
  double scale = 0;                   // 0: 1, unless a size is given
  CurveControls controls;
  std::string contact_sheet;   // optional .png
  std::vector<int> sheet_frames;  // empty: 6 evenly spaced over the range
  bool resume = false;         // skip frames already rendered from the same recipe (folders only)
  bool snap_first = true;      // snap the source drawing onto the video's first frame
  bool ignore_unmatched = false;
  // The user's drawings of later frames of the video (`track --keyframe`): the driver's motion
  // passes through each, the range then tracked whole before the first frame is rendered.
  std::vector<Keyframe> keyframes;
  TrackOptions track;
  CrossMapOptions cross;
  // What of the driver's head motion reaches the target: by default its expression alone
  // (retarget/head_pose.h), aᵏ = M(ŝᵏ) with ŝᵏ the driver's curves brought back into the
  // reference frame's pose.
  PoseTransfer pose;
  bool allow_folds = false;  // the fold guard off (FoldGuard, animate/frame_renderer.h)
  // The driver's curves smoothed over time (retarget/one_euro.h) before the map, from the
  // driver's first frame on whatever the range, so that shards and resumed renders agree.
  bool smooth = false;
  OneEuroOptions smoothing;
  // Optional, for checking and compositing: the target's curves of every frame rendered, as the
  // frame's solve was given them (after the controls and the fold guard), on the target's
  // canvas, as a motion; and each frame's backward field, DIR/000123.flo (Middlebury, the
  // output's size: output pixel q samples the target at q + (u, v)).
  std::string motion_out, flow_out;
  // As `warp` takes it; the output's border held still (`warp --pin-border`): a driver's head
  // that turns or moves would otherwise turn or move the target's whole picture with it.
  DrawingSolve solve{.pin_border = true};
};

struct AnimateReport {
  int width = 0, height = 0;  // of the output
  int rendered = 0, skipped = 0;  // frames; skipped: already done (--resume)
  double fps = 0;
  double decode_ms = 0, track_ms = 0, retarget_ms = 0, solve_ms = 0, warp_ms = 0, encode_ms = 0;
  // --pose follow's carried pose and its composition with the field; the fold guard's checks and
  // the solves it asked for (not in solve_ms).
  double pose_ms = 0, guard_ms = 0;
  double total_ms = 0;
  std::vector<std::string> dropped;  // curves left out (ignore_unmatched)
  bool pose_removed = false;         // --pose still took the driver's head motion out
  int reference = -1;                // the frame --reference auto picked
  // The fold guard: frames whose field as solved fell under its margin (folded or nearly), and
  // of them the frames it limited (none with allow_folds) with the least factor it left.
  int under_margin = 0, limited = 0, folded = 0;  // folded: rendered with a fold (allow_folds)
  // Of them, frames the guard left curve constraints out of round their folds (FoldGuard), and
  // the most it left out of one.
  int relaxed = 0;
  size_t most_left_out = 0;
  double least_limit = 1, least_det = 1;         // least_det: of the fields as first solved
  double least_head_limit = 1;                   // of --pose follow's move (last_head_limit)
  bool sheet_written = false;  // the contact sheet had frames to show and was written
  SolveTally solves;                             // cycles and work units (the fold guard's solves too)
};

// progress(frames done, frames to do, −1 when unknown) after every frame of the range; with
// keyframes, track_progress(frames tracked, frames to track) first, as the range is tracked.
// Every input is checked, and the map fitted, before the first frame is rendered; problems are
// UserErrors of one line naming the file. Outputs are written under temporary names and renamed.
AnimateReport run_animate_job(const gpu::Context& ctx, const AnimateJob& job,
                              const std::function<void(int, int)>& progress = {},
                              const std::function<void(int, int)>& track_progress = {});

}  // namespace rw
