#pragma once
// Loading PNG and JPEG images and saving PNG. Anything the loader cannot trust is a UserError
// of one line that starts with the file.
#include <cstdint>
#include <string>

#include "image/image.h"

namespace rw {

// Checked against the dimensions the file declares, before any pixel is decoded, so that a small
// file claiming a huge image cannot make the loader allocate it.
struct ImageLimits {
  int max_side = 32768;
  int64_t max_pixels = int64_t(1) << 28;
};

inline constexpr std::uintmax_t max_image_file_bytes = std::uintmax_t(1) << 30;

// PNG or JPEG, any bit depth and channel count, decoded to 8-bit RGBA.
Image load_image(const std::string& path, const ImageLimits& limits = {});

// Writes under a temporary name and renames (io/atomic_file.h). Throws std::invalid_argument for
// an image whose size and buffer disagree.
void save_png(const std::string& path, const Image& image);

}  // namespace rw
