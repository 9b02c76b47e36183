#pragma once
// `rotowarp preview --script FILE` (issue 7): a list of UI actions played in order, so the
// preview and its drawing editor are tested without anyone at the mouse. The parser checks the
// whole script before anything runs and apply_edit makes the drawing edits; the preview does the
// rest (loading media, playing, screenshots).
//
// The format, one action a line:
//
//   # a comment: '#' outside quotes runs to the end of the line; blank lines are skipped
//   load motion FILE                 the source curves of every frame (*.motion.json)
//   load video FILE                  the driving video or image sequence
//   load target_image FILE           the still image to animate
//   load source_drawing FILE         into the source drawing's editor (an undoable step)
//   load target_drawing FILE         into the target drawing's editor (an undoable step)
//   save motion FILE
//   save source_drawing FILE
//   save target_drawing FILE
//   select WHICH CURVE [POINT]
//   add_curve WHICH NAME [closed] [tear]      a new, empty curve (open unless `closed`)
//   rename WHICH CURVE NEW_NAME
//   delete_curve WHICH CURVE
//   set WHICH CURVE closed|tear on|off
//   add_point WHICH CURVE X Y                 appended after the last point
//   insert_point WHICH CURVE AFTER X Y        inserted after point AFTER
//   drag WHICH CURVE POINT X Y [X Y ...]      the point dragged through each (X, Y) in turn:
//                                             one undo step, as a mouse drag is
//   delete_point WHICH CURVE POINT
//   snap WHICH CURVE                          `rotowarp snap` on that curve, with its defaults
//   undo WHICH
//   redo WHICH
//   play N                                    advance N ≥ 1 frames, showing each
//   frame N                                   go to frame N (the motion's N-th frame, from 0)
//   screenshot FILE                           write the presented image now, as PNG
//   resize WIDTH HEIGHT                       resize the window (its swapchain is made again)
//
// - Words are separated by spaces or tabs. A word holding a space, a tab, '#' or '"' is written
//   in double quotes, with \" and \\ for a quote and a backslash inside ("left brow").
// - WHICH is `source` (the drawing of the driving frames) or `target` (the target image's).
// - CURVE is a curve's name; POINT and AFTER are point indices from 0; X and Y are image
//   pixels (DESIGN.md, Files: origin at the centre of the top-left pixel, x right, y down),
//   finite decimal numbers.
// - FILE is a path as the shell would take it: relative to the current directory.
//
// A script that breaks these rules is refused whole, with a UserError of one line,
// "FILE:LINE: what is wrong". Unknown curves and points are only known when the action runs:
// apply_edit's errors name the line too.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec2.hpp>

#include "edit/drawing_editor.h"
#include "snap/edge_image.h"

namespace rw {

// A script is a few hundred lines; anything this big is not one.
inline constexpr std::uintmax_t max_ui_script_bytes = std::uintmax_t(16) << 20;

enum class UiActionKind {
  load, save,
  select, add_curve, rename_curve, delete_curve, set_flag,
  add_point, insert_point, drag, delete_point, snap, undo, redo,
  play, frame, screenshot, resize,
};

enum class UiFile { motion, video, target_image, source_drawing, target_drawing };
enum class UiDrawing { source, target };
enum class UiFlag { closed, tear };

struct UiAction {
  UiActionKind kind = UiActionKind::play;
  std::string file;  // the script, and the line the action is on (from 1), for messages
  int line = 0;

  UiFile what = UiFile::motion;  // load, save
  std::string path;              // load, save, screenshot

  UiDrawing drawing = UiDrawing::source;  // the drawing edits; load, save: the drawing's
  std::string curve;                      // the curve acted on; add_curve: the new one's name
  std::string new_name;                   // rename
  int point = -1;                         // select (-1: the whole curve), drag, delete_point;
                                          // insert_point: AFTER
  std::vector<glm::dvec2> positions;      // add_point, insert_point: one; drag: the path
  bool closed = false, tear = false;      // add_curve
  UiFlag flag = UiFlag::closed;           // set
  bool on = false;                        // set
  int count = 0;                          // play: frames; frame: the index; resize: the width
                                          // (and `point` the height)

  // "FILE:LINE", the start of every message about this action.
  std::string where() const { return file + ":" + std::to_string(line); }
};

std::vector<UiAction> parse_ui_script(std::string_view text, const std::string& path_for_messages);
std::vector<UiAction> read_ui_script(const std::string& path);

// Whether apply_edit makes this action: the edits, undo and redo, and loading and saving the
// two drawings. The preview itself handles the others (motion, video, target image, play,
// frame, screenshot), and should solve again whenever an editor's revision() changed.
bool is_drawing_edit(const UiAction& action);

// Makes a drawing edit on the editor of action.drawing. `snap` needs the edge image of that
// drawing's image (built as the editor's snap says); UserError if it is null. Every UserError
// (an unknown curve or point, a name in use, a file) starts with action.where(). Throws
// std::invalid_argument for an action that is not a drawing edit.
void apply_edit(const UiAction& action, DrawingEditor& source, DrawingEditor& target,
                const EdgeImage* source_edges = nullptr, const EdgeImage* target_edges = nullptr);

}  // namespace rw
