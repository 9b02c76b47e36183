#include "track/lucas_kanade.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "io/parallel_for.h"

namespace rw {

namespace {

// One point at one level: `v` is where b's window is relative to p (in the level's pixels),
// refined in place. False where the window is too flat.
bool track_level(const GrayFrame& a, const GrayFrame& adx, const GrayFrame& ady, const GrayFrame& b, glm::dvec2 p,
                 glm::dvec2& v, const LucasKanadeOptions& o, double epsilon, double& residual) {
  const int r = o.window / 2, n = o.window * o.window;
  // Scratch kept from call to call: this runs for every point at every level, frame after frame.
  thread_local std::vector<float> t, ix, iy, w;
  t.resize(size_t(n));
  ix.resize(size_t(n));
  iy.resize(size_t(n));
  w.resize(size_t(n));
  sample_window(a, p, r, t.data());
  sample_window(adx, p, r, ix.data());
  sample_window(ady, p, r, iy.data());
  double gxx = 0, gxy = 0, gyy = 0, tm = 0;
  for (int k = 0; k < n; ++k) {
    gxx += double(ix[size_t(k)]) * ix[size_t(k)];
    gxy += double(ix[size_t(k)]) * iy[size_t(k)];
    gyy += double(iy[size_t(k)]) * iy[size_t(k)];
    tm += t[size_t(k)];
  }
  tm /= n;
  const double det = gxx * gyy - gxy * gxy;
  const double min_eig = 0.5 * (gxx + gyy - std::sqrt((gxx - gyy) * (gxx - gyy) + 4 * gxy * gxy));
  if (min_eig / n < o.min_eigen || det <= 0) return false;
  for (int it = 0; it < o.iterations; ++it) {
    sample_window(b, p + v, r, w.data());
    double bm = 0;
    for (int k = 0; k < n; ++k) bm += w[size_t(k)];
    bm /= n;
    double bx = 0, by = 0, res = 0;
    for (int k = 0; k < n; ++k) {
      const double e = (t[size_t(k)] - tm) - (w[size_t(k)] - bm);
      bx += e * ix[size_t(k)];
      by += e * iy[size_t(k)];
      res += std::abs(e);
    }
    residual = res / n;
    const glm::dvec2 step((gyy * bx - gxy * by) / det, (gxx * by - gxy * bx) / det);
    v += step;
    if (std::abs(step.x) < epsilon && std::abs(step.y) < epsilon) break;
  }
  return true;
}

bool inside(const GrayFrame& f, glm::dvec2 p) {
  return p.x >= 0 && p.y >= 0 && p.x <= f.width - 1 && p.y <= f.height - 1 && std::isfinite(p.x) && std::isfinite(p.y);
}

}  // namespace

std::vector<FlowPoint> lucas_kanade(const GrayPyramid& a, const GrayPyramid& b, const std::vector<glm::dvec2>& points,
                                    const std::vector<glm::dvec2>& guesses, const LucasKanadeOptions& o) {
  std::vector<FlowPoint> out(points.size());
  int top = int(std::min(a.levels.size(), b.levels.size())) - 1;
  if (o.levels > 0) top = std::min(top, o.levels - 1);
  parallel_for(points.size(), [&](size_t i) {
    const glm::dvec2 p = points[i], guess = guesses.empty() ? p : guesses[i];
    glm::dvec2 v = (guess - p) / double(1 << top);
    bool ok = inside(a.levels[0], p);
    double residual = 0;
    for (int level = top; level >= 0 && ok; --level) {
      const double scale = 1.0 / double(1 << level);
      const size_t l = size_t(level);
      ok = track_level(a.levels[l], a.dx[l], a.dy[l], b.levels[l], p * scale, v, o, level ? o.coarse_epsilon : o.epsilon,
                       residual);
      if (level > 0) v *= 2.0;
    }
    out[i].position = p + v;
    out[i].found = ok && inside(b.levels[0], out[i].position);
    out[i].residual = residual;
  }, 32, o.threads);
  return out;
}

std::vector<double> forward_backward_error(const GrayPyramid& a, const GrayPyramid& b,
                                           const std::vector<glm::dvec2>& points, const std::vector<FlowPoint>& forward,
                                           const LucasKanadeOptions& o) {
  std::vector<glm::dvec2> there(points.size());
  for (size_t i = 0; i < points.size(); ++i) there[i] = forward[i].position;
  const std::vector<FlowPoint> back = lucas_kanade(b, a, there, points, o);
  std::vector<double> err(points.size(), std::numeric_limits<double>::infinity());
  for (size_t i = 0; i < points.size(); ++i)
    if (forward[i].found && back[i].found) {
      const glm::dvec2 d = back[i].position - points[i];
      err[i] = std::sqrt(d.x * d.x + d.y * d.y);
    }
  return err;
}

std::vector<glm::dvec2> good_features(const GrayFrame& f, int x0, int y0, int x1, int y1, const FeatureOptions& o) {
  x0 = std::clamp(x0, 1, f.width - 1);
  y0 = std::clamp(y0, 1, f.height - 1);
  x1 = std::clamp(x1, x0, f.width - 1);
  y1 = std::clamp(y1, y0, f.height - 1);
  const int w = x1 - x0, h = y1 - y0, r = o.block / 2;
  if (w <= 0 || h <= 0) return {};
  // Gradient products, then their box sums over the block.
  std::vector<double> xx(size_t(w) * size_t(h)), xy(xx.size()), yy(xx.size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double gx = 0.5 * (f.at(x0 + x + 1, y0 + y) - f.at(x0 + x - 1, y0 + y));
      const double gy = 0.5 * (f.at(x0 + x, y0 + y + 1) - f.at(x0 + x, y0 + y - 1));
      const size_t k = size_t(y) * size_t(w) + size_t(x);
      xx[k] = gx * gx;
      xy[k] = gx * gy;
      yy[k] = gy * gy;
    }
  std::vector<std::pair<double, int>> scored;
  double best = 0;
  for (int y = r; y < h - r; ++y)
    for (int x = r; x < w - r; ++x) {
      double a = 0, b = 0, c = 0;
      for (int j = -r; j <= r; ++j)
        for (int i = -r; i <= r; ++i) {
          const size_t k = size_t(y + j) * size_t(w) + size_t(x + i);
          a += xx[k];
          b += xy[k];
          c += yy[k];
        }
      const double e = 0.5 * (a + c - std::sqrt((a - c) * (a - c) + 4 * b * b));
      best = std::max(best, e);
      scored.emplace_back(e, y * w + x);
    }
  std::stable_sort(scored.begin(), scored.end(), [](const auto& p, const auto& q) { return p.first > q.first; });
  std::vector<glm::dvec2> out;
  const double d2 = o.min_distance * o.min_distance;
  for (const auto& [e, k] : scored) {
    if (e < o.quality * best || e <= 0 || int(out.size()) >= o.max_features) break;
    const glm::dvec2 p(x0 + k % w, y0 + k / w);
    bool far = true;
    for (const glm::dvec2& q : out)
      if ((p.x - q.x) * (p.x - q.x) + (p.y - q.y) * (p.y - q.y) < d2) {
        far = false;
        break;
      }
    if (far) out.push_back(p);
  }
  return out;
}

}  // namespace rw
