#pragma once
// Where a backward field folds the picture (issue 17's guard): the warp samples the target at
// B(q) = q + Δ(q), Δ bilinear between the field's nodes, so on each cell of nodes B is a bilinear
// map, one-to-one exactly where its Jacobian determinant at the cell's four corners (from the
// cell's edges) is positive. Where it is ≤ 0 two parts of the output sample one part of the
// target in the wrong order (the picture folds over itself); a small positive one stretches the
// target there that many times over.
#include <cstddef>
#include <vector>

#include <glm/vec2.hpp>

#include "solve/field.h"

namespace rw {

struct FoldCheck {
  double min_det = 1;      // the least determinant over every cell's corners
  std::size_t below = 0;   // cells with a corner under the margin
};

// `where`, if given, gets the centre (px) of every cell with a corner under the margin.
FoldCheck check_folds(const Field& field, double margin, std::vector<glm::dvec2>* where = nullptr);

}  // namespace rw
