#pragma once
// Checks on an output path made before any work, so that a run which would fail at the end
// (wrong extension, missing folder) fails at once and writes nothing.
#include <string>

namespace rw {

// The path's extension with its dot, lower case ("clip.MP4" → ".mp4"; "" when it has none).
std::string lower_extension(const std::string& path);

// Throws "path: <what> must be a <extension> file" or "path: the folder ... does not exist".
// `extension` is lower case with its dot (".png"); the path's is compared case-insensitively.
void check_output_path(const std::string& path, const std::string& extension, const char* what);

// For an output folder (numbered frames): throws "path: <what> must be a folder" when path is a
// file, or "path: the folder PARENT does not exist" (the folder itself may be missing).
void check_output_folder(const std::string& path, const char* what);
// Checks it as above and makes it if missing.
void make_output_folder(const std::string& path, const char* what);

}  // namespace rw
