#include "drawing/smooth_curve.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

namespace rw {

namespace {

// Point t ∈ [0, 1] of the centripetal Catmull–Rom segment from p1 to p2 (Barry–Goldman's
// pyramid, knots spaced by the square root of the chord lengths).
glm::dvec2 centripetal(glm::dvec2 p0, glm::dvec2 p1, glm::dvec2 p2, glm::dvec2 p3, double t) {
  const auto knot = [](glm::dvec2 a, glm::dvec2 b) { return std::max(1e-9, std::sqrt(glm::length(b - a))); };
  const double t0 = 0, t1 = t0 + knot(p0, p1), t2 = t1 + knot(p1, p2), t3 = t2 + knot(p2, p3);
  const double u = t1 + t * (t2 - t1);
  const glm::dvec2 a1 = ((t1 - u) * p0 + (u - t0) * p1) / (t1 - t0);
  const glm::dvec2 a2 = ((t2 - u) * p1 + (u - t1) * p2) / (t2 - t1);
  const glm::dvec2 a3 = ((t3 - u) * p2 + (u - t2) * p3) / (t3 - t2);
  const glm::dvec2 b1 = ((t2 - u) * a1 + (u - t0) * a2) / (t2 - t0);
  const glm::dvec2 b2 = ((t3 - u) * a2 + (u - t1) * a3) / (t3 - t1);
  return ((t2 - u) * b1 + (u - t1) * b2) / (t2 - t1);
}

}  // namespace

std::vector<glm::dvec2> smooth_curve_points(const Curve& c, int per_segment, double max_chord) {
  const std::vector<glm::dvec2>& p = c.points;
  const int n = int(p.size());
  if (n < 3 || per_segment < 1) return p;
  const auto corner = [&](int i) { return std::binary_search(c.corners.begin(), c.corners.end(), i); };
  const int segments = c.closed ? n : n - 1;
  const auto at = [&](int i) { return c.closed ? p[size_t((i % n + n) % n)] : p[size_t(std::clamp(i, 0, n - 1))]; };
  std::vector<glm::dvec2> out;
  out.reserve(size_t(segments) * per_segment + 1);
  for (int s = 0; s < segments; ++s) {
    const int i1 = s, i2 = s + 1;
    const glm::dvec2 p1 = at(i1), p2 = at(i2);
    // At an open end or a corner the neighbour beyond is the reflection of the one inside, so the
    // curve leaves the point along its chord: a corner stays a corner.
    const bool end1 = (!c.closed && i1 == 0) || corner(i1 % n);
    const bool end2 = (!c.closed && i2 == n - 1) || corner(i2 % n);
    const glm::dvec2 p0 = end1 ? 2.0 * p1 - p2 : at(i1 - 1);
    const glm::dvec2 p3 = end2 ? 2.0 * p2 - p1 : at(i2 + 1);
    out.push_back(p1);
    const double chord = glm::length(p2 - p1);
    const bool repeated = chord < 1e-12;  // nothing between: the point again
    // The straight chord stands for the arc's length: within a few per cent on a drawn curve.
    int steps = per_segment;
    if (max_chord > 0 && !repeated) steps = std::max(steps, int(std::ceil(std::min(chord / max_chord, 1e6))));
    for (int k = 1; k < steps; ++k) out.push_back(repeated ? p1 : centripetal(p0, p1, p2, p3, double(k) / steps));
  }
  if (!c.closed) out.push_back(p.back());
  return out;
}

Drawing smoothed(Drawing d, int per_segment) {
  for (Curve& c : d.curves) {
    const bool kept = c.points.size() >= 3 && per_segment >= 1;
    c.points = smooth_curve_points(c, per_segment);
    if (kept)
      for (int& k : c.corners) k *= per_segment;  // the same points, at their new indices
  }
  return d;
}

std::vector<glm::dvec2> curve_as_drawn(const Curve& curve) { return smooth_curve_points(curve, 16, 1.0); }

}  // namespace rw
