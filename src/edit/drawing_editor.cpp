#include "edit/drawing_editor.h"

#include <algorithm>
#include <stdexcept>
#include <utility>

#include <glm/geometric.hpp>

#include "drawing/drawing_io.h"
#include "io/user_error.h"

namespace rw {

DrawingEditor::DrawingEditor(Drawing drawing) : drawing_(std::move(drawing)) {}

Curve& DrawingEditor::curve_at(int curve) {
  check_point(curve, -1);
  return drawing_.curves[size_t(curve)];
}

void DrawingEditor::check_point(int curve, int point) const {
  if (curve < 0 || size_t(curve) >= drawing_.curves.size())
    throw std::out_of_range("DrawingEditor: no curve " + std::to_string(curve) + " (the drawing has " +
                            std::to_string(drawing_.curves.size()) + ")");
  const size_t n = drawing_.curves[size_t(curve)].points.size();
  if (point < -1 || (point >= 0 && size_t(point) >= n))
    throw std::out_of_range("DrawingEditor: curve " + std::to_string(curve) + " has no point " +
                            std::to_string(point) + " (it has " + std::to_string(n) + ")");
}

void DrawingEditor::check_new_name(const std::string& name) const {
  if (name.empty()) throw UserError("a curve needs a name");
  if (drawing_.find(name)) throw UserError("there is already a curve named " + quote_name(name));
}

void DrawingEditor::save_step() {
  undo_.push_back(state());
  if (undo_.size() > max_undo_steps) undo_.pop_front();
  redo_.clear();
}

void DrawingEditor::begin_step() {
  end_drag();
  save_step();
  ++revision_;
}

void DrawingEditor::restore(State s) {
  drawing_ = std::move(s.drawing);
  selection_ = s.selection;
  ++revision_;
}

void DrawingEditor::select(int curve, int point) {
  check_point(curve, point);
  selection_ = {curve, point};
}

std::optional<int> DrawingEditor::find_curve(std::string_view name) const {
  for (size_t i = 0; i < drawing_.curves.size(); ++i)
    if (drawing_.curves[i].name == name) return int(i);
  return std::nullopt;
}

std::optional<PointHit> DrawingEditor::nearest_point(glm::dvec2 p, double radius) const {
  std::optional<PointHit> best;
  for (size_t c = 0; c < drawing_.curves.size(); ++c) {
    const std::vector<glm::dvec2>& pts = drawing_.curves[c].points;
    for (size_t i = 0; i < pts.size(); ++i) {
      const double d = glm::length(pts[i] - p);
      if (d <= radius && (!best || d < best->distance)) best = PointHit{int(c), int(i), d};
    }
  }
  return best;
}

std::optional<SegmentHit> DrawingEditor::nearest_segment(glm::dvec2 p, double radius) const {
  std::optional<SegmentHit> best;
  for (size_t c = 0; c < drawing_.curves.size(); ++c) {
    const Curve& curve = drawing_.curves[c];
    const size_t n = curve.points.size();
    if (n < 2) continue;
    // A closed curve of two points would have its one segment twice.
    const size_t segments = curve.closed && n > 2 ? n : n - 1;
    for (size_t i = 0; i < segments; ++i) {
      const glm::dvec2 a = curve.points[i], ab = curve.points[(i + 1) % n] - a;
      const double len2 = glm::dot(ab, ab);
      const double t = len2 > 0 ? std::clamp(glm::dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
      const glm::dvec2 foot = a + t * ab;
      const double d = glm::length(p - foot);
      if (d <= radius && (!best || d < best->distance)) best = SegmentHit{int(c), int(i), foot, d};
    }
  }
  return best;
}

int DrawingEditor::add_curve(const std::string& name, bool closed, bool tear) {
  check_new_name(name);
  begin_step();
  drawing_.curves.push_back(Curve{name, closed, tear, {}, {}});
  selection_ = {int(drawing_.curves.size()) - 1, -1};
  return selection_.curve;
}

void DrawingEditor::rename_curve(int curve, const std::string& name) {
  if (curve_at(curve).name == name) return;
  check_new_name(name);
  begin_step();
  drawing_.curves[size_t(curve)].name = name;
}

void DrawingEditor::delete_curve(int curve) {
  check_point(curve, -1);
  begin_step();
  drawing_.curves.erase(drawing_.curves.begin() + curve);
  if (selection_.curve == curve)
    selection_ = {};
  else if (selection_.curve > curve)
    --selection_.curve;
}

void DrawingEditor::set_closed(int curve, bool closed) {
  if (curve_at(curve).closed == closed) return;
  begin_step();
  drawing_.curves[size_t(curve)].closed = closed;
}

void DrawingEditor::set_tear(int curve, bool tear) {
  if (curve_at(curve).tear == tear) return;
  begin_step();
  drawing_.curves[size_t(curve)].tear = tear;
}

int DrawingEditor::add_point(int curve, glm::dvec2 p) {
  return insert_point(curve, int(curve_at(curve).points.size()) - 1, p);
}

int DrawingEditor::insert_point(int curve, int after, glm::dvec2 p) {
  check_point(curve, after);
  begin_step();
  Curve& c = drawing_.curves[size_t(curve)];
  const int at = after + 1;
  c.points.insert(c.points.begin() + at, p);
  for (int& k : c.corners)
    if (k >= at) ++k;
  selection_ = {curve, at};
  return at;
}

void DrawingEditor::move_point(int curve, int point, glm::dvec2 p) {
  check_point(curve, point);
  if (point < 0) throw std::out_of_range("DrawingEditor::move_point: no point given");
  if (!dragging_) {
    begin_step();
  } else {
    // The state before a drag's first move is the one its undo goes back to.
    if (!drag_step_saved_) save_step();
    drag_step_saved_ = true;
    ++revision_;
  }
  drawing_.curves[size_t(curve)].points[size_t(point)] = p;
  selection_ = {curve, point};
}

void DrawingEditor::delete_point(int curve, int point) {
  check_point(curve, point);
  if (point < 0) throw std::out_of_range("DrawingEditor::delete_point: no point given");
  begin_step();
  Curve& c = drawing_.curves[size_t(curve)];
  c.points.erase(c.points.begin() + point);
  std::erase(c.corners, point);
  for (int& k : c.corners)
    if (k > point) --k;
  if (selection_.curve == curve) {
    if (selection_.point == point)
      selection_.point = -1;
    else if (selection_.point > point)
      --selection_.point;
  }
}

void DrawingEditor::begin_drag() {
  end_drag();
  dragging_ = true;
  drag_step_saved_ = false;
}

void DrawingEditor::end_drag() { dragging_ = drag_step_saved_ = false; }

SnapCurveReport DrawingEditor::snap(int curve, const EdgeImage& edges, const SnapOptions& options) {
  check_point(curve, -1);
  if (drawing_.width > 0 && (edges.width != drawing_.width || edges.height != drawing_.height))
    throw UserError("cannot snap " + quote_name(drawing_.curves[size_t(curve)].name) + ": the drawing is " +
                    std::to_string(drawing_.width) + "x" + std::to_string(drawing_.height) + " but the image is " +
                    std::to_string(edges.width) + "x" + std::to_string(edges.height));
  // snap_drawing is what `rotowarp snap` runs per curve (resampling, point features kept).
  Drawing one{drawing_.width, drawing_.height, {drawing_.curves[size_t(curve)]}};
  std::vector<SnapCurveReport> reports;
  Drawing snapped = snap_drawing(edges, one, options, &reports);
  begin_step();
  drawing_.curves[size_t(curve)] = std::move(snapped.curves.front());
  if (selection_.curve == curve) selection_.point = -1;
  return reports.front();
}

void DrawingEditor::set_drawing(Drawing drawing) {
  begin_step();
  drawing_ = std::move(drawing);
  selection_ = {};
}

void DrawingEditor::load(const std::string& path) { set_drawing(read_drawing(path)); }

void DrawingEditor::save(const std::string& path) const { write_drawing(path, drawing_); }

bool DrawingEditor::undo() { return travel(undo_, redo_); }

bool DrawingEditor::redo() { return travel(redo_, undo_); }

bool DrawingEditor::travel(std::deque<State>& from, std::deque<State>& to) {
  end_drag();
  if (from.empty()) return false;
  to.push_back(state());
  State s = std::move(from.back());
  from.pop_back();
  restore(std::move(s));
  return true;
}

}  // namespace rw
