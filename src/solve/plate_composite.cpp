#include "solve/plate_composite.h"

#include <Eigen/Sparse>
#include <Eigen/CholmodSupport>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <utility>

#include <glm/geometric.hpp>

#include "solve/tear_geometry.h"

namespace rw {

namespace {

// A node's value as a combination of unknowns, sorted by unknown.
using Row = std::vector<std::pair<int, double>>;

void compress(Row& r) {
  std::sort(r.begin(), r.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  size_t out = 0;
  for (size_t k = 0; k < r.size(); ++k) {
    if (out > 0 && r[out - 1].first == r[k].first)
      r[out - 1].second += r[k].second;
    else
      r[out++] = r[k];
  }
  r.resize(out);
}

// The 1-D taps of fine node f on a coarser line of nc nodes (plate_system.h's prolong_weight).
int taps_1d(int f, int nc, int index[4], double weight[4]) {
  if (f % 2 == 0) {
    index[0] = f / 2;
    weight[0] = 1;
    return 1;
  }
  int k = 0;
  for (int a = f / 2 - 1; a <= f / 2 + 2; ++a) {
    if (a < 0 || a >= nc) continue;
    const double w = prolong_weight(f, a, nc);
    if (w == 0) continue;
    index[k] = a;
    weight[k] = w;
    ++k;
  }
  return k;
}

// A u = f for both right-hand sides. CHOLMOD's supernodal Cholesky of A scaled to a unit
// diagonal (the levels' weights span 4^levels, the springs 100 times the finest's), on OpenBLAS:
// at 512² its factor takes 0.31 s against Eigen's SimplicialLDLT's 0.58, at 2048² 1.5 s
// against 3.9, the same fields (bench --drawing-composite 1). Where it finds a pivot that is not
// positive (7680×4320 at 0.52 px a node), the LDLᵀ factor, which takes it.
void solve_energy(const Eigen::SparseMatrix<double>& A, const Eigen::VectorXd& fx, const Eigen::VectorXd& fy,
                  Eigen::VectorXd& ux, Eigen::VectorXd& uy) {
  const Eigen::VectorXd s = A.diagonal().cwiseSqrt().cwiseInverse();
  const Eigen::SparseMatrix<double> scaled = s.asDiagonal() * A * s.asDiagonal();
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>> llt;
  llt.cholmod().print = 0;  // its warning on a pivot that is not positive: the fallback below says nothing either
  llt.compute(scaled);
  if (llt.info() == Eigen::Success) {
    ux = s.asDiagonal() * llt.solve(Eigen::VectorXd(s.asDiagonal() * fx));
    uy = s.asDiagonal() * llt.solve(Eigen::VectorXd(s.asDiagonal() * fy));
    return;
  }
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(A);
  if (ldlt.info() != Eigen::Success) throw std::runtime_error("CompositePlate: factorisation failed");
  ux = ldlt.solve(fx);
  uy = ldlt.solve(fy);
}

// Each point's distance to its nearest other (infinity for a lone one): sorted by x, each scans
// both ways while the x gap alone is under the best it has found.
std::vector<double> nearest_gaps(const std::vector<glm::dvec2>& p) {
  std::vector<size_t> order(p.size());
  for (size_t k = 0; k < p.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return p[a].x < p[b].x; });
  std::vector<double> best(p.size(), std::numeric_limits<double>::infinity());
  for (size_t a = 0; a < order.size(); ++a) {
    double& g = best[order[a]];
    const auto look = [&](size_t b) {
      const glm::dvec2 d = p[order[b]] - p[order[a]];
      if (std::abs(d.x) >= g) return false;
      g = std::min(g, std::sqrt(d.x * d.x + d.y * d.y));
      return true;
    };
    for (size_t b = a + 1; b < order.size() && look(b); ++b) {
    }
    for (size_t b = a; b-- > 0 && look(b);) {
    }
  }
  return best;
}

}  // namespace

CompositeGrid composite_grid(int width, int height, double finest, double band, double beta) {
  if (!(finest > 0)) throw std::invalid_argument("composite_grid: finest spacing must be positive");
  // The canvas' own level at 1/64 of its short side a node (8 px at 512², 67.5 px at 7680×4320):
  // what matters far from the curves is the drawing's scale, and a drawing scales with the short side.
  const int long_side = std::max(width, height), short_side = std::min(width, height);
  const double outer_step = 4 * std::max(1.0, short_side / 64.0);
  CompositeGrid g;
  g.grid = choose_plate_grid(width, height, std::max(2, int(std::ceil((long_side - 1) / outer_step)) + 1), 3.0, 300);
  g.options.boxes = {1.0, 0.375};
  g.options.refine = 2;
  while (g.grid.step / double(1 << g.options.refine) > finest * (1 + 1e-9)) ++g.options.refine;
  const double h = g.grid.step / double(1 << g.options.refine);
  g.options.band = band > 0 ? band : 6.0 * std::sqrt(std::max(1.0, std::max(width, height) / 512.0)) * h;
  g.options.beta = beta;
  return g;
}

template <class Fn>
bool CompositePlate::any_tear_near(glm::dvec2 lo, glm::dvec2 hi, Fn&& fn) const {
  if (tear_segments_.empty()) return false;
  const int bx0 = int(std::floor(lo.x / kTearBucket)), bx1 = int(std::floor(hi.x / kTearBucket));
  const int by0 = int(std::floor(lo.y / kTearBucket)), by1 = int(std::floor(hi.y / kTearBucket));
  for (int by = by0; by <= by1; ++by)
    for (int bx = bx0; bx <= bx1; ++bx) {
      auto it = tear_buckets_.find((long long)by << 32 ^ (unsigned)bx);
      if (it == tear_buckets_.end()) continue;
      for (const int s : it->second)
        if (fn(tear_segments_[size_t(s)].first, tear_segments_[size_t(s)].second)) return true;
    }
  return false;
}

bool CompositePlate::cut_edge(int l, int i, int j, int di, int dj) const {
  const Level& L = levels_[size_t(l)];
  const glm::dvec2 o(grid_.origin_x, grid_.origin_y);
  const glm::dvec2 a = o + glm::dvec2(i, j) * L.step, b = o + glm::dvec2(i + di, j + dj) * L.step;
  return any_tear_near(glm::min(a, b) - 1e-6, glm::max(a, b) + 1e-6, [&](glm::dvec2 p, glm::dvec2 q) {
    return segment_cuts_edge(glm::dvec2(i, j), glm::dvec2(i + di, j + dj), (p - o) / L.step, (q - o) / L.step);
  });
}

bool CompositePlate::cut_cell(int l, int i, int j) const {
  const Level& L = levels_[size_t(l)];
  const glm::dvec2 o(grid_.origin_x, grid_.origin_y);
  const glm::dvec2 a = o + glm::dvec2(i, j) * L.step;
  return any_tear_near(a - 1e-6, a + L.step + 1e-6, [&](glm::dvec2 p, glm::dvec2 q) {
    return segment_meets_cell((p - o) / L.step, (q - o) / L.step, i, j);
  });
}

int CompositePlate::taps(int l, int i, int j, Tap out[16]) const {
  const Level& C = levels_[size_t(l - 1)];
  int ti[4], tj[4];
  double wi[4], wj[4];
  const int ni = taps_1d(i, C.nx, ti, wi), nj = taps_1d(j, C.ny, tj, wj);
  int n = 0;
  for (int b = 0; b < nj; ++b)
    for (int a = 0; a < ni; ++a) out[n++] = {ti[a], tj[b], wi[a] * wj[b]};
  if (tear_segments_.empty()) return n;
  // Drop the taps across a tear and renormalise what is left (TransferWeights in
  // plate_system.h); a node cut off from all of them keeps them all.
  const Level& L = levels_[size_t(l)];
  const glm::dvec2 o(grid_.origin_x, grid_.origin_y);
  const glm::dvec2 node = o + glm::dvec2(i, j) * L.step;
  int kept = 0;
  double norm = 0;
  Tap keep[16];
  for (int k = 0; k < n; ++k) {
    const glm::dvec2 coarse = o + glm::dvec2(out[k].i, out[k].j) * C.step;
    const bool cut = any_tear_near(glm::min(node, coarse) - 1e-6, glm::max(node, coarse) + 1e-6, [&](glm::dvec2 p, glm::dvec2 q) {
      return segments_meet(glm::dvec2(i, j), glm::dvec2(2 * out[k].i, 2 * out[k].j), (p - o) / L.step, (q - o) / L.step);
    });
    if (cut) continue;
    keep[kept++] = out[k];
    norm += out[k].w;
  }
  if (kept == n || kept == 0 || norm == 0) return n;
  for (int k = 0; k < kept; ++k) out[k] = {keep[k].i, keep[k].j, keep[k].w / norm};
  return kept;
}

double CompositePlate::frac(int l, int i, int j) const {
  const Level& L = levels_[size_t(l)];
  if (i < 0 || j < 0 || i >= L.nx || j >= L.ny) return 0;
  if (l == 0) return 1;
  const Level& C = levels_[size_t(l - 1)];
  // A node between two coarser ones owns half of each one's area side.
  const auto parents = [](int f, int p[2], double w[2]) {
    if (f % 2 == 0) {
      p[0] = f / 2;
      w[0] = 1;
      return 1;
    }
    p[0] = f / 2;
    p[1] = f / 2 + 1;
    w[0] = w[1] = 0.5;
    return 2;
  };
  int pi[2], pj[2];
  double wi[2], wj[2];
  const int ni = parents(i, pi, wi), nj = parents(j, pj, wj);
  double s = 0;
  for (int b = 0; b < nj; ++b)
    for (int a = 0; a < ni; ++a)
      if (pi[a] < C.nx && pj[b] < C.ny && C.refined[size_t(pj[b]) * C.nx + pi[a]]) s += wi[a] * wj[b];
  return s;
}

bool CompositePlate::inside(int l, int i, int j) const { return frac(l, i, j) == 1.0; }

bool CompositePlate::active(int l, int i, int j) const {
  const Level& L = levels_[size_t(l)];
  if (i < 0 || j < 0 || i >= L.nx || j >= L.ny) return false;
  if (l == 0) return true;
  // One ring inside the level's area, so that the detail a node adds fades out before the
  // molecules that share the area with the coarser level.
  for (int dj = -1; dj <= 1; ++dj)
    for (int di = -1; di <= 1; ++di)
      if (!inside(l, i + di, j + dj)) return false;
  return true;
}

CompositePlate CompositePlate::solve(const PlateGrid& grid, const std::vector<PlateConstraint>& curves,
                                     const std::vector<PlateConstraint>& pins, const std::vector<Polyline>& tears,
                                     const CompositeOptions& options) {
  if (grid.nx < 3 || grid.ny < 3) throw std::invalid_argument("CompositePlate: grid too small");
  const int R = std::max(0, options.refine);
  CompositePlate cp;
  cp.grid_ = grid;
  cp.levels_.resize(size_t(R) + 1);
  for (int l = 0; l <= R; ++l) {
    // A node's index on its level is an int (and the levels under the finest hold a flag per
    // node): at 7680×4320 the outer plate of 264 px a node refined to 0.52 px has 6·10⁹.
    const long long nx = (grid.nx - 1LL) * (1LL << l) + 1, ny = (grid.ny - 1LL) * (1LL << l) + 1;
    if (nx * ny > std::numeric_limits<int>::max()) {
      char msg[256];
      std::snprintf(msg, sizeof msg,
                    "composite grid: a %.3g px node is too fine for this canvas (its level %d would have %lld nodes); "
                    "%.3g px is the finest it takes",
                    grid.step / double(1 << R), l, nx * ny, grid.step / double(1 << (l - 1)));
      throw std::invalid_argument(msg);
    }
    Level& L = cp.levels_[size_t(l)];
    L.nx = int(nx);
    L.ny = int(ny);
    L.step = grid.step / double(1 << l);
  }
  const glm::dvec2 origin(grid.origin_x, grid.origin_y);
  for (const Polyline& t : tears)
    for (size_t k = 0; k + 1 < t.size(); ++k) {
      const int index = int(cp.tear_segments_.size());
      cp.tear_segments_.push_back({t[k], t[k + 1]});
      const glm::dvec2 lo = glm::min(t[k], t[k + 1]), hi = glm::max(t[k], t[k + 1]);
      for (int by = int(std::floor(lo.y / kTearBucket)); by <= int(std::floor(hi.y / kTearBucket)); ++by)
        for (int bx = int(std::floor(lo.x / kTearBucket)); bx <= int(std::floor(hi.x / kTearBucket)); ++bx)
          cp.tear_buckets_[(long long)by << 32 ^ (unsigned)bx].push_back(index);
    }

  // The bands lie round the curves' constraints and round the whole of every tear: a node
  // prolonged from coarser ones across a tear takes the ones on its side only, which keeps
  // constants but not the plane, so no such node may lie near one (a tear reaching 10 px past
  // the last constraint otherwise bent an affine field by 0.05 px).
  // Each constraint refines as deep as its nearest neighbour's distance asks (density): points
  // 50 px apart need no 1 px nodes between them, a curve's points 2 px apart do.
  std::vector<glm::dvec2> centres;
  std::vector<int> deepest;  // per centre: the finest level round it
  for (const PlateConstraint& c : curves) centres.push_back(c.pos);
  const std::vector<double> gaps = nearest_gaps(centres);
  for (const double gap : gaps) {
    int l = R;  // a lone point's gap is infinite: level 0
    if (options.density > 0)
      while (l > 0 && grid.step / double(1 << (l - 1)) <= gap / options.density) --l;
    deepest.push_back(l);
  }
  const double finest = grid.step / double(1 << R);
  for (const auto& [a, b] : cp.tear_segments_) {
    const int n = std::max(1, int(std::ceil(glm::length(b - a) / (0.5 * finest))));
    for (int k = 0; k <= n; ++k) {
      centres.push_back(a + (b - a) * (double(k) / n));
      deepest.push_back(R);
    }
  }

  // The areas, coarse to fine: level l + 1 covers the nodes of level l within its band.
  for (int l = 0; l < R; ++l) {
    Level& L = cp.levels_[size_t(l)];
    L.refined.assign(size_t(L.nx) * L.ny, false);
    const auto refine = [&L](int i, int j) {
      const size_t k = size_t(j) * L.nx + i;
      if (L.refined[k]) return;
      L.refined[k] = true;
      L.refined_nodes.push_back(k);
    };
    if (size_t(l) < options.boxes.size()) {
      const double mx = options.boxes[size_t(l)] * grid.width, my = options.boxes[size_t(l)] * grid.height;
      for (int j = 2; j <= L.ny - 3; ++j)
        for (int i = 2; i <= L.nx - 3; ++i) {
          if (l > 0 && !cp.active(l, i, j)) continue;
          const glm::dvec2 q = origin + glm::dvec2(i, j) * L.step;
          if (q.x >= -mx && q.y >= -my && q.x <= grid.width - 1 + mx && q.y <= grid.height - 1 + my) refine(i, j);
        }
    }
    const double pad = options.band * double(1 << (R - l - 1));
    for (size_t c = 0; c < centres.size(); ++c) {
      if (deepest[c] <= l) continue;  // it asks for no level finer than l
      const glm::dvec2 q = (centres[c] - origin) / L.step;
      const double r = pad / L.step;
      for (int j = int(std::ceil(q.y - r)); j <= int(std::floor(q.y + r)); ++j)
        for (int i = int(std::ceil(q.x - r)); i <= int(std::floor(q.x + r)); ++i) {
          if (i < 2 || j < 2 || i > L.nx - 3 || j > L.ny - 3) continue;
          if ((i - q.x) * (i - q.x) + (j - q.y) * (j - q.y) > r * r) continue;
          if (l > 0 && !cp.active(l, i, j)) continue;  // nested: inside the coarser area
          refine(i, j);
        }
    }
  }

  // Unknowns: every node of level 0, then each finer level's active nodes.
  size_t n = size_t(grid.nx) * grid.ny;
  std::vector<std::vector<int>> candidates(size_t(R) + 1);  // per level ≥ 1: nodes with some area there
  for (int l = 1; l <= R; ++l) {
    const Level& C = cp.levels_[size_t(l - 1)];
    Level& L = cp.levels_[size_t(l)];
    std::vector<int>& cand = candidates[size_t(l)];
    for (const size_t k : C.refined_nodes) {
      const int J = int(k / size_t(C.nx)), I = int(k % size_t(C.nx));
      for (int j = 2 * J - 2; j <= 2 * J + 1; ++j)  // one more up and left, for the cells' molecules
        for (int i = 2 * I - 2; i <= 2 * I + 1; ++i)
          if (i >= 0 && j >= 0 && i < L.nx && j < L.ny) cand.push_back(j * L.nx + i);
    }
    std::sort(cand.begin(), cand.end());
    cand.erase(std::unique(cand.begin(), cand.end()), cand.end());
    for (const int node : cand)
      if (cp.active(l, node % L.nx, node / L.nx)) L.column.emplace(node, int(n++));
  }
  cp.unknowns_ = n;

  // Each node's value in unknowns, level by level (memoised: the prolongation of level l - 1
  // where the node is not active).
  std::vector<std::unordered_map<int, Row>> rows(size_t(R) + 1);
  const auto row = [&](auto&& self, int l, int i, int j) -> const Row& {
    const Level& L = cp.levels_[size_t(l)];
    const int node = j * L.nx + i;
    auto it = rows[size_t(l)].find(node);
    if (it != rows[size_t(l)].end()) return it->second;
    Row r;
    if (l == 0) {
      r.push_back({node, 1.0});
    } else if (auto c = L.column.find(node); c != L.column.end()) {
      r.push_back({c->second, 1.0});
    } else {
      Tap t[16];
      const int nt = cp.taps(l, i, j, t);
      for (int k = 0; k < nt; ++k)
        for (const auto& [u, w] : self(self, l - 1, t[k].i, t[k].j)) r.push_back({u, w * t[k].w});
      compress(r);
    }
    return rows[size_t(l)].emplace(node, std::move(r)).first->second;
  };

  std::vector<Eigen::Triplet<double>> t;
  Eigen::VectorXd fx = Eigen::VectorXd::Zero(Eigen::Index(n)), fy = Eigen::VectorXd::Zero(Eigen::Index(n));
  Row m;
  const auto add_term = [&](double w, const Row& r, const glm::dvec2* d) {
    for (const auto& [a, ca] : r) {
      for (const auto& [b, cb] : r) t.emplace_back(a, b, w * ca * cb);
      if (d) {
        fx[a] += w * ca * d->x;
        fy[a] += w * ca * d->y;
      }
    }
  };
  // Molecule of nodes (i_k, j_k) with coefficients c_k on level l, weighted w.
  const auto molecule = [&](int l, double w, const int (*nodes)[2], const double* c, int count) {
    m.clear();
    for (int k = 0; k < count; ++k)
      for (const auto& [u, cu] : row(row, l, nodes[k][0], nodes[k][1])) m.push_back({u, c[k] * cu});
    compress(m);
    add_term(w, m, nullptr);
  };
  for (int l = 0; l <= R; ++l) {
    const Level& L = cp.levels_[size_t(l)];
    const double scale = std::pow(4.0, l);
    // The share of a node's area that level l is the finest over.
    const auto own = [&](int i, int j) {
      if (i < 0 || j < 0 || i >= L.nx || j >= L.ny) return 0.0;
      const double r = l < R ? double(L.refined[size_t(j) * L.nx + i]) : 0.0;
      return std::max(0.0, cp.frac(l, i, j) - r);
    };
    const auto at_node = [&](int i, int j) {
      const double w = own(i, j);
      if (w > 0 && i >= 1 && i <= L.nx - 2 && !cp.cut_edge(l, i - 1, j, 1, 0) && !cp.cut_edge(l, i, j, 1, 0)) {
        const int nodes[3][2] = {{i - 1, j}, {i, j}, {i + 1, j}};
        const double c[3] = {1, -2, 1};
        molecule(l, scale * w, nodes, c, 3);
      }
      if (w > 0 && j >= 1 && j <= L.ny - 2 && !cp.cut_edge(l, i, j - 1, 0, 1) && !cp.cut_edge(l, i, j, 0, 1)) {
        const int nodes[3][2] = {{i, j - 1}, {i, j}, {i, j + 1}};
        const double c[3] = {1, -2, 1};
        molecule(l, scale * w, nodes, c, 3);
      }
      if (i <= L.nx - 2 && j <= L.ny - 2) {  // 2·u_xy² over the cell, its corners' mean share
        const double wc = (own(i, j) + own(i + 1, j) + own(i, j + 1) + own(i + 1, j + 1)) / 4;
        if (wc > 0 && !cp.cut_cell(l, i, j)) {
          const int nodes[4][2] = {{i, j}, {i + 1, j}, {i, j + 1}, {i + 1, j + 1}};
          const double c[4] = {1, -1, -1, 1};
          molecule(l, 2 * scale * wc, nodes, c, 4);
        }
      }
    };
    if (l == 0) {
      for (int j = 0; j < L.ny; ++j)
        for (int i = 0; i < L.nx; ++i) at_node(i, j);
    } else {
      for (const int node : candidates[size_t(l)]) at_node(node % L.nx, node / L.nx);
    }
  }

  // Springs, each on the finest level whose four nodes round it lie inside that level.
  const double beta = options.beta * std::pow(4.0, R);
  const auto spring = [&](const PlateConstraint& c) {
    int i = 0, j = 0;
    double ax = 0, ay = 0;
    const int l = cp.finest_level_at(c.pos, i, j, ax, ay);
    const double w[4] = {(1 - ax) * (1 - ay), ax * (1 - ay), (1 - ax) * ay, ax * ay};
    const int nodes[4][2] = {{i, j}, {i + 1, j}, {i, j + 1}, {i + 1, j + 1}};
    m.clear();
    for (int k = 0; k < 4; ++k)
      for (const auto& [u, cu] : row(row, l, nodes[k][0], nodes[k][1])) m.push_back({u, w[k] * cu});
    compress(m);
    add_term(beta, m, &c.value);
  };
  for (const PlateConstraint& c : curves) spring(c);
  for (const PlateConstraint& c : pins) spring(c);

  // Unknowns nothing refers to (level 0 deep inside the finer levels) are held at 0.
  cp.used_.assign(n, 0);
  for (const auto& e : t) cp.used_[size_t(e.row())] = 1;
  for (size_t k = 0; k < n; ++k)
    if (!cp.used_[k]) t.emplace_back(int(k), int(k), 1.0);
  const auto size = Eigen::Index(n);
  Eigen::SparseMatrix<double> A(size, size);
  A.setFromTriplets(t.begin(), t.end());
  t.clear();
  t.shrink_to_fit();
  Eigen::VectorXd ux, uy;
  solve_energy(A, fx, fy, ux, uy);
  cp.x_.resize(n);
  for (size_t k = 0; k < n; ++k) cp.x_[k] = glm::dvec2(ux[Eigen::Index(k)], uy[Eigen::Index(k)]);
  cp.memo_.resize(size_t(R) + 1);
  return cp;
}

int CompositePlate::finest_level_at(glm::dvec2 p, int& i, int& j, double& fx, double& fy) const {
  for (int l = int(levels_.size()) - 1; l >= 0; --l) {
    const Level& L = levels_[size_t(l)];
    const double x = (p.x - grid_.origin_x) / L.step, y = (p.y - grid_.origin_y) / L.step;
    const int ci = std::clamp(int(std::floor(x)), 0, L.nx - 2), cj = std::clamp(int(std::floor(y)), 0, L.ny - 2);
    if (l > 0 && !(inside(l, ci, cj) && inside(l, ci + 1, cj) && inside(l, ci, cj + 1) && inside(l, ci + 1, cj + 1)))
      continue;
    i = ci;
    j = cj;
    fx = std::clamp(x - ci, 0.0, 1.0);
    fy = std::clamp(y - cj, 0.0, 1.0);
    return l;
  }
  return 0;
}

glm::dvec2 CompositePlate::value(int l, int i, int j) const {
  const Level& L = levels_[size_t(l)];
  const int node = j * L.nx + i;
  auto& memo = memo_[size_t(l)];
  if (auto it = memo.find(node); it != memo.end()) return it->second;
  glm::dvec2 v(0);
  if (l == 0) {
    v = x_[size_t(node)];
  } else if (auto c = L.column.find(node); c != L.column.end() && used_[size_t(c->second)]) {
    v = x_[size_t(c->second)];
  } else {
    Tap t[16];
    const int nt = taps(l, i, j, t);
    for (int k = 0; k < nt; ++k) v += t[k].w * value(l - 1, t[k].i, t[k].j);
  }
  memo.emplace(node, v);
  return v;
}

glm::dvec2 CompositePlate::at(glm::dvec2 p) const {
  int i = 0, j = 0;
  double fx = 0, fy = 0;
  const int l = finest_level_at(p, i, j, fx, fy);
  return (1 - fx) * (1 - fy) * value(l, i, j) + fx * (1 - fy) * value(l, i + 1, j) + (1 - fx) * fy * value(l, i, j + 1) +
         fx * fy * value(l, i + 1, j + 1);
}

std::vector<glm::dvec2> CompositePlate::at(const std::vector<glm::dvec2>& points) const {
  std::vector<glm::dvec2> out;
  out.reserve(points.size());
  for (const glm::dvec2 p : points) out.push_back(at(p));
  return out;
}

size_t CompositePlate::active_nodes(int level) const {
  const Level& L = levels_[size_t(level)];
  return level == 0 ? size_t(L.nx) * L.ny : L.column.size();
}

}  // namespace rw
