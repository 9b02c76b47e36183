#include "track/curve_shape.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>
#include <glm/geometric.hpp>

namespace rw {

namespace {

double cross(glm::dvec2 a, glm::dvec2 b) { return a.x * b.y - a.y * b.x; }

bool segments_cross(glm::dvec2 a, glm::dvec2 b, glm::dvec2 c, glm::dvec2 d) {
  const double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a), d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
  return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

// The region's linear part with the curve's singular values clamped to the allowed range of it.
glm::dmat2 clamp_scale(const glm::dmat2& m, double region_scale, const CurveShapeOptions& o) {
  Eigen::Matrix2d a;
  a << m[0][0], m[1][0], m[0][1], m[1][1];
  Eigen::JacobiSVD<Eigen::Matrix2d> svd(a, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector2d s = svd.singularValues();
  for (int i = 0; i < 2; ++i) s(i) = std::clamp(s(i), o.min_scale * region_scale, o.max_scale * region_scale);
  const Eigen::Matrix2d b = svd.matrixU() * s.asDiagonal() * svd.matrixV().transpose();
  return glm::dmat2(b(0, 0), b(1, 0), b(0, 1), b(1, 1));
}

}  // namespace

int self_crossings(const std::vector<glm::dvec2>& p, bool closed) {
  const int n = int(p.size()), segs = closed ? n : n - 1;
  int count = 0;
  for (int a = 0; a < segs; ++a)
    for (int b = a + 1; b < segs; ++b) {
      const int a1 = (a + 1) % n, b1 = (b + 1) % n;
      if (a1 == b || b1 == a) continue;
      count += segments_cross(p[size_t(a)], p[size_t(a1)], p[size_t(b)], p[size_t(b1)]);
    }
  return count;
}

bool gaps_within(const std::vector<glm::dvec2>& key, const std::vector<glm::dvec2>& p, bool closed, double lo,
                 double hi) {
  const size_t n = p.size(), segs = closed ? n : n - 1;
  for (size_t i = 0; i < segs && n >= 2; ++i) {
    const double k = glm::length(key[(i + 1) % n] - key[i]), g = glm::length(p[(i + 1) % n] - p[i]);
    if (k < 1e-9) continue;
    if (g < lo * k || g > hi * k) return false;
  }
  return true;
}

bool shape_acceptable(const std::vector<glm::dvec2>& key, const std::vector<glm::dvec2>& p, bool closed,
                      const CurveShapeOptions& o) {
  return self_crossings(p, closed) <= self_crossings(key, closed) && gaps_within(key, p, closed, o.min_gap, o.max_gap);
}

CurveShape fit_curve_shape(const std::vector<glm::dvec2>& key, const std::vector<glm::dvec2>& measured,
                           const std::vector<double>& weights, bool closed, const Affine2& region,
                           const CurveShapeOptions& o) {
  const int n = int(key.size());
  CurveShape out;
  double sw = 0;
  for (double w : weights) sw += w;
  // The curve's spread, for the ridge's scale.
  glm::dvec2 mean(0.0);
  for (const glm::dvec2& p : key) mean += p;
  mean /= double(std::max(1, n));
  double spread = 0;
  for (const glm::dvec2& p : key) spread += glm::dot(p - mean, p - mean);
  spread /= double(std::max(1, n));
  if (sw < 1e-9) {
    out.motion = region;
  } else {
    out.motion = fit_affine_towards(key, measured, weights, region.linear, o.ridge * std::max(spread, 1.0) * std::max(sw, 1.0));
    out.motion.linear = clamp_scale(out.motion.linear, region.scale(), o);
    if (glm::determinant(out.motion.linear) <= 0) out.motion.linear = region.linear;
    // The shift again for the clamped map: through the weighted means.
    glm::dvec2 mk(0.0), mm(0.0);
    for (int i = 0; i < n; ++i) {
      mk += weights[size_t(i)] * key[size_t(i)];
      mm += weights[size_t(i)] * measured[size_t(i)];
    }
    out.motion.shift = mm / sw - out.motion.linear * (mk / sw);
  }
  std::vector<glm::dvec2> base(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) base[size_t(i)] = out.motion(key[size_t(i)]);
  // The residual: Σ w |x − r|² + stretch Σ |Δx|² + bend Σ |Δ²x|² + a trace of Σ |x|², which
  // keeps it defined where no point is measured.
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(n, n) * 1e-6;
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n, 2);
  for (int i = 0; i < n; ++i) {
    const double w = weights[size_t(i)];
    A(i, i) += w;
    rhs(i, 0) = w * (measured[size_t(i)].x - base[size_t(i)].x);
    rhs(i, 1) = w * (measured[size_t(i)].y - base[size_t(i)].y);
  }
  auto add_difference = [&](const std::vector<std::pair<int, double>>& taps, double weight) {
    for (const auto& [i, a] : taps)
      for (const auto& [j, b] : taps) A(i, j) += weight * a * b;
  };
  for (int i = 0; i < n; ++i) {
    if (closed || i + 1 < n) add_difference({{i, -1.0}, {(i + 1) % n, 1.0}}, o.stretch);
    if (closed ? n >= 3 : (i >= 1 && i + 1 < n)) add_difference({{(i + n - 1) % n, 1.0}, {i, -2.0}, {(i + 1) % n, 1.0}}, o.bend);
  }
  const Eigen::MatrixXd x = A.ldlt().solve(rhs);
  auto acceptable = [&](const std::vector<glm::dvec2>& p) { return n < 2 || shape_acceptable(key, p, closed, o); };
  for (double s : {1.0, 0.5, 0.25, 0.0}) {
    out.points.assign(size_t(n), glm::dvec2(0.0));
    for (int i = 0; i < n; ++i) out.points[size_t(i)] = base[size_t(i)] + s * glm::dvec2(x(i, 0), x(i, 1));
    out.residual_scale = s;
    if (acceptable(out.points)) return out;
  }
  // The curve's own map breaks it too (squeezed past the gaps' range): the region's rotation and
  // scale with the curve's own shift, which keeps every gap's ratio at the region's scale.
  glm::dvec2 centre(0.0), now(0.0);
  for (int i = 0; i < n; ++i) {
    centre += key[size_t(i)];
    now += out.points[size_t(i)];
  }
  out.motion.linear = region.linear;
  out.motion.shift = now / double(n) - region.linear * (centre / double(n));
  for (int i = 0; i < n; ++i) out.points[size_t(i)] = out.motion(key[size_t(i)]);
  return out;
}

}  // namespace rw
