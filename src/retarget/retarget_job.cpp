#include "retarget/retarget_job.h"

#include <algorithm>
#include <cmath>

#include "drawing/drawing_io.h"
#include "io/output_path.h"
#include "io/elapsed.h"
#include "io/user_error.h"
#include "retarget/head_follow.h"
#include "retarget/reference_frame.h"

namespace rw {

namespace {


void check_options(const CrossMapOptions& o) {
  if (!(o.spacing >= 0.5) || !std::isfinite(o.spacing)) throw UserError("--spacing must be at least 0.5 px");
  const MbaOptions& m = o.mba;
  const auto spacing_ok = [](double h) { return h == 0.0 || (h > 0.0 && std::isfinite(h)); };
  if (!spacing_ok(m.coarsest_spacing)) throw UserError("--coarsest must be a positive number of px (or 0: default)");
  if (!spacing_ok(m.finest_spacing)) throw UserError("--finest must be a positive number of px (or 0: default)");
  if (m.coarsest_spacing > 0 && m.finest_spacing > m.coarsest_spacing)
    throw UserError("--finest must not be above --coarsest");
  if (!(m.threshold >= 0) || !std::isfinite(m.threshold)) throw UserError("--threshold must be a finite number >= 0");
}

// The motion's curve names that `d` lacks, in the motion's order.
std::vector<std::string> missing_from(const Motion& motion, const Drawing& d) {
  std::vector<std::string> names;
  for (const Curve& c : motion.frames.front().curves)
    if (!d.find(c.name)) names.push_back(c.name);
  return names;
}

void check_has_motion_curves(const Motion& motion, const Drawing& d, const std::string& motion_path,
                             const std::string& drawing_path) {
  const std::vector<std::string> missing = missing_from(motion, d);
  if (missing.empty()) return;
  const bool one = missing.size() == 1;
  throw file_error(drawing_path, std::string(one ? "no curve " : "no curves ") + quote_names(missing) +
                                     (one ? " (it is in " : " (they are in ") + motion_path +
                                     "; --ignore-unmatched leaves such curves out)");
}

}  // namespace

void follow_driver_pose(const Motion& motion, const TransferredMotion& expression, const PoseTransfer& pose,
                        const CrossMap& map, const Drawing& target, const std::vector<std::string>& keep, Motion& out) {
  const std::vector<Curve>& first = motion.frames.front().curves;
  const HeadCarry carry = head_carry(first, rigid_points(first, pose.head.rigid), map);
  Motion rest_motion = motion;
  rest_motion.frames.resize(1);
  const HeadRegion region = head_region(retarget_motion(rest_motion, map, target, keep).frames.front().curves,
                                        target.width, target.height);
  const Affine2& reference = expression.poses[expression.reference];
  for (size_t k = 0; k < out.frames.size(); ++k)
    follow_curves(out.frames[k].curves, carry_pose(carry, expression.poses[k], reference, pose.follow).similarity(), region);
}

Motion retarget_motion(const Motion& motion, const CrossMap& map, const Drawing& target,
                       const std::vector<std::string>& keep, const std::vector<Curve>* rest) {
  Motion out;
  out.width = target.width;
  out.height = target.height;
  out.fps = motion.fps;
  out.frames.reserve(motion.frames.size());
  for (const MotionFrame& f : motion.frames) {
    MotionFrame g;
    g.index = f.index;
    for (const Curve& c : f.curves) {
      if (std::find(keep.begin(), keep.end(), c.name) == keep.end()) continue;
      Curve m;
      m.name = c.name;
      const Curve* r = nullptr;
      if (rest)
        for (const Curve& k : *rest)
          if (k.name == c.name) r = &k;
      m.points = map.carry(c.name, c.points, r ? &r->points : nullptr);
      g.curves.push_back(std::move(m));
    }
    out.frames.push_back(std::move(g));
  }
  return out;
}

RetargetReport run_retarget_job(const RetargetJob& job) {
  check_output_path(job.output, ".json", "the output motion");
  check_options(job.options);

  RetargetReport rep;
  auto t0 = Clock::now();
  const Motion motion = read_motion(job.motion);
  const Drawing source = read_drawing(job.source);
  const Drawing target = read_drawing(job.target);
  rep.read_ms = ms_since(t0);
  if (source.width != motion.width || source.height != motion.height)
    throw file_error(job.source, "drawing is " + std::to_string(source.width) + "x" + std::to_string(source.height) +
                                     " but the motion " + job.motion + " is " + std::to_string(motion.width) + "x" +
                                     std::to_string(motion.height) + " (it must be the drawing of the motion's frame 0)");
  if (motion.frames.empty()) throw file_error(job.motion, "no frames");

  // A motion curve is retargeted when both drawings have it: the map is fitted on the pairs,
  // and the target's drawing is what the warp will hold the mapped curve against.
  std::vector<std::string> keep;
  if (job.options.ignore_unmatched) {
    for (const Curve& c : motion.frames.front().curves) {
      if (source.find(c.name) && target.find(c.name))
        keep.push_back(c.name);
      else
        rep.dropped.push_back(c.name);
    }
  } else {
    check_has_motion_curves(motion, source, job.motion, job.source);
    check_has_motion_curves(motion, target, job.motion, job.target);
    for (const Curve& c : motion.frames.front().curves) keep.push_back(c.name);
  }
  if (keep.empty())
    throw file_error(job.motion, "no curve of it is in both " + job.source + " and " + job.target);

  t0 = Clock::now();
  const CrossMap map = fit_cross_map(source, target, job.source, job.target, job.options);
  rep.fit_ms = ms_since(t0);
  rep.unmatched = map.unmatched;
  rep.reversed = map.reversed;
  rep.pairs = map.points;
  rep.levels = map.displacement.levels();
  rep.coarsest_spacing = map.displacement.coarsest_spacing();
  rep.finest_spacing = map.displacement.finest_spacing();
  rep.max_residual = map.displacement.max_residual();

  t0 = Clock::now();
  rep.pose_removed = removes_pose(motion.frames.front().curves, job.pose);
  PoseTransfer pose = job.pose;
  if (pose.auto_reference && pose.takes_pose_out()) rep.reference = pose.reference = reference_like_target(motion, target);
  const TransferredMotion expression = transferred_motion(motion, pose);
  Motion out = retarget_motion(expression.motion, map, target, keep, &motion.frames.front().curves);
  if (rep.pose_removed && pose.mode == PoseMode::Follow) follow_driver_pose(motion, expression, pose, map, target, keep, out);
  rep.map_ms = ms_since(t0);
  rep.frames = int(out.frames.size());
  rep.curves = int(out.frames.front().curves.size());
  rep.width = out.width;
  rep.height = out.height;
  for (const Curve& c : out.frames.front().curves) rep.points_per_frame += c.points.size();
  for (const MotionFrame& f : out.frames)
    for (const Curve& c : f.curves)
      for (const glm::dvec2& p : c.points)
        rep.outside += !(p.x >= 0 && p.y >= 0 && p.x <= out.width - 1.0 && p.y <= out.height - 1.0);

  t0 = Clock::now();
  write_motion(job.output, out);
  rep.write_ms = ms_since(t0);
  return rep;
}

}  // namespace rw
