#include "image/resize.h"

#include <stb_image_resize.h>

namespace rw {

Image resized(const Image& image, int width, int height) {
  Image out = Image::blank(width, height);
  stbir_resize_uint8_srgb(image.rgba.data(), image.width, image.height, 0, out.rgba.data(), width, height, 0, 4, 3, 0);
  return out;
}

}  // namespace rw
