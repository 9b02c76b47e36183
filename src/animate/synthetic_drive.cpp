#include "animate/synthetic_drive.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

namespace rw {

namespace {

double bump(glm::dvec2 q, glm::dvec2 c, double s) { return std::exp(-glm::dot(q - c, q - c) / (2 * s * s)); }

}  // namespace

glm::dvec2 SyntheticDrive::backward(int k, glm::dvec2 q) const {
  const double t = double(k) / period;
  const glm::dvec2 shift(shift_x * std::sin(2 * M_PI * t), shift_y * (1 - std::cos(2 * M_PI * t)));
  const double angle = turn_degrees * M_PI / 180 * std::sin(2 * M_PI * t);
  const glm::dvec2 d = q - centre;
  // The face grows by 1 + scale·sin: a frame samples it at d / (1 + scale·sin) about the centre.
  const double grow = 1.0 / (1.0 + scale * std::sin(2 * M_PI * t));
  const glm::dvec2 turned = grow * glm::dvec2(std::cos(angle) * d.x + std::sin(angle) * d.y,
                                              -std::sin(angle) * d.x + std::cos(angle) * d.y);
  const double open = jaw_px * std::pow(std::sin(M_PI * t), 2);
  const double closed = blink * std::pow(std::sin(2 * M_PI * t), 2);
  const double raised = brow_px * std::pow(std::sin(M_PI * t), 2);
  glm::dvec2 out = shift + (turned - d);
  out.y -= open * bump(q, jaw, 22);
  for (const glm::dvec2 eye : eyes) out.y += closed * (q.y - eye.y) * bump(q, eye, 9);
  for (const glm::dvec2 brow : brows) out.y += raised * bump(q, brow, 10);
  return out;
}

glm::dvec2 SyntheticDrive::forward(int k, glm::dvec2 p0) const {
  // The backward field moves by under a pixel per pixel (about 0.3 at 15° and 15 %), so the
  // fixed point converges.
  glm::dvec2 p = p0;
  for (int i = 0; i < 100; ++i) p = p0 - backward(k, p);
  return p;
}

Image SyntheticDrive::frame(const Image& face, int k, std::mt19937& rng) const {
  Image out = Image::blank(face.width, face.height);
  std::normal_distribution<double> n(0, noise > 0 ? noise : 1);
  const double g = 1 + gain * std::sin(2 * M_PI * k / (2.0 * period / 3.0));
  for (int y = 0; y < face.height; ++y)
    for (int x = 0; x < face.width; ++x) {
      const glm::dvec2 s = glm::dvec2(x, y) + backward(k, glm::dvec2(x, y));
      const double sx = std::clamp(s.x, 0.0, face.width - 1.0), sy = std::clamp(s.y, 0.0, face.height - 1.0);
      const int x0 = std::min(int(sx), face.width - 2), y0 = std::min(int(sy), face.height - 2);
      const double fx = sx - x0, fy = sy - y0;
      uint8_t* o = out.pixel(x, y);
      for (int ch = 0; ch < 3; ++ch) {
        const double v = (1 - fy) * ((1 - fx) * face.pixel(x0, y0)[ch] + fx * face.pixel(x0 + 1, y0)[ch]) +
                         fy * ((1 - fx) * face.pixel(x0, y0 + 1)[ch] + fx * face.pixel(x0 + 1, y0 + 1)[ch]);
        o[ch] = uint8_t(std::clamp(std::lround(g * v + (noise > 0 ? n(rng) : 0.0)), 0L, 255L));
      }
      o[3] = 255;
    }
  return out;
}

Motion SyntheticDrive::motion(const Drawing& face, int frames, double fps) const {
  Motion m{face.width, face.height, fps, {}};
  for (int k = 0; k < frames; ++k) {
    MotionFrame f{k, {}};
    for (const Curve& c : face.curves) {
      Curve moved{c.name, false, false, {}, {}};
      for (const glm::dvec2& p : c.points) moved.points.push_back(forward(k, p));
      f.curves.push_back(std::move(moved));
    }
    m.frames.push_back(std::move(f));
  }
  return m;
}

}  // namespace rw
