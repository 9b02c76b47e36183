#include "image/draw.h"

#include <algorithm>
#include <cmath>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

namespace rw {

namespace {

void blend(Image& im, int x, int y, Rgba8 c, double coverage) {
  if (x < 0 || y < 0 || x >= im.width || y >= im.height || coverage <= 0) return;
  const double a = std::min(1.0, coverage) * c.a / 255.0;
  uint8_t* p = im.pixel(x, y);
  const uint8_t src[3] = {c.r, c.g, c.b};
  for (int k = 0; k < 3; ++k) p[k] = uint8_t(std::lround(p[k] * (1 - a) + src[k] * a));
  p[3] = std::max(p[3], uint8_t(std::lround(255 * a)));
}

// The pixels a stroke may touch, and how much it covers each.
struct Coverage {
  int x0 = 0, y0 = 0, w = 0, h = 0;
  std::vector<float> c;
  float& at(int x, int y) { return c[size_t(y - y0) * w + (x - x0)]; }
};

// Coverage of one segment of a stroke: 1 within width/2 of it, fading over one pixel.
void draw_segment(glm::dvec2 a, glm::dvec2 b, double width, Coverage& cover) {
  const double h = width / 2 + 0.5;
  const int x0 = std::max(cover.x0, int(std::floor(std::min(a.x, b.x) - h)));
  const int x1 = std::min(cover.x0 + cover.w - 1, int(std::ceil(std::max(a.x, b.x) + h)));
  const int y0 = std::max(cover.y0, int(std::floor(std::min(a.y, b.y) - h)));
  const int y1 = std::min(cover.y0 + cover.h - 1, int(std::ceil(std::max(a.y, b.y) + h)));
  const glm::dvec2 ab = b - a;
  const double len2 = glm::dot(ab, ab);
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const glm::dvec2 p(x, y);
      const double t = len2 > 0 ? std::clamp(glm::dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
      const double d = glm::length(p - (a + t * ab));
      float& cv = cover.at(x, y);
      cv = std::max(cv, float(std::clamp(h - d, 0.0, 1.0)));
    }
}

}  // namespace

void draw_polyline(Image& im, const std::vector<glm::dvec2>& pts, bool closed, Rgba8 c, double width) {
  if (pts.empty() || im.width == 0) return;
  // Coverage is the most any segment gives a pixel, so joints are not blended twice.
  glm::dvec2 lo = pts[0], hi = pts[0];
  for (const glm::dvec2& p : pts) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  const double h = width / 2 + 1;
  Coverage cover;
  cover.x0 = std::clamp(int(std::floor(lo.x - h)), 0, im.width - 1);
  cover.y0 = std::clamp(int(std::floor(lo.y - h)), 0, im.height - 1);
  cover.w = std::clamp(int(std::ceil(hi.x + h)), 0, im.width - 1) - cover.x0 + 1;
  cover.h = std::clamp(int(std::ceil(hi.y + h)), 0, im.height - 1) - cover.y0 + 1;
  cover.c.assign(size_t(cover.w) * cover.h, 0.0f);
  const size_t n = pts.size();
  if (n == 1) draw_segment(pts[0], pts[0], width, cover);
  for (size_t i = 0; i + 1 < n; ++i) draw_segment(pts[i], pts[i + 1], width, cover);
  if (closed && n > 2) draw_segment(pts[n - 1], pts[0], width, cover);
  for (int y = cover.y0; y < cover.y0 + cover.h; ++y)
    for (int x = cover.x0; x < cover.x0 + cover.w; ++x) blend(im, x, y, c, cover.at(x, y));
}

void draw_marker(Image& im, glm::dvec2 p, Rgba8 c, double size) {
  const double h = size / 2;
  for (int y = int(std::floor(p.y - h)); y <= int(std::ceil(p.y + h)); ++y)
    for (int x = int(std::floor(p.x - h)); x <= int(std::ceil(p.x + h)); ++x) {
      const double cx = std::clamp(h + 0.5 - std::abs(x - p.x), 0.0, 1.0), cy = std::clamp(h + 0.5 - std::abs(y - p.y), 0.0, 1.0);
      blend(im, x, y, c, cx * cy);
    }
}

Image enlarge(const Image& im, int f) {
  f = std::max(1, f);
  Image out = Image::blank(im.width * f, im.height * f);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) {
      const uint8_t* s = im.pixel(x / f, y / f);
      std::copy(s, s + 4, out.pixel(x, y));
    }
  return out;
}

}  // namespace rw
