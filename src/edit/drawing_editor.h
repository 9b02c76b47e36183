#pragma once
// The drawing editor of `rotowarp preview` (issue 7) without its window: a drawing, a selection
// and an undo history. The preview turns mouse events into these calls and reads `revision()` to
// know when to solve and warp again; `--script` (edit/ui_script.h) makes the same calls, so the
// editing is tested without a window.
//
// Every edit is one undo step, and a drag (the moves between begin_drag() and end_drag()) is one
// step however many moves it makes. Undo keeps whole copies of the drawing rather than inverse
// operations: drawings hold tens of curves of tens to hundreds of points (the bundled
// astronaut's: 9 curves, 70 points, about 1 KB), so `max_undo_steps` copies cost a few MB, and
// undo gives back exactly the state before, corners and flags included, by construction.
//
// Indices out of range are the caller's mistake and throw std::out_of_range; what a user can get
// wrong (a name already used, an empty name, a file) throws UserError.
#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec2.hpp>

#include "drawing/drawing.h"
#include "snap/edge_image.h"
#include "snap/snap_job.h"

namespace rw {

// The oldest steps are forgotten beyond this.
inline constexpr std::size_t max_undo_steps = 500;

// -1 for none; point is -1 when a curve is selected as a whole.
struct Selection {
  int curve = -1;
  int point = -1;
  bool operator==(const Selection&) const = default;
};

struct PointHit {
  int curve = 0, point = 0;
  double distance = 0;
};

// The segment from point `after` to the next one (to point 0 for a closed curve's last); a point
// inserted there goes in after `after`.
struct SegmentHit {
  int curve = 0, after = 0;
  glm::dvec2 foot{0.0};  // the nearest place on the segment
  double distance = 0;
};

class DrawingEditor {
 public:
  explicit DrawingEditor(Drawing drawing = {});

  const Drawing& drawing() const { return drawing_; }
  const Selection& selection() const { return selection_; }
  // Changes on every edit, undo, redo and load; not on selection alone (it changes no image).
  std::uint64_t revision() const { return revision_; }

  // Selecting is not an edit: no undo step, no new revision.
  void select(int curve, int point = -1);
  void clear_selection() { selection_ = {}; }
  std::optional<int> find_curve(std::string_view name) const;

  // Hit tests for the mouse, within `radius` px (inclusive); of equally near ones, the first in
  // curve order, then point order.
  std::optional<PointHit> nearest_point(glm::dvec2 p, double radius) const;
  std::optional<SegmentHit> nearest_segment(glm::dvec2 p, double radius) const;

  // The new curve (empty, selected) goes last; returns its index. The name must be non-empty and
  // not already used. An empty or a closed curve under 3 points may be edited but not saved
  // (write_drawing refuses it).
  int add_curve(const std::string& name, bool closed = false, bool tear = false);
  void rename_curve(int curve, const std::string& name);
  void delete_curve(int curve);
  void set_closed(int curve, bool closed);
  void set_tear(int curve, bool tear);

  // The new point is selected; returns its index. insert_point puts it after `after` (-1: first).
  // Corners after it shift up by one.
  int add_point(int curve, glm::dvec2 p);
  int insert_point(int curve, int after, glm::dvec2 p);
  void move_point(int curve, int point, glm::dvec2 p);
  // A deleted corner is dropped from `corners`, the ones after it shift down by one.
  void delete_point(int curve, int point);

  // Moves between these are one undo step (none if nothing moved). Any other edit, undo or redo
  // ends an open drag first.
  void begin_drag();
  void end_drag();
  bool dragging() const { return dragging_; }

  // `rotowarp snap` on one curve (snap_drawing): resampled to options.spacing, snapped onto
  // `edges`, corners set. Build the edges as the command does:
  //   edge_image(image, snap_sigma(image, options)).
  // The point count changes, so a selected point is deselected. Throws UserError if the edges
  // are not of the drawing's size.
  SnapCurveReport snap(int curve, const EdgeImage& edges, const SnapOptions& options = {});

  // Replaces the whole drawing, as one undo step; the selection is cleared.
  void set_drawing(Drawing drawing);
  void load(const std::string& path);        // read_drawing, then set_drawing
  void save(const std::string& path) const;  // write_drawing: UserError for what it refuses

  bool can_undo() const { return !undo_.empty(); }
  bool can_redo() const { return !redo_.empty(); }
  // False when there is nothing to undo (redo).
  bool undo();
  bool redo();

 private:
  struct State {
    Drawing drawing;
    Selection selection;
  };

  Curve& curve_at(int curve);
  void check_point(int curve, int point) const;
  void check_new_name(const std::string& name) const;
  // Saves the state for undo and forgets what could be redone.
  void save_step();
  // The same after ending a drag, and a new revision: call before an edit.
  void begin_step();
  State state() const { return {drawing_, selection_}; }
  void restore(State s);
  // Undo and redo: the state on top of `from` becomes current, the current one goes onto `to`.
  bool travel(std::deque<State>& from, std::deque<State>& to);

  Drawing drawing_;
  Selection selection_;
  std::uint64_t revision_ = 0;
  std::deque<State> undo_, redo_;
  bool dragging_ = false;
  bool drag_step_saved_ = false;
};

}  // namespace rw
