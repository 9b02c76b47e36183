#pragma once
// The cross map of the thesis' ch. 5 (after Patterson, Litwinowicz & Greene 1991): from the
// source face's frame-0 drawing s⁰ to the target's drawing t, M(p) = p + D(p) over the whole
// source frame, D the multilevel B-spline approximation of the displacements tᵢ − s⁰ᵢ at
// corresponding points. A tracked source drawing sᵏ then becomes the target drawing M(sᵏ).
#include <string>
#include <utility>
#include <vector>

#include <glm/mat2x2.hpp>
#include <glm/vec2.hpp>

#include "drawing/drawing.h"
#include "drawing/motion.h"
#include "retarget/mba.h"

namespace rw {

struct CrossMapOptions {
  // Each curve pair is resampled by arc length to one point every `spacing` px of the longer of
  // its two curves (the thesis' one-to-one mapping; the warp's pairing, drawing/resample.h).
  double spacing = 2.0;
  // Curves that only one drawing has are left out of the map instead of refused.
  bool ignore_unmatched = false;
  MbaOptions mba;
};

struct CrossMap {
  MultilevelBspline displacement;  // D, over the source canvas
  // Of every closed curve paired (an eye, a mouth drawn round), the linear part of the best
  // affine map from the source's curve onto the target's (least squares over the pairs).
  std::vector<std::pair<std::string, glm::dmat2>> closed_linear;
  std::vector<std::string> paired;     // curve names the map was fitted on, in the source's order
  std::vector<std::string> unmatched;  // names in one drawing only, left out (ignore_unmatched)
  std::vector<std::string> reversed;   // open curves the target runs the other way, paired end to end
  std::size_t points = 0;              // corresponding point pairs

  glm::dvec2 operator()(glm::dvec2 p) const { return p + displacement.eval(p); }

  // A source curve of a later frame carried onto the target: point by point through M, except
  // that the points of a closed curve that move out of its frame-0 contour `rest` (the same
  // count; the contour moved with the curve's centroid c) move no farther than the curve's own
  // proportion takes them: M's displacement, shortened where it is longer than
  // M(c) − M(c⁰) + L·(now − rest − (c − c⁰)), L its closed_linear (the curve's move as a whole
  // through M, its change of shape in proportion to the two curves' sizes). M is fitted on the
  // contours: inside an eye it carries the driver's eye onto the target's (a blink shuts the
  // target's eye exactly, its lids meeting), but beyond the contour its scale is the face's, and
  // a lid opened past its rest took the face's ratio (on the cat 3.9, where the eyes' is 1.35): a
  // wide-eyed driver's eyes opened 30 % wider opened a small-eyed cat's 1.9–2.1 times
  // (tests/test_retarget_cli.cpp). The other way, a small-eyed driver onto a big-eyed cat, M's is
  // the shorter and is kept: L alone made the cat's eyes as tall as its forehead where Megamind's
  // tracked eyes narrow and open as he turns (shot 4, frame 269).
  std::vector<glm::dvec2> carry(const std::string& name, const std::vector<glm::dvec2>& now,
                                const std::vector<glm::dvec2>* rest) const;
};

// Pairs the curves of `source` and `target` by name and fits D on the pairs, over the source
// canvas (the box [0, W-1] x [0, H-1] widened to its points). Throws UserError naming the file
// at fault for a curve in one drawing only (unless options.ignore_unmatched), a curve open in
// one and closed in the other, a point feature paired with a curve, or no curve in common.
// Closed curves correspond from their first points on, in the order they are drawn, so the two
// drawings must start each closed curve at the same feature point (an eye's outer corner) and
// run the same way round. An open curve that the target runs the other way (its end-to-end
// direction against the source's: a lower lip drawn right to left on one face, left to right on
// the other) is paired reversed, its first point with the source's last, and named in
// `reversed`: paired as drawn, its ends crossed over and the map missed by a lip's width.
CrossMap fit_cross_map(const Drawing& source, const Drawing& target, const std::string& source_path,
                       const std::string& target_path, const CrossMapOptions& options = {});

// Whether open curve `b` runs the other way from `a` (their end-to-end directions opposed): how
// the map, and --reference auto's likeness, pair such curves end to end.
bool runs_the_other_way(const Curve& a, const Curve& b);

// A frame of a motion as a drawing of the source, for the map to be fitted on: a motion keeps
// names and points only, so whether a curve is closed or a tear comes from the target's drawing
// of it (curves the target lacks stay open).
Drawing motion_frame_drawing(const Motion& motion, const MotionFrame& frame, const Drawing& target);

}  // namespace rw
