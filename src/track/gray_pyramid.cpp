#include "track/gray_pyramid.h"

#include <algorithm>
#include <cmath>

namespace rw {

namespace {

GrayFrame half(const GrayFrame& f) {
  static constexpr float w[5] = {1 / 16.f, 4 / 16.f, 6 / 16.f, 4 / 16.f, 1 / 16.f};
  GrayFrame rows{(f.width + 1) / 2, f.height, std::vector<float>(size_t((f.width + 1) / 2) * size_t(f.height))};
  for (int y = 0; y < f.height; ++y)
    for (int x = 0; x < rows.width; ++x) {
      float s = 0;
      for (int k = -2; k <= 2; ++k) s += w[k + 2] * f.clamped(2 * x + k, y);
      rows.v[size_t(y) * size_t(rows.width) + size_t(x)] = s;
    }
  GrayFrame out{rows.width, (f.height + 1) / 2, std::vector<float>(size_t(rows.width) * size_t((f.height + 1) / 2))};
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) {
      float s = 0;
      for (int k = -2; k <= 2; ++k) s += w[k + 2] * rows.clamped(x, 2 * y + k);
      out.v[size_t(y) * size_t(out.width) + size_t(x)] = s;
    }
  return out;
}

}  // namespace

GrayPyramid make_pyramid(const GrayFrame& frame, int levels) {
  GrayPyramid p;
  p.levels.push_back(frame);
  while (int(p.levels.size()) < levels && p.levels.back().width >= 16 && p.levels.back().height >= 16)
    p.levels.push_back(half(p.levels.back()));
  return p;
}

float sample(const GrayFrame& f, glm::dvec2 p) {
  const double x = std::clamp(p.x, 0.0, double(f.width - 1)), y = std::clamp(p.y, 0.0, double(f.height - 1));
  const int x0 = std::min(int(x), f.width - 2 < 0 ? 0 : f.width - 2), y0 = std::min(int(y), f.height - 2 < 0 ? 0 : f.height - 2);
  const int x1 = std::min(x0 + 1, f.width - 1), y1 = std::min(y0 + 1, f.height - 1);
  const float ax = float(x - x0), ay = float(y - y0);
  const float a = f.at(x0, y0), b = f.at(x1, y0), c = f.at(x0, y1), d = f.at(x1, y1);
  return (a + (b - a) * ax) + ((c + (d - c) * ax) - (a + (b - a) * ax)) * ay;
}

}  // namespace rw
