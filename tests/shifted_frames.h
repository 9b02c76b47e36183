#pragma once
// A driving clip with a known motion, for the commands that track one (track, animate): the
// astronaut moved right by `dx` px a frame (edge pixels repeated), as frames/0000.png, ....
#include <algorithm>
#include <cstdio>

#include "cli_sandbox.h"
#include "image/image_io.h"

namespace rw::test {

inline void write_shifted_frames(const Sandbox& box, int count, int dx) {
  const Image first = load_image(ROTOWARP_ASSETS "/astronaut.png");
  fs::create_directories(box.path("frames"));
  for (int k = 0; k < count; ++k) {
    Image f = Image::blank(first.width, first.height);
    for (int y = 0; y < f.height; ++y)
      for (int x = 0; x < f.width; ++x) {
        const uint8_t* s = first.pixel(std::max(0, x - k * dx), y);
        std::copy(s, s + 4, f.pixel(x, y));
      }
    char name[32];
    std::snprintf(name, sizeof name, "frames/%04d.png", k);
    save_png(box.path(name), f);
  }
}

}  // namespace rw::test
