// The snake's edge image (snap/edge_image.h) held to what Sobel must give on images whose
// gradient is known exactly: a Gaussian leaves a linear ramp as it is, so the magnitude of a
// ramp of slope (a, b) gray levels per pixel is 8·|(a, b)| everywhere away from the border.
#include <catch2/catch.hpp>

#include <cmath>

#include "snake_fixtures.h"
#include "snap/edge_image.h"

using namespace rw;

namespace {
Image gray_image(int w, int h, double (*f)(int, int)) {
  Image im = Image::blank(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      uint8_t* p = im.pixel(x, y);
      p[0] = p[1] = p[2] = uint8_t(std::lround(f(x, y)));
      p[3] = 255;
    }
  return im;
}
}  // namespace

TEST_CASE("edge image: a linear ramp reads 8 times its slope, in every direction", "[cpu][snap]") {
  const Image along_x = gray_image(40, 30, [](int x, int) { return 20.0 + 3.0 * x; });
  const Image diagonal = gray_image(40, 30, [](int x, int y) { return 10.0 + 2.0 * x + 3.0 * y; });
  for (double sigma : {0.0, 1.0, 2.0}) {
    const EdgeImage a = edge_image(along_x, sigma), d = edge_image(diagonal, sigma);
    const int m = 1 + int(std::ceil(3 * sigma));  // away from the replicated border
    for (int y = m; y < 30 - m; ++y)
      for (int x = m; x < 40 - m; ++x) {
        CHECK(a.at(x, y) == 24);
        CHECK(d.at(x, y) == int(std::lround(8 * std::sqrt(13.0))));
      }
  }
}

TEST_CASE("edge image: flat images and their borders are no edge; strong steps clamp at 255", "[cpu][snap]") {
  const EdgeImage flat = edge_image(gray_image(17, 9, [](int, int) { return 128.0; }));
  for (uint8_t v : flat.mag) CHECK(v == 0);
  const EdgeImage step = edge_image(gray_image(32, 8, [](int x, int) { return x < 16 ? 0.0 : 255.0; }), 0.0);
  CHECK(step.at(15, 4) == 255);
  CHECK(step.at(16, 4) == 255);
  CHECK(step.at(0, 4) == 0);
  CHECK(step.at(31, 4) == 0);
}

TEST_CASE("edge image: a step edge peaks on the pixels beside it, symmetrically", "[cpu][snap]") {
  // Dark left of x = 20.5 (between pixels 20 and 21), light right of it.
  const Image im = test::shape_image(48, 24, [](double x, double) { return x < 20.5; }, 0.0, 1);
  const EdgeImage e = edge_image(im, 2.0);
  for (int y = 0; y < 24; ++y) {
    CHECK(e.at(20, y) == e.at(21, y));
    for (int x = 0; x < 48; ++x)
      if (x != 20 && x != 21) CHECK(e.at(x, y) <= e.at(20, y));
    for (int k = 1; k < 8; ++k) CHECK(e.at(20 - k, y) == e.at(21 + k, y));
  }
  // A step of 130 between pixels 20 and 21, smoothed by the sampled Gaussian k (σ = 2):
  // s(21) − s(19) = 130·(k(0) + k(1)), and Sobel reads 4 times that (its [1 2 1] sums to 4).
  double z = 0;
  for (int t = -6; t <= 6; ++t) z += std::exp(-t * t / 8.0);
  CHECK(int(e.at(20, 12)) == int(std::lround(4 * 130 * (1 + std::exp(-1 / 8.0)) / z)));
}
