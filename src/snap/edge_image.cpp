#include "snap/edge_image.h"

#include <algorithm>
#include <cmath>

#include "image/gray_frame.h"

namespace rw {

namespace {

// The sampled Gaussian along x, then along y, replicating borders: along x through a padded
// copy of each row, along y as a weighted sum of whole rows, so that both inner loops run over
// contiguous floats and vectorise (measured at 512², σ = 2, the whole edge image: 16.7 ms with
// the border clamp in the inner loop, 2.0 ms like this; `rotowarp bench snap`).
void gaussian_x(const std::vector<float>& in, std::vector<float>& out, int w, int h, const std::vector<float>& k) {
  const int r = int(k.size() / 2);
  out.resize(in.size());
  std::vector<float> row(size_t(w + 2 * r));
  for (int y = 0; y < h; ++y) {
    const float* src = &in[size_t(y) * w];
    for (int x = -r; x < w + r; ++x) row[size_t(x + r)] = src[std::clamp(x, 0, w - 1)];
    float* dst = &out[size_t(y) * w];
    for (int x = 0; x < w; ++x) dst[x] = 0.0f;
    for (int t = 0; t <= 2 * r; ++t) {
      const float kt = k[size_t(t)];
      const float* s = &row[size_t(t)];
      for (int x = 0; x < w; ++x) dst[x] += kt * s[x];
    }
  }
}

void gaussian_y(const std::vector<float>& in, std::vector<float>& out, int w, int h, const std::vector<float>& k) {
  const int r = int(k.size() / 2);
  out.assign(in.size(), 0.0f);
  for (int y = 0; y < h; ++y) {
    float* dst = &out[size_t(y) * w];
    for (int t = -r; t <= r; ++t) {
      const float kt = k[size_t(t + r)];
      const float* s = &in[size_t(std::clamp(y + t, 0, h - 1)) * w];
      for (int x = 0; x < w; ++x) dst[x] += kt * s[x];
    }
  }
}

}  // namespace

std::vector<float> gaussian_taps(double sigma) {
  const int r = std::max(1, int(std::ceil(3 * sigma)));
  std::vector<float> k(size_t(2 * r + 1));
  double sum = 0;
  for (int t = -r; t <= r; ++t) sum += k[size_t(t + r)] = float(std::exp(-0.5 * t * t / (sigma * sigma)));
  for (float& v : k) v = float(v / sum);
  return k;
}


EdgeImage edge_image(const Image& image, double sigma) { return edge_image(to_gray(image), sigma); }

EdgeImage edge_image(const GrayFrame& g, double sigma) {
  const int w = g.width, h = g.height;
  EdgeImage e;
  e.width = w;
  e.height = h;
  e.mag.assign(size_t(w) * h, 0);
  if (w == 0 || h == 0) return e;
  const std::vector<float>& gray = g.v;
  std::vector<float> tmp, smooth;
  if (sigma > 0) {
    const std::vector<float> k = gaussian_taps(sigma);
    gaussian_x(gray, tmp, w, h, k);
    gaussian_y(tmp, smooth, w, h, k);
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

double estimate_noise(const Image& image) {
  const int w = image.width, h = image.height;
  if (w < 3 || h < 3) return 0.0;
  const std::vector<float> g = to_gray(image).v;
  double sum = 0;
  for (int y = 1; y + 1 < h; ++y) {
    const float* a = &g[size_t(y - 1) * w];
    const float* b = &g[size_t(y) * w];
    const float* c = &g[size_t(y + 1) * w];
    double row = 0;
    for (int x = 1; x + 1 < w; ++x)
      row += std::abs((a[x - 1] - 2 * a[x] + a[x + 1]) - 2 * (b[x - 1] - 2 * b[x] + b[x + 1]) +
                      (c[x - 1] - 2 * c[x] + c[x + 1]));
    sum += row;
  }
  return std::sqrt(M_PI / 2) / (6.0 * double(w - 2) * double(h - 2)) * sum;
}

double smoothing_for_noise(double noise) { return std::clamp(noise / 5.0, 1.0, 2.0); }

}  // namespace rw
