#pragma once
// A clip whose frames a lossy codec keeps recognisable, for the video tests: frame i is a flat
// colour coded by its index, with an 8x8 white square moving right; flat areas survive a lossy
// codec to within a few levels.
#include <array>
#include <cstdint>

#include "image/image.h"

namespace rw::test {

struct SquareClip {
  int x0, dx;                 // the square's left edge in frame i: x0 + dx·i
  std::array<int, 3> c0, dc;  // the background of frame i: c0 + dc·i
  static constexpr int y = 20;  // the square's top edge

  int square_x(int i) const { return x0 + dx * i; }
  std::array<int, 3> colour(int i) const { return {c0[0] + dc[0] * i, c0[1] + dc[1] * i, c0[2] + dc[2] * i}; }

  Image frame(int w, int h, int i) const {
    Image image = Image::blank(w, h);
    const auto c = colour(i);
    for (int yy = 0; yy < h; ++yy)
      for (int x = 0; x < w; ++x) {
        const bool in_square = x >= square_x(i) && x < square_x(i) + 8 && yy >= y && yy < y + 8;
        uint8_t* p = image.pixel(x, yy);
        for (int k = 0; k < 3; ++k) p[k] = in_square ? 255 : uint8_t(c[std::size_t(k)]);
        p[3] = 255;
      }
    return image;
  }
};

}  // namespace rw::test
