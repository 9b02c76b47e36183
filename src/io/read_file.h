#pragma once
// Reading a whole file that a user handed us, refusing it by its size before anything is read
// (so a huge file, or /dev/zero, is refused rather than loaded).
#include <cstdint>
#include <string>
#include <vector>

namespace rw {

// The file's bytes; a UserError naming the file if it cannot be read or holds more than
// max_bytes ("... over the limit of N for <what>").
std::vector<uint8_t> read_file(const std::string& path, std::uintmax_t max_bytes, const std::string& what);

// Its first `count` bytes (all of them when it is shorter), refused as read_file refuses it: for a
// reader that checks a header before it reads the rest.
std::vector<uint8_t> read_file_start(const std::string& path, std::uintmax_t max_bytes, const std::string& what,
                                     std::size_t count);

}  // namespace rw
