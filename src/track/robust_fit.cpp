#include "track/robust_fit.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace rw {

Affine2 Affine2::inverse() const {
  const glm::dmat2 inv = glm::inverse(linear);
  return {inv, -(inv * shift)};
}

double Affine2::scale() const { return std::sqrt(std::abs(glm::determinant(linear))); }

double rms_spread(const std::vector<glm::dvec2>& points) {
  if (points.empty()) return 0;
  glm::dvec2 mid(0.0);
  for (const glm::dvec2& p : points) mid += p;
  mid /= double(points.size());
  double sum = 0;
  for (const glm::dvec2& p : points) sum += glm::dot(p - mid, p - mid);
  return std::sqrt(sum / double(points.size()));
}

Affine2 fit_similarity(const std::vector<glm::dvec2>& src, const std::vector<glm::dvec2>& dst,
                       const std::vector<double>& weights) {
  double sw = 0;
  glm::dvec2 ms(0.0), md(0.0);
  for (size_t i = 0; i < src.size(); ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    sw += w;
    ms += w * src[i];
    md += w * dst[i];
  }
  Affine2 out;
  if (sw <= 0) return out;
  ms /= sw;
  md /= sw;
  double a = 0, b = 0, q = 0;
  for (size_t i = 0; i < src.size(); ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    const glm::dvec2 p = src[i] - ms, r = dst[i] - md;
    a += w * (p.x * r.x + p.y * r.y);
    b += w * (p.x * r.y - p.y * r.x);
    q += w * (p.x * p.x + p.y * p.y);
  }
  if (q > 1e-12 && (a != 0 || b != 0)) {
    a /= q;
    b /= q;
    out.linear = glm::dmat2(a, b, -b, a);  // columns: (a, b), (−b, a)
  }
  out.shift = md - out.linear * ms;
  return out;
}

RansacFit ransac_similarity(const std::vector<glm::dvec2>& src, const std::vector<glm::dvec2>& dst, double threshold,
                            int iterations, std::uint32_t seed) {
  RansacFit best;
  const size_t n = src.size();
  best.inlier.assign(n, false);
  if (n == 0) return best;
  const double t2 = threshold * threshold;
  auto score = [&](const Affine2& m, std::vector<bool>& in) {
    double cost = 0;
    int count = 0;
    for (size_t i = 0; i < n; ++i) {
      const glm::dvec2 d = m(src[i]) - dst[i];
      const double e = d.x * d.x + d.y * d.y;
      in[i] = e < t2;
      count += in[i];
      cost += std::min(e, t2);
    }
    return std::pair(cost, count);
  };
  std::mt19937 rng(seed);
  std::uniform_int_distribution<size_t> pick(0, n - 1);
  best.motion = fit_similarity(src, dst);
  double best_cost = score(best.motion, best.inlier).first;
  std::vector<bool> in(n);
  for (int it = 0; it < iterations && n >= 2; ++it) {
    const size_t i = pick(rng), j = pick(rng);
    if (i == j) continue;
    const Affine2 m = fit_similarity({src[i], src[j]}, {dst[i], dst[j]});
    const double cost = score(m, in).first;
    if (cost < best_cost) {
      best_cost = cost;
      best.motion = m;
    }
  }
  // Refined by iteratively reweighted least squares with Tukey's biweight, to convergence: a
  // refit on the best sample's inliers depended on which sample that was (two samples that
  // count nearly the same pairs as inliers gave motions a pixel apart, which the tracking after
  // a fast nod then amplified), where the weighted fit's fixed point is the same from any good
  // start. The biweight's constant is 1.5 × the threshold: Tukey's 4.685 σ for σ ≈ 1 px at the
  // tracker's 3 px.
  const double c2 = 2.25 * t2;
  std::vector<double> w(n);
  for (int round = 0; round < 50; ++round) {
    int used = 0;
    for (size_t i = 0; i < n; ++i) {
      const glm::dvec2 d = best.motion(src[i]) - dst[i];
      const double u = (d.x * d.x + d.y * d.y) / c2;
      w[i] = u < 1 ? (1 - u) * (1 - u) : 0.0;
      used += w[i] > 0;
    }
    if (used < 2) break;
    const Affine2 m = fit_similarity(src, dst, w);
    // Converged once the motion moves no point of a 1000 px frame by more than a nanopixel.
    const double change = glm::length(m.shift - best.motion.shift) +
                          1000 * (glm::length(m.linear[0] - best.motion.linear[0]) + glm::length(m.linear[1] - best.motion.linear[1]));
    best.motion = m;
    if (change < 1e-9) break;
  }
  best.inliers = score(best.motion, best.inlier).second;
  return best;
}

Affine2 fit_affine_towards(const std::vector<glm::dvec2>& src, const std::vector<glm::dvec2>& dst,
                           const std::vector<double>& weights, const glm::dmat2& prior, double ridge) {
  double sw = 0;
  glm::dvec2 ms(0.0), md(0.0);
  for (size_t i = 0; i < src.size(); ++i) {
    sw += weights[i];
    ms += weights[i] * src[i];
    md += weights[i] * dst[i];
  }
  Affine2 out;
  out.linear = prior;
  if (sw <= 0) return out;
  ms /= sw;
  md /= sw;
  // linear = (Σ w r pᵀ + ridge·prior)(Σ w p pᵀ + ridge·I)⁻¹ with p, r centred.
  glm::dmat2 rp = ridge * prior, pp(ridge);
  for (size_t i = 0; i < src.size(); ++i) {
    const glm::dvec2 p = src[i] - ms, r = dst[i] - md;
    rp += weights[i] * glm::outerProduct(r, p);
    pp += weights[i] * glm::outerProduct(p, p);
  }
  if (std::abs(glm::determinant(pp)) > 1e-12) out.linear = rp * glm::inverse(pp);
  out.shift = md - out.linear * ms;
  return out;
}

}  // namespace rw
