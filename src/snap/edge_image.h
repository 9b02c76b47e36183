#pragma once
// The image term of the snake (thesis §3.2): gradient magnitude as an 8-bit value, 0–255, the
// scale its thresholds (a corner needs magnitude > 100, E_image's min := max − 5) assume.
#include <cstdint>
#include <vector>

#include "image/image.h"

namespace rw {

struct EdgeImage {
  int width = 0, height = 0;
  std::vector<uint8_t> mag;  // width * height, row-major

  uint8_t at(int x, int y) const { return mag[size_t(y) * size_t(width) + size_t(x)]; }
};

// Gray (Rec. 601 luma of RGB; alpha ignored), smoothed by the 5-tap binomial [1 4 6 4 1]/16
// along x and y (σ = 1 px: light enough to keep a step edge's peak on the pixels beside it,
// and it cuts the gradient noise of σ = 10 gray-level noise about fivefold), then Sobel.
// The magnitude is |Sobel| / 4, i.e. I(x+1) − I(x−1) on a ramp: a full-contrast step between
// two pixels would read 255; it is rounded and clamped to 255. Borders replicate the edge
// pixels, so the image's own border is no edge.
EdgeImage edge_image(const Image& image, double sigma = 1.0);

// The smoothing's taps: the Gaussian of standard deviation sigma sampled at −r..r,
// r = max(1, ⌈3σ⌉), normalised to sum 1.
std::vector<float> gaussian_taps(double sigma);

// The standard deviation of the image's noise in gray levels, by Immerkær's estimator ("Fast
// noise variance estimation", CVIU 1996): the mean absolute response to the mask
// [1 −2 1; −2 4 −2; 1 −2 1], which cancels smooth image structure, times √(π/2) / 6.
// Measured: 0.2 on a clean synthetic disc, 10.2 on it with σ = 10 noise added, 2.4 on the
// bundled astronaut photograph.
double estimate_noise(const Image& image);

// The smoothing the snake's edge image gets for an image of this noise: noise / 5 px, within
// [1, 2]. Measured (tests/test_snake.cpp shapes started 3–5 px off, and the astronaut's eye and
// mouth): with σ = 10 noise, smoothing by 1 or 1.5 px left points trapped on noise up to 8 px
// from the edge and 2 px left none; on the photograph 2 px blurred its 8 px tall eye into one
// blob the contour collapsed into (1.4 px from hand-placed edge points on average, the mouth
// 6.4), and 1 px kept it (0.3 and 1.3).
double smoothing_for_noise(double noise);

}  // namespace rw
