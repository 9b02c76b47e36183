// Every input the fuzz targets (tests/fuzz/) found a bug with, minimised (libFuzzer's
// -minimize_crash=1) and embedded here, with the UserError it must now get.
#include <catch2/catch.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "image/image_io.h"
#include "temp_dir.h"
#include "user_error_check.h"

namespace {

using rw::test::TempDir;

// fuzz_image: a JPEG with a frame header and then a DHT (FF C4, length 0x0501, table 0x01) whose
// code counts are 0xC7, 0xFF and then zeros past the end of the file (as stb reads them): 454
// codes, where a table holds at most 256. Debian 12's stb_image did not check the sum and wrote past
// stbi__huffman::size[257] (UBSan: index 257 out of bounds, stb_image.h:1990).
const std::vector<uint8_t> jpeg_dht_over_256_codes = {
    0xff, 0xd8, 0xff, 0xc0, 0x00, 0x11, 0x08, 0x00, 0x07, 0x00, 0x09, 0x03, 0xd9, 0x22,
    0x00, 0x02, 0x11, 0x01, 0x03, 0x11, 0x01, 0xff, 0xc4, 0x05, 0x01, 0x01, 0xc7, 0xff,
};

}  // namespace

TEST_CASE("fuzz regression: a JPEG Huffman table of more than 256 codes is refused before stb", "[cpu]") {
  TempDir dir;
  const std::string path = dir.write("dht.jpg", jpeg_dht_over_256_codes);
  rw::test::require_user_error([&] { rw::load_image(path); }, path, "Huffman table at byte 21 defines more than 256 codes");
}
