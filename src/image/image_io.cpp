#include "image/image_io.h"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>

#include <stb_image.h>
#include <stb_image_write.h>

#include "io/atomic_file.h"
#include "io/read_file.h"
#include "io/user_error.h"

namespace rw {
namespace {


bool is_png(const std::vector<uint8_t>& b) {
  static constexpr uint8_t signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  return b.size() >= 8 && std::memcmp(b.data(), signature, 8) == 0;
}

bool is_jpeg(const std::vector<uint8_t>& b) { return b.size() >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF; }

std::string stb_reason() {
  // stb reports an unknown critical chunk by its type, which is empty when a PNG is cut off
  // between chunks.
  const char* reason = stbi_failure_reason();
  return reason != nullptr && *reason != '\0' ? reason : "corrupt or truncated data";
}

std::string size_text(int64_t w, int64_t h) { return std::to_string(w) + "x" + std::to_string(h); }

uint32_t be16(const uint8_t* p) { return uint32_t(p[0]) << 8 | p[1]; }
uint32_t be32(const uint8_t* p) { return be16(p) << 16 | be16(p + 2); }

struct DeclaredSize {
  int64_t width = 0, height = 0;
};

// The size a PNG declares, from its IHDR chunk, which the format requires to come first.
DeclaredSize png_size(const std::vector<uint8_t>& b, const std::string& path) {
  if (b.size() < 24 || be32(&b[8]) != 13 || std::memcmp(&b[12], "IHDR", 4) != 0) {
    throw file_error(path, "corrupt PNG: it does not start with an IHDR chunk");
  }
  return {be32(&b[16]), be32(&b[20])};
}

// The size a JPEG declares, from its first frame header (SOFn), found by walking the marker
// segments that precede it; none when b ends or the image data starts before one.
std::optional<DeclaredSize> jpeg_size(const std::vector<uint8_t>& b) {
  std::size_t at = 2;
  while (at < b.size() && b[at] == 0xFF) {
    while (at < b.size() && b[at] == 0xFF) ++at;  // fill bytes may precede a marker
    if (at >= b.size()) break;
    const uint8_t marker = b[at++];
    if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD8)) continue;  // no length follows
    if (marker == 0x00 || marker == 0xD9 || marker == 0xDA) break;       // not a marker, end, image data
    if (at + 2 > b.size()) break;
    const uint32_t length = be16(&b[at]);
    const bool frame = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (frame) {
      if (length < 7 || at + 7 > b.size()) break;
      return DeclaredSize{be16(&b[at + 5]), be16(&b[at + 3])};
    }
    if (length < 2) break;
    at += length;
  }
  return std::nullopt;
}

// Debian 12's stb_image (git 2022-09-08) copies a DHT table's 16 code counts into a 257-byte
// array without checking that they sum to at most 256 (upstream added that check in 2023), so a
// table claiming more codes writes past it: found by tests/fuzz/fuzz_image.cpp, regression test
// in tests/test_fuzz_regressions.cpp. stb reads a DHT wherever it finds the bytes FF C4 as a
// marker, so every FF C4 pair in the file is read here as stb would read a DHT (its tables in
// turn, a byte past the end read as 0, as stbi__get8 does) and the file refused if any table
// holds more than 256 codes. A pair that is not a marker (inside an APPn or DQT payload) is
// checked too: that can refuse a valid file only if those bytes also read as such a table.
// Returns the offset of the first such table, or 0 for none.
std::size_t jpeg_oversized_huffman_table(const std::vector<uint8_t>& b) {
  const auto byte = [&](std::size_t i) -> int { return i < b.size() ? b[i] : 0; };
  for (std::size_t m = 0; m + 1 < b.size(); ++m) {
    if (b[m] != 0xFF || b[m + 1] != 0xC4) continue;
    std::size_t at = m + 2;
    long remaining = long(byte(at) << 8 | byte(at + 1)) - 2;
    at += 2;
    while (remaining > 0 && at < b.size()) {
      const int q = byte(at++);
      if ((q >> 4) > 1 || (q & 15) > 3) break;  // stb refuses the table itself
      long codes = 0;
      for (int i = 0; i < 16; ++i) codes += byte(at++);
      if (codes > 256) return m;
      at += std::size_t(codes);
      remaining -= 17 + codes;
    }
  }
  return 0;
}

// The same stb decodes a scan with whatever its Huffman table structs held when they were
// allocated (malloc, not zeroed) when the scan names a table that no DHT defined: an
// out-of-bounds heap read in a release build (an assertion at stb_image.h:2115 in the fuzz
// build), found by tests/fuzz/fuzz_image.cpp. The marker segments are walked here as stb walks
// them, the tables each DHT defines recorded, and the file refused at the first scan that uses
// one before it is defined: a sequential scan uses its components' DC and AC tables, a
// progressive one its DC tables in a first DC scan (Ss = 0, Ah = 0) and its AC tables in an AC
// scan (Ss > 0), as stbi__parse_entropy_coded_data does. Returns the scan's offset, or 0.
std::size_t jpeg_scan_with_undefined_table(const std::vector<uint8_t>& b) {
  bool defined[2][4] = {};  // [DC, AC][table id]
  bool progressive = false;
  std::size_t at = 2;
  while (at + 1 < b.size()) {
    if (b[at] != 0xFF) return 0;  // not where a marker must be: stb refuses the file itself
    while (at < b.size() && b[at] == 0xFF) ++at;
    if (at >= b.size()) return 0;
    const std::size_t marker_at = at - 1;
    const uint8_t marker = b[at++];
    if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD8)) continue;
    if (marker == 0xD9 || at + 2 > b.size()) return 0;
    const std::size_t length = be16(&b[at]);
    if (length < 2 || at + length > b.size()) return 0;
    const uint8_t* seg = &b[at + 2];
    const std::size_t n = length - 2;
    if (marker == 0xC4) {
      for (std::size_t i = 0; i + 17 <= n;) {
        const int tc = seg[i] >> 4, th = seg[i] & 15;
        if (tc > 1 || th > 3) break;
        std::size_t codes = 0;
        for (int k = 1; k <= 16; ++k) codes += seg[i + size_t(k)];
        defined[tc][th] = true;
        i += 17 + codes;
      }
    } else if (marker >= 0xC0 && marker <= 0xCF && marker != 0xC8 && marker != 0xCC) {
      progressive = marker == 0xC2;
    } else if (marker == 0xDA) {
      if (n < 1) return 0;
      const std::size_t ns = seg[0];
      if (n < 1 + 2 * ns + 3) return 0;
      const int ss = seg[1 + 2 * ns], ah = seg[3 + 2 * ns] >> 4;
      for (std::size_t c = 0; c < ns; ++c) {
        const int td = seg[2 + 2 * c] >> 4, ta = seg[2 + 2 * c] & 15;
        if (td > 3 || ta > 3) return 0;  // stb refuses these itself
        const bool uses_dc = !progressive || (ss == 0 && ah == 0), uses_ac = !progressive || ss > 0;
        if ((uses_dc && !defined[0][td]) || (uses_ac && !defined[1][ta])) return marker_at;
      }
      // The entropy-coded data runs to the next marker: FF followed by neither 00 (a stuffed
      // FF) nor a restart marker.
      at += length;
      while (at + 1 < b.size() && !(b[at] == 0xFF && b[at + 1] != 0x00 && !(b[at + 1] >= 0xD0 && b[at + 1] <= 0xD7)))
        ++at;
      continue;
    }
    at += length;
  }
  return 0;
}

// Where a PNG that stb cannot decode was cut short, for a message that says so rather than stb's
// "outofdata" or the letters of a chunk type cut in half: "" unless its chunks run past the end
// of the file or stop before the IEND chunk that stb requires. With `past_end_only`, only a
// chunk that runs past the end counts: that is checked before stb, which grows its buffer to a
// chunk's declared length before reading it (fuzz_image: 139 bytes declaring a 2 GiB IDAT chunk
// made it allocate 2 GiB).
std::string png_truncation(const std::vector<uint8_t>& b, bool past_end_only = false) {
  std::size_t at = 8;
  for (; at + 12 <= b.size(); at += 12 + std::size_t(be32(&b[at]))) {
    const std::string type(reinterpret_cast<const char*>(&b[at + 4]), 4);
    const bool named = std::all_of(type.begin(), type.end(), [](char c) { return std::isalpha(uint8_t(c)) != 0; });
    if (at + 12 + std::size_t(be32(&b[at])) > b.size())
      return "inside the " + (named ? type + " " : "") + "chunk at byte " + std::to_string(at);
    if (type == "IEND") return "";
  }
  if (at < b.size()) return "inside the chunk at byte " + std::to_string(at);
  return past_end_only ? "" : "before the IEND chunk";
}

// The same for a JPEG, walking its marker segments and the image data of each scan as
// jpeg_scan_with_undefined_table does: "" unless they run past the end of the file before the
// end-of-image marker, or when a byte that is not a marker stands where one must (corrupt, not cut short).
std::string jpeg_truncation(const std::vector<uint8_t>& b) {
  std::size_t at = 2;
  while (at < b.size()) {
    if (b[at] != 0xFF) return "";
    const std::size_t marker_at = at;
    while (at < b.size() && b[at] == 0xFF) ++at;
    if (at >= b.size()) break;
    const uint8_t marker = b[at++];
    if (marker == 0xD9) return "";
    if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD8)) continue;
    if (at + 2 > b.size() || at + be16(&b[at]) > b.size())
      return "inside the segment at byte " + std::to_string(marker_at);
    if (be16(&b[at]) < 2) return "";
    at += be16(&b[at]);
    if (marker != 0xDA) continue;
    while (at + 1 < b.size() && !(b[at] == 0xFF && b[at + 1] != 0x00 && !(b[at + 1] >= 0xD0 && b[at + 1] <= 0xD7)))
      ++at;
    if (at + 1 >= b.size()) return "inside the image data of the scan at byte " + std::to_string(marker_at);
  }
  return "before the end-of-image marker";
}

// Enough of the start of a file for its header, read before the rest so that a file declaring
// an image over the limits is refused without reading its data: `rotowarp snap` on a 700 MiB file
// declaring 100000x100000 took 5.5 s and 750 MB to refuse it when the file was read whole first,
// 0.1 s and 36 MB now. A JPEG's metadata segments (EXIF, ICC) can push its frame header further;
// then the whole file is read to find it.
constexpr std::size_t image_header_bytes = 64 << 10;

}  // namespace

ImageLimits& ImageLimits::process_default() {
  static ImageLimits limits;
  return limits;
}

Image load_image(const std::string& path, const ImageLimits& limits) {
  std::vector<uint8_t> bytes = read_file_start(path, max_image_file_bytes, "an image", image_header_bytes);
  const auto read_whole = [&] {
    if (bytes.size() == image_header_bytes) bytes = read_file(path, max_image_file_bytes, "an image");
  };
  if (bytes.empty()) throw file_error(path, "file is empty");
  // Checked here rather than left to stb so the message says what was expected.
  const bool png = is_png(bytes);
  if (!png && !is_jpeg(bytes)) throw file_error(path, "not a PNG or JPEG image");
  const char* kind = png ? "PNG" : "JPEG";

  // The declared size is read from the header by hand, not with stbi_info_from_memory: stb
  // refuses any header over 2^30 bytes of pixels and then reports only "unknown image type",
  // so it cannot say how big the image claims to be, which is the message the user needs.
  std::optional<DeclaredSize> declared = png ? png_size(bytes, path) : jpeg_size(bytes);
  if (!declared) {
    read_whole();
    declared = jpeg_size(bytes);
  }
  if (!declared) throw file_error(path, "corrupt JPEG: no frame header before the image data");
  const auto [w, h] = *declared;
  if (w <= 0 || h <= 0) throw file_error(path, "image is " + size_text(w, h) + ", it has no pixels");
  if (w > limits.max_side || h > limits.max_side) {
    throw file_error(path, "image is " + size_text(w, h) + ", over the limit of " + std::to_string(limits.max_side) +
                               " pixels a side");
  }
  if (w * h > limits.max_pixels) {
    throw file_error(path, "image is " + size_text(w, h) + " (" + std::to_string(w * h) +
                               " pixels), over the limit of " + std::to_string(limits.max_pixels) + " pixels");
  }

  read_whole();
  const auto truncated = [&](const std::string& where) {
    return file_error(path, std::string("cannot decode ") + kind + ": the file is truncated (its " +
                                std::to_string(bytes.size()) + " bytes end " + where + ")");
  };
  if (png) {
    if (const std::string cut = png_truncation(bytes, true); !cut.empty()) throw truncated(cut);
  } else {
    if (const std::size_t at = jpeg_oversized_huffman_table(bytes); at != 0) {
      throw file_error(path, "corrupt JPEG: the Huffman table at byte " + std::to_string(at) +
                                 " defines more than 256 codes");
    }
    if (const std::size_t at = jpeg_scan_with_undefined_table(bytes); at != 0)
      throw file_error(path, "corrupt JPEG: the scan at byte " + std::to_string(at) +
                                 " uses a Huffman table that no table before it defines");
  }

  // stb takes the length as an int; the file cap (1 GiB) keeps it in range.
  int dw = 0, dh = 0, channels = 0;
  stbi_uc* pixels = stbi_load_from_memory(bytes.data(), static_cast<int>(bytes.size()), &dw, &dh, &channels, 4);
  if (pixels == nullptr) {
    const std::string cut = png ? png_truncation(bytes) : jpeg_truncation(bytes);
    if (!cut.empty()) throw truncated(cut);
    throw file_error(path, std::string("cannot decode ") + kind + ": " + stb_reason());
  }
  Image image;
  image.width = dw;
  image.height = dh;
  image.rgba.assign(pixels, pixels + std::size_t(dw) * std::size_t(dh) * 4);
  stbi_image_free(pixels);
  if (dw != w || dh != h) {
    throw file_error(path, "decoded " + size_text(dw, dh) + " pixels but the header says " + size_text(w, h));
  }
  return image;
}

void save_png(const std::string& path, const Image& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgba.size() != std::size_t(image.width) * std::size_t(image.height) * 4) {
    throw std::invalid_argument("save_png: a " + size_text(image.width, image.height) + " image with " +
                                std::to_string(image.rgba.size()) + " bytes of pixels");
  }
  std::vector<uint8_t> encoded;
  const auto append = [](void* context, void* data, int size) {
    auto* out = static_cast<std::vector<uint8_t>*>(context);
    const auto* p = static_cast<const uint8_t*>(data);
    out->insert(out->end(), p, p + size);
  };
  if (!stbi_write_png_to_func(append, &encoded, image.width, image.height, 4, image.rgba.data(), image.width * 4)) {
    throw file_error(path, "cannot encode PNG");
  }
  write_file_atomically(path, encoded);
}

}  // namespace rw
