#pragma once
// Reading and writing `*.drawing.json` (DESIGN.md, Files). The reader rejects anything it cannot
// trust with a UserError of one line that starts with the file and names the place, e.g.
//   face.drawing.json: curves[2] ("mouth").points[5][1]: not a finite number
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "drawing/drawing.h"
#include "drawing/motion.h"

namespace rw {

// Limits on what a reader accepts; the writer enforces the same ones, so whatever it writes can
// be read back.
inline constexpr int max_drawing_side = 32768;
inline constexpr std::size_t max_points_per_curve = 100'000;
inline constexpr std::size_t max_points_per_drawing = 1'000'000;
inline constexpr int max_json_depth = 64;
inline constexpr std::uintmax_t max_drawing_file_bytes = std::uintmax_t(64) << 20;
// A motion of a few hundred points per frame for an hour at 30 fps is ~30M points.
inline constexpr std::size_t max_points_per_motion = 50'000'000;
inline constexpr std::uintmax_t max_motion_file_bytes = std::uintmax_t(2) << 30;
inline constexpr double max_motion_fps = 1000.0;

Drawing read_drawing(const std::string& path);
Drawing parse_drawing(const std::string& text, const std::string& path_for_messages);

// Writes under a temporary name and renames (io/atomic_file.h). Throws UserError, and writes
// nothing, for a drawing the reader would reject.
void write_drawing(const std::string& path, const Drawing& drawing);

// `*.motion.json`, checked as drawings are, and so that every frame holds the first frame's
// curves in its order with its point counts, frame indices ascend and the fps is in (0, 1000].
Motion read_motion(const std::string& path);
Motion parse_motion(const std::string& text, const std::string& path_for_messages);
void write_motion(const std::string& path, const Motion& motion);

// Throws "path: drawing is WxH but the image is WxH" unless the sizes match.
void check_same_canvas(const Drawing& drawing, int width, int height, const std::string& path);

// A curve name as it appears in messages: in double quotes, with quotes and control characters
// escaped as in JSON, so a message stays one line whatever the name holds.
std::string quote_name(std::string_view name);
// Several, comma-separated: "a", "b", "c".
std::string quote_names(const std::vector<std::string>& names);

}  // namespace rw
