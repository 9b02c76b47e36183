#include "retarget/mba.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <glm/geometric.hpp>

namespace rw {
namespace {

// Below this ratio of the smaller to the larger principal variance of the points, the affine
// part across their line is fixed by noise (one slightly curved curve) and would carry that
// slope over the whole box; a translation is taken instead and the levels do the rest.
constexpr double kCollinearRatio = 1e-6;

struct Affine {
  glm::dvec2 centre{0.0}, a0{0.0}, ax{0.0}, ay{0.0};
  glm::dvec2 operator()(glm::dvec2 p) const { return a0 + ax * (p.x - centre.x) + ay * (p.y - centre.y); }
};

// Least squares over the points, in coordinates centred on their mean so that a0 is the mean
// value and the 2x2 normal equations stay well conditioned for coordinates in the thousands.
Affine fit_affine(std::span<const glm::dvec2> points, std::span<const glm::dvec2> values) {
  Affine a;
  const std::size_t n = points.size();
  if (n == 0) return a;
  for (std::size_t c = 0; c < n; ++c) {
    a.centre += points[c];
    a.a0 += values[c];
  }
  a.centre /= double(n);
  a.a0 /= double(n);
  double sxx = 0, sxy = 0, syy = 0;
  glm::dvec2 bx(0.0), by(0.0);
  for (std::size_t c = 0; c < n; ++c) {
    const glm::dvec2 d = points[c] - a.centre, v = values[c] - a.a0;
    sxx += d.x * d.x;
    sxy += d.x * d.y;
    syy += d.y * d.y;
    bx += d.x * v;
    by += d.y * v;
  }
  const double det = sxx * syy - sxy * sxy, trace = sxx + syy;
  const double small = 0.5 * (trace - std::sqrt(std::max(0.0, trace * trace - 4.0 * det)));
  if (n < 3 || !(small > kCollinearRatio * (trace - small))) return a;
  a.ax = (syy * bx - sxy * by) / det;
  a.ay = (sxx * by - sxy * bx) / det;
  return a;
}

// Where a coordinate falls on a lattice of `cells` cells: the cell index i in [0, cells) and
// the position s in [0, 1] within it. Outside the box the nearest cell's edge.
inline void locate(double u, int cells, int& i, double& s) {
  u = std::clamp(u, 0.0, double(cells));
  i = std::min(int(u), cells - 1);
  s = u - i;
}

// One B-spline refinement step (Lee, Wolberg & Shin 1997, §4.2): the lattice of spacing h/2
// that gives the same function as `c` of spacing h. It is the tensor product of the 1-D
// subdivision rule, so it runs as a pass along the rows and a pass down the columns: a fine
// control point at a coarse one's position takes (c[I-1] + 6 c[I] + c[I+1]) / 8, one midway
// (c[I] + c[I+1]) / 2. Array index I is the paper's index I-1, fine F = 2I-1 sits on coarse I.
std::vector<glm::dvec2> refine(const std::vector<glm::dvec2>& c, int cols, int rows) {
  const int fc = 2 * cols - 3, fr = 2 * rows - 3;
  std::vector<glm::dvec2> across(std::size_t(rows) * fc);
  for (int j = 0; j < rows; ++j) {
    const glm::dvec2* in = &c[std::size_t(j) * cols];
    glm::dvec2* out = &across[std::size_t(j) * fc];
    for (int i = 0; i + 1 < cols; ++i) out[2 * i] = 0.5 * (in[i] + in[i + 1]);
    for (int i = 1; i + 1 < cols; ++i) out[2 * i - 1] = 0.125 * (in[i - 1] + 6.0 * in[i] + in[i + 1]);
  }
  std::vector<glm::dvec2> fine(std::size_t(fr) * fc);
  for (int j = 0; j + 1 < rows; ++j) {
    const glm::dvec2* a = &across[std::size_t(j) * fc];
    const glm::dvec2* b = a + fc;
    glm::dvec2* out = &fine[std::size_t(2 * j) * fc];
    for (int i = 0; i < fc; ++i) out[i] = 0.5 * (a[i] + b[i]);
  }
  for (int j = 1; j + 1 < rows; ++j) {
    const glm::dvec2* b = &across[std::size_t(j) * fc];
    const glm::dvec2 *a = b - fc, *d = b + fc;
    glm::dvec2* out = &fine[std::size_t(2 * j - 1) * fc];
    for (int i = 0; i < fc; ++i) out[i] = 0.125 * (a[i] + 6.0 * b[i] + d[i]);
  }
  return fine;
}

// The 16 control points one data point touches on a lattice and their weights w_kl =
// B_k(s) B_l(t), with sum_ab w_ab^2 (separable: (sum_k B_k(s)^2)(sum_l B_l(t)^2)).
struct Taps {
  std::size_t base;  // control point (i, j) in array indices, the top-left of the 4x4
  double bx[4], by[4];
  double sum2;
};

Taps taps_at(glm::dvec2 p, glm::dvec2 origin, double h, int cells_x, int cells_y, int cols) {
  Taps t;
  int i, j;
  double s, u;
  locate((p.x - origin.x) / h, cells_x, i, s);
  locate((p.y - origin.y) / h, cells_y, j, u);
  bspline_basis(s, t.bx);
  bspline_basis(u, t.by);
  double sx = 0, sy = 0;
  for (int k = 0; k < 4; ++k) {
    sx += t.bx[k] * t.bx[k];
    sy += t.by[k] * t.by[k];
  }
  t.sum2 = sx * sy;
  t.base = std::size_t(j) * cols + std::size_t(i);
  return t;
}

// Control point sums of eq. 4 for one level: delta = sum_c w_c^2 phi_c, omega = sum_c w_c^2,
// with phi_c = w_c r_c / sum_ab w_ab^2 (eq. 2). Only the control points near data are ever
// touched, so the arrays are cleared through `touched` instead of whole, and grow with the
// levels without being zeroed again.
struct LevelSums {
  std::vector<glm::dvec2> delta;
  std::vector<double> omega;
  std::vector<std::size_t> touched;
};

}  // namespace

MultilevelBspline MultilevelBspline::fit(std::span<const glm::dvec2> points, std::span<const glm::dvec2> values,
                                         glm::dvec2 lo, glm::dvec2 hi, const MbaOptions& o) {
  const std::size_t n = points.size();
  if (values.size() != n) throw std::invalid_argument("MultilevelBspline::fit: points and values differ in length");
  const auto finite = [](glm::dvec2 v) { return std::isfinite(v.x) && std::isfinite(v.y); };
  if (!finite(lo) || !finite(hi) || lo.x > hi.x || lo.y > hi.y)
    throw std::invalid_argument("MultilevelBspline::fit: the box must be finite with lo <= hi");
  for (std::size_t c = 0; c < n; ++c)
    if (!finite(points[c]) || !finite(values[c]))
      throw std::invalid_argument("MultilevelBspline::fit: non-finite point or value");
  const auto spacing_ok = [](double h) { return h == 0.0 || (h > 0.0 && std::isfinite(h)); };
  if (!spacing_ok(o.coarsest_spacing) || !spacing_ok(o.finest_spacing))
    throw std::invalid_argument("MultilevelBspline::fit: spacings must be positive and finite (or 0: default)");
  if (o.coarsest_spacing > 0 && o.finest_spacing > 0 && o.coarsest_spacing < o.finest_spacing)
    throw std::invalid_argument("MultilevelBspline::fit: the coarsest spacing is below the finest");
  if (!(o.threshold >= 0.0)) throw std::invalid_argument("MultilevelBspline::fit: the threshold must be >= 0");

  // The spacing comes from the box as given, and points outside it widen the lattice by whole
  // coarsest cells: the knots stay where the box puts them, so a feature added off the canvas
  // does not shift every lattice (and the whole map) by a fraction of a cell.
  const glm::dvec2 given = hi - lo;
  double h = o.coarsest_spacing > 0 ? o.coarsest_spacing : std::max({given.x, given.y, 1.0}) / 4.0;
  glm::dvec2 pmin = lo, pmax = hi;
  for (const glm::dvec2& p : points) {
    pmin = glm::min(pmin, p);
    pmax = glm::max(pmax, p);
  }
  lo -= h * glm::ceil((lo - pmin) / h);
  hi = glm::max(hi, pmax);
  const glm::dvec2 extent = hi - lo;

  MultilevelBspline f;
  f.origin_ = lo;
  double finest = o.finest_spacing > 0 ? o.finest_spacing : std::min(1.0, h);
  // The box decides how fine the memory cap lets the last lattice be; the last level's spacing
  // is in (finest / 2, finest], hence the factor 2.
  finest = std::max(finest, 2.0 * std::sqrt(std::max(extent.x, 1.0) * std::max(extent.y, 1.0) /
                                            double(max_mba_control_points)));
  finest = std::min(finest, h);
  f.cells_x_ = std::max(1, int(std::ceil(extent.x / h - 1e-9)));
  f.cells_y_ = std::max(1, int(std::ceil(extent.y / h - 1e-9)));
  f.columns_ = f.cells_x_ + 3;
  f.rows_ = f.cells_y_ + 3;
  f.spacing_ = f.coarsest_spacing_ = h;
  f.phi_.assign(std::size_t(f.columns_) * f.rows_, glm::dvec2(0.0));

  const Affine affine = o.affine_first ? fit_affine(points, values) : Affine{};
  std::vector<glm::dvec2> residual(n);
  for (std::size_t c = 0; c < n; ++c) residual[c] = values[c] - affine(points[c]);
  const auto largest = [&] {
    double m = 0;
    for (const glm::dvec2& r : residual) m = std::max(m, glm::length(r));
    return m;
  };
  f.max_residual_ = largest();

  LevelSums sums;
  std::vector<Taps> taps(n);
  // Without data there is nothing to fit; with data every level is fitted until the
  // threshold is met, so an affine residual of zero still stops after level 0.
  while (n > 0) {
    if (f.levels_ > 0) {
      f.phi_ = refine(f.phi_, f.columns_, f.rows_);
      f.cells_x_ *= 2;
      f.cells_y_ *= 2;
      f.columns_ = f.cells_x_ + 3;
      f.rows_ = f.cells_y_ + 3;
      f.spacing_ /= 2;
    }
    const std::size_t size = f.phi_.size();
    if (sums.omega.size() < size) {
      sums.omega.resize(size, 0.0);
      sums.delta.resize(size, glm::dvec2(0.0));
    }
    // Eq. 2 and 4: each point asks each of its 16 control points for phi_c = w_kl r / sum w^2;
    // a control point takes the w^2-weighted mean of what its points ask.
    for (std::size_t c = 0; c < n; ++c) {
      const Taps t = taps_at(points[c], f.origin_, f.spacing_, f.cells_x_, f.cells_y_, f.columns_);
      taps[c] = t;
      for (int l = 0; l < 4; ++l)
        for (int k = 0; k < 4; ++k) {
          const double w = t.bx[k] * t.by[l], w2 = w * w;
          if (w2 == 0.0) continue;
          const std::size_t idx = t.base + std::size_t(l) * f.columns_ + k;
          if (sums.omega[idx] == 0.0) sums.touched.push_back(idx);
          sums.omega[idx] += w2;
          sums.delta[idx] += (w2 * w / t.sum2) * residual[c];
        }
    }
    for (std::size_t idx : sums.touched) sums.delta[idx] /= sums.omega[idx];
    // This level's function at the points, from its own (sparse) lattice, leaves the residual
    // the next level fits.
    for (std::size_t c = 0; c < n; ++c) {
      const Taps& t = taps[c];
      glm::dvec2 v(0.0);
      for (int l = 0; l < 4; ++l) {
        const glm::dvec2* row = &sums.delta[t.base + std::size_t(l) * f.columns_];
        v += t.by[l] * (t.bx[0] * row[0] + t.bx[1] * row[1] + t.bx[2] * row[2] + t.bx[3] * row[3]);
      }
      residual[c] -= v;
    }
    for (std::size_t idx : sums.touched) {
      f.phi_[idx] += sums.delta[idx];
      sums.delta[idx] = glm::dvec2(0.0);
      sums.omega[idx] = 0.0;
    }
    sums.touched.clear();
    ++f.levels_;
    f.max_residual_ = largest();
    if (f.max_residual_ <= o.threshold) break;
    // The last level is the first at or below the finest spacing.
    if (f.spacing_ <= finest * (1 + 1e-9)) break;
  }

  // Uniform cubic B-splines reproduce linear functions (sum_k B_k(s) (i - 1 + k) = i + s), so
  // the affine part is added as its values at the control points' positions.
  for (int j = 0; j < f.rows_; ++j)
    for (int i = 0; i < f.columns_; ++i)
      f.phi_[std::size_t(j) * f.columns_ + i] += affine(f.origin_ + f.spacing_ * glm::dvec2(i - 1, j - 1));
  return f;
}

glm::dvec2 MultilevelBspline::eval(glm::dvec2 p) const {
  if (std::isnan(p.x) || std::isnan(p.y)) return glm::dvec2(std::numeric_limits<double>::quiet_NaN());
  const Taps t = taps_at(p, origin_, spacing_, cells_x_, cells_y_, columns_);
  glm::dvec2 v(0.0);
  for (int l = 0; l < 4; ++l) {
    const glm::dvec2* row = &phi_[t.base + std::size_t(l) * columns_];
    v += t.by[l] * (t.bx[0] * row[0] + t.bx[1] * row[1] + t.bx[2] * row[2] + t.bx[3] * row[3]);
  }
  return v;
}

void MultilevelBspline::eval_grid(int width, int height, double origin_x, double origin_y, double step,
                                  std::vector<float>& out_xy) const {
  if (width <= 0 || height <= 0) {
    out_xy.clear();
    return;
  }
  out_xy.resize(std::size_t(2) * width * height);
  std::vector<int> column(width);
  std::vector<double> column_basis(std::size_t(4) * width);
  int first = cells_x_, last = 0;
  for (int x = 0; x < width; ++x) {
    double s;
    locate((origin_x + x * step - origin_.x) / spacing_, cells_x_, column[x], s);
    bspline_basis(s, &column_basis[std::size_t(4) * x]);
    first = std::min(first, column[x]);
    last = std::max(last, column[x]);
  }
  // The row's four lattice rows blended by its basis, over the control columns it reaches.
  std::vector<double> blend_x(columns_), blend_y(columns_);
  for (int y = 0; y < height; ++y) {
    int j;
    double t, by[4];
    locate((origin_y + y * step - origin_.y) / spacing_, cells_y_, j, t);
    bspline_basis(t, by);
    const glm::dvec2* r0 = &phi_[std::size_t(j) * columns_];
    const glm::dvec2 *r1 = r0 + columns_, *r2 = r1 + columns_, *r3 = r2 + columns_;
    for (int i = first; i < last + 4; ++i) {
      const glm::dvec2 v = by[0] * r0[i] + by[1] * r1[i] + by[2] * r2[i] + by[3] * r3[i];
      blend_x[i] = v.x;
      blend_y[i] = v.y;
    }
    float* out = &out_xy[std::size_t(2) * width * y];
    for (int x = 0; x < width; ++x) {
      const double* b = &column_basis[std::size_t(4) * x];
      const int i = column[x];
      out[2 * x] = float(b[0] * blend_x[i] + b[1] * blend_x[i + 1] + b[2] * blend_x[i + 2] + b[3] * blend_x[i + 3]);
      out[2 * x + 1] =
          float(b[0] * blend_y[i] + b[1] * blend_y[i + 1] + b[2] * blend_y[i + 2] + b[3] * blend_y[i + 3]);
    }
  }
}

}  // namespace rw
