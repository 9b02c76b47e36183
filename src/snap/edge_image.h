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

}  // namespace rw
