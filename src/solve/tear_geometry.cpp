#include "solve/tear_geometry.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include <glm/geometric.hpp>

namespace rw {

bool segment_cuts_edge(glm::dvec2 a, glm::dvec2 b, glm::dvec2 p, glm::dvec2 q) {
  const glm::dvec2 r = b - a, s = q - p;
  const double den = r.x * s.y - r.y * s.x;
  const glm::dvec2 ap = p - a;
  if (std::abs(den) < 1e-12) {
    if (std::abs(ap.x * r.y - ap.y * r.x) > 1e-12) return false;  // parallel, apart
    const double rr = glm::dot(r, r);
    const double t0 = glm::dot(p - a, r) / rr, t1 = glm::dot(q - a, r) / rr;
    return std::max(t0, t1) >= 0 && std::min(t0, t1) < 1;  // collinear overlap
  }
  const double t = (ap.x * s.y - ap.y * s.x) / den;
  const double u = (ap.x * r.y - ap.y * r.x) / den;
  return t >= 0 && t < 1 && u >= 0 && u <= 1;
}

bool segment_meets_cell(glm::dvec2 p, glm::dvec2 q, int i, int j) {
  double t0 = 0, t1 = 1;
  const glm::dvec2 d = q - p;
  const double lo[2] = {double(i), double(j)}, hi[2] = {double(i + 1), double(j + 1)};
  for (int k = 0; k < 2; ++k) {
    const double pk = k ? p.y : p.x, dk = k ? d.y : d.x;
    if (std::abs(dk) < 1e-15) {
      if (pk < lo[k] || pk > hi[k]) return false;
      continue;
    }
    double a = (lo[k] - pk) / dk, b = (hi[k] - pk) / dk;
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    if (t0 > t1) return false;
  }
  return true;
}

bool segments_meet(glm::dvec2 a, glm::dvec2 b, glm::dvec2 p, glm::dvec2 q) {
  const auto orient = [](glm::dvec2 o, glm::dvec2 u, glm::dvec2 v) {
    const double c = (u.x - o.x) * (v.y - o.y) - (u.y - o.y) * (v.x - o.x);
    return c > 1e-12 ? 1 : (c < -1e-12 ? -1 : 0);
  };
  const int o1 = orient(a, b, p), o2 = orient(a, b, q), o3 = orient(p, q, a), o4 = orient(p, q, b);
  if (o1 != o2 && o3 != o4) return true;
  const auto on = [](glm::dvec2 u, glm::dvec2 v, glm::dvec2 w) {
    return std::min(u.x, v.x) - 1e-12 <= w.x && w.x <= std::max(u.x, v.x) + 1e-12 &&
           std::min(u.y, v.y) - 1e-12 <= w.y && w.y <= std::max(u.y, v.y) + 1e-12;
  };
  return (o1 == 0 && on(a, b, p)) || (o2 == 0 && on(a, b, q)) || (o3 == 0 && on(p, q, a)) || (o4 == 0 && on(p, q, b));
}

}  // namespace rw
