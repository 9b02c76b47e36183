#include "solve/field.h"

#include <algorithm>

namespace rw {

namespace {
inline glm::vec2 mix(glm::vec2 a, glm::vec2 b, float t) { return a * (1.0f - t) + b * t; }
}  // namespace

glm::vec2 Field::sample(float x, float y) const {
  const float gx = std::clamp((x - float(origin_x)) / float(step), 0.0f, float(nx - 1));
  const float gy = std::clamp((y - float(origin_y)) / float(step), 0.0f, float(ny - 1));
  const int i0 = std::min(int(gx), nx - 1), j0 = std::min(int(gy), ny - 1);
  const int i1 = std::min(i0 + 1, nx - 1), j1 = std::min(j0 + 1, ny - 1);
  const float fx = gx - float(i0), fy = gy - float(j0);
  const glm::vec2 d0 = mix(at(i0, j0), at(i1, j0), fx);
  const glm::vec2 d1 = mix(at(i0, j1), at(i1, j1), fx);
  return mix(d0, d1, fy);
}

std::vector<float> Field::per_pixel(int width, int height) const {
  std::vector<float> out(size_t(width) * height * 2);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const glm::vec2 v = sample(float(x), float(y));
      out[(size_t(y) * width + x) * 2] = v.x;
      out[(size_t(y) * width + x) * 2 + 1] = v.y;
    }
  return out;
}

}  // namespace rw
