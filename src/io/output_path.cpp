#include "io/output_path.h"

#include <cctype>
#include <filesystem>

#include "io/user_error.h"

namespace rw {

std::string lower_extension(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

void check_output_path(const std::string& path, const std::string& extension, const char* what) {
  if (lower_extension(path) != extension)
    throw file_error(path, std::string(what) + " must be a " + extension + " file");
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent))
    throw file_error(path, "the folder " + parent.string() + " does not exist");
}

}  // namespace rw
