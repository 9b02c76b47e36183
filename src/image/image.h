#pragma once
// An 8-bit RGBA image in memory, the one pixel format the engine works in: loaders convert to
// it, so nothing downstream branches on channel counts.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace rw {

struct Image {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgba;  // width * height * 4 bytes, row-major, top row first

  // Transparent black, the right size.
  static Image blank(int width, int height) {
    return Image{width, height, std::vector<uint8_t>(std::size_t(width) * std::size_t(height) * 4, 0)};
  }
  // Opaque gray, the background of overlays and contact sheets.
  static Image gray(int width, int height, uint8_t level) {
    Image g = blank(width, height);
    for (std::size_t i = 0; i < g.rgba.size(); i += 4) {
      g.rgba[i] = g.rgba[i + 1] = g.rgba[i + 2] = level;
      g.rgba[i + 3] = 255;
    }
    return g;
  }

  // Red and blue exchanged in every pixel: the bytes of a B, G, R, A surface (a window's
  // swapchain), and back.
  void swap_red_blue() {
    for (std::size_t i = 0; i < rgba.size(); i += 4) {
      const uint8_t r = rgba[i];
      rgba[i] = rgba[i + 2];
      rgba[i + 2] = r;
    }
  }

  uint8_t* pixel(int x, int y) { return rgba.data() + (std::size_t(y) * std::size_t(width) + std::size_t(x)) * 4; }
  const uint8_t* pixel(int x, int y) const {
    return rgba.data() + (std::size_t(y) * std::size_t(width) + std::size_t(x)) * 4;
  }
};

}  // namespace rw
