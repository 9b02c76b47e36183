#pragma once
// The basic molecules of thesis §6.3.3 (Fig. 6.4), one definition for every CPU consumer: the
// reference operator, the dense coarsest solve and the sparse direct solve. The energy is
// ½ Σ w (c·u)² over the molecules present in the level's mask.
#include "solve/plate_system.h"

namespace rw {

// cb(weight, nodes[count], coefficients[count], count) for every molecule of the level.
template <class Callback>
void for_each_molecule(const PlateLevel& L, double membrane, Callback&& cb) {
  const int nx = L.nx;
  const double pw = L.plate_w;
  for (int j = 0; j < L.ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int n = j * nx + i;
      const uint32_t m = L.mask[size_t(n)];
      if (m & PLATE_XX) {
        const int nodes[3] = {n - 1, n, n + 1};
        const double c[3] = {1, -2, 1};
        cb(pw, nodes, c, 3);
      }
      if (m & PLATE_YY) {
        const int nodes[3] = {n - nx, n, n + nx};
        const double c[3] = {1, -2, 1};
        cb(pw, nodes, c, 3);
      }
      if (m & PLATE_XY) {  // 2·u_xy² (thesis eq. 4)
        const int nodes[4] = {n, n + 1, n + nx, n + nx + 1};
        const double c[4] = {1, -1, -1, 1};
        cb(2 * pw, nodes, c, 4);
      }
      if (membrane > 0 && (m & PLATE_EX)) {
        const int nodes[2] = {n, n + 1};
        const double c[2] = {-1, 1};
        cb(membrane, nodes, c, 2);
      }
      if (membrane > 0 && (m & PLATE_EY)) {
        const int nodes[2] = {n, n + nx};
        const double c[2] = {-1, 1};
        cb(membrane, nodes, c, 2);
      }
    }
}

}  // namespace rw
