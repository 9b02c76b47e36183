#include "solve/field_folds.h"

#include <algorithm>

namespace rw {

FoldCheck check_folds(const Field& f, double margin, std::vector<glm::dvec2>* where) {
  FoldCheck out;
  if (f.nx < 2 || f.ny < 2 || !(f.step > 0)) return out;
  const double h = f.step;
  for (int j = 0; j + 1 < f.ny; ++j)
    for (int i = 0; i + 1 < f.nx; ++i) {
      const glm::dvec2 d00(f.at(i, j)), d10(f.at(i + 1, j)), d01(f.at(i, j + 1)), d11(f.at(i + 1, j + 1));
      // Each corner's edges along x and along y, as columns of I + ∂Δ.
      const glm::dvec2 ex[4] = {d10 - d00, d10 - d00, d11 - d01, d11 - d01};
      const glm::dvec2 ey[4] = {d01 - d00, d11 - d10, d01 - d00, d11 - d10};
      double least = 1e30;
      for (int c = 0; c < 4; ++c) {
        const double a = 1 + ex[c].x / h, b = ey[c].x / h, cc = ex[c].y / h, d = 1 + ey[c].y / h;
        least = std::min(least, a * d - b * cc);
      }
      out.min_det = std::min(out.min_det, least);
      out.below += least < margin;
      if (where && least < margin) where->push_back(glm::dvec2(f.origin_x + (i + 0.5) * h, f.origin_y + (j + 0.5) * h));
    }
  return out;
}

}  // namespace rw
