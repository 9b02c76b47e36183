#pragma once
// Multilevel B-spline approximation of scattered 2-vector data (Lee, Wolberg & Shin, "Scattered
// data interpolation with multilevel B-splines", IEEE TVCG 3(3), 1997; thesis ch. 5): uniform
// cubic B-spline lattices from coarse to fine, h_{k+1} = h_k / 2, each fitted by the paper's
// closed-form B-spline approximation to what the levels above left, and the whole hierarchy
// collapsed by B-spline refinement into one lattice, so that evaluation costs 16 taps per point
// whatever the number of levels. Both coordinates of the value are fitted at once.
#include <cstddef>
#include <span>
#include <vector>

#include <glm/vec2.hpp>

namespace rw {

// The four uniform cubic B-spline basis functions at t in [0, 1] (thesis eq. 1).
inline void bspline_basis(double t, double b[4]) {
  const double t2 = t * t, t3 = t2 * t, u = 1.0 - t;
  b[0] = u * u * u / 6.0;
  b[1] = (3.0 * t3 - 6.0 * t2 + 4.0) / 6.0;
  b[2] = (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) / 6.0;
  b[3] = t3 / 6.0;
}

// The lattice the fit stops at holds at most about this many control points (64 MiB of
// dvec2): a box over 1024² gets a coarser finest spacing than 1 px instead of running out of
// memory.
inline constexpr std::size_t max_mba_control_points = std::size_t(1) << 22;

struct MbaOptions {
  // Spacing of the coarsest lattice, px. It sets how far one data point's influence reaches
  // (thesis §5.2: "h_0 determines the effect of an interpolated point"). 0: the box's larger
  // side / 4, a lattice of four cells, so that the coarsest level spreads what the features
  // say over the regions between them (a face's cheeks move with its eyes and mouth) rather
  // than leaving them to the finer levels' local bumps.
  double coarsest_spacing = 0.0;
  // The last level is the first whose spacing is at or below this, px, unless every data point
  // is within `threshold` earlier. 0: 1 px (the last level then has 0.5-1 px, finer than the
  // curves' 2 px point spacing, so that neighbouring points of a curve get control points of
  // their own). Either way coarser where the box would need more than max_mba_control_points.
  double finest_spacing = 0.0;
  // Largest distance, px, the fit may leave between a data value and the approximation there
  // before it stops adding levels (thesis §5.2).
  double threshold = 0.05;
  // Beyond the paper: fit the least-squares affine map first and the levels to what it leaves
  // (as ddemidov/mba does). The B-spline lattice reproduces an affine function exactly, so this
  // costs nothing at evaluation; it makes an affine displacement exact everywhere, not only near
  // the data, and keeps sparse data from being pulled toward zero between points.
  bool affine_first = true;
};

class MultilevelBspline {
 public:
  // Fits f(points[c]) ≈ values[c] over the box [lo, hi], widened by whole coarsest cells to
  // hold every point; the lattice covers it rounded up to whole cells, and outside the lattice
  // f takes the value at its nearest point. No points gives f = 0. One thread: a fit of 2000
  // points takes about 1 ms (rotowarp bench retarget), below what a second thread would save.
  // Throws std::invalid_argument for mismatched spans, non-finite input or options out of
  // range (spacings not positive and finite, coarsest below finest, negative threshold).
  static MultilevelBspline fit(std::span<const glm::dvec2> points, std::span<const glm::dvec2> values, glm::dvec2 lo,
                               glm::dvec2 hi, const MbaOptions& options = {});

  // 16 taps (eq. 1) on the collapsed lattice.
  glm::dvec2 eval(glm::dvec2 p) const;

  // Writes f(origin_x + i*step, origin_y + j*step) for i < width, j < height into out_xy as
  // interleaved (x, y) floats, row-major, resizing it to 2*width*height, on the calling
  // thread. The basis is separable: each output row first blends its four lattice rows into
  // one (4 taps per control point of the row), then each pixel takes 4 taps of that blend with
  // the weights of its column, computed once per grid.
  void eval_grid(int width, int height, double origin_x, double origin_y, double step,
                 std::vector<float>& out_xy) const;

  // Levels fitted (1 for the coarsest alone), the spacing of the first and the last.
  int levels() const { return levels_; }
  double coarsest_spacing() const { return coarsest_spacing_; }
  double finest_spacing() const { return spacing_; }
  // Largest |values[c] - f(points[c])| after the last level (0 without points).
  double max_residual() const { return max_residual_; }
  // Control points of the collapsed lattice: (cells_x + 3) x (cells_y + 3).
  int lattice_columns() const { return columns_; }
  int lattice_rows() const { return rows_; }

 private:
  glm::dvec2 origin_{0.0};  // the box's low corner: control point (1, 1) of the lattice sits here
  double spacing_ = 1.0;
  double coarsest_spacing_ = 1.0;
  int cells_x_ = 1, cells_y_ = 1;
  int columns_ = 4, rows_ = 4;
  std::vector<glm::dvec2> phi_ = std::vector<glm::dvec2>(16, glm::dvec2(0.0));  // row-major
  int levels_ = 0;
  double max_residual_ = 0.0;
};

}  // namespace rw
