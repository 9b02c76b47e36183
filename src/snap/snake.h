#pragma once
// The greedy active contour of Williams & Shah (1992), as thesis §3.2 gives it: each point in
// turn moves to the position of its square neighbourhood that minimises
//   E = α·E_cont + β·E_curv + γ·E_image,
// E_cont = |d̄ − |c − vᵢ₋₁||, E_curv = |vᵢ₋₁ − 2c + vᵢ₊₁|², each divided by its largest value
// over the neighbourhood, E_image = (min − mag(c)) / (max − min) with min := max − 5 where
// max − min < 5. After each pass corners are found (curvature maxima above 0.25 where the
// gradient magnitude is above 100) and get β = 0 for the next pass; the snake stops when fewer
// than three points moved in a pass.
//
// Choices where the thesis is silent, each tested in tests/test_snake.cpp:
// - Points live on pixels (the thesis' neighbourhood is of pixels): they are rounded to the
//   nearest pixel first, and a candidate outside the image is not considered, so a point never
//   leaves it.
// - Each point is visited once per pass, in order, seeing the new position of the point before
//   it (greedy, in place); a closed curve's first point sees the old last one.
// - The current position is scored first and a candidate replaces it only if strictly lower:
//   on a plateau of equal energy the point stays instead of drifting to the scan's first
//   corner.
// - The end points of an open curve have one neighbour: E_cont is measured to it, and they have
//   no E_curv (no curvature is defined there) and are never corners.
// - β is worked out afresh after every pass from the contour as it now is; a corner that the
//   points slid past does not stay flagged.
// - A curve with fewer movable points than the stopping threshold stops when none moved.
// - A pass that brings the contour back to where it was within the last 8 passes also stops it:
//   the passes are deterministic, so it would cycle for ever (measured: the astronaut's head
//   outline, 96 points on hair, moved exactly 3 points a pass from pass 13 to the cap of 300).
#include <cstddef>
#include <vector>

#include <glm/vec2.hpp>

#include "snap/edge_image.h"

namespace rw {

struct SnakeOptions {
  double alpha = 1.0, beta = 1.0, gamma = 1.2;
  int neighbourhood = 3;           // side of the square of candidate positions, odd, ≥ 3
  double corner_curvature = 0.25;  // a corner's |ûᵢ − ûᵢ₊₁|² must exceed this ...
  int corner_magnitude = 100;      // ... and its gradient magnitude this
  int min_moved = 3;               // stop once a pass moved fewer points than this
  int max_iterations = 300;        // ... or after this many passes
  bool fixed_ends = false;         // hold the end points of open curves (tracking needs this)
  // Beyond the thesis: after the last pass, move each point along its normal to the sub-pixel
  // peak of the gradient magnitude within ±subpixel_reach px (see refine_subpixel).
  bool subpixel = true;
  double subpixel_reach = 2.0;
};

struct SnakeResult {
  std::vector<glm::dvec2> points;
  std::vector<int> corners;  // indices of the points flagged as corners after the last pass
  int iterations = 0;        // passes run
  std::vector<int> moved;    // points moved in each pass
  bool converged = false;    // stopped by the moved-points threshold or a cycle, not the cap
  bool cycled = false;       // ... by a cycle: the last pass repeated an earlier contour
};

// Snaps one curve. `held` lists points that never move (besides the ends with fixed_ends).
// Throws std::invalid_argument for an empty curve, an even or too small neighbourhood, or an
// empty edge image.
SnakeResult snap_curve(const EdgeImage& edges, const std::vector<glm::dvec2>& points, bool closed,
                       const SnakeOptions& options, const std::vector<int>& held = {});

// The energy terms of every candidate position of point i, as the pass scores them (for tests
// and for anyone tuning the weights): the neighbourhood in scan order, rows top to bottom.
struct CandidateEnergy {
  glm::ivec2 pos;
  double cont, curv, image, total;  // cont and curv already normalised to [0, 1]
};
std::vector<CandidateEnergy> snake_candidates(const EdgeImage& edges, const std::vector<glm::ivec2>& points,
                                              bool closed, size_t i, double mean_spacing, double beta_i,
                                              const SnakeOptions& options);

// The snake's points sit on pixels, and its curvature term holds a contour that came from
// inside a curved edge about a pixel short of it (measured: a disc of radius 60, started 3–5 px
// inside, stopped up to 1.1 px inside, 0.45 px on average). Each point not held and not a
// corner is moved along its normal (perpendicular to the chord of its neighbours) to where the
// magnitude, sampled bilinearly every 1/4 px within ±reach, peaks, refined by a parabola
// through the best sample and its two neighbours. Corners keep their pixel: their normal is not
// defined.
std::vector<glm::dvec2> refine_subpixel(const EdgeImage& edges, const std::vector<glm::ivec2>& points, bool closed,
                                        const std::vector<bool>& keep, double reach);

// |ûᵢ − ûᵢ₊₁|² at every point (thesis §3.2, the corner test), 0 where it is not defined (the
// ends of an open curve, a zero-length segment).
std::vector<double> contour_curvature(const std::vector<glm::ivec2>& points, bool closed);

}  // namespace rw
