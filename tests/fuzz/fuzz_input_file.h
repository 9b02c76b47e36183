#pragma once
// The image and .flo readers take a path and have no parse-from-memory entry point, so each
// input is written to a file first: in /dev/shm where it exists (no disk I/O per input), named
// by the process so that libFuzzer's -jobs/-fork workers do not share one.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

namespace rw::fuzz {

inline std::string scratch_path(const std::string& stem) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::is_directory("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
  return (dir / ("rotowarp-fuzz-" + stem + "-" + std::to_string(::getpid()))).string();
}

inline void write_bytes(const std::string& path, const uint8_t* data, std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  // A scratch file that cannot be written is a broken harness, not a finding in the reader.
  if (!out) std::abort();
}

// A check of the harness's own invariant (a round trip that does not come back the same):
// abort, so that libFuzzer saves the input as a crash.
inline void require(bool ok) {
  if (!ok) std::abort();
}

}  // namespace rw::fuzz
