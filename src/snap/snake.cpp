#include "snap/snake.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rw {

namespace {

double dist(glm::ivec2 a, glm::ivec2 b) { return std::hypot(double(a.x - b.x), double(a.y - b.y)); }

double mean_spacing(const std::vector<glm::ivec2>& v, bool closed) {
  const size_t n = v.size();
  const size_t segments = closed ? n : n - 1;
  if (n < 2 || segments == 0) return 0.0;
  double sum = 0;
  for (size_t i = 0; i + 1 < n; ++i) sum += dist(v[i], v[i + 1]);
  if (closed) sum += dist(v[n - 1], v[0]);
  return sum / double(segments);
}

// The neighbours point i is scored against: previous and next, or -1 where there is none.
void neighbours(size_t n, bool closed, size_t i, long& prev, long& next) {
  prev = i > 0 ? long(i) - 1 : (closed ? long(n) - 1 : -1);
  next = i + 1 < n ? long(i) + 1 : (closed ? 0 : -1);
  if (closed && n < 3) prev = next = -1;
}

double magnitude_at(const EdgeImage& e, glm::dvec2 p) {
  const double x = std::clamp(p.x, 0.0, double(e.width - 1)), y = std::clamp(p.y, 0.0, double(e.height - 1));
  const int x0 = std::min(int(x), e.width - 1), y0 = std::min(int(y), e.height - 1);
  const int x1 = std::min(x0 + 1, e.width - 1), y1 = std::min(y0 + 1, e.height - 1);
  const double fx = x - x0, fy = y - y0;
  const double top = e.at(x0, y0) * (1 - fx) + e.at(x1, y0) * fx;
  const double bottom = e.at(x0, y1) * (1 - fx) + e.at(x1, y1) * fx;
  return top * (1 - fy) + bottom * fy;
}

}  // namespace

std::vector<glm::dvec2> refine_subpixel(const EdgeImage& edges, const std::vector<glm::ivec2>& v, bool closed,
                                        const std::vector<bool>& keep, double reach) {
  const size_t n = v.size();
  std::vector<glm::dvec2> out(v.begin(), v.end());
  constexpr double step = 0.25;
  const int samples = int(std::floor(reach / step));
  for (size_t i = 0; i < n; ++i) {
    if (keep[i] || samples < 1) continue;
    long prev, next;
    neighbours(n, closed, i, prev, next);
    const glm::dvec2 a(v[size_t(prev >= 0 ? prev : long(i))]), b(v[size_t(next >= 0 ? next : long(i))]);
    const glm::dvec2 chord = b - a;
    const double len = std::hypot(chord.x, chord.y);
    if (len == 0) continue;
    const glm::dvec2 normal(-chord.y / len, chord.x / len), p(v[i]);
    std::vector<double> m(size_t(2 * samples + 1));
    int best = samples;
    for (int k = -samples; k <= samples; ++k) {
      m[size_t(k + samples)] = magnitude_at(edges, p + (k * step) * normal);
      // Ties go to the sample nearest the pixel the snake chose.
      const double mb = m[size_t(best)];
      if (m[size_t(k + samples)] > mb || (m[size_t(k + samples)] == mb && std::abs(k) < std::abs(best - samples)))
        best = k + samples;
    }
    double t = (best - samples) * step;
    if (best > 0 && best < 2 * samples) {
      const double l = m[size_t(best - 1)], c = m[size_t(best)], r = m[size_t(best + 1)];
      const double den = l - 2 * c + r;
      if (den < 0) t += step * std::clamp(0.5 * (l - r) / den, -0.5, 0.5);
    }
    const glm::dvec2 q = p + t * normal;
    out[i] = glm::dvec2(std::clamp(q.x, 0.0, double(edges.width - 1)), std::clamp(q.y, 0.0, double(edges.height - 1)));
  }
  return out;
}

std::vector<double> contour_curvature(const std::vector<glm::ivec2>& v, bool closed) {
  const size_t n = v.size();
  std::vector<double> c(n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    long prev, next;
    neighbours(n, closed, i, prev, next);
    if (prev < 0 || next < 0) continue;
    const glm::dvec2 a = glm::dvec2(v[i] - v[size_t(prev)]), b = glm::dvec2(v[size_t(next)] - v[i]);
    const double la = std::hypot(a.x, a.y), lb = std::hypot(b.x, b.y);
    if (la == 0 || lb == 0) continue;
    const glm::dvec2 d = a / la - b / lb;
    c[i] = d.x * d.x + d.y * d.y;
  }
  return c;
}

std::vector<CandidateEnergy> snake_candidates(const EdgeImage& edges, const std::vector<glm::ivec2>& v, bool closed,
                                              size_t i, double dbar, double beta_i, const SnakeOptions& o) {
  const size_t n = v.size();
  long prev, next;
  neighbours(n, closed, i, prev, next);
  // An end of an open curve measures its spacing to its one neighbour.
  const long spaced = prev >= 0 ? prev : next;
  const bool curved = prev >= 0 && next >= 0;
  const int r = o.neighbourhood / 2;
  std::vector<CandidateEnergy> out;
  out.reserve(size_t(o.neighbourhood) * size_t(o.neighbourhood));
  double max_cont = 0, max_curv = 0;
  int max_mag = 0, min_mag = 255;
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx) {
      const glm::ivec2 c = v[i] + glm::ivec2(dx, dy);
      if (c.x < 0 || c.y < 0 || c.x >= edges.width || c.y >= edges.height) continue;
      CandidateEnergy e{c, 0, 0, 0, 0};
      if (spaced >= 0) e.cont = std::abs(dbar - dist(c, v[size_t(spaced)]));
      if (curved) {
        const glm::ivec2 k = v[size_t(prev)] - 2 * c + v[size_t(next)];
        e.curv = double(k.x) * k.x + double(k.y) * k.y;
      }
      const int m = edges.at(c.x, c.y);
      e.image = m;
      max_cont = std::max(max_cont, e.cont);
      max_curv = std::max(max_curv, e.curv);
      max_mag = std::max(max_mag, m);
      min_mag = std::min(min_mag, m);
      out.push_back(e);
    }
  if (max_mag - min_mag < 5) min_mag = max_mag - 5;
  for (CandidateEnergy& e : out) {
    e.cont = max_cont > 0 ? e.cont / max_cont : 0.0;
    e.curv = max_curv > 0 ? e.curv / max_curv : 0.0;
    e.image = (double(min_mag) - e.image) / double(max_mag - min_mag);
    e.total = o.alpha * e.cont + beta_i * e.curv + o.gamma * e.image;
  }
  return out;
}

SnakeResult snap_curve(const EdgeImage& edges, const std::vector<glm::dvec2>& points, bool closed,
                       const SnakeOptions& o, const std::vector<int>& held) {
  if (points.empty()) throw std::invalid_argument("snap_curve: no points");
  if (o.neighbourhood < 3 || o.neighbourhood % 2 == 0)
    throw std::invalid_argument("snap_curve: the neighbourhood must be odd and at least 3");
  if (edges.width < 1 || edges.height < 1) throw std::invalid_argument("snap_curve: empty edge image");
  const size_t n = points.size();
  std::vector<glm::ivec2> v(n);
  for (size_t i = 0; i < n; ++i)
    v[i] = glm::ivec2(std::clamp(int(std::lround(points[i].x)), 0, edges.width - 1),
                      std::clamp(int(std::lround(points[i].y)), 0, edges.height - 1));
  std::vector<bool> fixed(n, false);
  for (int h : held)
    if (h >= 0 && size_t(h) < n) fixed[size_t(h)] = true;
  if (o.fixed_ends && !closed) fixed.front() = fixed.back() = true;
  const int movable = int(std::count(fixed.begin(), fixed.end(), false));
  const int threshold = std::max(1, std::min(o.min_moved, movable));

  std::vector<double> beta(n, o.beta);
  std::vector<int> corners;
  const auto find_corners = [&] {
    const std::vector<double> c = contour_curvature(v, closed);
    corners.clear();
    for (size_t i = 0; i < n; ++i) {
      const double before = i > 0 ? c[i - 1] : (closed ? c[n - 1] : 0.0);
      const double after = i + 1 < n ? c[i + 1] : (closed ? c[0] : 0.0);
      const bool corner = c[i] > before && c[i] > after && c[i] > o.corner_curvature &&
                          edges.at(v[i].x, v[i].y) > o.corner_magnitude;
      beta[i] = corner ? 0.0 : o.beta;
      if (corner) corners.push_back(int(i));
    }
  };

  SnakeResult res;
  constexpr size_t kHistory = 8;
  std::vector<std::vector<glm::ivec2>> history;
  while (res.iterations < o.max_iterations && movable > 0) {
    const double dbar = mean_spacing(v, closed);
    int moved = 0;
    for (size_t i = 0; i < n; ++i) {
      if (fixed[i]) continue;
      const std::vector<CandidateEnergy> cands = snake_candidates(edges, v, closed, i, dbar, beta[i], o);
      // The current position first: it is kept unless something is strictly lower.
      const CandidateEnergy* best = nullptr;
      for (const CandidateEnergy& e : cands)
        if (e.pos == v[i]) best = &e;
      for (const CandidateEnergy& e : cands)
        if (e.total < best->total) best = &e;
      if (best->pos != v[i]) {
        v[i] = best->pos;
        ++moved;
      }
    }
    ++res.iterations;
    res.moved.push_back(moved);
    find_corners();
    if (moved < threshold) {
      res.converged = true;
      break;
    }
    if (std::find(history.begin(), history.end(), v) != history.end()) {
      res.converged = res.cycled = true;
      break;
    }
    if (history.size() == kHistory) history.erase(history.begin());
    history.push_back(v);
  }
  if (movable == 0) {
    find_corners();
    res.converged = true;
  }
  if (o.subpixel) {
    // Where the contour bends as much as a corner may, its chord is no normal to the edge.
    std::vector<bool> keep = fixed;
    const std::vector<double> bend = contour_curvature(v, closed);
    for (size_t i = 0; i < n; ++i) keep[i] = keep[i] || bend[i] > o.corner_curvature;
    for (int c : corners) keep[size_t(c)] = true;
    res.points = refine_subpixel(edges, v, closed, keep, o.subpixel_reach);
  } else {
    res.points.assign(v.begin(), v.end());
  }
  // Held points come back exactly as given, not rounded to their pixel.
  for (size_t i = 0; i < n; ++i)
    if (fixed[i]) res.points[i] = points[i];
  res.corners = corners;
  return res;
}

}  // namespace rw
