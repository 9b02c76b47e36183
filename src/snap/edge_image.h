#pragma once
// The image term of the snake (thesis §3.2): gradient magnitude as an 8-bit value, 0–255, the
// scale its thresholds (a corner needs magnitude > 100, E_image's min := max − 5) assume.
#include <cstdint>
#include <vector>

#include "image/gray_frame.h"
#include "image/image.h"

namespace rw {

struct EdgeImage {
  int width = 0, height = 0;
  std::vector<uint8_t> mag;  // width * height, row-major

  uint8_t at(int x, int y) const { return mag[size_t(y) * size_t(width) + size_t(x)]; }
};

// Gray (Rec. 601 luma of RGB; alpha ignored), smoothed along x and y by the sampled Gaussian
// of gaussian_taps(sigma) (none for sigma 0), then Sobel with its [1 2 1] weights. The
// magnitude is |Sobel| (8 times the slope of a ramp in gray levels per pixel, the 8-bit scale
// of OpenCV's Sobel), rounded and clamped to 255. Borders replicate the edge pixels, so the
// image's own border is no edge.
//
// Where it runs: here for `rotowarp snap`, one image: 1.8 ms at 512² on one core against
// 1.1–1.5 ms for gpu::EdgeKernel on lavapipe (kernels/edge.h), whose device start-up and
// pipeline compilation (60–200 ms per smoothing radius) a single image never earns back. The
// tracker, which needs an edge image every frame, uses the kernel. `rotowarp bench snap`
// prints both.
EdgeImage edge_image(const Image& image, double sigma = 1.0);
// The same from gray levels already made (to_gray), as the tracker has them.
EdgeImage edge_image(const GrayFrame& gray, double sigma = 1.0);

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
