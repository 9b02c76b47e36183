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

void check_output_folder(const std::string& path, const char* what) {
  namespace fs = std::filesystem;
  if (fs::exists(path) && !fs::is_directory(path)) throw file_error(path, std::string(what) + " must be a folder");
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty() && !fs::is_directory(parent))
    throw file_error(path, "the folder " + parent.string() + " does not exist");
}

void make_output_folder(const std::string& path, const char* what) {
  check_output_folder(path, what);
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec) throw file_error(path, "cannot make the folder: " + ec.message());
}

}  // namespace rw
