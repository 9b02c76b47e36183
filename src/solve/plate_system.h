#pragma once
// The discrete energy of thesis chapter 6 on a hierarchy of nested grids, ready to relax:
//   E(u) = ½ Σ plate_w (molecule·u)² + ½ Σ ε (edge·u)² + ½ Σ_k β (w_kᵀu − d_k)²
// Thin-plate molecules (xx, yy and 2·xy) are summed only where they stay on the grid and do
// not cross a tear (free borders by molecular summation, §6.3.3). Each constraint is spread
// bilinearly over the four nodes around its sub-pixel position (w_k) instead of being rounded
// to one node. Coarse levels rediscretise the plate (weight 4^-l) and carry the springs by
// Galerkin projection w_k ← Pᵀ w_k, which keeps every spring exact on every level at the cost
// of a few more taps (the springs are what rediscretisation gets wrong).
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include <array>
#include <cstdint>
#include <vector>

#include "plate_params.h"

namespace rw {

struct PlateOptions {
  // Spring stiffness in node units of the solve grid (the plate's own diagonal is 20). The
  // thesis' β = 2 lets the plate miss its constraints by ~0.04 px; see thin_plate.h.
  double beta = 10.0;
  // ε of the thesis' membrane term (τ < 1), off by default: the thin plate alone. Degenerate
  // constraint sets are handled by the coarsest solve's pseudo-inverse instead.
  double membrane = 0.0;
  // The coarsest level, solved directly (a dense inverse or Cholesky factor made on the host
  // for every system, CoarseSolve below), has at most this many nodes. Measured at 1024², grid
  // 129: with at most 81 nodes (8×8 for a square canvas) the solve took 90 ms and missed the
  // exact spline by 0.058 px inside the hull; with 300 (14×14), 57 ms and 0.032 px: the
  // W-cycle's many visits to tiny levels cost dispatches, and solving a bigger level exactly
  // serves the stiff Galerkin springs better. Either costs O(nodes³) on the host.
  int coarsest_nodes = 300;
};

// Node (i, j) of the finest grid sits at pixel (origin_x + i·step, origin_y + j·step);
// nx - 1 and ny - 1 are multiples of 2^(levels - 1) so the levels nest exactly.
struct PlateGrid {
  int nx = 0, ny = 0;
  double origin_x = 0, origin_y = 0, step = 1;
  int levels = 1;
  int width = 0, height = 0;  // the canvas the grid covers, with its margin

  // The finest nodes that lie on the canvas: [i0, i1] × [j0, j1].
  int i0() const;
  int i1() const;
  int j0() const;
  int j1() const;
};

struct PlateConstraint {
  glm::dvec2 pos;    // pixels
  glm::dvec2 value;  // the displacement wanted there
};

using Polyline = std::vector<glm::dvec2>;

struct SpringPatch {
  int i0 = 0, j0 = 0;          // first node of the patch
  int w = 0, h = 0;            // its size in nodes
  std::vector<float> weights;  // h × w, row-major: the weight of node (i0 + a, j0 + b) at b·w + a
  glm::vec2 value{0};
  float at(int a, int b) const { return weights[size_t(b) * w + a]; }
};

// Which of its 4×4 cubic-transfer taps a node may use: bit 4·ty + tx stands for the coarse node
// (i/2 - 1 + tx, j/2 - 1 + ty). Nodes near a tear drop the taps across it, so that
// interpolation never carries a correction from one side of a cut to the other.
inline constexpr uint32_t kAllTaps = 0xFFFFu;

struct PlateLevel {
  int nx = 0, ny = 0;
  float plate_w = 1;
  std::vector<uint32_t> mask;          // PLATE_* bits per node
  std::vector<uint32_t> taps;          // per node, the taps of the transfer to the next coarser level
  std::vector<SpringPatch> springs;    // Galerkin-projected constraints of this level
  // Spring operator S = Σ β w wᵀ as a (2r+1)² stencil per node that some spring touches:
  // spring_index[node] is the stencil's row in spring_table or -1. Each row holds the l1 norm
  // of the stencil followed by its (2r+1)² coefficients, offsets row-major from (-r, -r).
  int spring_radius = 0;
  std::vector<int32_t> spring_index;
  std::vector<float> spring_table;
  std::vector<glm::vec2> f;            // right-hand side β Σ w_k d_k

  size_t nodes() const { return size_t(nx) * ny; }
  int row_size() const { return 1 + (2 * spring_radius + 1) * (2 * spring_radius + 1); }
};

// How the coarsest level is solved: by a dense inverse (a matrix product, what the device
// kernels take) or, on the host, by the Cholesky factor A = LLᵀ (two triangular solves a
// visit), which a host solve visits only a few times. The inverse costs more to make: the
// preview's system took 5.9–7.1 ms to build with it, 2.5–2.9 ms with the factor (256 coarsest
// nodes; `rotowarp bench preview`).
enum class CoarseSolve { inverse, factor };

struct PlateSystem {
  PlateGrid grid;
  PlateOptions options;
  std::vector<PlateLevel> levels;      // levels[0] is the finest
  // One of the two, as CoarseSolve asked; the inverse always where the level is singular (no
  // spring: the pseudo-inverse).
  std::vector<float> coarse_inverse;   // A⁻¹ of the coarsest level, row-major, nodes² floats
  std::vector<double> coarse_factor;   // L of A = LLᵀ, row-major, nodes² (zero above the diagonal)
};

// The finest grid for a width × height canvas: at most max_nodes nodes along the image's long
// side, plus a margin of at least margin_fraction of the image on every side, rounded up so
// that levels nest down to a coarsest grid of at most coarsest_nodes nodes.
PlateGrid choose_plate_grid(int width, int height, int max_nodes, double margin_fraction, int coarsest_nodes);

PlateSystem build_plate_system(const PlateGrid& grid, const std::vector<PlateConstraint>& constraints,
                               const std::vector<Polyline>& tears, const PlateOptions& options,
                               CoarseSolve coarse = CoarseSolve::inverse);

// The 1-D cubic prolongation weight of coarse node I at fine node f (fine size 2(nc-1)+1):
// the 4-point cubic (-1, 9, 9, -1)/16 between nodes, one-sided quadratic next to the borders.
// Cubic rather than linear because a fourth-order operator needs transfers of higher order
// than linear to converge well (measured: 0.73 per V-cycle with bilinear, 0.33 with cubic).
float prolong_weight(int f, int I, int nc);

// The transfer weights between `fine` and the next coarser level (cnx × cny), as the cycle's
// restriction and prolongation and the Galerkin springs use them (plate_ops.glsl's
// transfer_weight on the device): between node (fi, fj) and coarse node (I, J), the product of
// the 1-D weights over the taps the node may use, renormalised to sum to one so that constants
// still interpolate exactly; 0 outside its 4×4 taps. The 1-D weights are tabulated once: called
// for every tap, prolong_weight itself was a fifth of a host solve's time.
class TransferWeights {
 public:
  TransferWeights(const PlateLevel& fine, int cnx, int cny);
  float operator()(int fi, int fj, int I, int J) const {
    const int tx = I - fi / 2 + 1, ty = J - fj / 2 + 1;  // which of the node's taps (I, J) is
    if (tx < 0 || tx > 3 || ty < 0 || ty > 3) return 0.0f;
    const uint32_t t = fine_->taps[size_t(fj) * fine_->nx + fi];
    return t == kAllTaps ? wx_[size_t(fi)][size_t(tx)] * wy_[size_t(fj)][size_t(ty)] : cut(t, fi, fj, tx, ty);
  }

 private:
  float cut(uint32_t t, int fi, int fj, int tx, int ty) const;  // a node that drops taps
  const PlateLevel* fine_;
  std::vector<std::array<float, 4>> wx_, wy_;  // prolong_weight(f, f/2 - 1 + a, n) at [f][a]
};

}  // namespace rw
