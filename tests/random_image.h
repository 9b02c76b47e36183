#pragma once
// An image of uniformly random bytes, the same for a seed on every run: the GPU kernels' tests
// against their CPU references (warp, edge image, the warp under a memory cap).
#include <cstdint>
#include <random>

#include "image/image.h"

namespace rw::test {

inline Image random_image(int w, int h, uint32_t seed) {
  std::mt19937 rng(seed);
  Image im = Image::blank(w, h);
  for (auto& v : im.rgba) v = uint8_t(rng() & 0xff);
  return im;
}

}  // namespace rw::test
