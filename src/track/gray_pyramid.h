#pragma once
// An image pyramid of a gray frame and bilinear sampling in it, for the sparse trackers
// (lucas_kanade.h, patch_align.h): level 0 is the frame, each level above it half the size of
// the one below, smoothed by the binomial [1 4 6 4 1]/16 before it is decimated (Bouguet,
// "Pyramidal implementation of the Lucas Kanade feature tracker", 2000).
#include <vector>

#include <glm/vec2.hpp>

#include "image/gray_frame.h"

namespace rw {

struct GrayPyramid {
  std::vector<GrayFrame> levels;
};

// As many levels as asked for, fewer where a level would be smaller than 8 px a side.
GrayPyramid make_pyramid(const GrayFrame& frame, int levels);

// The frame at p (pixel centres at integers), bilinear; beyond the frame, its edge repeated.
float sample(const GrayFrame& f, glm::dvec2 p);

}  // namespace rw
