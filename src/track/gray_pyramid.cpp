#include "track/gray_pyramid.h"

#include <algorithm>
#include <cmath>

namespace rw {

namespace {

GrayFrame half(const GrayFrame& f) {
  static constexpr float w[5] = {1 / 16.f, 4 / 16.f, 6 / 16.f, 4 / 16.f, 1 / 16.f};
  GrayFrame rows{(f.width + 1) / 2, f.height, std::vector<float>(size_t((f.width + 1) / 2) * size_t(f.height))};
  for (int y = 0; y < f.height; ++y) {
    const float* in = &f.v[size_t(y) * size_t(f.width)];
    float* out = &rows.v[size_t(y) * size_t(rows.width)];
    for (int x = 0; x < rows.width; ++x) {
      float s = 0;
      if (2 * x - 2 >= 0 && 2 * x + 2 < f.width)
        for (int k = -2; k <= 2; ++k) s += w[k + 2] * in[2 * x + k];
      else
        for (int k = -2; k <= 2; ++k) s += w[k + 2] * f.clamped(2 * x + k, y);
      out[x] = s;
    }
  }
  GrayFrame out{rows.width, (f.height + 1) / 2, std::vector<float>(size_t(rows.width) * size_t((f.height + 1) / 2))};
  for (int y = 0; y < out.height; ++y) {
    float* o = &out.v[size_t(y) * size_t(out.width)];
    const float* taps[5];
    for (int k = -2; k <= 2; ++k)
      taps[k + 2] = &rows.v[size_t(std::clamp(2 * y + k, 0, rows.height - 1)) * size_t(rows.width)];
    for (int x = 0; x < out.width; ++x) {
      float s = 0;
      for (int k = 0; k < 5; ++k) s += w[k] * taps[k][x];
      o[x] = s;
    }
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
    const size_t w = size_t(f.width);
    for (int y = 0; y < f.height; ++y) {
      const float* row = &f.v[size_t(y) * w];
      const float* up = &f.v[size_t(std::max(0, y - 1)) * w];
      const float* down = &f.v[size_t(std::min(f.height - 1, y + 1)) * w];
      float* ox = &dx.v[size_t(y) * w];
      float* oy = &dy.v[size_t(y) * w];
      for (size_t x = 0; x < w; ++x) {
        ox[x] = 0.5f * (row[std::min(x + 1, w - 1)] - row[x > 0 ? x - 1 : 0]);
        oy[x] = 0.5f * (down[x] - up[x]);
      }
    }
    p.dx.push_back(std::move(dx));
    p.dy.push_back(std::move(dy));
  }
  return p;
}

}  // namespace rw
