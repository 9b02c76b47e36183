#pragma once
// Antialiased strokes over an RGBA image, for the overlays a user checks by eye.
#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>

#include "image/image.h"

namespace rw {

struct Rgba8 {
  uint8_t r, g, b, a;
};

// A polyline of the given width (px), each pixel blended by how much of it the stroke covers.
void draw_polyline(Image& image, const std::vector<glm::dvec2>& points, bool closed, Rgba8 colour, double width);
// A filled square marker of side `size` px centred on p.
void draw_marker(Image& image, glm::dvec2 p, Rgba8 colour, double size);
// Nearest-neighbour enlargement by an integer factor, coordinates scaling with it.
Image enlarge(const Image& image, int factor);

}  // namespace rw
