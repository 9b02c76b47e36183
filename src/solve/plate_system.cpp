#include "solve/plate_system.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <unordered_map>

#include "solve/plate_molecules.h"
#include "solve/tear_geometry.h"

namespace rw {

int PlateGrid::i0() const { return std::clamp(int(std::ceil(-origin_x / step - 1e-9)), 0, nx - 1); }
int PlateGrid::i1() const { return std::clamp(int(std::floor((width - 1 - origin_x) / step + 1e-9)), i0(), nx - 1); }
int PlateGrid::j0() const { return std::clamp(int(std::ceil(-origin_y / step - 1e-9)), 0, ny - 1); }
int PlateGrid::j1() const { return std::clamp(int(std::floor((height - 1 - origin_y) / step + 1e-9)), j0(), ny - 1); }

float prolong_weight(int f, int I, int nc) {
  if (f % 2 == 0) return f / 2 == I ? 1.0f : 0.0f;
  const int a = f / 2;  // f lies between coarse a and a + 1
  if (nc == 2) return (I == a || I == a + 1) ? 0.5f : 0.0f;
  if (a == 0) {  // quadratic through 0, 1, 2 at 1/2
    if (I == 0) return 0.375f;
    if (I == 1) return 0.75f;
    if (I == 2) return -0.125f;
    return 0.0f;
  }
  if (a + 1 == nc - 1) {  // quadratic through nc-3, nc-2, nc-1 at nc-1.5
    if (I == a - 1) return -0.125f;
    if (I == a) return 0.75f;
    if (I == a + 1) return 0.375f;
    return 0.0f;
  }
  if (I == a - 1 || I == a + 2) return -0.0625f;
  if (I == a || I == a + 1) return 0.5625f;
  return 0.0f;
}

namespace {

std::vector<std::array<float, 4>> prolong_table(int nc) {
  std::vector<std::array<float, 4>> t(size_t(2 * (nc - 1) + 1));
  for (int f = 0; f < int(t.size()); ++f)
    for (int a = 0; a < 4; ++a) t[size_t(f)][size_t(a)] = prolong_weight(f, f / 2 - 1 + a, nc);
  return t;
}

}  // namespace

TransferWeights::TransferWeights(const PlateLevel& fine, int cnx, int cny)
    : fine_(&fine), wx_(prolong_table(cnx)), wy_(prolong_table(cny)) {}

float TransferWeights::cut(uint32_t t, int fi, int fj, int tx, int ty) const {
  if (!((t >> (4 * ty + tx)) & 1u)) return 0.0f;
  const std::array<float, 4>&wx = wx_[size_t(fi)], &wy = wy_[size_t(fj)];
  float norm = 0;
  for (int b = 0; b < 4; ++b)
    for (int a = 0; a < 4; ++a)
      if ((t >> (4 * b + a)) & 1u) norm += wx[size_t(a)] * wy[size_t(b)];
  return wx[size_t(tx)] * wy[size_t(ty)] / norm;
}

PlateGrid choose_plate_grid(int width, int height, int max_nodes, double margin_fraction, int coarsest_nodes) {
  if (width < 1 || height < 1) throw std::invalid_argument("choose_plate_grid: empty canvas");
  max_nodes = std::max(max_nodes, 2);
  coarsest_nodes = std::max(coarsest_nodes, 16);
  const int long_side = std::max(width, height);
  PlateGrid g;
  g.step = std::max(1.0, double(long_side - 1) / double(max_nodes - 1));
  const auto nodes_for = [&](int side) {
    return int(std::ceil((side - 1 + 2.0 * margin_fraction * side) / g.step - 1e-9)) + 1;
  };
  const int need_x = std::max(nodes_for(width), 5), need_y = std::max(nodes_for(height), 5);
  // Coarsen while the coarsest level would have too many nodes, and while both sides keep at
  // least 3 nodes (the cubic transfers' one-sided ends need three).
  const auto side = [](int need, int L) { return ((need - 1 + (1 << L) - 1) >> L) + 1; };
  int L = 0;
  while (side(need_x, L) * side(need_y, L) > coarsest_nodes && side(need_x, L + 1) >= 3 && side(need_y, L + 1) >= 3)
    ++L;
  const auto round_up = [&](int need) { return (((need - 1) + (1 << L) - 1) >> L << L) + 1; };
  g.nx = round_up(need_x);
  g.ny = round_up(need_y);
  g.levels = L + 1;
  g.width = width;
  g.height = height;
  // Centre the canvas in the grid: the solve domain depends on the canvas and the grid cap
  // only, never on which part of the image is rendered, so a crop gets the same field.
  g.origin_x = (width - 1) / 2.0 - (g.nx - 1) * g.step / 2.0;
  g.origin_y = (height - 1) / 2.0 - (g.ny - 1) * g.step / 2.0;
  return g;
}

namespace {

// fn(p, q, i, j) for every tear segment p→q (grid units) and every node of an nx × ny grid
// within `pad` nodes of its bounding box: tears are tested against what is near them only.
template <class Fn>
void for_nodes_near_tears(const std::vector<Polyline>& tears_grid, int nx, int ny, int pad, Fn&& fn) {
  for (const Polyline& t : tears_grid)
    for (size_t s = 0; s + 1 < t.size(); ++s) {
      const glm::dvec2 p = t[s], q = t[s + 1];
      const int i0 = std::max(0, int(std::floor(std::min(p.x, q.x))) - pad);
      const int i1 = std::min(nx - 1, int(std::ceil(std::max(p.x, q.x))) + pad);
      const int j0 = std::max(0, int(std::floor(std::min(p.y, q.y))) - pad);
      const int j1 = std::min(ny - 1, int(std::ceil(std::max(p.y, q.y))) + pad);
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i) fn(p, q, i, j);
    }
}

std::vector<uint32_t> build_mask(int nx, int ny, const std::vector<Polyline>& tears_grid) {
  const auto idx = [nx](int i, int j) { return size_t(j) * nx + i; };
  // Which edges and cells the tears cut, found near each tear segment only.
  std::vector<uint8_t> cut_x(size_t(nx) * ny, 0), cut_y(size_t(nx) * ny, 0), cut_cell(size_t(nx) * ny, 0);
  for_nodes_near_tears(tears_grid, nx, ny, 1, [&](glm::dvec2 p, glm::dvec2 q, int i, int j) {
    const glm::dvec2 a(i, j);
    if (i + 1 < nx && segment_cuts_edge(a, a + glm::dvec2(1, 0), p, q)) cut_x[idx(i, j)] = 1;
    if (j + 1 < ny && segment_cuts_edge(a, a + glm::dvec2(0, 1), p, q)) cut_y[idx(i, j)] = 1;
    if (i + 1 < nx && j + 1 < ny && segment_meets_cell(p, q, i, j)) cut_cell[idx(i, j)] = 1;
  });
  std::vector<uint32_t> mask(size_t(nx) * ny, 0);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      uint32_t m = 0;
      if (i > 0 && i + 1 < nx && !cut_x[idx(i - 1, j)] && !cut_x[idx(i, j)]) m |= PLATE_XX;
      if (j > 0 && j + 1 < ny && !cut_y[idx(i, j - 1)] && !cut_y[idx(i, j)]) m |= PLATE_YY;
      if (i + 1 < nx && j + 1 < ny && !cut_cell[idx(i, j)]) m |= PLATE_XY;
      if (i + 1 < nx && !cut_x[idx(i, j)]) m |= PLATE_EX;
      if (j + 1 < ny && !cut_y[idx(i, j)]) m |= PLATE_EY;
      mask[idx(i, j)] = m;
    }
  return mask;
}

// The taps each node of a level (nx × ny, tears in its grid units) may use toward a coarser
// level of cnx × cny: those whose segment from the node to the coarse node crosses no tear.
std::vector<uint32_t> build_taps(int nx, int ny, int cnx, int cny, const std::vector<Polyline>& tears_grid) {
  std::vector<uint32_t> taps(size_t(nx) * ny, kAllTaps);
  // A tap reaches at most three nodes away (to 2·(i/2 + 2)), so nodes within 4 of a segment
  // are all the ones whose taps it can cross.
  for_nodes_near_tears(tears_grid, nx, ny, 4, [&](glm::dvec2 p, glm::dvec2 q, int i, int j) {
    for (int b = 0; b < 4; ++b)
      for (int a = 0; a < 4; ++a) {
        const int I = i / 2 - 1 + a, J = j / 2 - 1 + b;
        if (I < 0 || J < 0 || I >= cnx || J >= cny) continue;
        if (segments_meet(glm::dvec2(i, j), glm::dvec2(2 * I, 2 * J), p, q)) taps[size_t(j) * nx + i] &= ~(1u << (4 * b + a));
      }
  });
  // A node cut off from every coarse node it could use keeps them all rather than none.
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      uint32_t& t = taps[size_t(j) * nx + i];
      if (t == kAllTaps) continue;
      float kept = 0;
      for (int b = 0; b < 4; ++b)
        for (int a = 0; a < 4; ++a)
          if ((t >> (4 * b + a)) & 1u)
            kept += std::abs(prolong_weight(i, i / 2 - 1 + a, cnx) * prolong_weight(j, j / 2 - 1 + b, cny));
      if (kept == 0) t = kAllTaps;
    }
  return taps;
}

// Pᵀ of a spring's patch: its weights carried to the next coarser level by the same transfer
// the cycle uses, so that the coarse springs are the Galerkin springs.
// `weights`: from the patch's level to C.
SpringPatch restrict_patch(const SpringPatch& p, const PlateLevel& C, const TransferWeights& weights) {
  const int I0 = std::max(0, (p.i0 - 3) / 2 - 1), I1 = std::min(C.nx - 1, (p.i0 + p.w + 2) / 2 + 1);
  const int J0 = std::max(0, (p.j0 - 3) / 2 - 1), J1 = std::min(C.ny - 1, (p.j0 + p.h + 2) / 2 + 1);
  const int w = I1 - I0 + 1, h = J1 - J0 + 1;
  std::vector<double> c(size_t(w) * h, 0.0);
  for (int b = 0; b < p.h; ++b)
    for (int a = 0; a < p.w; ++a) {
      const double v = p.at(a, b);
      if (v == 0) continue;
      const int fi = p.i0 + a, fj = p.j0 + b;
      for (int J = std::max(J0, fj / 2 - 1); J <= std::min(J1, fj / 2 + 2); ++J)
        for (int I = std::max(I0, fi / 2 - 1); I <= std::min(I1, fi / 2 + 2); ++I)
          c[size_t(J - J0) * w + (I - I0)] += double(weights(fi, fj, I, J)) * v;
    }
  // Trim rows and columns that came out zero.
  int a0 = 0, a1 = w - 1, b0 = 0, b1 = h - 1;
  const auto col_zero = [&](int a) {
    for (int b = 0; b < h; ++b)
      if (c[size_t(b) * w + a] != 0) return false;
    return true;
  };
  const auto row_zero = [&](int b) {
    for (int a = 0; a < w; ++a)
      if (c[size_t(b) * w + a] != 0) return false;
    return true;
  };
  while (a0 < a1 && col_zero(a0)) ++a0;
  while (a1 > a0 && col_zero(a1)) --a1;
  while (b0 < b1 && row_zero(b0)) ++b0;
  while (b1 > b0 && row_zero(b1)) --b1;
  SpringPatch q;
  q.i0 = I0 + a0;
  q.j0 = J0 + b0;
  q.w = a1 - a0 + 1;
  q.h = b1 - b0 + 1;
  q.value = p.value;
  for (int b = b0; b <= b1; ++b)
    for (int a = a0; a <= a1; ++a) q.weights.push_back(float(c[size_t(b) * w + a]));
  return q;
}

void build_springs(PlateLevel& L, double beta) {
  int r = 0;
  for (const SpringPatch& p : L.springs) r = std::max({r, p.w - 1, p.h - 1});
  L.spring_radius = r;
  const int side = 2 * r + 1, row = L.row_size();
  L.spring_index.assign(L.nodes(), -1);
  L.spring_table.clear();
  L.f.assign(L.nodes(), glm::vec2(0));
  std::vector<double> acc;  // accumulate in double, store float
  std::vector<glm::dvec2> f(L.nodes(), glm::dvec2(0));
  for (const SpringPatch& p : L.springs) {
    const int w = p.w, h = p.h;
    for (int b = 0; b < h; ++b)
      for (int a = 0; a < w; ++a) {
        const double wn = p.at(a, b);
        if (wn == 0) continue;
        const size_t n = size_t(p.j0 + b) * L.nx + (p.i0 + a);
        int& slot = L.spring_index[n];
        if (slot < 0) {
          slot = int(acc.size() / row);
          acc.resize(acc.size() + row, 0.0);
        }
        double* s = &acc[size_t(slot) * row + 1];
        for (int bb = 0; bb < h; ++bb)
          for (int aa = 0; aa < w; ++aa) {
            const double wm = p.at(aa, bb);
            s[(bb - b + r) * side + (aa - a + r)] += beta * wn * wm;
          }
        f[n] += beta * wn * glm::dvec2(p.value);
      }
  }
  const size_t rows = acc.size() / row;
  L.spring_table.resize(acc.size());
  for (size_t k = 0; k < rows; ++k) {
    double l1 = 0;
    for (int c = 1; c < row; ++c) {
      L.spring_table[k * row + c] = float(acc[k * row + c]);
      l1 += std::abs(acc[k * row + c]);
    }
    L.spring_table[k * row] = float(l1);
  }
  for (size_t n = 0; n < L.nodes(); ++n) L.f[n] = glm::vec2(f[n]);
}

void solve_coarsest(const PlateLevel& L, double membrane, CoarseSolve coarse, PlateSystem& sys) {
  const int n = int(L.nodes());
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  // The coarsest solve alone adds a faint membrane (1e-2 of the plate): where the constraints
  // leave affine modes free (fewer than three non-collinear points) it picks the flattest
  // field, a translation for one point and a field varying along the line for two; the finer
  // levels' plate energy cannot see those modes and keeps what this level chose. With three
  // good points it only nudges the coarse correction, which the cycles absorb.
  membrane = std::max(membrane, 1e-2 * L.plate_w);
  for_each_molecule(L, membrane, [&](double w, const int* nodes, const double* c, int count) {
    for (int a = 0; a < count; ++a)
      for (int b = 0; b < count; ++b) A(nodes[a], nodes[b]) += w * c[a] * c[b];
  });
  const int r = L.spring_radius, side = 2 * r + 1;
  for (int j = 0; j < L.ny; ++j)
    for (int i = 0; i < L.nx; ++i) {
      const int slot = L.spring_index[size_t(j) * L.nx + i];
      if (slot < 0) continue;
      const float* s = &L.spring_table[size_t(slot) * L.row_size() + 1];
      for (int b = -r; b <= r; ++b)
        for (int a = -r; a <= r; ++a) {
          const float c = s[(b + r) * side + (a + r)];
          if (c != 0.0f) A(j * L.nx + i, (j + b) * L.nx + (i + a)) += c;
        }
    }
  // With a constraint the membrane makes A positive definite and a Cholesky factorisation
  // inverts it (5× faster than the pseudo-inverse at 225 nodes); with none the constant mode
  // is still free, and the pseudo-inverse makes it zero instead of dividing by zero.
  Eigen::MatrixXd inv;
  const Eigen::LLT<Eigen::MatrixXd> llt(A);
  const bool definite = !L.springs.empty() && llt.info() == Eigen::Success;
  if (definite && coarse == CoarseSolve::factor) {
    const Eigen::MatrixXd f = llt.matrixL();
    sys.coarse_factor.resize(size_t(n) * n);
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) sys.coarse_factor[size_t(a) * n + b] = f(a, b);
    return;
  }
  if (definite) {
    inv = llt.solve(Eigen::MatrixXd::Identity(n, n));
  } else {
    Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(A);
    cod.setThreshold(1e-10);
    inv = cod.pseudoInverse();
  }
  sys.coarse_inverse.resize(size_t(n) * n);
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) sys.coarse_inverse[size_t(a) * n + b] = float(inv(a, b));
}

}  // namespace

PlateSystem build_plate_system(const PlateGrid& grid, const std::vector<PlateConstraint>& constraints,
                               const std::vector<Polyline>& tears, const PlateOptions& options,
                               CoarseSolve coarse) {
  PlateSystem sys;
  sys.grid = grid;
  sys.options = options;
  sys.levels.resize(grid.levels);
  for (int l = 0; l < grid.levels; ++l) {
    PlateLevel& L = sys.levels[l];
    L.nx = ((grid.nx - 1) >> l) + 1;
    L.ny = ((grid.ny - 1) >> l) + 1;
    L.plate_w = float(std::ldexp(1.0, -2 * l));
    const double h = grid.step * double(1 << l);
    std::vector<Polyline> tg;
    for (const Polyline& t : tears) {
      Polyline q;
      for (const glm::dvec2& p : t) q.push_back((p - glm::dvec2(grid.origin_x, grid.origin_y)) / h);
      tg.push_back(std::move(q));
    }
    // Tears cut every level, and the transfers drop the taps across them (build_taps): with
    // cuts on every level but transfers that interpolate across them the cycles diverged
    // (measured: a 68 px seam, the jump across it -92 px after 16 cycles), and with the coarse
    // levels whole they could not open the seam at all (21 conjugate-gradient steps).
    L.mask = build_mask(L.nx, L.ny, tg);
    const int cnx = ((grid.nx - 1) >> (l + 1)) + 1, cny = ((grid.ny - 1) >> (l + 1)) + 1;
    L.taps = l + 1 < grid.levels ? build_taps(L.nx, L.ny, cnx, cny, tg) : std::vector<uint32_t>(L.nodes(), kAllTaps);
  }

  PlateLevel& fine = sys.levels[0];
  for (const PlateConstraint& c : constraints) {
    const double gx = (c.pos.x - grid.origin_x) / grid.step, gy = (c.pos.y - grid.origin_y) / grid.step;
    // Constraints beyond the grid (drawings may run off the canvas, further than the margin)
    // are held at the nearest border cell.
    const int i0 = std::clamp(int(std::floor(gx)), 0, fine.nx - 2);
    const int j0 = std::clamp(int(std::floor(gy)), 0, fine.ny - 2);
    const float fx = float(std::clamp(gx - i0, 0.0, 1.0)), fy = float(std::clamp(gy - j0, 0.0, 1.0));
    SpringPatch p;
    p.i0 = i0;
    p.j0 = j0;
    p.w = p.h = 2;
    p.weights = {(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy};
    p.value = glm::vec2(c.value);
    fine.springs.push_back(std::move(p));
  }
  for (int l = 1; l < grid.levels; ++l) {
    const PlateLevel& F = sys.levels[l - 1];
    PlateLevel& C = sys.levels[l];
    const TransferWeights weights(F, C.nx, C.ny);
    C.springs.reserve(F.springs.size());
    for (const SpringPatch& p : F.springs) C.springs.push_back(restrict_patch(p, C, weights));
  }
  for (int l = 0; l + 1 < grid.levels; ++l) {
    const PlateLevel& F = sys.levels[l];
    PlateLevel& C = sys.levels[l + 1];
    for (int j = 0; j < F.ny; ++j)
      for (int i = 0; i < F.nx; ++i)
        if (F.taps[size_t(j) * F.nx + i] != kAllTaps)
          for (int J = std::max(0, j / 2 - 1); J <= std::min(C.ny - 1, j / 2 + 2); ++J)
            for (int I = std::max(0, i / 2 - 1); I <= std::min(C.nx - 1, i / 2 + 2); ++I)
              C.mask[size_t(J) * C.nx + I] |= PLATE_CUT_TAPS;
  }
  for (PlateLevel& L : sys.levels) build_springs(L, options.beta);
  solve_coarsest(sys.levels.back(), options.membrane, coarse, sys);
  return sys;
}

}  // namespace rw
