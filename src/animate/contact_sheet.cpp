#include "animate/contact_sheet.h"

#include <algorithm>
#include <cmath>

#include "drawing/smooth_curve.h"
#include "image/draw.h"
#include "image/resize.h"

namespace rw {

std::vector<int> evenly_spaced_frames(int first, int last, int count) {
  std::vector<int> out;
  if (last < first || count < 1) return out;
  const int n = std::min(count, last - first + 1);
  for (int i = 0; i < n; ++i) out.push_back(n == 1 ? first : first + int(std::lround(double(i) * (last - first) / (n - 1))));
  return out;
}

Image shrink_to_height(const Image& image, int h) {
  return resized(image, std::max(1, int(std::lround(double(image.width) * h / image.height))), h);
}

namespace {

// Curves drawn over a picture shrunk from a canvas of src_w × src_h.
void draw_curves(Image& picture, int src_w, int src_h, const std::vector<Curve>& curves, Rgba8 colour) {
  const double sx = double(picture.width) / src_w, sy = double(picture.height) / src_h;
  for (const Curve& c : curves) {
    std::vector<glm::dvec2> pts;
    for (const glm::dvec2& p : curve_as_drawn(c))
      pts.emplace_back((p.x + 0.5) * sx - 0.5, (p.y + 0.5) * sy - 0.5);
    if (pts.size() == 1)
      draw_marker(picture, pts[0], colour, 3.0);
    else
      draw_polyline(picture, pts, c.closed, colour, 1.2);
  }
}

}  // namespace

void ContactSheet::add_column(const Image* driver, int driver_w, int driver_h, const std::vector<Curve>& driver_curves,
                              const Image& target, const std::vector<Curve>& target_curves, const Image& animated) {
  Column c;
  if (driver) {
    c.rows[0] = shrink_to_height(*driver, row_height_);
  } else {
    c.rows[0] = Image::gray(std::max(1, int(std::lround(double(driver_w) * row_height_ / driver_h))), row_height_, 64);
  }
  draw_curves(c.rows[0], driver_w, driver_h, driver_curves, Rgba8{80, 255, 120, 255});
  c.rows[1] = shrink_to_height(target, row_height_);
  draw_curves(c.rows[1], target.width, target.height, target_curves, Rgba8{255, 170, 40, 255});
  c.rows[2] = shrink_to_height(animated, row_height_);
  columns_.push_back(std::move(c));
}

Image ContactSheet::compose() const {
  constexpr int gap = 6;
  int width = gap;
  for (const Column& c : columns_) {
    int w = 0;
    for (int r = 0; r < 3; ++r) w = std::max(w, c.rows[r].width);
    width += w + gap;
  }
  const int height = gap + 3 * (row_height_ + gap);
  Image sheet = Image::gray(width, height, 24);
  int x0 = gap;
  for (const Column& c : columns_) {
    int w = 0;
    for (int r = 0; r < 3; ++r) {
      const Image& p = c.rows[r];
      const int y0 = gap + r * (row_height_ + gap);
      for (int y = 0; y < p.height; ++y)
        std::copy(p.pixel(0, y), p.pixel(0, y) + size_t(p.width) * 4, sheet.pixel(x0, y0 + y));
      w = std::max(w, p.width);
    }
    x0 += w + gap;
  }
  return sheet;
}

}  // namespace rw
