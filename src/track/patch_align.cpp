#include "track/patch_align.h"

#include <cmath>
#include <map>
#include <vector>

#include <Eigen/Dense>

#include "io/parallel_for.h"
#include "track/gray_pyramid.h"

namespace rw {

void window_moments(const std::vector<double>& v, double& mean, double& sd) {
  double s = 0, q = 0;
  for (double x : v) s += x;
  mean = s / double(v.size());
  for (double x : v) q += (x - mean) * (x - mean);
  sd = std::sqrt(q / double(v.size()));
}

bool patch_in_frame(const GrayFrame& f, glm::dvec2 p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && p.x >= -0.5 && p.y >= -0.5 && p.x <= f.width - 0.5 &&
         p.y <= f.height - 0.5;
}

namespace {

// A window's offsets, row by row, and the Gaussian over it (σ = radius / 1.5: its middle, where
// the point is, counts most), made once per radius: the tracker aligns a few hundred windows a
// frame, and their exp() calls alone took about a millisecond.
struct WindowLayout {
  std::vector<glm::dvec2> offsets;
  std::vector<double> weight;
};

const WindowLayout& window_layout(int r) {
  thread_local std::map<int, WindowLayout> layouts;  // nodes stay put as radii are added
  WindowLayout& l = layouts[r];
  if (l.offsets.empty()) {
    const double s2 = 2 * (r / 1.5) * (r / 1.5);
    for (int j = -r; j <= r; ++j)
      for (int i = -r; i <= r; ++i) {
        l.offsets.emplace_back(i, j);
        l.weight.push_back(std::exp(-(i * i + j * j) / s2));
      }
  }
  return l;
}

}  // namespace

double zncc(const std::vector<double>& a, const std::vector<double>& b) {
  double am, as, bm, bs;
  window_moments(a, am, as);
  window_moments(b, bm, bs);
  if (as < 1e-6 || bs < 1e-6) return 0;
  double s = 0;
  for (size_t k = 0; k < a.size(); ++k) s += (a[k] - am) * (b[k] - bm);
  return s / (double(a.size()) * as * bs);
}

double patch_zncc(const GrayFrame& ref, glm::dvec2 ref_point, const GrayFrame& frame, glm::dvec2 c,
                  const glm::dmat2& linear, int radius) {
  std::vector<double> t, w;
  for (int j = -radius; j <= radius; ++j)
    for (int i = -radius; i <= radius; ++i) {
      const glm::dvec2 d(i, j);
      t.push_back(sample(ref, ref_point + d));
      w.push_back(sample(frame, c + linear * d));
    }
  return zncc(t, w);
}

PatchFit align_patch(const GrayFrame& ref, glm::dvec2 ref_point, const GrayPyramid& pyramid, glm::dvec2 guess,
                     const glm::dmat2& linear_guess, const PatchAlignOptions& o) {
  const GrayFrame &frame = pyramid.levels[0], &fdx = pyramid.dx[0], &fdy = pyramid.dy[0];
  PatchFit fit;
  fit.position = guess;
  fit.linear = linear_guess;
  const int r = o.radius, n = (2 * r + 1) * (2 * r + 1);
  const WindowLayout& layout = window_layout(r);
  const std::vector<glm::dvec2>& offsets = layout.offsets;
  const std::vector<double>& weight = layout.weight;
  std::vector<double> t(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) t[size_t(k)] = sample(ref, ref_point + offsets[size_t(k)]);
  double tm, ts;
  window_moments(t, tm, ts);
  if (ts < o.min_std || !patch_in_frame(frame, guess)) return fit;
  for (double& v : t) v = (v - tm) / ts;
  std::vector<float> wv(static_cast<size_t>(n)), wx(static_cast<size_t>(n)), wy(static_cast<size_t>(n));
  for (int it = 0; it < o.iterations; ++it) {
    double wm = 0, wq = 0;
    for (int k = 0; k < n; ++k) {
      const glm::dvec2 q = fit.position + fit.linear * offsets[size_t(k)];
      sample3(frame, fdx, fdy, q, wv[size_t(k)], wx[size_t(k)], wy[size_t(k)]);
      wm += wv[size_t(k)];
    }
    wm /= n;
    for (int k = 0; k < n; ++k) wq += (wv[size_t(k)] - wm) * (wv[size_t(k)] - wm);
    const double ws = std::sqrt(wq / n);
    if (ws < 1e-3) return fit;
    // Residual of the normalised windows and its Jacobian j in (c, A), with the window's own
    // mean taken out of each column (the normalisation's first-order effect):
    // Σ w (j − m)(j − m)ᵀ = Σ w j jᵀ − m sᵀ − s mᵀ + (Σ w) m mᵀ, s = Σ w j, m the plain mean of j.
    if (o.translation_only) {
      // The 2 × 2 system of the position alone, A held.
      double hxx = 0, hxy = 0, hyy = 0, gx2 = 0, gy2 = 0, mx = 0, my = 0, sx = 0, sy = 0, sw = 0, se = 0;
      for (int k = 0; k < n; ++k) {
        const double ax = wx[size_t(k)] / ws, ay = wy[size_t(k)] / ws, w = weight[size_t(k)];
        const double e = t[size_t(k)] - (wv[size_t(k)] - wm) / ws;
        mx += ax;
        my += ay;
        hxx += w * ax * ax;
        hxy += w * ax * ay;
        hyy += w * ay * ay;
        sx += w * ax;
        sy += w * ay;
        gx2 += w * e * ax;
        gy2 += w * e * ay;
        sw += w;
        se += w * e;
      }
      mx /= n;
      my /= n;
      hxx += -2 * mx * sx + sw * mx * mx;
      hyy += -2 * my * sy + sw * my * my;
      hxy += -mx * sy - my * sx + sw * mx * my;
      gx2 -= se * mx;
      gy2 -= se * my;
      const double det = hxx * hyy - hxy * hxy;
      if (!(det > 1e-12)) return fit;
      glm::dvec2 dc((hyy * gx2 - hxy * gy2) / det, (hxx * gy2 - hxy * gx2) / det);
      const double len = std::sqrt(dc.x * dc.x + dc.y * dc.y);
      if (len > o.max_step) dc *= o.max_step / len;
      fit.position += dc;
      if (!patch_in_frame(frame, fit.position)) return fit;
      if (std::min(len, o.max_step) < o.epsilon) break;
      continue;
    }
    Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero(), mean = g, sj = g;
    double sw = 0, se = 0;
    for (int k = 0; k < n; ++k) {
      const glm::dvec2 d = offsets[size_t(k)];
      const double ax = wx[size_t(k)] / ws, ay = wy[size_t(k)] / ws, w = weight[size_t(k)];
      Eigen::Matrix<double, 6, 1> j;
      j << ax, ay, ax * d.x, ax * d.y, ay * d.x, ay * d.y;
      const double e = t[size_t(k)] - (wv[size_t(k)] - wm) / ws;
      mean += j;
      H.noalias() += (w * j) * j.transpose();
      sj += w * j;
      g += (w * e) * j;
      sw += w;
      se += w * e;
    }
    mean /= double(n);
    H += -mean * sj.transpose() - sj * mean.transpose() + sw * mean * mean.transpose();
    g -= se * mean;
    // The ridge holds A to its guess, in units of the data term's mean curvature in A.
    const double lambda = o.stiffness * ((H(2, 2) + H(3, 3) + H(4, 4) + H(5, 5)) / 4.0 + 1e-9);
    const glm::dmat2 dA = fit.linear - linear_guess;  // glm is column-major: dA[col][row]
    const double da[4] = {dA[0][0], dA[1][0], dA[0][1], dA[1][1]};  // a11, a12, a21, a22
    for (int q = 0; q < 4; ++q) {
      H(2 + q, 2 + q) += lambda;
      g(2 + q) -= lambda * da[q];
    }
    const Eigen::Matrix<double, 6, 1> step = H.ldlt().solve(g);
    if (!step.allFinite()) return fit;
    glm::dvec2 dc(step(0), step(1));
    const double len = std::sqrt(dc.x * dc.x + dc.y * dc.y);
    const double cut = len > o.max_step ? o.max_step / len : 1.0;
    fit.position += dc * cut;
    fit.linear[0][0] += cut * step(2);
    fit.linear[1][0] += cut * step(3);
    fit.linear[0][1] += cut * step(4);
    fit.linear[1][1] += cut * step(5);
    if (!patch_in_frame(frame, fit.position)) return fit;
    if (len * cut < o.epsilon) break;
  }
  // The template is in t already (normalised, which ZNCC does not see); only the frame's window
  // at the final warp is sampled again.
  std::vector<double> final_window(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) final_window[size_t(k)] = sample(frame, fit.position + fit.linear * offsets[size_t(k)]);
  fit.zncc = zncc(t, final_window);
  fit.aligned = true;
  return fit;
}

std::vector<PatchFit> align_patches(const GrayFrame& ref, const std::vector<PatchRequest>& requests,
                                    const GrayPyramid& frame, const PatchAlignOptions& options, unsigned threads) {
  std::vector<PatchFit> fits(requests.size());
  parallel_for(
      requests.size(),
      [&](size_t i) {
        fits[i] = align_patch(ref, requests[i].ref_point, frame, requests[i].guess, requests[i].linear_guess, options);
      },
      32, threads);
  return fits;
}

}  // namespace rw
