#pragma once
// An image pyramid of a gray frame and bilinear sampling in it, for the sparse trackers
// (lucas_kanade.h, patch_align.h): level 0 is the frame, each level above it half the size of
// the one below, smoothed by the binomial [1 4 6 4 1]/16 before it is decimated (Bouguet,
// "Pyramidal implementation of the Lucas Kanade feature tracker", 2000).
#include <algorithm>
#include <cmath>
#include <vector>

#include <glm/vec2.hpp>

#include "image/gray_frame.h"

namespace rw {

struct GrayPyramid {
  std::vector<GrayFrame> levels;
  // Each level's derivatives along x and y, central differences (edges repeated): sampled
  // bilinearly where the trackers need a gradient off the pixel grid, which costs two samples
  // instead of four.
  std::vector<GrayFrame> dx, dy;
};

// As many levels as asked for, fewer where a level would be smaller than 8 px a side.
GrayPyramid make_pyramid(const GrayFrame& frame, int levels);

// The frame at p (pixel centres at integers), bilinear; beyond the frame, its edge repeated.
inline float sample(const GrayFrame& f, glm::dvec2 p) {
  int x0 = int(std::floor(p.x)), y0 = int(std::floor(p.y));
  float ax = float(p.x - x0), ay = float(p.y - y0);
  if (x0 < 0 || y0 < 0 || x0 >= f.width - 1 || y0 >= f.height - 1) {
    // Off the interior: clamped to the frame (and a frame of one pixel's width or height).
    const double x = std::clamp(p.x, 0.0, double(f.width - 1)), y = std::clamp(p.y, 0.0, double(f.height - 1));
    x0 = std::max(0, std::min(int(x), f.width - 2));
    y0 = std::max(0, std::min(int(y), f.height - 2));
    ax = f.width > 1 ? float(x - x0) : 0.f;
    ay = f.height > 1 ? float(y - y0) : 0.f;
  }
  const int x1 = std::min(x0 + 1, f.width - 1), y1 = std::min(y0 + 1, f.height - 1);
  const float* r0 = &f.v[size_t(y0) * size_t(f.width)];
  const float* r1 = &f.v[size_t(y1) * size_t(f.width)];
  const float top = r0[x0] + (r0[x1] - r0[x0]) * ax, bottom = r1[x0] + (r1[x1] - r1[x0]) * ax;
  return top + (bottom - top) * ay;
}

// f, fx and fy (frames of one size: a level and its derivatives) at p, with the bilinear
// weights found once.
inline void sample3(const GrayFrame& f, const GrayFrame& fx, const GrayFrame& fy, glm::dvec2 p, float& v, float& vx,
                    float& vy) {
  const int x0 = int(std::floor(p.x)), y0 = int(std::floor(p.y));
  if (x0 < 0 || y0 < 0 || x0 >= f.width - 1 || y0 >= f.height - 1) {
    v = sample(f, p);
    vx = sample(fx, p);
    vy = sample(fy, p);
    return;
  }
  const float ax = float(p.x - x0), ay = float(p.y - y0);
  const float w00 = (1 - ax) * (1 - ay), w10 = ax * (1 - ay), w01 = (1 - ax) * ay, w11 = ax * ay;
  const size_t k = size_t(y0) * size_t(f.width) + size_t(x0), k1 = k + size_t(f.width);
  v = w00 * f.v[k] + w10 * f.v[k + 1] + w01 * f.v[k1] + w11 * f.v[k1 + 1];
  vx = w00 * fx.v[k] + w10 * fx.v[k + 1] + w01 * fx.v[k1] + w11 * fx.v[k1 + 1];
  vy = w00 * fy.v[k] + w10 * fy.v[k + 1] + w01 * fy.v[k1] + w11 * fy.v[k1 + 1];
}

// The (2r + 1)² samples of f at centre + (i, j), i, j in [−r, r], row by row, into out: the
// bilinear weights are the same for every pixel of such a window, so a window inside the frame
// is read row by row without a floor or a clamp per pixel.
inline void sample_window(const GrayFrame& f, glm::dvec2 centre, int r, float* out) {
  const int x0 = int(std::floor(centre.x)) - r, y0 = int(std::floor(centre.y)) - r, side = 2 * r + 1;
  if (x0 < 0 || y0 < 0 || x0 + side >= f.width || y0 + side >= f.height) {
    for (int j = -r; j <= r; ++j)
      for (int i = -r; i <= r; ++i) *out++ = sample(f, centre + glm::dvec2(i, j));
    return;
  }
  const float ax = float(centre.x - std::floor(centre.x)), ay = float(centre.y - std::floor(centre.y));
  const float w00 = (1 - ax) * (1 - ay), w10 = ax * (1 - ay), w01 = (1 - ax) * ay, w11 = ax * ay;
  for (int j = 0; j < side; ++j) {
    const float* r0 = &f.v[size_t(y0 + j) * size_t(f.width) + size_t(x0)];
    const float* r1 = r0 + f.width;
    for (int i = 0; i < side; ++i) *out++ = w00 * r0[i] + w10 * r0[i + 1] + w01 * r1[i] + w11 * r1[i + 1];
  }
}

}  // namespace rw
