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
  // What every reader of images and video frames uses unless given others: the defaults above,
  // or what the command line's --max-image-side and --max-image-pixels set (src/app/main.cpp).
  static ImageLimits& process_default();
};
// The most a limit may be raised to: stb_image holds no more than 2^31 - 1 bytes of RGBA, and the
// drawings' coordinates are checked against 32768 a side (drawing/drawing_io.h).
inline constexpr int max_image_side_ceiling = 32768;
inline constexpr int64_t max_image_pixels_ceiling = (int64_t(1) << 29) - 1;

inline constexpr std::uintmax_t max_image_file_bytes = std::uintmax_t(1) << 30;

// PNG or JPEG, any bit depth and channel count, decoded to 8-bit RGBA.
Image load_image(const std::string& path, const ImageLimits& limits = ImageLimits::process_default());

// Writes under a temporary name and renames (io/atomic_file.h). Throws std::invalid_argument for
// an image whose size and buffer disagree.
void save_png(const std::string& path, const Image& image);

}  // namespace rw
