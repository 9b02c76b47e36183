#pragma once
// Resampling curves to points evenly spaced in arc length, and pairing the curves of two
// drawings so that point i of one corresponds to point i of the other.
#include <string>
#include <vector>

#include <glm/vec2.hpp>

#include "drawing/drawing.h"

namespace rw {

// Over all pairs together: what the solver downstream can take, and about fifteen curves each
// running round the whole edge of the largest image at 2 px.
inline constexpr int max_paired_points = 1'000'000;

// Length of the polyline; a closed one includes the segment from the last point back to the first.
double curve_length(const std::vector<glm::dvec2>& pts, bool closed);

// `count` points evenly spaced in arc length along the polyline. Open: the first and last
// points are kept exactly, spacing L/(count-1), count >= 2. Closed: the first point is kept,
// spacing L/count, no copy of the first point at the end, count >= 1. A one-point curve needs
// count 1 and comes back as it is; a curve of zero length comes back as count copies of its
// point. Throws std::invalid_argument for an empty curve or a count it cannot meet.
std::vector<glm::dvec2> resample_by_arc_length(const std::vector<glm::dvec2>& pts, bool closed, int count);

// Points for a curve of this length at about `spacing` pixels apart: open max(2, ceil(L/s)+1),
// closed max(3, ceil(L/s)).
int point_count_for_length(double length, bool closed, double spacing = 2.0);

struct CurvePair {
  std::string name;
  bool closed = false;
  bool tear = false;
  std::vector<glm::dvec2> from, to;  // the same size
};

// Pairs the curves of `from` and `to` by name, in the order of `from`, each pair resampled to
// one count set by the longer of its two curves, along the polylines through their points or,
// with `smooth`, along the smooth curves through them (drawing/smooth_curve.h). Throws
// UserError naming the file at fault for a curve that only one drawing has, a curve open in one
// and closed in the other, or a point feature (one point) in one that is a curve in the other.
std::vector<CurvePair> pair_curves(const Drawing& from, const Drawing& to, const std::string& from_path,
                                   const std::string& to_path, double spacing = 2.0, bool smooth = false);

}  // namespace rw
