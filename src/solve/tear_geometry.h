#pragma once
// Where a tear cuts a grid: the tests that the plate's molecules and transfers are cut by, in
// grid units, shared by the multigrid's system (plate_system.cpp) and the composite grid
// (plate_composite.cpp).
#include <glm/vec2.hpp>

namespace rw {

// Edge a→b is cut when tear segment p→q meets it at a parameter t in [0, 1): half-open, so that
// a tear through a node cuts only the edges leaving it right and down and the node keeps its
// molecules to the left and above.
bool segment_cuts_edge(glm::dvec2 a, glm::dvec2 b, glm::dvec2 p, glm::dvec2 q);

// Whether segment p→q meets the closed unit cell [i, i+1] × [j, j+1] (Liang–Barsky).
bool segment_meets_cell(glm::dvec2 p, glm::dvec2 q, int i, int j);

// Whether the closed segments a→b and p→q meet (a transfer's tap crossing a tear).
bool segments_meet(glm::dvec2 a, glm::dvec2 b, glm::dvec2 p, glm::dvec2 q);

}  // namespace rw
