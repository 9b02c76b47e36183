#include "retarget/reference_frame.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "drawing/resample.h"
#include "retarget/cross_map.h"
#include "io/user_error.h"
#include "track/robust_fit.h"

namespace rw {

namespace {

constexpr int kPointsPerCurve = 16;

// The points of `curves` that `target` has too, each curve resampled, in `target`'s order.
std::vector<glm::dvec2> common_points(const std::vector<Curve>& curves, const Drawing& target) {
  std::vector<glm::dvec2> out;
  for (const Curve& t : target.curves) {
    const auto c = std::find_if(curves.begin(), curves.end(), [&](const Curve& k) { return k.name == t.name; });
    if (c == curves.end()) continue;
    std::vector<glm::dvec2> p =
        c->points.size() == 1 ? c->points : resample_by_arc_length(c->points, t.closed, kPointsPerCurve);
    // An open curve drawn the other way round on the target is paired end to end, as the map does.
    if (runs_the_other_way(*c, t)) std::reverse(p.begin(), p.end());
    out.insert(out.end(), p.begin(), p.end());
  }
  return out;
}

}  // namespace

std::vector<double> likeness_to_target(const Motion& motion, const Drawing& target) {
  std::vector<double> out;
  if (motion.frames.empty()) return out;
  const std::vector<Curve>& first = motion.frames.front().curves;
  std::vector<glm::dvec2> t;
  // The target's own curves, in the same order and counts as the driver's common points.
  for (const Curve& c : target.curves) {
    const auto in = std::find_if(first.begin(), first.end(), [&](const Curve& k) { return k.name == c.name; });
    if (in == first.end()) continue;
    const std::vector<glm::dvec2> p = in->points.size() == 1 ? std::vector<glm::dvec2>{c.points.front()}
                                                             : resample_by_arc_length(c.points, c.closed, kPointsPerCurve);
    t.insert(t.end(), p.begin(), p.end());
  }
  if (t.empty()) throw UserError("--reference auto: the driver and the target drawing share no curve");
  const double spread = rms_spread(t);
  for (const MotionFrame& f : motion.frames) {
    const std::vector<glm::dvec2> s = common_points(f.curves, target);
    const Affine2 onto = fit_similarity(s, t);
    double e = 0;
    for (size_t i = 0; i < s.size(); ++i) e += glm::dot(onto(s[i]) - t[i], onto(s[i]) - t[i]);
    out.push_back(std::sqrt(e / double(s.size())) / std::max(spread, 1e-9));
  }
  return out;
}

int reference_like_target(const Motion& motion, const Drawing& target) {
  const std::vector<double> score = likeness_to_target(motion, target);
  if (score.empty()) throw UserError("--reference auto: the driver has no frames");
  return motion.frames[size_t(std::min_element(score.begin(), score.end()) - score.begin())].index;
}

}  // namespace rw
