#pragma once
// The driver's head pose per frame (issue 17): the similarity (rotation, uniform scale,
// translation) taking the rigid points of the motion's first frame to those of frame k, fitted
// robustly (RANSAC over pairs of points, then Tukey's biweight: track/robust_fit.h) so that a
// brow raised or a lid closing does not pass for a turn of the head. What is left of the curves
// once that pose is taken back out is the expression (LivePortrait's and First Order Motion's
// relative motion).
//
// The rigid points, by default: the corners of every curve named "eye…" (its two points farthest
// apart, drawn closed or open: a motion keeps no flags) and the middle point of every curve named
// "nose…", the features that move with the skull and not with the expression; the ends of the
// open curves named "brow…" only where those give fewer than 3 points (brows rise and fall with
// the expression, together, and pass for a turn of the head). Naming curves instead
// (`--rigid NAME,...`) takes all their points.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "drawing/drawing.h"
#include "drawing/motion.h"
#include "track/robust_fit.h"

namespace rw {

struct RigidPoint {
  std::size_t curve = 0, point = 0;
};

struct HeadPoseOptions {
  std::vector<std::string> rigid;  // curve names; empty: the default above
  // A point agrees with a pose within this fraction of the rigid points' spread (their RMS
  // distance from their centroid in the first frame).
  double threshold = 0.05;
  int iterations = 200;
};

// What of the driver's head motion reaches the target (`animate`, `retarget` --pose): `still`
// the expression alone (expression_motion), the target's head held; `follow` the expression,
// and the target's head moved by the driver's pose (retarget/head_follow.h); `absolute` the
// driver's curves as they are, head motion and all (the thesis' transfer, aᵏ = M(sᵏ)), for
// comparison.
enum class PoseMode { Still, Follow, Absolute };

// `--pose follow`: how much of the driver's pose the target's head takes (`--pose-strength`), and
// the bounds of its size: a driver who leans into the camera would otherwise grow the target's
// head past its canvas, the held border pinching what is round it.
struct FollowOptions {
  double strength = 1;
  double min_scale = 0.8, max_scale = 1.25;
};

// The driver's pose settings of `animate` and `retarget`.
struct PoseTransfer {
  PoseMode mode = PoseMode::Still;
  int reference = -1;  // the driver frame that stands for the rest (−1: its first)
  // `--reference auto`: the frame most like the target drawing (retarget/reference_frame.h),
  // found by the command, which then sets `reference`.
  bool auto_reference = false;
  HeadPoseOptions head;
  FollowOptions follow;
  bool takes_pose_out() const { return mode != PoseMode::Absolute; }
};

// The rigid points of `curves` (a motion's first frame). Throws UserError for a named curve that
// is not there, or where fewer than 3 points are found (naming which curves it looked for).
std::vector<RigidPoint> rigid_points(const std::vector<Curve>& curves, const std::vector<std::string>& names);

struct HeadPoseFit {
  Affine2 pose;        // first frame → this frame, a similarity
  int inliers = 0;     // rigid points that agree with it
  int points = 0;
};

// The pose taking `rigid`'s points of `first` to theirs in `now` (the same curves, point counts).
HeadPoseFit fit_head_pose(const std::vector<Curve>& first, const std::vector<Curve>& now,
                          const std::vector<RigidPoint>& rigid, const HeadPoseOptions& options);

// Every frame's pose from the motion's first frame (the first's is the identity).
std::vector<HeadPoseFit> motion_poses(const Motion& motion, const HeadPoseOptions& options);

// Every frame's pose from the first as a similarity: the motion's own ("pose" of every frame)
// unless curves are named or a frame has none, when they are fitted (motion_poses).
std::vector<Affine2> head_poses(const Motion& motion, const HeadPoseOptions& options);

// Every frame's pose written into the motion (MotionFrame::pose). Without names, a drawing with
// too few default rigid points gets none and false is returned; named curves that are not
// there, or too few points on them, throw as rigid_points does.
bool add_head_poses(Motion& motion, const HeadPoseOptions& options);

// The motion with the head's pose taken out (`--pose still`): frame k's curves brought back from
// its pose P_k into the first frame's, less what the reference frame r holds beyond the first
// once its own pose is taken out, so that the reference is the rest:
//   ŝᵏ = s⁰ + P_k⁻¹(sᵏ) − P_r⁻¹(sʳ).
// The poses are head_poses'. `reference` is a frame index of the motion; UserError if it has none.
Motion expression_motion(const Motion& motion, int reference, const HeadPoseOptions& options);

// Whether `transfer` takes the head's pose out of a driver drawn with `curves`: --pose still, and
// the curves named, or enough of the default rigid points (a drawing of other features, an arm
// or a tail, has no head: it goes through as it is, and the commands say so).
bool removes_pose(const std::vector<Curve>& curves, const PoseTransfer& transfer);

// One frame's curves as expression_motion makes them, its pose and the reference's fitted here
// (the preview's, frame by frame as the driver is edited): s⁰ + P⁻¹(now) − P_r⁻¹(reference).
std::vector<Curve> expression_curves(const std::vector<Curve>& first, const std::vector<Curve>& now,
                                     const std::vector<Curve>& reference, const HeadPoseOptions& options);
// The same with both poses given (fitted once by a caller that also needs them).
std::vector<Curve> expression_curves(const std::vector<Curve>& first, const std::vector<Curve>& now,
                                     const std::vector<Curve>& reference, const Affine2& now_pose,
                                     const Affine2& reference_pose);

// The motion as `transfer` says it reaches the target: itself (absolute, or no head to take out),
// or expression_motion with the reference (its first frame unless one is given); with the head's
// poses taken out (head_poses; empty where none was) and the reference frame's position, which
// --pose follow puts back on the target.
struct TransferredMotion {
  Motion motion;
  std::vector<Affine2> poses;
  std::size_t reference = 0;
};
TransferredMotion transferred_motion(const Motion& motion, const PoseTransfer& transfer);

// The pose as the motion file writes it: p ↦ scale · R(rotation) · p + translation, rotation
// in degrees (counter-clockwise on the page's axes, x right and y down: towards +y from +x).
MotionPose to_motion_pose(const Affine2& similarity);
Affine2 from_motion_pose(const MotionPose& pose);

}  // namespace rw
