#include "solve/plate_ref.h"

#include <algorithm>
#include <cmath>

#include "solve/plate_molecules.h"

namespace rw {

void plate_apply_ref(const PlateLevel& L, double membrane, const std::vector<glm::vec2>& u,
                     std::vector<glm::vec2>& Au, std::vector<float>& l1) {
  std::vector<glm::dvec2> acc(L.nodes(), glm::dvec2(0));
  std::vector<double> norm(L.nodes(), 0.0);
  for_each_molecule(L, membrane, [&](double w, const int* nodes, const double* c, int count) {
    glm::dvec2 v(0);
    double sum_abs = 0;
    for (int k = 0; k < count; ++k) {
      v += c[k] * glm::dvec2(u[nodes[k]]);
      sum_abs += std::abs(c[k]);
    }
    for (int k = 0; k < count; ++k) {
      acc[nodes[k]] += w * c[k] * v;
      norm[nodes[k]] += w * std::abs(c[k]) * sum_abs;
    }
  });
  const int r = L.spring_radius, side = 2 * r + 1;
  for (int j = 0; j < L.ny; ++j)
    for (int i = 0; i < L.nx; ++i) {
      const size_t n = size_t(j) * L.nx + i;
      const int slot = L.spring_index[n];
      if (slot < 0) continue;
      const float* row = &L.spring_table[size_t(slot) * L.row_size()];
      norm[n] += row[0];
      for (int b = -r; b <= r; ++b)
        for (int a = -r; a <= r; ++a) {
          const float c = row[1 + (b + r) * side + (a + r)];
          if (c != 0.0f) acc[n] += double(c) * glm::dvec2(u[size_t(j + b) * L.nx + (i + a)]);
        }
    }
  Au.resize(L.nodes());
  l1.resize(L.nodes());
  for (size_t n = 0; n < L.nodes(); ++n) {
    Au[n] = glm::vec2(acc[n]);
    l1[n] = float(norm[n]);
  }
}

void plate_residual_ref(const PlateLevel& L, double membrane, const std::vector<glm::vec2>& f,
                        const std::vector<glm::vec2>& u, std::vector<glm::vec2>& r) {
  std::vector<glm::vec2> Au;
  std::vector<float> l1;
  plate_apply_ref(L, membrane, u, Au, l1);
  r.resize(L.nodes());
  for (size_t n = 0; n < L.nodes(); ++n) r[n] = f[n] - Au[n];
}

void plate_smooth_ref(const PlateLevel& L, double membrane, const std::vector<glm::vec2>& f, float a, float b,
                      const std::vector<glm::vec2>& u_in, std::vector<glm::vec2>& d, std::vector<glm::vec2>& u_out) {
  std::vector<glm::vec2> Au;
  std::vector<float> l1;
  plate_apply_ref(L, membrane, u_in, Au, l1);
  u_out.resize(L.nodes());
  for (size_t n = 0; n < L.nodes(); ++n) {
    const glm::vec2 z = l1[n] > 0 ? (f[n] - Au[n]) / l1[n] : glm::vec2(0);
    d[n] = a * d[n] + b * z;
    u_out[n] = u_in[n] + d[n];
  }
}

void plate_restrict_ref(const PlateLevel& fine, const std::vector<glm::vec2>& r, const PlateLevel& coarse,
                        std::vector<glm::vec2>& f_c) {
  const int fnx = fine.nx, fny = fine.ny, cnx = coarse.nx, cny = coarse.ny;
  const TransferWeights weights(fine, cnx, cny);
  f_c.assign(size_t(cnx) * cny, glm::vec2(0));
  for (int J = 0; J < cny; ++J)
    for (int I = 0; I < cnx; ++I) {
      glm::dvec2 s(0);
      for (int fj = std::max(0, 2 * J - 3); fj <= std::min(fny - 1, 2 * J + 3); ++fj)
        for (int fi = std::max(0, 2 * I - 3); fi <= std::min(fnx - 1, 2 * I + 3); ++fi) {
          const float w = weights(fi, fj, I, J);
          if (w != 0.0f) s += double(w) * glm::dvec2(r[size_t(fj) * fnx + fi]);
        }
      f_c[size_t(J) * cnx + I] = glm::vec2(s);
    }
}

void plate_prolong_ref(const PlateLevel& coarse, const std::vector<glm::vec2>& e, const PlateLevel& fine,
                       std::vector<glm::vec2>& u_f, bool add) {
  const int fnx = fine.nx, fny = fine.ny, cnx = coarse.nx, cny = coarse.ny;
  const TransferWeights weights(fine, cnx, cny);
  u_f.resize(size_t(fnx) * fny);
  for (int fj = 0; fj < fny; ++fj)
    for (int fi = 0; fi < fnx; ++fi) {
      glm::dvec2 s(0);
      for (int J = std::max(0, fj / 2 - 1); J <= std::min(cny - 1, fj / 2 + 2); ++J)
        for (int I = std::max(0, fi / 2 - 1); I <= std::min(cnx - 1, fi / 2 + 2); ++I) {
          const float w = weights(fi, fj, I, J);
          if (w != 0.0f) s += double(w) * glm::dvec2(e[size_t(J) * cnx + I]);
        }
      glm::vec2& out = u_f[size_t(fj) * fnx + fi];
      out = add ? out + glm::vec2(s) : glm::vec2(s);
    }
}

void plate_coarse_solve_ref(const PlateSystem& sys, const std::vector<glm::vec2>& f, std::vector<glm::vec2>& u) {
  const size_t n = f.size();
  u.assign(n, glm::vec2(0));
  if (!sys.coarse_factor.empty()) {
    // L y = f forward, then Lᵀ u = y backward (Lᵀ's row a is L's column a).
    const std::vector<double>& L = sys.coarse_factor;
    std::vector<glm::dvec2> y(n);
    for (size_t a = 0; a < n; ++a) {
      glm::dvec2 s(f[a]);
      for (size_t b = 0; b < a; ++b) s -= L[a * n + b] * y[b];
      y[a] = s / L[a * n + a];
    }
    for (size_t a = n; a-- > 0;) {
      glm::dvec2 s = y[a];
      for (size_t b = a + 1; b < n; ++b) s -= L[b * n + a] * y[b];
      y[a] = s / L[a * n + a];
    }
    for (size_t a = 0; a < n; ++a) u[a] = glm::vec2(y[a]);
    return;
  }
  const std::vector<float>& inverse = sys.coarse_inverse;
  for (size_t a = 0; a < n; ++a) {
    glm::dvec2 s(0);
    for (size_t b = 0; b < n; ++b) s += double(inverse[a * n + b]) * glm::dvec2(f[b]);
    u[a] = glm::vec2(s);
  }
}

std::vector<ChebyshevStep> chebyshev_steps(int degree, double lo, double hi) {
  // Saad, Iterative Methods for Sparse Linear Systems, Alg. 12.1, written as
  // d_k = a_k d_{k-1} + b_k D⁻¹ r_k, u_{k+1} = u_k + d_k.
  std::vector<ChebyshevStep> steps;
  const double theta = (hi + lo) / 2, delta = (hi - lo) / 2, sigma = theta / delta;
  double rho = 1 / sigma;
  steps.push_back({0.0f, float(1 / theta)});
  for (int k = 1; k < degree; ++k) {
    const double next = 1 / (2 * sigma - rho);
    steps.push_back({float(next * rho), float(2 * next / delta)});
    rho = next;
  }
  return steps;
}

PlateState::PlateState(const PlateSystem& sys) {
  for (const PlateLevel& L : sys.levels) {
    u[0].emplace_back(L.nodes(), glm::vec2(0));
    u[1].emplace_back(L.nodes(), glm::vec2(0));
    d.emplace_back(L.nodes(), glm::vec2(0));
    r.emplace_back(L.nodes(), glm::vec2(0));
    f.push_back(L.f);
  }
}

void run_op_ref(const PlateSystem& sys, PlateState& st, const PlateOp& op) {
  const int l = op.level;
  const PlateLevel& L = sys.levels[l];
  const double membrane = sys.options.membrane;
  switch (op.kind) {
    case PLATE_OP_SMOOTH:
      plate_smooth_ref(L, membrane, st.f[l], op.a, op.b, st.u[op.u_in][l], st.d[l], st.u[op.u_out][l]);
      break;
    case PLATE_OP_RESIDUAL:
      plate_residual_ref(L, membrane, st.f[l], st.u[op.u_in][l], st.r[l]);
      break;
    case PLATE_OP_APPLY: {
      std::vector<float> l1;
      plate_apply_ref(L, membrane, st.u[op.u_in][l], st.r[l], l1);
      break;
    }
    case PLATE_OP_RESTRICT: {
      plate_restrict_ref(L, op.arg == 1 ? st.f[l] : st.r[l], sys.levels[l + 1], st.f[l + 1]);
      break;
    }
    case PLATE_OP_ZERO:
      std::fill(st.u[op.u_out][l].begin(), st.u[op.u_out][l].end(), glm::vec2(0));
      std::fill(st.d[l].begin(), st.d[l].end(), glm::vec2(0));
      break;
    case PLATE_OP_PROLONG: {
      plate_prolong_ref(sys.levels[l + 1], st.u[op.u_in][l + 1], L, st.u[op.u_out][l], op.arg == 1);
      break;
    }
    case PLATE_OP_DIRECT:
      plate_coarse_solve_ref(sys, st.f[l], st.u[op.u_out][l]);
      break;
  }
}

namespace {

// The largest change of a node on the canvas (plate_maxdiff.comp).
double max_change(const PlateGrid& g, const std::vector<glm::vec2>& a, const std::vector<glm::vec2>& b) {
  double m = 0;
  for (int j = g.j0(); j <= g.j1(); ++j)
    for (int i = g.i0(); i <= g.i1(); ++i) {
      const size_t k = size_t(j) * g.nx + i;
      m = std::max<double>({m, std::abs(a[k].x - b[k].x), std::abs(a[k].y - b[k].y)});
    }
  return m;
}

double dot(const std::vector<glm::vec2>& a, const std::vector<glm::vec2>& b) {
  double s = 0;
  for (size_t k = 0; k < a.size(); ++k) s += double(a[k].x) * b[k].x + double(a[k].y) * b[k].y;
  return s;
}

// Conjugate gradients on the finest level, preconditioned by one cycle from zero (symmetric:
// the same Chebyshev polynomial before and after, Pᵀ for restriction, an exact coarsest
// solve). Starts from st.u[0][0] and leaves the solution there. The GPU solver makes the same
// steps (gpu/kernels/plate.cpp).
void solve_krylov_ref(const PlateSystem& sys, PlateState& st, const std::vector<PlateOp>& cycle,
                      const MultigridOptions& opt, SolveStats& stats) {
  const size_t n = sys.levels[0].nodes();
  std::vector<glm::vec2> x = st.u[0][0], p(n, glm::vec2(0));
  run_op_ref(sys, st, PlateOp{PLATE_OP_RESIDUAL, 0, 0, 0, 0, 0, 0, 0});
  std::vector<glm::vec2> r = st.r[0];
  stats.work_units += kKrylovStartWork;
  const double step_work = krylov_step_work(sys, cycle);
  double rho_prev = 0;
  while (!done_cycling(stats, opt)) {
    st.f[0] = r;
    run_op_ref(sys, st, PlateOp{PLATE_OP_ZERO, 0, 0, 0, 0, 0, 0, 0});
    for (const PlateOp& op : cycle) run_op_ref(sys, st, op);
    const std::vector<glm::vec2>& z = st.u[0][0];
    const double rho = dot(r, z);
    const float beta = stats.cycles == 0 || rho_prev == 0 ? 0.0f : float(rho / rho_prev);
    for (size_t k = 0; k < n; ++k) p[k] = z[k] + beta * p[k];
    st.u[1][0] = p;
    run_op_ref(sys, st, PlateOp{PLATE_OP_APPLY, 0, 1, 0, 0, 0, 0, 0});
    const std::vector<glm::vec2>& q = st.r[0];
    const double pq = dot(p, q);
    const float alpha = pq > 0 ? float(rho / pq) : 0.0f;
    const std::vector<glm::vec2> before = x;
    for (size_t k = 0; k < n; ++k) {
      x[k] += alpha * p[k];
      r[k] -= alpha * q[k];
    }
    stats.corrections.push_back(max_change(sys.grid, x, before));
    stats.work_units += step_work;
    rho_prev = rho;
    ++stats.cycles;
  }
  stats.converged = met_tolerance(stats, opt);
  st.u[0][0] = x;
}

}  // namespace

SolveStats solve_plate_ref(const PlateSystem& sys, std::vector<glm::vec2>& u, const MultigridOptions& opt) {
  SolveStats stats;
  PlateState st(sys);
  u.resize(sys.levels[0].nodes(), glm::vec2(0));
  const auto run = [&](const std::vector<PlateOp>& ops) {
    const std::vector<glm::vec2> before = st.u[0][0];
    for (const PlateOp& op : ops) run_op_ref(sys, st, op);
    stats.corrections.push_back(max_change(sys.grid, st.u[0][0], before));
    stats.work_units += schedule_work(sys, ops);
  };
  if (!opt.fmg) st.u[0][0] = u;
  run(opt.fmg ? plan_fmg(sys, opt.schedule, !opt.krylov) : plan_warm(sys, opt.schedule));
  const std::vector<PlateOp> cycle = plan_cycle(sys, opt.schedule);
  if (opt.krylov) {
    solve_krylov_ref(sys, st, cycle, opt, stats);
    u = st.u[0][0];
    return stats;
  }
  while (!done_cycling(stats, opt)) {
    run(cycle);
    ++stats.cycles;
  }
  stats.converged = met_tolerance(stats, opt);
  u = st.u[0][0];
  return stats;
}

}  // namespace rw
