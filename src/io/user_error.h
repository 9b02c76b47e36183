#pragma once
// Errors the user can fix (a bad file, a bad argument). They reach the user as one line and a
// non-zero exit; programming and driver errors use other types (gpu/vk_error.h).
#include <stdexcept>
#include <string>

namespace rw {

class UserError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// "path: what" — every message about a file starts with the file it is about.
inline UserError file_error(const std::string& path, const std::string& what) {
  return UserError(path + ": " + what);
}

}  // namespace rw
