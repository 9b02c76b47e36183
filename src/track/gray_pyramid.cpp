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
  for (const GrayFrame& f : p.levels) {
    GrayFrame dx{f.width, f.height, std::vector<float>(f.v.size())}, dy = dx;
    for (int y = 0; y < f.height; ++y)
      for (int x = 0; x < f.width; ++x) {
        const size_t k = size_t(y) * size_t(f.width) + size_t(x);
        dx.v[k] = 0.5f * (f.clamped(x + 1, y) - f.clamped(x - 1, y));
        dy.v[k] = 0.5f * (f.clamped(x, y + 1) - f.clamped(x, y - 1));
      }
    p.dx.push_back(std::move(dx));
    p.dy.push_back(std::move(dy));
  }
  return p;
}

}  // namespace rw
