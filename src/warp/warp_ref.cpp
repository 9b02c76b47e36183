#include "warp/warp_ref.h"

#include <algorithm>
#include <cmath>

namespace rw {

namespace {
struct Rgba {
  float c[4];
};
inline Rgba texel(const Image& im, int x, int y) {
  const uint8_t* p = &im.rgba[(size_t(y) * im.width + x) * 4];
  return {{float(p[0]), float(p[1]), float(p[2]), float(p[3])}};
}
inline Rgba mix(const Rgba& a, const Rgba& b, float t) {
  Rgba r;
  for (int k = 0; k < 4; ++k) r.c[k] = a.c[k] * (1.0f - t) + b.c[k] * t;
  return r;
}
}  // namespace

Image warp_ref(const Image& in, const Field& field, int out_w, int out_h) {
  Image out;
  out.width = out_w;
  out.height = out_h;
  out.rgba.resize(size_t(out_w) * out_h * 4);
  for (int y = 0; y < out_h; ++y)
    for (int x = 0; x < out_w; ++x) {
      const glm::vec2 d = field.sample(float(x), float(y));
      const float sx = std::clamp(float(x) + d.x, 0.0f, float(in.width - 1));
      const float sy = std::clamp(float(y) + d.y, 0.0f, float(in.height - 1));
      const int x0 = std::min(int(sx), in.width - 1), y0 = std::min(int(sy), in.height - 1);
      const int x1 = std::min(x0 + 1, in.width - 1), y1 = std::min(y0 + 1, in.height - 1);
      const float ax = sx - float(x0), ay = sy - float(y0);
      const Rgba c = mix(mix(texel(in, x0, y0), texel(in, x1, y0), ax), mix(texel(in, x0, y1), texel(in, x1, y1), ax), ay);
      uint8_t* o = &out.rgba[(size_t(y) * out_w + x) * 4];
      for (int k = 0; k < 4; ++k) o[k] = uint8_t(std::clamp(std::floor(c.c[k] + 0.5f), 0.0f, 255.0f));
    }
  return out;
}

}  // namespace rw
