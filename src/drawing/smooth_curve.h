#pragma once
// A drawing's curve read as a smooth curve through its points rather than the polyline: a
// centripetal Catmull–Rom spline (Yuksel, Schaefer & Keyser 2011: no cusps or self-crossings
// within a segment, unlike the uniform one), kept sharp at the curve's corners (Curve::corners,
// `snap`'s), written out as a polyline of `per_segment` points a segment. Measured (issue 18):
// the exact thin-plate spline through polyline curves resampled every 2 px moves by up to
// 1.3–3.6 px, away from the curves, when the spacing changes, because the displacement along a
// polyline has a kink at every vertex; through the same curves read smooth, by 0.004–0.3 px.
#include <vector>

#include <glm/vec2.hpp>

#include "drawing/drawing.h"

namespace rw {

// The curve's points through which the spline passes are kept exactly, at indices
// k·per_segment (a closed curve comes back without a copy of its first point at the end);
// with max_chord > 0 a segment longer than per_segment·max_chord gets more points, about
// max_chord px apart (and its curve's points are no longer at k·per_segment).
// Curves of fewer than three points come back as they are.
std::vector<glm::dvec2> smooth_curve_points(const Curve& curve, int per_segment = 16, double max_chord = 0);

// Every curve of the drawing read smooth, its corners' indices moved with their points.
Drawing smoothed(Drawing drawing, int per_segment = 16);

// The polyline to draw a curve with in an overlay, the preview or a contact sheet: smooth as
// the solve reads it (DrawingSolve::polylines), in chords of at most about 1 px.
std::vector<glm::dvec2> curve_as_drawn(const Curve& curve);

}  // namespace rw
