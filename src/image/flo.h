#pragma once
// Middlebury optical-flow files (.flo), the format OpenCV's readOpticalFlow/writeOpticalFlow and
// the flow benchmarks use: the float 202021.25 (the bytes "PIEH"), int32 width, int32 height,
// then width*height (u, v) float32 pairs, row-major, all little-endian.
#include <string>
#include <vector>

namespace rw {

inline constexpr int max_flo_side = 32768;
inline constexpr long long max_flo_pixels = 1LL << 28;

// uv holds u, v interleaved per pixel, row-major, width * height * 2 floats. Writes under a
// temporary name and renames (io/atomic_file.h). Throws std::invalid_argument for sizes the
// reader would refuse or a uv of the wrong length.
void write_flo(const std::string& path, int width, int height, const std::vector<float>& uv);

// Throws UserError, starting with the path, for a wrong tag, dimensions out of range or a file
// whose size is not exactly what its dimensions call for.
std::vector<float> read_flo(const std::string& path, int& width, int& height);

}  // namespace rw
