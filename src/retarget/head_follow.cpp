#include "retarget/head_follow.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>
#include <glm/mat2x2.hpp>

namespace rw {

namespace {

constexpr double kDegrees = 180.0 / std::numbers::pi;

glm::dvec2 centroid(const std::vector<glm::dvec2>& p) {
  glm::dvec2 c(0.0);
  for (const glm::dvec2& q : p) c += q;
  return p.empty() ? c : c / double(p.size());
}

// Where the ray from the region's centre through the ellipse-space direction u (|u| = 1) leaves
// the box, in the ellipse's radii.
double border_radius(const HeadRegion& r, glm::dvec2 u) {
  double out = 1e300;
  for (int k = 0; k < 2; ++k) {
    const double step = r.radii[k] * u[k];
    if (step > 0) out = std::min(out, (r.hi[k] - r.centre[k]) / step);
    if (step < 0) out = std::min(out, (r.lo[k] - r.centre[k]) / step);
  }
  return out;
}

}  // namespace

Affine2 HeadMove::similarity(double f) const {
  const double a = angle * f / kDegrees, s = std::pow(scale, f);
  Affine2 out;
  out.linear = glm::dmat2(s * std::cos(a), s * std::sin(a), -s * std::sin(a), s * std::cos(a));
  out.shift = centre + shift * f - out.linear * centre;
  return out;
}

HeadCarry head_carry(const std::vector<Curve>& driver0, const std::vector<RigidPoint>& rigid, const CrossMap& map) {
  std::vector<glm::dvec2> d, t;
  for (const RigidPoint& r : rigid) {
    d.push_back(driver0.at(r.curve).points.at(r.point));
    t.push_back(map(d.back()));
  }
  HeadCarry c;
  c.driver_centre = centroid(d);
  c.target_centre = map(c.driver_centre);
  const double sd = rms_spread(d);
  c.size_ratio = sd > 0 ? rms_spread(t) / sd : 1;
  return c;
}

HeadMove carry_pose(const HeadCarry& carry, const Affine2& now, const Affine2& reference, const FollowOptions& o) {
  const Affine2 q = reference.inverse().then(now);
  const MotionPose p = to_motion_pose(q);
  // How far the reference frame's head centre moves from there to now.
  const glm::dvec2 c = reference(carry.driver_centre);
  HeadMove m;
  m.angle = p.rotation * o.strength;
  m.scale = std::clamp(std::pow(p.scale, o.strength), o.min_scale, o.max_scale);
  m.shift = (q(c) - c) * carry.size_ratio * o.strength;
  m.centre = carry.target_centre;
  return m;
}

double HeadRegion::weight(glm::dvec2 p) const {
  const glm::dvec2 u = (p - centre) / radii;
  const double rho = glm::length(u);
  if (rho <= 1) return 1;
  const double end = std::min(1 + reach, border_radius(*this, u / rho));
  if (rho >= end) return 0;
  const double t = (rho - 1) / (end - 1);
  return 1 - t * t * (3 - 2 * t);
}

HeadRegion HeadRegion::scaled(double sx, double sy) const {
  auto on = [&](glm::dvec2 p) { return glm::dvec2((p.x + 0.5) * sx - 0.5, (p.y + 0.5) * sy - 0.5); };
  HeadRegion r = *this;
  r.centre = on(centre);
  r.radii = radii * glm::dvec2(sx, sy);
  r.lo = on(lo);
  r.hi = on(hi);
  return r;
}

HeadRegion head_region(const std::vector<Curve>& rest, int width, int height) {
  HeadRegion r;
  r.lo = glm::dvec2(2.0);
  r.hi = glm::max(glm::dvec2(width - 3.0, height - 3.0), r.lo + 1e-3);
  glm::dvec2 lo(1e300), hi(-1e300);
  for (const Curve& c : rest)
    for (const glm::dvec2& p : c.points) lo = glm::min(lo, p), hi = glm::max(hi, p);
  if (lo.x > hi.x) {  // no points: a region of nothing
    r.centre = 0.5 * (r.lo + r.hi);
    r.radii = glm::dvec2(1e-3);
    return r;
  }
  r.centre = glm::clamp(0.5 * (lo + hi), r.lo + 1.0, r.hi - 1.0);
  r.radii = glm::max(0.5 * (hi - lo) * 1.2, glm::dvec2(1.0));
  // The nearest side, along the axes (where the ellipse meets the box first).
  const glm::dvec2 room = glm::min(r.centre - r.lo, r.hi - r.centre);
  const double fits = std::min(room.x / r.radii.x, room.y / r.radii.y);
  if (fits < 1.3) r.radii *= fits / 1.3;
  return r;
}

Affine2 on_scaled_canvas(const Affine2& s, double sx, double sy) {
  // A(p) = diag(sx, sy)·p + (0.5·sx − 0.5, 0.5·sy − 0.5).
  const Affine2 a{glm::dmat2(sx, 0, 0, sy), glm::dvec2(0.5 * sx - 0.5, 0.5 * sy - 0.5)};
  return a.inverse().then(s).then(a);
}

glm::dvec2 follow_point(glm::dvec2 p, const Affine2& s, const HeadRegion& region) {
  return p + region.weight(p) * (s(p) - p);
}

void follow_curves(std::vector<Curve>& curves, const Affine2& s, const HeadRegion& region) {
  for (Curve& c : curves)
    for (glm::dvec2& p : c.points) p = follow_point(p, s, region);
}

Field follow_field(const Field& expression, const Affine2& s, const HeadRegion& region, std::size_t* unresolved) {
  Field out = expression;
  if (unresolved) *unresolved = 0;
  auto t = [&](glm::dvec2 x) { return follow_point(x, s, region); };
  constexpr double h = 1e-3;  // px, for the Jacobian by central differences
  for (int j = 0; j < out.ny; ++j)
    for (int i = 0; i < out.nx; ++i) {
      const glm::dvec2 q(out.origin_x + i * out.step, out.origin_y + j * out.step);
      // T(x) = q by Newton from q.
      glm::dvec2 x = q;
      bool found = false;
      for (int it = 0; it < 30; ++it) {
        const glm::dvec2 r = t(x) - q;
        if (glm::length(r) < 1e-4) {
          found = true;
          break;
        }
        const glm::dvec2 dx = (t(x + glm::dvec2(h, 0)) - t(x - glm::dvec2(h, 0))) / (2 * h);
        const glm::dvec2 dy = (t(x + glm::dvec2(0, h)) - t(x - glm::dvec2(0, h))) / (2 * h);
        const glm::dmat2 j_t(dx, dy);
        if (std::abs(glm::determinant(j_t)) < 1e-9) break;
        x -= glm::inverse(j_t) * r;
      }
      if (!found && unresolved) ++*unresolved;
      const glm::vec2 e = expression.sample(float(x.x), float(x.y));
      out.at(i, j) = glm::vec2(float(x.x - q.x) + e.x, float(x.y - q.y) + e.y);
    }
  return out;
}

}  // namespace rw
