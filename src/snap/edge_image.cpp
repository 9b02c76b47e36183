#include "snap/edge_image.h"

#include <algorithm>
#include <cmath>

namespace rw {

namespace {

// One pass of the sampled Gaussian along x or y, replicating borders. Plain loops that the
// compiler vectorises: at 512² the whole edge image takes about a millisecond on one core,
// less than one upload and readback on lavapipe.
void gaussian(const std::vector<float>& in, std::vector<float>& out, int w, int h, bool along_x,
              const std::vector<float>& k) {
  const int r = int(k.size() / 2);
  out.resize(in.size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float s = 0;
      for (int t = -r; t <= r; ++t) {
        const int xx = along_x ? std::clamp(x + t, 0, w - 1) : x;
        const int yy = along_x ? y : std::clamp(y + t, 0, h - 1);
        s += k[size_t(t + r)] * in[size_t(yy) * w + xx];
      }
      out[size_t(y) * w + x] = s;
    }
}

std::vector<float> gaussian_taps(double sigma) {
  const int r = std::max(1, int(std::ceil(3 * sigma)));
  std::vector<float> k(size_t(2 * r + 1));
  double sum = 0;
  for (int t = -r; t <= r; ++t) sum += k[size_t(t + r)] = float(std::exp(-0.5 * t * t / (sigma * sigma)));
  for (float& v : k) v = float(v / sum);
  return k;
}

}  // namespace

EdgeImage edge_image(const Image& image, double sigma) {
  const int w = image.width, h = image.height;
  EdgeImage e;
  e.width = w;
  e.height = h;
  e.mag.assign(size_t(w) * h, 0);
  if (w == 0 || h == 0) return e;
  std::vector<float> gray(size_t(w) * h), tmp, smooth;
  for (size_t k = 0; k < gray.size(); ++k) {
    const uint8_t* p = &image.rgba[k * 4];
    gray[k] = 0.299f * p[0] + 0.587f * p[1] + 0.114f * p[2];
  }
  if (sigma > 0) {
    const std::vector<float> k = gaussian_taps(sigma);
    gaussian(gray, tmp, w, h, true, k);
    gaussian(tmp, smooth, w, h, false, k);
  } else {
    smooth = gray;
  }
  for (int y = 0; y < h; ++y) {
    const float* up = &smooth[size_t(std::max(y - 1, 0)) * w];
    const float* mid = &smooth[size_t(y) * w];
    const float* dn = &smooth[size_t(std::min(y + 1, h - 1)) * w];
    for (int x = 0; x < w; ++x) {
      const int l = std::max(x - 1, 0), r = std::min(x + 1, w - 1);
      const float gx = (up[r] - up[l]) + 2.0f * (mid[r] - mid[l]) + (dn[r] - dn[l]);
      const float gy = (dn[l] - up[l]) + 2.0f * (dn[x] - up[x]) + (dn[r] - up[r]);
      const float m = std::sqrt(gx * gx + gy * gy);
      e.mag[size_t(y) * w + x] = uint8_t(std::min(255.0f, std::floor(m + 0.5f)));
    }
  }
  return e;
}

}  // namespace rw
