#pragma once
// A frame as the trackers see it: brightness on the 0–255 scale of the 8-bit frames, as floats,
// row-major, so that thresholds (block flatness, the flow's α) read in gray levels.
#include <algorithm>
#include <vector>

#include "image/image.h"

namespace rw {

struct GrayFrame {
  int width = 0, height = 0;
  std::vector<float> v;

  float at(int x, int y) const { return v[size_t(y) * size_t(width) + size_t(x)]; }
  // Pixels beyond the frame repeat its edge.
  float clamped(int x, int y) const { return at(std::clamp(x, 0, width - 1), std::clamp(y, 0, height - 1)); }
};

// Rec. 601 luma, 0.299 R + 0.587 G + 0.114 B, alpha ignored: the gray of the trackers and of
// snap/edge_image.h (and of shaders/edge_image.comp).
GrayFrame to_gray(const Image& image);

}  // namespace rw
