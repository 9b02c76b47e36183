#pragma once
// `rotowarp retarget` as a library call: a motion tracked on one face, the drawing of its frame 0
// and a target's drawing of the same features in, the motion the target's drawings make out
// (aᵏ = M(sᵏ), thesis ch. 5). Inputs are checked before any work and the motion is written
// atomically, so a failure leaves no file.
#include <string>
#include <vector>

#include "drawing/motion.h"
#include "retarget/cross_map.h"
#include "retarget/head_pose.h"

namespace rw {

// Every frame of `motion` through the map, on the target's canvas: the same frame indices and
// fps, the motion's curves in its order with the motion's point counts (the tracked points
// are mapped one by one; the target drawing's own counts only enter the fit), except the
// curves not in `keep`, which are left out. With `rest`, the curves the map was fitted on (the
// motion's frame 0 as tracked), closed curves change shape in proportion (CrossMap::carry).
Motion retarget_motion(const Motion& motion, const CrossMap& map, const Drawing& target,
                       const std::vector<std::string>& keep, const std::vector<Curve>* rest = nullptr);

// `--pose follow` on a retargeted expression (`out`, from retarget_motion of `expression`, the
// motion with its pose taken out): every frame's curves moved by the driver's pose of that frame
// from the reference's, carried onto the target (retarget/head_follow.h), as animate's frames
// show them.
void follow_driver_pose(const Motion& motion, const TransferredMotion& expression, const PoseTransfer& pose,
                        const CrossMap& map, const Drawing& target, const std::vector<std::string>& keep, Motion& out);

struct RetargetJob {
  std::string motion, source, target, output;
  CrossMapOptions options;
  PoseTransfer pose;  // the driver's head motion taken out by default (--pose still)
};

struct RetargetReport {
  int frames = 0, curves = 0;
  std::size_t points_per_frame = 0;
  int width = 0, height = 0;  // the target's canvas
  // Curves left out under ignore_unmatched: from the map (in one drawing only) and from the
  // output (motion curves that a drawing lacks).
  std::vector<std::string> unmatched, dropped;
  std::vector<std::string> reversed;  // target curves drawn the other way round (CrossMap::reversed)
  std::size_t pairs = 0;  // corresponding points the map was fitted on
  int levels = 0;
  double coarsest_spacing = 0, finest_spacing = 0, max_residual = 0;
  std::size_t outside = 0;  // mapped points outside the target canvas [0, W-1] x [0, H-1]
  bool pose_removed = false;  // --pose still took the driver's head motion out
  int reference = -1;         // the reference frame --reference auto picked
  double read_ms = 0, fit_ms = 0, map_ms = 0, write_ms = 0;
};

// Throws UserError naming the file at fault: unreadable or malformed files, a source drawing
// not on the motion's canvas, curves in one file only (unless options.ignore_unmatched), a
// mapped point the motion format cannot hold; and for options out of range.
RetargetReport run_retarget_job(const RetargetJob& job);

}  // namespace rw
