#include "solve/field_accuracy.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <glm/geometric.hpp>

namespace rw {

std::vector<glm::dvec2> convex_hull(std::vector<glm::dvec2> p) {
  std::sort(p.begin(), p.end(), [](glm::dvec2 a, glm::dvec2 b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  const auto cross = [](glm::dvec2 o, glm::dvec2 a, glm::dvec2 b) {
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
  };
  std::vector<glm::dvec2> h(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

bool inside_convex(const std::vector<glm::dvec2>& hull, glm::dvec2 q) {
  if (hull.size() < 3) return false;
  for (size_t i = 0; i < hull.size(); ++i) {
    const glm::dvec2 a = hull[i], b = hull[(i + 1) % hull.size()];
    if ((b.x - a.x) * (q.y - a.y) - (b.y - a.y) * (q.x - a.x) < 0) return false;
  }
  return true;
}

FieldAccuracy field_accuracy(const Field& field, const std::vector<float>& tps, int width, int height,
                             const std::vector<PlateConstraint>& constraints) {
  std::vector<glm::dvec2> pts;
  for (const auto& c : constraints) pts.push_back(c.pos);
  const std::vector<glm::dvec2> hull = convex_hull(pts);
  FieldAccuracy acc;
  double sum = 0;
  size_t count = 0;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const glm::vec2 v = field.sample(float(x), float(y));
      const size_t k = (size_t(y) * width + x) * 2;
      const double ex = v.x - tps[k], ey = v.y - tps[k + 1];
      const double e = std::max(std::abs(ex), std::abs(ey));
      if (x >= 0.1 * width && x <= 0.9 * (width - 1) && y >= 0.1 * height && y <= 0.9 * (height - 1)) {
        sum += ex * ex + ey * ey;
        count += 2;
      }
      if (inside_convex(hull, glm::dvec2(x, y)))
        acc.max_hull = std::max(acc.max_hull, e);
      else
        acc.max_outside = std::max(acc.max_outside, e);
    }
  acc.rms_central = count ? std::sqrt(sum / double(count)) : 0.0;
  for (const auto& c : constraints) {
    const glm::vec2 v = field.sample(float(c.pos.x), float(c.pos.y));
    acc.max_constraint = std::max(acc.max_constraint, double(glm::length(glm::dvec2(v) - c.value)));
  }
  return acc;
}

AccuracySamples accuracy_samples(int width, int height, const std::vector<PlateConstraint>& constraints, int stride,
                                 int radius) {
  AccuracySamples s;
  stride = std::max(1, stride);
  for (int y = 0; y < height; y += stride)
    for (int x = 0; x < width; x += stride) s.points.push_back({x, y});
  s.lattice = s.points.size();
  if (stride == 1) return s;  // every pixel already
  std::vector<uint8_t> taken(size_t(width) * height, 0);
  for (const PlateConstraint& c : constraints) {
    if (c.pos.x <= 0 || c.pos.y <= 0 || c.pos.x >= width - 1 || c.pos.y >= height - 1) continue;  // a pin
    const int cx = int(std::lround(c.pos.x)), cy = int(std::lround(c.pos.y));
    for (int y = std::max(0, cy - radius); y <= std::min(height - 1, cy + radius); ++y)
      for (int x = std::max(0, cx - radius); x <= std::min(width - 1, cx + radius); ++x) {
        uint8_t& t = taken[size_t(y) * width + x];
        if (t || (x % stride == 0 && y % stride == 0)) continue;
        t = 1;
        s.points.push_back({x, y});
      }
  }
  return s;
}

SampledError sampled_error(const Field& field, const AccuracySamples& samples, const std::vector<glm::dvec2>& truth,
                           const std::vector<glm::dvec2>& hull) {
  std::vector<glm::dvec2> values;
  values.reserve(samples.points.size());
  for (const glm::dvec2 p : samples.points) values.push_back(glm::dvec2(field.sample(float(p.x), float(p.y))));
  return sampled_error(values, samples, truth, hull);
}

SampledError sampled_error(const std::vector<glm::dvec2>& values, const AccuracySamples& samples,
                           const std::vector<glm::dvec2>& truth, const std::vector<glm::dvec2>& hull) {
  SampledError e;
  double sum = 0;
  size_t count = 0;
  for (size_t k = 0; k < samples.points.size(); ++k) {
    const glm::dvec2 p = samples.points[k];
    if (!inside_convex(hull, p)) continue;
    const double d = glm::length(values[k] - truth[k]);
    e.max_hull = std::max(e.max_hull, d);
    if (k < samples.lattice) {
      sum += d;
      ++count;
    }
  }
  e.mean_hull = count ? sum / double(count) : 0.0;
  return e;
}

double constraint_miss(const Field& field, const std::vector<PlateConstraint>& constraints) {
  double m = 0;
  for (const auto& c : constraints)
    m = std::max(m, glm::length(glm::dvec2(field.sample(float(c.pos.x), float(c.pos.y))) - c.value));
  return m;
}

void unique_positions(const std::vector<PlateConstraint>& cs, std::vector<glm::dvec2>& pts, std::vector<glm::dvec2>& vals) {
  std::vector<PlateConstraint> sorted = cs;
  std::sort(sorted.begin(), sorted.end(), [](const PlateConstraint& a, const PlateConstraint& b) {
    return a.pos.x < b.pos.x || (a.pos.x == b.pos.x && a.pos.y < b.pos.y);
  });
  pts.clear();
  vals.clear();
  std::vector<int> count;
  for (const PlateConstraint& c : sorted) {
    if (!pts.empty() && glm::length(pts.back() - c.pos) < 1e-6) {
      vals.back() += c.value;
      ++count.back();
      continue;
    }
    pts.push_back(c.pos);
    vals.push_back(c.value);
    count.push_back(1);
  }
  for (size_t k = 0; k < vals.size(); ++k) vals[k] /= count[k];
}

}  // namespace rw
