#include "solve/plate_direct.h"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <stdexcept>

#include "solve/plate_molecules.h"

namespace rw {

namespace {

// Springs straight from their patches, in double, rather than from the float stencil table.
template <class Callback>
void for_each_spring(const PlateLevel& L, double beta, Callback&& cb) {
  std::vector<int> nodes;
  std::vector<double> w;
  for (const SpringPatch& p : L.springs) {
    nodes.clear();
    w.clear();
    for (int b = 0; b < p.h; ++b)
      for (int a = 0; a < p.w; ++a) {
        nodes.push_back((p.j0 + b) * L.nx + p.i0 + a);
        w.push_back(p.at(a, b));
      }
    cb(beta, nodes, w, glm::dvec2(p.value));
  }
}

}  // namespace

std::vector<glm::dvec2> solve_plate_direct(const PlateSystem& sys) {
  const PlateLevel& L = sys.levels[0];
  const int n = int(L.nodes());
  std::vector<Eigen::Triplet<double>> t;
  for_each_molecule(L, sys.options.membrane, [&](double w, const int* nodes, const double* c, int count) {
    for (int a = 0; a < count; ++a)
      for (int b = 0; b < count; ++b) t.emplace_back(nodes[a], nodes[b], w * c[a] * c[b]);
  });
  Eigen::VectorXd fx = Eigen::VectorXd::Zero(n), fy = Eigen::VectorXd::Zero(n);
  for_each_spring(L, sys.options.beta, [&](double beta, const std::vector<int>& nodes, const std::vector<double>& w,
                                           glm::dvec2 d) {
    for (size_t a = 0; a < nodes.size(); ++a) {
      for (size_t b = 0; b < nodes.size(); ++b) t.emplace_back(nodes[a], nodes[b], beta * w[a] * w[b]);
      fx[nodes[a]] += beta * w[a] * d.x;
      fy[nodes[a]] += beta * w[a] * d.y;
    }
  });
  Eigen::SparseMatrix<double> A(n, n);
  A.setFromTriplets(t.begin(), t.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(A);
  if (ldlt.info() != Eigen::Success) throw std::runtime_error("solve_plate_direct: factorisation failed");
  const Eigen::VectorXd ux = ldlt.solve(fx), uy = ldlt.solve(fy);
  std::vector<glm::dvec2> u(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) u[size_t(k)] = glm::dvec2(ux[k], uy[k]);
  return u;
}

double plate_energy(const PlateSystem& sys, const std::vector<glm::dvec2>& u) {
  const PlateLevel& L = sys.levels[0];
  double e = 0;
  for_each_molecule(L, sys.options.membrane, [&](double w, const int* nodes, const double* c, int count) {
    glm::dvec2 v(0);
    for (int k = 0; k < count; ++k) v += c[k] * u[size_t(nodes[k])];
    e += 0.5 * w * glm::dot(v, v);
  });
  for_each_spring(L, sys.options.beta, [&](double beta, const std::vector<int>& nodes, const std::vector<double>& w,
                                           glm::dvec2 d) {
    glm::dvec2 v(0);
    for (size_t k = 0; k < nodes.size(); ++k) v += w[k] * u[size_t(nodes[k])];
    e += 0.5 * beta * glm::dot(v - d, v - d);
  });
  return e;
}

}  // namespace rw
