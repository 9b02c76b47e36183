#include "retarget/head_pose.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include "io/user_error.h"

namespace rw {

namespace {

bool starts_with(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

// The default rigid points (the header's), however few.
std::vector<RigidPoint> default_rigid_points(const std::vector<Curve>& curves) {
  std::vector<RigidPoint> out, brows;
  for (size_t c = 0; c < curves.size(); ++c) {
    const Curve& k = curves[c];
    const size_t n = k.points.size();
    if (n == 0) continue;
    if (starts_with(k.name, "nose")) {
      // Its middle point only: a nose's line of nostrils widens with a smile or a sneer (by 40 %
      // on Megamind shot 4, frames 230–243), and five points of it outvoted the eyes' corners.
      out.push_back({c, n / 2});
    } else if (starts_with(k.name, "brow") && !k.closed) {
      brows.push_back({c, 0});
      if (n > 1) brows.push_back({c, n - 1});
    } else if (starts_with(k.name, "eye")) {
      // The corners: the two points farthest apart, whether the eye is drawn closed or as an open
      // lid (and a motion, which keeps no flags, reads every curve as open).
      size_t a = 0, b = 0;
      for (size_t i = 0; i < n; ++i)
        for (size_t j = i + 1; j < n; ++j)
          if (glm::distance(k.points[i], k.points[j]) > glm::distance(k.points[a], k.points[b])) a = i, b = j;
      out.push_back({c, a});
      if (b != a) out.push_back({c, b});
    }
  }
  // The brows' ends only where the eyes and nose give too few: brows are expression first. On
  // Megamind shot 4 both rise and fall together by 14–26 px against the eyes (frames 233–269), a
  // motion as rigid among its four ends as the head's, and RANSAC took it for the head's in turn.
  if (out.size() < 3) out.insert(out.end(), brows.begin(), brows.end());
  return out;
}

bool has_default_rigid_points(const std::vector<Curve>& curves) { return default_rigid_points(curves).size() >= 3; }

// s⁰ + P⁻¹(now) − P_r⁻¹(reference), `back` and `back_r` the two inverse poses.
std::vector<Curve> expression_of(const std::vector<Curve>& first, const std::vector<Curve>& now,
                                 const std::vector<Curve>& reference, const Affine2& back, const Affine2& back_r) {
  std::vector<Curve> out = now;
  for (size_t c = 0; c < out.size(); ++c)
    for (size_t i = 0; i < out[c].points.size(); ++i)
      out[c].points[i] = first[c].points[i] + back(now[c].points[i]) - back_r(reference[c].points[i]);
  return out;
}

// The position in the motion of the frame with index `reference`; UserError if it has none.
size_t frame_position(const Motion& motion, int reference) {
  const auto ref = std::find_if(motion.frames.begin(), motion.frames.end(), [&](const MotionFrame& f) { return f.index == reference; });
  if (ref == motion.frames.end())
    throw UserError("--reference " + std::to_string(reference) + ": the driver has no such frame (it holds frames " +
                    std::to_string(motion.frames.front().index) + " to " + std::to_string(motion.frames.back().index) + ")");
  return size_t(ref - motion.frames.begin());
}

// expression_motion with its poses found and the reference frame at position r.
Motion expression_with(const Motion& motion, size_t r, const std::vector<Affine2>& poses) {
  Motion out = motion;
  const std::vector<Curve>& first = motion.frames.front().curves;
  const Affine2 back_r = poses[r].inverse();
  for (size_t k = 0; k < motion.frames.size(); ++k) {
    out.frames[k].curves = expression_of(first, motion.frames[k].curves, motion.frames[r].curves, poses[k].inverse(), back_r);
    out.frames[k].pose.reset();  // what is left has no pose
  }
  return out;
}

}  // namespace

std::vector<RigidPoint> rigid_points(const std::vector<Curve>& curves, const std::vector<std::string>& names) {
  std::vector<RigidPoint> out;
  if (!names.empty()) {
    for (const std::string& n : names) {
      const auto it = std::find_if(curves.begin(), curves.end(), [&](const Curve& c) { return c.name == n; });
      if (it == curves.end()) throw UserError("--rigid: no curve \"" + n + "\" in the driver's drawing");
      for (size_t i = 0; i < it->points.size(); ++i) out.push_back({size_t(it - curves.begin()), i});
    }
  } else {
    out = default_rigid_points(curves);
  }
  if (out.size() < 3)
    throw UserError(names.empty() ? "the driver's drawing has fewer than 3 points on curves named brow…, eye… or nose… "
                                    "to find the head's pose from: name the curves that move with the head (--rigid NAME,...)"
                                  : "--rigid: fewer than 3 points on the curves named");
  return out;
}

HeadPoseFit fit_head_pose(const std::vector<Curve>& first, const std::vector<Curve>& now,
                          const std::vector<RigidPoint>& rigid, const HeadPoseOptions& options) {
  std::vector<glm::dvec2> src, dst;
  for (const RigidPoint& r : rigid) {
    src.push_back(first.at(r.curve).points.at(r.point));
    dst.push_back(now.at(r.curve).points.at(r.point));
  }
  const RansacFit fit = ransac_similarity(src, dst, std::max(0.5, options.threshold * rms_spread(src)), options.iterations);
  return {fit.motion, fit.inliers, int(src.size())};
}

std::vector<HeadPoseFit> motion_poses(const Motion& motion, const HeadPoseOptions& options) {
  std::vector<HeadPoseFit> out;
  if (motion.frames.empty()) return out;
  const std::vector<Curve>& first = motion.frames.front().curves;
  const std::vector<RigidPoint> rigid = rigid_points(first, options.rigid);
  for (const MotionFrame& f : motion.frames) out.push_back(fit_head_pose(first, f.curves, rigid, options));
  return out;
}

std::vector<Affine2> head_poses(const Motion& motion, const HeadPoseOptions& options) {
  std::vector<Affine2> poses;
  const bool stored = options.rigid.empty() &&
                      std::all_of(motion.frames.begin(), motion.frames.end(), [](const MotionFrame& f) { return f.pose.has_value(); });
  if (stored) {
    for (const MotionFrame& f : motion.frames) poses.push_back(from_motion_pose(*f.pose));
  } else {
    for (const HeadPoseFit& f : motion_poses(motion, options)) poses.push_back(f.pose);
  }
  return poses;
}

bool add_head_poses(Motion& motion, const HeadPoseOptions& options) {
  if (motion.frames.empty()) return false;
  // A drawing of no face's features (an arm, a tail) has no pose to find.
  if (options.rigid.empty() && !has_default_rigid_points(motion.frames.front().curves)) return false;
  const std::vector<HeadPoseFit> poses = motion_poses(motion, options);
  for (size_t k = 0; k < poses.size(); ++k) motion.frames[k].pose = to_motion_pose(poses[k].pose);
  return true;
}

Motion expression_motion(const Motion& motion, int reference, const HeadPoseOptions& options) {
  if (motion.frames.empty()) return motion;
  return expression_with(motion, frame_position(motion, reference), head_poses(motion, options));
}

std::vector<Curve> expression_curves(const std::vector<Curve>& first, const std::vector<Curve>& now,
                                     const std::vector<Curve>& reference, const HeadPoseOptions& options) {
  const std::vector<RigidPoint> rigid = rigid_points(first, options.rigid);
  return expression_curves(first, now, reference, fit_head_pose(first, now, rigid, options).pose,
                           fit_head_pose(first, reference, rigid, options).pose);
}

std::vector<Curve> expression_curves(const std::vector<Curve>& first, const std::vector<Curve>& now,
                                     const std::vector<Curve>& reference, const Affine2& now_pose,
                                     const Affine2& reference_pose) {
  return expression_of(first, now, reference, now_pose.inverse(), reference_pose.inverse());
}

bool removes_pose(const std::vector<Curve>& curves, const PoseTransfer& transfer) {
  if (!transfer.takes_pose_out()) return false;
  return !transfer.head.rigid.empty() || has_default_rigid_points(curves);
}

TransferredMotion transferred_motion(const Motion& motion, const PoseTransfer& transfer) {
  TransferredMotion out{motion, {}, 0};
  if (motion.frames.empty() || !removes_pose(motion.frames.front().curves, transfer)) return out;
  out.reference = frame_position(motion, transfer.reference >= 0 ? transfer.reference : motion.frames.front().index);
  out.poses = head_poses(motion, transfer.head);
  out.motion = expression_with(motion, out.reference, out.poses);
  return out;
}

MotionPose to_motion_pose(const Affine2& s) {
  // glm is column-major: linear[0] is the image of +x, scale · (cos θ, sin θ).
  MotionPose p;
  p.scale = std::hypot(s.linear[0][0], s.linear[0][1]);
  p.rotation = std::atan2(s.linear[0][1], s.linear[0][0]) * 180.0 / std::numbers::pi;
  p.translation = s.shift;
  return p;
}

Affine2 from_motion_pose(const MotionPose& p) {
  const double a = p.rotation * std::numbers::pi / 180.0, c = p.scale * std::cos(a), s = p.scale * std::sin(a);
  Affine2 out;
  out.linear = glm::dmat2(c, s, -s, c);
  out.shift = p.translation;
  return out;
}

}  // namespace rw
