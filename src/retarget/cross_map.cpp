#include "retarget/cross_map.h"

#include <algorithm>

#include <glm/geometric.hpp>

#include "drawing/resample.h"
#include "track/robust_fit.h"
#include "io/user_error.h"

namespace rw {

namespace {

// `d` without the curves `other` does not name, their names appended to `dropped`.
Drawing common_curves(const Drawing& d, const Drawing& other, std::vector<std::string>& dropped) {
  Drawing out = d;
  out.curves.clear();
  for (const Curve& c : d.curves) {
    if (other.find(c.name))
      out.curves.push_back(c);
    else
      dropped.push_back(c.name);
  }
  return out;
}

// Whether p is inside the closed polygon (even-odd).
bool inside(const std::vector<glm::dvec2>& polygon, glm::dvec2 p) {
  bool in = false;
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const glm::dvec2 a = polygon[i], b = polygon[j];
    if ((a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y)) in = !in;
  }
  return in;
}

}  // namespace

CrossMap fit_cross_map(const Drawing& source, const Drawing& target_as_drawn, const std::string& source_path,
                       const std::string& target_path, const CrossMapOptions& options) {
  CrossMap map;
  Drawing target = target_as_drawn;
  for (Curve& b : target.curves) {
    const Curve* a = source.find(b.name);
    if (a && runs_the_other_way(*a, b)) {
      std::reverse(b.points.begin(), b.points.end());
      map.reversed.push_back(b.name);
    }
  }
  std::vector<CurvePair> pairs;
  if (options.ignore_unmatched) {
    const Drawing s = common_curves(source, target, map.unmatched);
    const Drawing t = common_curves(target, source, map.unmatched);
    pairs = pair_curves(s, t, source_path, target_path, options.spacing);
  } else {
    pairs = pair_curves(source, target, source_path, target_path, options.spacing);
  }
  if (pairs.empty()) throw file_error(target_path, "no curve of it has a name that " + source_path + " has too");

  std::vector<glm::dvec2> points, values;
  for (const CurvePair& p : pairs) {
    map.paired.push_back(p.name);
    if (p.closed && p.from.size() >= 3)
      map.closed_linear.emplace_back(p.name, fit_affine_towards(p.from, p.to, std::vector<double>(p.from.size(), 1.0), glm::dmat2(1.0), 0.0).linear);
    for (std::size_t i = 0; i < p.from.size(); ++i) {
      points.push_back(p.from[i]);
      values.push_back(p.to[i] - p.from[i]);
    }
  }
  map.points = points.size();
  map.displacement = MultilevelBspline::fit(points, values, glm::dvec2(0.0),
                                            glm::dvec2(source.width - 1.0, source.height - 1.0), options.mba);
  return map;
}

std::vector<glm::dvec2> CrossMap::carry(const std::string& name, const std::vector<glm::dvec2>& now,
                                        const std::vector<glm::dvec2>* rest) const {
  std::vector<glm::dvec2> out;
  out.reserve(now.size());
  const auto linear = std::find_if(closed_linear.begin(), closed_linear.end(), [&](const auto& c) { return c.first == name; });
  if (linear == closed_linear.end() || !rest || rest->size() != now.size()) {
    for (const glm::dvec2& p : now) out.push_back((*this)(p));
    return out;
  }
  // The curve's move as a whole, its centroid's, is the face's to scale; only its change of shape
  // is the curve's own.
  glm::dvec2 c0(0.0), c(0.0);
  for (std::size_t i = 0; i < now.size(); ++i) c0 += (*rest)[i], c += now[i];
  c0 /= double(now.size());
  c /= double(now.size());
  const glm::dvec2 moved = c - c0, whole = (*this)(c) - (*this)(c0);
  std::vector<glm::dvec2> contour = *rest;
  for (glm::dvec2& p : contour) p += moved;
  for (std::size_t i = 0; i < now.size(); ++i) {
    const glm::dvec2 at = (*this)((*rest)[i]), by_map = (*this)(now[i]) - at;
    if (inside(contour, now[i])) {
      out.push_back(at + by_map);
      continue;
    }
    // M's displacement, no longer than the curve's own proportion would make it.
    const double own = glm::length(whole + linear->second * (now[i] - (*rest)[i] - moved)), m = glm::length(by_map);
    out.push_back(at + (m > own ? by_map * (own / m) : by_map));
  }
  return out;
}

bool runs_the_other_way(const Curve& a, const Curve& b) {
  if (a.closed || b.closed || a.points.size() < 2 || b.points.size() < 2) return false;
  return glm::dot(a.points.back() - a.points.front(), b.points.back() - b.points.front()) < 0;
}

Drawing motion_frame_drawing(const Motion& motion, const MotionFrame& frame, const Drawing& target) {
  Drawing d{motion.width, motion.height, frame.curves};
  for (Curve& c : d.curves)
    if (const Curve* t = target.find(c.name)) {
      c.closed = t->closed;
      c.tear = t->tear;
    }
  return d;
}

}  // namespace rw
