// libFuzzer target: load_image (the PNG/JPEG signature and declared-size checks, then stb) on
// arbitrary bytes. Expected rejections: rw::UserError. Anything else is a finding. A decoded
// image must be the size it says with 4 bytes a pixel, and must encode again with save_png.
//
// The limits are smaller than the defaults (2^28 pixels, 1 GiB of RGBA): the checks are the
// same code whatever the numbers, and a header that legitimately declares a 16384² image would
// otherwise make stb allocate and decode a gigabyte per input, which is slow, not a bug.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "fuzz_input_file.h"
#include "image/image_io.h"
#include "io/user_error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  static const std::string path = rw::fuzz::scratch_path("image");
  rw::fuzz::write_bytes(path, data, size);
  rw::ImageLimits limits;
  limits.max_side = 4096;
  limits.max_pixels = int64_t(1) << 22;
  rw::Image image;
  try {
    image = rw::load_image(path, limits);
  } catch (const rw::UserError&) {
    std::remove(path.c_str());
    return 0;
  }
  std::remove(path.c_str());
  rw::fuzz::require(image.width >= 1 && image.height >= 1 && image.width <= limits.max_side &&
                    image.height <= limits.max_side &&
                    image.rgba.size() == std::size_t(image.width) * std::size_t(image.height) * 4);
  // save_png's std::invalid_argument (a size and buffer that disagree) must not happen for an
  // image the loader made, so it is not caught.
  static const std::string png_path = rw::fuzz::scratch_path("image-out") + ".png";
  rw::save_png(png_path, image);
  std::remove(png_path.c_str());
  return 0;
}
