#pragma once
// What the memory tests measure, in the sanitizer build too. Under AddressSanitizer a process's
// resident memory also holds the sanitizer's own: the shadow (an eighth of what is mapped) and the
// quarantine of freed blocks (256 MiB by default), which fills as frames come and go, so resident
// memory grows although the program holds no more. There:
// - a measured command runs without the quarantine (its peak resident memory is then the
//   program's plus the shadow and the red zones);
// - a test measuring its own process counts the heap in use by ASan's allocator (every block of
//   the project's, FFmpeg's and lavapipe's, none in quarantine).
#include <cstddef>
#include <fstream>
#include <string>

#if defined(__SANITIZE_ADDRESS__)
#define ROTOWARP_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define ROTOWARP_TEST_ASAN 1
#endif
#endif
#ifdef ROTOWARP_TEST_ASAN
// From <sanitizer/allocator_interface.h>, which clang has and Debian's gcc does not.
extern "C" size_t __sanitizer_get_current_allocated_bytes();
#endif

namespace rw::test {

#ifdef ROTOWARP_TEST_ASAN
constexpr bool kAddressSanitizer = true;
#else
constexpr bool kAddressSanitizer = false;
#endif

// Put before a shell command whose peak memory is measured.
inline std::string measured_command_env() { return kAddressSanitizer ? "ASAN_OPTIONS=quarantine_size_mb=0 " : ""; }

// A field of /proc/self/status in KiB (VmHWM:, VmRSS:), -1 if absent.
inline long status_kib(const char* field) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(field, 0) == 0) return std::stol(line.substr(std::string(field).size()));
  return -1;
}

// Memory this process holds now, in KiB: resident memory, or under ASan the heap in use.
inline long held_kib() {
#ifdef ROTOWARP_TEST_ASAN
  return long(__sanitizer_get_current_allocated_bytes() / 1024);
#else
  return status_kib("VmRSS:");
#endif
}

}  // namespace rw::test
