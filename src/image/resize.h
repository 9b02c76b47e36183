#pragma once
// Resizing an RGBA image (stb_image_resize, filtered in linear light, alpha kept apart): the
// target at another output size, the pictures of a contact sheet.
#include "image/image.h"

namespace rw {

Image resized(const Image& image, int width, int height);

}  // namespace rw
