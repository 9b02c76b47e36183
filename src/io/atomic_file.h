#pragma once
// Writes a file under a temporary name beside its final one and renames it into place, so a
// crash or an error never leaves a half-written file under the final name (DESIGN.md, Files).
#include <cstdint>
#include <functional>
#include <span>
#include <string>

namespace rw {

// Calls write(tmp_path) and renames tmp_path to path if it returns normally; on an exception
// the temporary file is removed and the exception propagates.
void write_atomically(const std::string& path, const std::function<void(const std::string& tmp_path)>& write);

void write_file_atomically(const std::string& path, std::span<const uint8_t> bytes);
void write_file_atomically(const std::string& path, const std::string& text);

}  // namespace rw
