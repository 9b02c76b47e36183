#include "edit/ui_script.h"

#include <charconv>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <utility>

#include "drawing/drawing_io.h"
#include "io/read_file.h"
#include "io/user_error.h"

namespace rw {
namespace {

struct Grammar {
  std::string_view name;
  UiActionKind kind;
  std::string_view usage;  // the arguments, for messages
  size_t min_args, max_args;
};

constexpr size_t unbounded = size_t(-1);

constexpr Grammar grammar[] = {
    {"load", UiActionKind::load, "motion|video|target_image|source_drawing|target_drawing FILE", 2, 2},
    {"save", UiActionKind::save, "motion|source_drawing|target_drawing FILE", 2, 2},
    {"select", UiActionKind::select, "WHICH CURVE [POINT]", 2, 3},
    {"add_curve", UiActionKind::add_curve, "WHICH NAME [closed] [tear]", 2, 4},
    {"rename", UiActionKind::rename_curve, "WHICH CURVE NEW_NAME", 3, 3},
    {"delete_curve", UiActionKind::delete_curve, "WHICH CURVE", 2, 2},
    {"set", UiActionKind::set_flag, "WHICH CURVE closed|tear on|off", 4, 4},
    {"add_point", UiActionKind::add_point, "WHICH CURVE X Y", 4, 4},
    {"insert_point", UiActionKind::insert_point, "WHICH CURVE AFTER X Y", 5, 5},
    {"drag", UiActionKind::drag, "WHICH CURVE POINT X Y [X Y ...]", 5, unbounded},
    {"delete_point", UiActionKind::delete_point, "WHICH CURVE POINT", 3, 3},
    {"snap", UiActionKind::snap, "WHICH CURVE", 2, 2},
    {"undo", UiActionKind::undo, "WHICH", 1, 1},
    {"redo", UiActionKind::redo, "WHICH", 1, 1},
    {"play", UiActionKind::play, "N", 1, 1},
    {"frame", UiActionKind::frame, "N", 1, 1},
    {"screenshot", UiActionKind::screenshot, "FILE", 1, 1},
    {"resize", UiActionKind::resize, "WIDTH HEIGHT", 2, 2},
};

std::string action_names() {
  std::string s;
  for (const Grammar& g : grammar) s += (s.empty() ? "" : ", ") + std::string(g.name);
  return s;
}

// The words of one line, quotes resolved and the comment dropped.
std::vector<std::string> split_words(std::string_view line, const std::string& where) {
  std::vector<std::string> words;
  size_t i = 0;
  while (i < line.size()) {
    const char c = line[i];
    if (c == ' ' || c == '\t' || c == '\r') {
      ++i;
    } else if (c == '#') {
      break;
    } else if (c == '"') {
      std::string word;
      for (++i;; ++i) {
        if (i >= line.size()) throw file_error(where, "a quote is not closed");
        if (line[i] == '"') break;
        if (line[i] == '\\') {
          if (i + 1 >= line.size() || (line[i + 1] != '"' && line[i + 1] != '\\'))
            throw file_error(where, "in quotes, a backslash must come before \" or \\");
          ++i;
        }
        word += line[i];
      }
      ++i;
      if (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r' && line[i] != '#')
        throw file_error(where, "a closing quote must end its word");
      words.push_back(std::move(word));
    } else {
      const size_t end = line.find_first_of(" \t\r#\"", i);
      words.emplace_back(line.substr(i, end == std::string_view::npos ? std::string_view::npos : end - i));
      i = end == std::string_view::npos ? line.size() : end;
      if (i < line.size() && line[i] == '"') throw file_error(where, "a quote may only start a word");
    }
  }
  return words;
}

class LineParser {
 public:
  LineParser(std::vector<std::string> words, std::string where) : words_(std::move(words)), where_(std::move(where)) {}

  UserError error(const std::string& what) const { return file_error(where_, what); }
  const std::string& word(size_t i) const { return words_[i]; }
  size_t args() const { return words_.size() - 1; }

  UiDrawing which(size_t i) const {
    if (word(i) == "source") return UiDrawing::source;
    if (word(i) == "target") return UiDrawing::target;
    throw error(quote_name(word(i)) + ": WHICH must be source or target");
  }

  // Indices and frame counts: whole numbers from `least`, as int.
  int whole(size_t i, const char* what, int least) const {
    int v = 0;
    const std::string& w = word(i);
    const auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), v);
    if (ec == std::errc::result_out_of_range) throw error(std::string(what) + " " + quote_name(w) + " is too large");
    if (ec != std::errc() || end != w.data() + w.size() || v < least)
      throw error(std::string(what) + " " + quote_name(w) + " is not a whole number from " + std::to_string(least));
    return v;
  }

  double number(size_t i, const char* what) const {
    double v = 0;
    const std::string& w = word(i);
    const auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), v);
    if (ec == std::errc::result_out_of_range) throw error(std::string(what) + " " + quote_name(w) + " is out of range");
    if (ec != std::errc() || end != w.data() + w.size())
      throw error(std::string(what) + " " + quote_name(w) + " is not a number");
    if (!std::isfinite(v)) throw error(std::string(what) + " " + quote_name(w) + " is not a finite number");
    return v;
  }

  glm::dvec2 position(size_t i) const { return {number(i, "X"), number(i + 1, "Y")}; }

  bool on_off(size_t i) const {
    if (word(i) == "on") return true;
    if (word(i) == "off") return false;
    throw error(quote_name(word(i)) + ": expected on or off");
  }

 private:
  std::vector<std::string> words_;
  std::string where_;
};

UiFile file_kind(const LineParser& p, UiActionKind kind) {
  const std::string& w = p.word(1);
  if (w == "motion") return UiFile::motion;
  if (w == "source_drawing") return UiFile::source_drawing;
  if (w == "target_drawing") return UiFile::target_drawing;
  if (kind == UiActionKind::load) {
    if (w == "video") return UiFile::video;
    if (w == "target_image") return UiFile::target_image;
    throw p.error(quote_name(w) + ": load what? motion, video, target_image, source_drawing or target_drawing");
  }
  throw p.error(quote_name(w) + ": save what? motion, source_drawing or target_drawing");
}

UiAction parse_line(const LineParser& p, const Grammar& g) {
  UiAction a;
  a.kind = g.kind;
  switch (g.kind) {
    case UiActionKind::load:
    case UiActionKind::save:
      a.what = file_kind(p, g.kind);
      if (a.what == UiFile::target_drawing) a.drawing = UiDrawing::target;
      a.path = p.word(2);
      break;
    case UiActionKind::screenshot:
      a.path = p.word(1);
      break;
    case UiActionKind::play:
      a.count = p.whole(1, "N", 1);
      break;
    case UiActionKind::frame:
      a.count = p.whole(1, "N", 0);
      break;
    case UiActionKind::resize:
      a.count = p.whole(1, "WIDTH", 1);
      a.point = p.whole(2, "HEIGHT", 1);
      break;
    case UiActionKind::undo:
    case UiActionKind::redo:
      a.drawing = p.which(1);
      break;
    default:
      a.drawing = p.which(1);
      a.curve = p.word(2);
      break;
  }
  switch (g.kind) {
    case UiActionKind::select:
      if (p.args() == 3) a.point = p.whole(3, "POINT", 0);
      break;
    case UiActionKind::add_curve:
      for (size_t i = 3; i <= p.args(); ++i) {
        bool* flag = p.word(i) == "closed" ? &a.closed : p.word(i) == "tear" ? &a.tear : nullptr;
        if (!flag) throw p.error(quote_name(p.word(i)) + ": add_curve takes closed and tear after the name");
        if (*flag) throw p.error(p.word(i) + " twice");
        *flag = true;
      }
      break;
    case UiActionKind::rename_curve:
      a.new_name = p.word(3);
      break;
    case UiActionKind::set_flag:
      if (p.word(3) == "closed")
        a.flag = UiFlag::closed;
      else if (p.word(3) == "tear")
        a.flag = UiFlag::tear;
      else
        throw p.error(quote_name(p.word(3)) + ": set takes closed or tear");
      a.on = p.on_off(4);
      break;
    case UiActionKind::add_point:
      a.positions = {p.position(3)};
      break;
    case UiActionKind::insert_point:
      a.point = p.whole(3, "AFTER", 0);
      a.positions = {p.position(4)};
      break;
    case UiActionKind::drag:
      a.point = p.whole(3, "POINT", 0);
      if ((p.args() - 3) % 2 != 0) throw p.error("drag: an X without its Y");
      for (size_t i = 4; i <= p.args(); i += 2) a.positions.push_back(p.position(i));
      break;
    case UiActionKind::delete_point:
      a.point = p.whole(3, "POINT", 0);
      break;
    default:
      break;
  }
  return a;
}

}  // namespace

std::vector<UiAction> parse_ui_script(std::string_view text, const std::string& path) {
  std::vector<UiAction> actions;
  int line_number = 0;
  for (size_t start = 0; start <= text.size();) {
    size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(start, end - start);
    start = end + 1;
    ++line_number;
    const std::string where = path + ":" + std::to_string(line_number);
    std::vector<std::string> words = split_words(line, where);
    if (words.empty()) continue;
    const Grammar* g = nullptr;
    for (const Grammar& candidate : grammar)
      if (candidate.name == words.front()) g = &candidate;
    if (!g)
      throw file_error(where, "unknown action " + quote_name(words.front()) + " (the actions: " + action_names() + ")");
    const size_t args = words.size() - 1;
    if (args < g->min_args || args > g->max_args)
      throw file_error(where, std::string(g->name) + " takes " + std::string(g->usage) + ", not " +
                                  std::to_string(args) + (args == 1 ? " word" : " words"));
    UiAction a = parse_line(LineParser(std::move(words), where), *g);
    a.file = path;
    a.line = line_number;
    actions.push_back(std::move(a));
  }
  return actions;
}

std::vector<UiAction> read_ui_script(const std::string& path) {
  const std::vector<uint8_t> bytes = read_file(path, max_ui_script_bytes, "a UI script");
  return parse_ui_script(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), path);
}

bool is_drawing_edit(const UiAction& a) {
  switch (a.kind) {
    case UiActionKind::load:
    case UiActionKind::save:
      return a.what == UiFile::source_drawing || a.what == UiFile::target_drawing;
    case UiActionKind::play:
    case UiActionKind::frame:
    case UiActionKind::screenshot:
    case UiActionKind::resize:
      return false;
    default:
      return true;
  }
}

namespace {

int curve_index(const UiAction& a, const DrawingEditor& e) {
  const std::optional<int> c = e.find_curve(a.curve);
  if (!c)
    throw UserError(std::string(a.drawing == UiDrawing::source ? "source" : "target") + " has no curve named " +
                    quote_name(a.curve));
  return *c;
}

void check_point_index(const UiAction& a, const DrawingEditor& e, int curve, int point) {
  const size_t n = e.drawing().curves[size_t(curve)].points.size();
  if (size_t(point) >= n)
    throw UserError(quote_name(a.curve) + " has " + std::to_string(n) + (n == 1 ? " point" : " points") +
                    ", no point " + std::to_string(point));
}

void edit(const UiAction& a, DrawingEditor& e, const EdgeImage* edges) {
  switch (a.kind) {
    case UiActionKind::load:
      e.load(a.path);
      return;
    case UiActionKind::save:
      e.save(a.path);
      return;
    case UiActionKind::add_curve:
      e.add_curve(a.curve, a.closed, a.tear);
      return;
    case UiActionKind::undo:
      e.undo();
      return;
    case UiActionKind::redo:
      e.redo();
      return;
    default:
      break;
  }
  const int c = curve_index(a, e);
  switch (a.kind) {
    case UiActionKind::select:
      if (a.point >= 0) check_point_index(a, e, c, a.point);
      e.select(c, a.point);
      break;
    case UiActionKind::rename_curve:
      e.rename_curve(c, a.new_name);
      break;
    case UiActionKind::delete_curve:
      e.delete_curve(c);
      break;
    case UiActionKind::set_flag:
      if (a.flag == UiFlag::closed)
        e.set_closed(c, a.on);
      else
        e.set_tear(c, a.on);
      break;
    case UiActionKind::add_point:
      e.add_point(c, a.positions.front());
      break;
    case UiActionKind::insert_point:
      check_point_index(a, e, c, a.point);
      e.insert_point(c, a.point, a.positions.front());
      break;
    case UiActionKind::drag:
      check_point_index(a, e, c, a.point);
      e.begin_drag();
      for (const glm::dvec2& p : a.positions) e.move_point(c, a.point, p);
      e.end_drag();
      break;
    case UiActionKind::delete_point:
      check_point_index(a, e, c, a.point);
      e.delete_point(c, a.point);
      break;
    case UiActionKind::snap:
      if (!edges) throw UserError("snap: no image is loaded for this drawing");
      e.snap(c, *edges);
      break;
    default:
      break;
  }
}

}  // namespace

void apply_edit(const UiAction& a, DrawingEditor& source, DrawingEditor& target, const EdgeImage* source_edges,
                const EdgeImage* target_edges) {
  if (!is_drawing_edit(a)) throw std::invalid_argument("apply_edit: not a drawing edit");
  const bool on_source = a.drawing == UiDrawing::source;
  try {
    edit(a, on_source ? source : target, on_source ? source_edges : target_edges);
  } catch (const UserError& e) {
    throw file_error(a.where(), e.what());
  }
}

}  // namespace rw
