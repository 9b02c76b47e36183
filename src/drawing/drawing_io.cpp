#include "drawing/drawing_io.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "io/atomic_file.h"
#include "io/read_file.h"
#include "io/user_error.h"

namespace rw {
namespace {

using nlohmann::json;

constexpr std::string_view format_tag = "rotowarp.drawing/1";
constexpr std::string_view motion_format_tag = "rotowarp.motion/1";

std::string read_text(const std::string& path) {
  const std::vector<uint8_t> bytes = read_file(path, max_drawing_file_bytes, "a drawing");
  return std::string(bytes.begin(), bytes.end());
}

// nlohmann's messages start with "[json.exception.parse_error.101] "; the user needs the rest.
std::string json_reason(const json::exception& e) {
  std::string what = e.what();
  if (!what.empty() && what.front() == '[') {
    const std::size_t end = what.find("] ");
    if (end != std::string::npos) what.erase(0, end + 2);
  }
  for (char& c : what) {
    if (static_cast<unsigned char>(c) < 0x20) c = ' ';
  }
  return what;
}

std::string curve_place(std::size_t index, const std::string* name, const std::string& prefix = "") {
  std::string place = prefix + "curves[" + std::to_string(index) + "]";
  if (name != nullptr) place += " (" + quote_name(*name) + ")";
  return place;
}

// What a wrong value is, for "not an integer (it is ...)": short values as written, long ones by kind.
std::string describe(const json& v) {
  if (v.is_array()) return "an array";
  if (v.is_object()) return "an object";
  std::string text = v.dump(-1, ' ', false, json::error_handler_t::replace);
  if (text.size() > 40) return v.is_string() ? "a long string" : "a number";
  return text;
}

int read_side(const json& root, const char* key, const std::string& path) {
  const auto it = root.find(key);
  if (it == root.end()) throw file_error(path, std::string(key) + ": missing");
  if (!it->is_number_integer()) {
    throw file_error(path, std::string(key) + ": not an integer (it is " + describe(*it) + ")");
  }
  // nlohmann stores non-negative integers as unsigned, and one past INT64_MAX would wrap
  // through get<int64_t>.
  const bool in_range =
      it->is_number_unsigned()
          ? it->get<std::uint64_t>() >= 1 && it->get<std::uint64_t>() <= std::uint64_t(max_drawing_side)
          : it->get<std::int64_t>() >= 1 && it->get<std::int64_t>() <= max_drawing_side;
  if (!in_range) {
    throw file_error(path,
                     std::string(key) + ": " + it->dump() + " is not in [1, " + std::to_string(max_drawing_side) + "]");
  }
  return static_cast<int>(it->get<std::int64_t>());
}

bool read_flag(const json& curve, const char* key, const std::string& path, const std::string& place) {
  const auto it = curve.find(key);
  if (it == curve.end()) return false;
  if (!it->is_boolean()) {
    throw file_error(path, place + "." + key + ": not true or false (it is " + describe(*it) + ")");
  }
  return it->get<bool>();
}

void check_point_count(std::size_t count, std::size_t& total, const std::string& path, const std::string& place) {
  if (count > max_points_per_curve) {
    throw file_error(path, place + ".points: " + std::to_string(count) + " points, over the limit of " +
                               std::to_string(max_points_per_curve) + " in one curve");
  }
  total += count;
  if (total > max_points_per_drawing) {
    throw file_error(path, place + ".points: the curves so far hold " + std::to_string(total) +
                               " points, over the limit of " + std::to_string(max_points_per_drawing) +
                               " in one drawing");
  }
}

std::string format_number(double v) {
  // Shortest representation that reads back to the same double.
  char buf[64];
  const auto result = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, result.ptr);
}

// The checks that apply to a Drawing however it was made: the reader runs them on what it
// parsed and the writer on what it is asked to write, so both refuse the same things.
void check_drawing(const Drawing& d, const std::string& path) {
  for (const auto& [key, side] : {std::pair{"width", d.width}, std::pair{"height", d.height}}) {
    if (side < 1 || side > max_drawing_side) {
      throw file_error(path, std::string(key) + ": " + std::to_string(side) + " is not in [1, " +
                                 std::to_string(max_drawing_side) + "]");
    }
  }
  // Points may run off the image (a curve drawn past the edge) but not far: anything further
  // out than one image size is a mistake, not a drawing.
  const double lo[2] = {-double(d.width), -double(d.height)};
  const double hi[2] = {2.0 * d.width, 2.0 * d.height};
  std::unordered_map<std::string_view, std::size_t> first_with_name;
  std::size_t total = 0;
  for (std::size_t i = 0; i < d.curves.size(); ++i) {
    const Curve& c = d.curves[i];
    if (c.name.empty()) throw file_error(path, curve_place(i, nullptr) + ".name: empty");
    try {
      (void)json(c.name).dump();
    } catch (const json::exception&) {
      // The reader only ever sees valid UTF-8 (nlohmann checks), so only the writer can get here.
      throw file_error(path, curve_place(i, nullptr) + ".name: not valid UTF-8");
    }
    const std::string place = curve_place(i, &c.name);
    const auto [it, inserted] = first_with_name.emplace(c.name, i);
    if (!inserted) {
      throw file_error(path, place + ": duplicate name, also the name of curves[" + std::to_string(it->second) + "]");
    }
    check_point_count(c.points.size(), total, path, place);
    if (c.points.empty()) throw file_error(path, place + ".points: no points");
    if (c.closed && c.points.size() < 3) {
      throw file_error(path,
                       place + ": a closed curve needs at least 3 points, it has " + std::to_string(c.points.size()));
    }
    for (std::size_t j = 0; j < c.corners.size(); ++j) {
      const int k = c.corners[j];
      const std::string at = place + ".corners[" + std::to_string(j) + "]";
      if (k < 0 || std::size_t(k) >= c.points.size())
        throw file_error(path, at + ": " + std::to_string(k) + " is not a point index (the curve has " +
                                   std::to_string(c.points.size()) + " points)");
      if (j > 0 && k <= c.corners[j - 1]) throw file_error(path, at + ": corner indices must be ascending");
    }
    for (std::size_t j = 0; j < c.points.size(); ++j) {
      for (int k = 0; k < 2; ++k) {
        const double v = c.points[j][k];
        const std::string coord = place + ".points[" + std::to_string(j) + "][" + std::to_string(k) + "]";
        if (!std::isfinite(v)) throw file_error(path, coord + ": not a finite number");
        if (v < lo[k] || v > hi[k]) {
          throw file_error(path, coord + ": " + format_number(v) + " is far outside the " + std::to_string(d.width) +
                                     "x" + std::to_string(d.height) + " image (" + (k == 0 ? "x" : "y") +
                                     " must be in [" + format_number(lo[k]) + ", " + format_number(hi[k]) + "])");
        }
      }
    }
  }
}

Curve read_curve(const json& jc, std::size_t index, std::size_t& total, const std::string& path,
                 const std::string& prefix = "") {
  if (!jc.is_object()) {
    throw file_error(path, curve_place(index, nullptr, prefix) + ": not an object (it is " + describe(jc) + ")");
  }
  Curve c;
  const auto name = jc.find("name");
  if (name == jc.end()) throw file_error(path, curve_place(index, nullptr, prefix) + ".name: missing");
  if (!name->is_string()) {
    throw file_error(path, curve_place(index, nullptr, prefix) + ".name: not a string (it is " + describe(*name) + ")");
  }
  c.name = name->get<std::string>();
  if (c.name.empty()) throw file_error(path, curve_place(index, nullptr, prefix) + ".name: empty");
  const std::string place = curve_place(index, &c.name, prefix);
  c.closed = read_flag(jc, "closed", path, place);
  c.tear = read_flag(jc, "tear", path, place);

  const auto points = jc.find("points");
  if (points == jc.end()) throw file_error(path, place + ".points: missing");
  if (!points->is_array()) {
    throw file_error(path, place + ".points: not an array (it is " + describe(*points) + ")");
  }
  // Counted before converting, so a file of millions of points is refused before it is copied.
  check_point_count(points->size(), total, path, place);
  c.points.reserve(points->size());
  for (std::size_t j = 0; j < points->size(); ++j) {
    const json& jp = (*points)[j];
    const std::string point_place = place + ".points[" + std::to_string(j) + "]";
    if (!jp.is_array() || jp.size() != 2) {
      throw file_error(path, point_place + ": not an [x, y] pair (it is " +
                                 (jp.is_array() ? "an array of " + std::to_string(jp.size()) : describe(jp)) + ")");
    }
    glm::dvec2 p;
    for (int k = 0; k < 2; ++k) {
      const json& v = jp[static_cast<std::size_t>(k)];
      if (!v.is_number()) {
        throw file_error(path, point_place + "[" + std::to_string(k) + "]: not a number (it is " + describe(v) + ")");
      }
      p[k] = v.get<double>();
    }
    c.points.push_back(p);
  }
  const auto corners = jc.find("corners");
  if (corners != jc.end()) {
    if (!corners->is_array()) {
      throw file_error(path, place + ".corners: not an array (it is " + describe(*corners) + ")");
    }
    if (corners->size() > c.points.size()) {
      throw file_error(path, place + ".corners: more corners than points");
    }
    for (std::size_t j = 0; j < corners->size(); ++j) {
      const json& v = (*corners)[j];
      if (!v.is_number_integer()) {
        throw file_error(path, place + ".corners[" + std::to_string(j) + "]: not an integer (it is " + describe(v) + ")");
      }
      const long long k = v.get<long long>();
      c.corners.push_back(k < 0 || k > (1 << 30) ? -1 : int(k));
    }
  }
  return c;
}

// obj[key], which must be an array; `place` is where obj is ("" at the top level, else "frames[3].").
const json& array_field(const json& obj, const char* key, const std::string& place, const std::string& path) {
  const auto it = obj.find(key);
  if (it == obj.end()) throw file_error(path, place + key + ": missing");
  if (!it->is_array()) throw file_error(path, place + key + ": not an array (it is " + describe(*it) + ")");
  return *it;
}

// The top level is an object whose "format" is `tag`; `kind` is "a drawing" or "a motion".
void check_header(const json& root, std::string_view tag, const std::string& kind, const std::string& path) {
  if (!root.is_object()) {
    throw file_error(path, "not " + kind + ": the top level is " + describe(root) + ", not an object");
  }
  const std::string want_format = "\"" + std::string(tag) + "\"";
  const auto format = root.find("format");
  if (format == root.end()) throw file_error(path, "format: missing (" + kind + " has \"format\": " + want_format + ")");
  if (!format->is_string() || format->get_ref<const std::string&>() != tag) {
    throw file_error(path, "format: " + describe(*format) + " is not " + want_format);
  }
}

json parse_json(const std::string& text, const std::string& path) {
  json root;
  try {
    // nlohmann parses without recursion, but copying, comparing and dumping a json value
    // recurse, so a file nested thousands deep could still blow the stack after parsing. The
    // callback sees each container open (depth 0 for the top level) and stops the parse there.
    root = json::parse(text, [&](int depth, json::parse_event_t event, json&) {
      if ((event == json::parse_event_t::object_start || event == json::parse_event_t::array_start) &&
          depth >= max_json_depth) {
        throw file_error(path, "JSON nested more than " + std::to_string(max_json_depth) + " deep");
      }
      return true;
    });
  } catch (const json::parse_error& e) {
    // "parse error at line 1, column 43: syntax error ..." becomes
    // "not valid JSON at byte 43 (line 1, column 43): syntax error ...".
    std::string reason = json_reason(e);
    std::string where;
    constexpr std::string_view lead = "parse error at ";
    if (reason.starts_with(lead)) {
      const std::size_t colon = reason.find(": ");
      if (colon != std::string::npos) {
        where = " (" + reason.substr(lead.size(), colon - lead.size()) + ")";
        reason.erase(0, colon + 2);
      }
    }
    throw file_error(path, "not valid JSON at byte " + std::to_string(e.byte) + where + ": " + reason);
  } catch (const json::exception& e) {
    throw file_error(path, "not valid JSON: " + json_reason(e));
  }

  return root;
}

}  // namespace

std::string quote_name(std::string_view name) {
  // replace: a name from elsewhere than the reader may not be valid UTF-8, and a message about
  // it must not throw.
  return json(std::string(name)).dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string quote_names(const std::vector<std::string>& names) {
  std::string list;
  for (std::size_t i = 0; i < names.size(); ++i) list += (i == 0 ? "" : ", ") + quote_name(names[i]);
  return list;
}

Drawing parse_drawing(const std::string& text, const std::string& path) {
  const json root = parse_json(text, path);

  check_header(root, format_tag, "a drawing", path);
  Drawing d;
  d.width = read_side(root, "width", path);
  d.height = read_side(root, "height", path);

  const json& curves = array_field(root, "curves", "", path);
  std::size_t total = 0;
  d.curves.reserve(curves.size());
  for (std::size_t i = 0; i < curves.size(); ++i) d.curves.push_back(read_curve(curves[i], i, total, path));

  check_drawing(d, path);
  return d;
}

Drawing read_drawing(const std::string& path) { return parse_drawing(read_text(path), path); }

void write_drawing(const std::string& path, const Drawing& d) {
  check_drawing(d, path);
  // Written by hand rather than with json::dump so that each curve stays on one line: a file a
  // person can read and diff, a few lines per curve rather than one per coordinate.
  std::ostringstream out;
  out << "{\n  \"format\": \"" << format_tag << "\",\n  \"width\": " << d.width << ",\n  \"height\": " << d.height
      << ",\n  \"curves\": [";
  for (std::size_t i = 0; i < d.curves.size(); ++i) {
    const Curve& c = d.curves[i];
    out << (i == 0 ? "\n" : ",\n") << "    {\"name\": " << quote_name(c.name)
        << ", \"closed\": " << (c.closed ? "true" : "false");
    if (c.tear) out << ", \"tear\": true";
    if (!c.corners.empty()) {
      out << ", \"corners\": [";
      for (std::size_t j = 0; j < c.corners.size(); ++j) out << (j == 0 ? "" : ", ") << c.corners[j];
      out << "]";
    }
    out << ", \"points\": [";
    for (std::size_t j = 0; j < c.points.size(); ++j) {
      out << (j == 0 ? "[" : ", [") << format_number(c.points[j].x) << ", " << format_number(c.points[j].y) << "]";
    }
    out << "]}";
  }
  out << (d.curves.empty() ? "]\n}\n" : "\n  ]\n}\n");
  write_file_atomically(path, out.str());
}

void check_same_canvas(const Drawing& d, int width, int height, const std::string& path) {
  if (d.width != width || d.height != height) {
    throw file_error(path, "drawing is " + std::to_string(d.width) + "x" + std::to_string(d.height) +
                               " but the image is " + std::to_string(width) + "x" + std::to_string(height));
  }
}

namespace {

// A frame's optional "pose" (drawing/motion.h): rotation and translation finite, scale positive.
std::optional<MotionPose> read_pose(const json& jf, const std::string& path, const std::string& place) {
  const auto it = jf.find("pose");
  if (it == jf.end()) return std::nullopt;
  const std::string at = place + ".pose";
  if (!it->is_object()) throw file_error(path, at + ": not an object (it is " + describe(*it) + ")");
  auto number = [&](const json& v, const std::string& where) {
    if (!v.is_number() || !std::isfinite(v.get<double>()))
      throw file_error(path, where + ": not a finite number (it is " + describe(v) + ")");
    return v.get<double>();
  };
  auto field = [&](const char* name) -> const json& {
    const auto f = it->find(name);
    if (f == it->end()) throw file_error(path, at + "." + name + ": missing");
    return *f;
  };
  MotionPose p;
  p.rotation = number(field("rotation"), at + ".rotation");
  p.scale = number(field("scale"), at + ".scale");
  if (!(p.scale > 0)) throw file_error(path, at + ".scale: " + format_number(p.scale) + " is not positive");
  const json& t = field("translation");
  if (!t.is_array() || t.size() != 2) throw file_error(path, at + ".translation: not an [x, y] pair (it is " + describe(t) + ")");
  p.translation = {number(t[0], at + ".translation[0]"), number(t[1], at + ".translation[1]")};
  return p;
}

// A curve's optional "confidence": one number in [0, 1] per point.
std::vector<double> read_confidence(const json& jc, std::size_t points, const std::string& path, const std::string& place) {
  const auto it = jc.find("confidence");
  if (it == jc.end()) return {};
  if (!it->is_array()) throw file_error(path, place + ".confidence: not an array (it is " + describe(*it) + ")");
  if (it->size() != points)
    throw file_error(path, place + ".confidence: " + std::to_string(it->size()) + " values for " + std::to_string(points) +
                               " points");
  std::vector<double> out;
  for (std::size_t j = 0; j < it->size(); ++j) {
    const json& v = (*it)[j];
    if (!v.is_number() || !(v.get<double>() >= 0 && v.get<double>() <= 1))
      throw file_error(path, place + ".confidence[" + std::to_string(j) + "]: not a number in [0, 1] (it is " +
                                 describe(v) + ")");
    out.push_back(v.get<double>());
  }
  return out;
}

void check_motion(const Motion& m, const std::string& path) {
  Drawing canvas;
  canvas.width = m.width;
  canvas.height = m.height;
  check_drawing(canvas, path);
  if (!(m.fps > 0 && m.fps <= max_motion_fps))
    throw file_error(path, "fps: " + format_number(m.fps) + " is not in (0, " + format_number(max_motion_fps) + "]");
  if (m.frames.empty()) throw file_error(path, "frames: no frames");
  std::size_t total = 0;
  for (std::size_t f = 0; f < m.frames.size(); ++f) {
    const MotionFrame& fr = m.frames[f];
    const std::string place = "frames[" + std::to_string(f) + "]";
    if (fr.index < 0) throw file_error(path, place + ".index: " + std::to_string(fr.index) + " is negative");
    if (f > 0 && fr.index <= m.frames[f - 1].index)
      throw file_error(path, place + ".index: " + std::to_string(fr.index) + " does not come after " +
                                 std::to_string(m.frames[f - 1].index));
    Drawing d = canvas;
    d.curves = fr.curves;
    try {
      check_drawing(d, path);
    } catch (const UserError& e) {
      // "path: curves[2] ..." becomes "path: frames[5].curves[2] ...".
      throw file_error(path, place + "." + std::string(e.what()).substr(path.size() + 2));
    }
    const std::vector<Curve>& first = m.frames.front().curves;
    if (fr.curves.size() != first.size())
      throw file_error(path, place + ".curves: " + std::to_string(fr.curves.size()) + " curves, but frames[0] has " +
                                 std::to_string(first.size()));
    for (std::size_t c = 0; c < first.size(); ++c) {
      const std::string cp = place + "." + curve_place(c, &fr.curves[c].name);
      if (fr.curves[c].name != first[c].name)
        throw file_error(path, cp + ": frames[0] has " + quote_name(first[c].name) + " here");
      if (fr.curves[c].points.size() != first[c].points.size())
        throw file_error(path, cp + ".points: " + std::to_string(fr.curves[c].points.size()) + " points, but " +
                                   std::to_string(first[c].points.size()) + " in frames[0]");
      total += fr.curves[c].points.size();
      if (c < fr.confidence.size() && !fr.confidence[c].empty() && fr.confidence[c].size() != fr.curves[c].points.size())
        throw file_error(path, cp + ".confidence: " + std::to_string(fr.confidence[c].size()) + " values for " +
                                   std::to_string(fr.curves[c].points.size()) + " points");
    }
    if (const auto& p = fr.pose;
        p && !(std::isfinite(p->rotation) && p->scale > 0 && std::isfinite(p->scale) && std::isfinite(p->translation.x) &&
               std::isfinite(p->translation.y)))
      throw file_error(path, place + ".pose: not finite, or a scale that is not positive");
    if (total > max_points_per_motion)
      throw file_error(path, place + ": the frames so far hold " + std::to_string(total) +
                                 " points, over the limit of " + std::to_string(max_points_per_motion) + " in one motion");
  }
}

}  // namespace

Motion parse_motion(const std::string& text, const std::string& path) {
  const json root = parse_json(text, path);
  check_header(root, motion_format_tag, "a motion", path);
  Motion m;
  m.width = read_side(root, "width", path);
  m.height = read_side(root, "height", path);
  const auto fps = root.find("fps");
  if (fps == root.end()) throw file_error(path, "fps: missing");
  if (!fps->is_number()) throw file_error(path, "fps: not a number (it is " + describe(*fps) + ")");
  m.fps = fps->get<double>();
  const json& frames = array_field(root, "frames", "", path);
  std::size_t total = 0;
  m.frames.reserve(frames.size());
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const json& jf = frames[f];
    const std::string place = "frames[" + std::to_string(f) + "]";
    if (!jf.is_object()) throw file_error(path, place + ": not an object (it is " + describe(jf) + ")");
    MotionFrame fr;
    const auto index = jf.find("index");
    if (index == jf.end()) throw file_error(path, place + ".index: missing");
    if (!index->is_number_integer() || index->get<std::int64_t>() < 0 || index->get<std::int64_t>() > (1 << 30))
      throw file_error(path, place + ".index: not a frame index (it is " + describe(*index) + ")");
    fr.index = int(index->get<std::int64_t>());
    const json& curves = array_field(jf, "curves", place + ".", path);
    // Points are counted per frame against the drawing limits, and over the motion below.
    std::size_t frame_total = 0;
    for (std::size_t c = 0; c < curves.size(); ++c) {
      fr.curves.push_back(read_curve(curves[c], c, frame_total, path, place + "."));
      fr.confidence.push_back(read_confidence(curves[c], fr.curves.back().points.size(), path,
                                              place + ".curves[" + std::to_string(c) + "]"));
    }
    const auto lost = jf.find("lost");
    if (lost != jf.end()) {
      if (!lost->is_boolean()) throw file_error(path, place + ".lost: not true or false (it is " + describe(*lost) + ")");
      fr.lost = lost->get<bool>();
    }
    fr.pose = read_pose(jf, path, place);
    total += frame_total;
    if (total > max_points_per_motion)
      throw file_error(path, place + ": the frames so far hold " + std::to_string(total) +
                                 " points, over the limit of " + std::to_string(max_points_per_motion) + " in one motion");
    m.frames.push_back(std::move(fr));
  }
  check_motion(m, path);
  return m;
}

Motion read_motion(const std::string& path) {
  const std::vector<uint8_t> bytes = read_file(path, max_motion_file_bytes, "a motion");
  return parse_motion(std::string(bytes.begin(), bytes.end()), path);
}

void write_motion(const std::string& path, const Motion& m) {
  check_motion(m, path);
  // One line per curve and frame, as drawings are written.
  std::ostringstream out;
  out << "{\n  \"format\": \"" << motion_format_tag << "\",\n  \"width\": " << m.width << ",\n  \"height\": "
      << m.height << ",\n  \"fps\": " << format_number(m.fps) << ",\n  \"frames\": [";
  for (std::size_t f = 0; f < m.frames.size(); ++f) {
    out << (f == 0 ? "\n" : ",\n") << "    {\"index\": " << m.frames[f].index;
    if (m.frames[f].lost) out << ", \"lost\": true";
    if (const auto& p = m.frames[f].pose)
      out << ", \"pose\": {\"rotation\": " << format_number(p->rotation) << ", \"scale\": " << format_number(p->scale)
          << ", \"translation\": [" << format_number(p->translation.x) << ", " << format_number(p->translation.y) << "]}";
    out << ", \"curves\": [";
    const std::vector<Curve>& curves = m.frames[f].curves;
    for (std::size_t c = 0; c < curves.size(); ++c) {
      out << (c == 0 ? "\n" : ",\n") << "      {\"name\": " << quote_name(curves[c].name) << ", \"points\": [";
      for (std::size_t j = 0; j < curves[c].points.size(); ++j)
        out << (j == 0 ? "[" : ", [") << format_number(curves[c].points[j].x) << ", "
            << format_number(curves[c].points[j].y) << "]";
      out << "]";
      const auto& confidence = m.frames[f].confidence;
      if (c < confidence.size() && !confidence[c].empty()) {
        out << ", \"confidence\": [";
        // Three decimals: what a colour or a threshold can use.
        for (std::size_t j = 0; j < confidence[c].size(); ++j)
          out << (j == 0 ? "" : ", ") << format_number(std::round(std::clamp(confidence[c][j], 0.0, 1.0) * 1000) / 1000);
      out << "]";
      }
      out << "}";
    }
    out << (curves.empty() ? "]}" : "\n    ]}");
  }
  out << "\n  ]\n}\n";
  write_file_atomically(path, out.str());
}

}  // namespace rw
