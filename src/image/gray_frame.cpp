#include "image/gray_frame.h"

namespace rw {

GrayFrame to_gray(const Image& image) {
  GrayFrame g;
  g.width = image.width;
  g.height = image.height;
  g.v.resize(size_t(image.width) * size_t(image.height));
  for (size_t k = 0; k < g.v.size(); ++k) {
    const uint8_t* p = &image.rgba[k * 4];
    g.v[k] = 0.299f * p[0] + 0.587f * p[1] + 0.114f * p[2];
  }
  return g;
}

}  // namespace rw
