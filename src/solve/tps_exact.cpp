#include "solve/tps_exact.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <system_error>
#include <thread>

#include <Eigen/Dense>

#include "io/parallel_for.h"

namespace rw {
namespace {

// Why fitting in normalised coordinates q = (x - c) / s gives the pixel-space spline itself:
// the TPS is the minimiser of the bending energy J[f] = integral of f_xx^2 + 2 f_xy^2 + f_yy^2
// subject to f(x_i) = d_i (Duchon 1976). Under x = c + s q the second derivatives pick up
// 1/s^2 each and the area element s^2, so J_x = J_q / s^2: a constant factor, which does not
// move the minimiser, and the constraints are the same points. Directly in the kernel:
// U(s r) = s^2 U(r) + s^2 log(s) r^2, and sum_i w_i |q - q_i|^2 = sum_i w_i |q_i|^2 is a
// constant under the side conditions sum w_i = 0, sum w_i q_i = 0, so the extra term is
// absorbed by a0 and both expansions span the same interpolant. Normalising keeps K and P
// of comparable size, which keeps the system well conditioned for coordinates in the
// thousands of pixels.

// RMS distance from the best-fit line, relative to the RMS radius, below which the affine
// part is not determined to a useful precision.
constexpr double kCollinearTolerance = 1e-8;
// Distance, relative to the RMS radius, below which two points count as the same one.
constexpr double kDuplicateTolerance = 1e-9;

// U(r) = r^2 log r, taken on r^2 as r^2 log(r^2) / 2 to spare the square root.
double kernel(double r2) { return r2 > 0.0 ? 0.5 * r2 * std::log(r2) : 0.0; }

// log(x) for x >= 0 in a form that g++ vectorises at -O2 (std::log is an opaque libm call).
// Range reduction after musl's log: x = 2^k m with m in [sqrt(1/2), sqrt(2)), done with
// integer adds, masks and a logical shift only, since SSE2 has no 64-bit arithmetic shift
// nor int64 -> double conversion (k goes through the 2^52 exponent trick instead). Then
// log(m) = 2 atanh(s) with s = f / (2 + f), f = m - 1 (fdlibm's e_log.c), so |s| <= 0.1716
// and z = s^2 <= 0.0295; 2 atanh(s) / s is a degree-5 Chebyshev fit in z (generated in long
// double), good to 1e-14 absolute, evaluated Estrin-style to shorten the dependency chain.
// Single precision is not an option here: for 300 random points with +-50 px values the
// weights reach 1e5, so the terms cancel by a factor 1e4 and float sums are off by ~1 px
// (still ~2e-3 px for a smooth field), while this double path stays within 1e-5 px.
// x = 0 comes out as a finite -709, so r^2 log(r^2) is exactly 0 at a centre without a branch.
inline double fast_log(double x) {
  const std::uint64_t ix = std::bit_cast<std::uint64_t>(x) + (0x3ff0000000000000ull - 0x3fe6a09e667f3bcdull);
  const double k = std::bit_cast<double>((ix >> 52) | 0x4330000000000000ull) - (4503599627370496.0 + 1023.0);
  const double f = std::bit_cast<double>((ix & 0x000fffffffffffffull) + 0x3fe6a09e667f3bcdull) - 1.0;
  const double s = f / (2.0 + f), z = s * s, z2 = z * z;
  const double g = (1.99999999999994715e+00 + 6.66666666795794116e-01 * z) +
                   (3.99999948917870274e-01 + 2.85721661504409863e-01 * z) * z2 +
                   (2.21742497241419895e-01 + 1.96080982792247172e-01 * z) * (z2 * z2);
  return k * 0.69314718055994530942 + s * g;
}

// Pixels per block: a compile-time trip count lets -O2's very-cheap vectoriser take the
// inner loop without an epilogue, and 2 x 64 accumulators stay in L1.
constexpr int kBlock = 64;

}  // namespace

ThinPlateSpline ThinPlateSpline::fit(std::span<const glm::dvec2> points, std::span<const glm::dvec2> values) {
  const std::size_t n = points.size();
  if (values.size() != n) throw std::invalid_argument("ThinPlateSpline::fit: points and values differ in length");
  if (n < 3) throw std::invalid_argument("ThinPlateSpline::fit: needs at least 3 points");
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(points[i].x) || !std::isfinite(points[i].y) || !std::isfinite(values[i].x) ||
        !std::isfinite(values[i].y))
      throw std::invalid_argument("ThinPlateSpline::fit: non-finite point or value");
  }

  ThinPlateSpline tps;
  glm::dvec2 sum(0.0);
  for (const glm::dvec2& p : points) sum += p;
  tps.centroid_ = sum / double(n);
  double sxx = 0.0, sxy = 0.0, syy = 0.0;
  for (const glm::dvec2& p : points) {
    const glm::dvec2 d = p - tps.centroid_;
    sxx += d.x * d.x;
    sxy += d.x * d.y;
    syy += d.y * d.y;
  }
  const double mean_r2 = (sxx + syy) / double(n);
  if (!(mean_r2 > 0.0)) throw std::invalid_argument("ThinPlateSpline::fit: all points coincide");
  tps.scale_ = std::sqrt(mean_r2);

  // The smaller eigenvalue of the 2x2 covariance is the mean squared distance from the
  // best-fit line; it is compared with the mean squared radius, i.e. the trace.
  const double cxx = sxx / double(n), cxy = sxy / double(n), cyy = syy / double(n);
  const double lambda_min = 0.5 * (cxx + cyy) - std::hypot(0.5 * (cxx - cyy), cxy);
  if (lambda_min <= kCollinearTolerance * kCollinearTolerance * mean_r2)
    throw std::invalid_argument("ThinPlateSpline::fit: points are collinear");

  tps.centres_.resize(n);
  for (std::size_t i = 0; i < n; ++i) tps.centres_[i] = (points[i] - tps.centroid_) / tps.scale_;

  const Eigen::Index m = Eigen::Index(n);
  Eigen::MatrixXd k(m, m);
  Eigen::MatrixXd p(m, 3);
  Eigen::MatrixXd d(m, 2);
  for (Eigen::Index i = 0; i < m; ++i) {
    const glm::dvec2 qi = tps.centres_[std::size_t(i)];
    k(i, i) = 0.0;
    for (Eigen::Index j = 0; j < i; ++j) {
      const glm::dvec2 e = qi - tps.centres_[std::size_t(j)];
      const double r2 = e.x * e.x + e.y * e.y;
      if (r2 <= kDuplicateTolerance * kDuplicateTolerance)
        throw std::invalid_argument("ThinPlateSpline::fit: duplicate points");
      k(i, j) = k(j, i) = kernel(r2);
    }
    p(i, 0) = 1.0;
    p(i, 1) = qi.x;
    p(i, 2) = qi.y;
    d(i, 0) = values[std::size_t(i)].x;
    d(i, 1) = values[std::size_t(i)].y;
  }

  // [K P; P^T 0] is symmetric indefinite, so rather than LU on it, solve by the null-space
  // method (Wendland 2005, sec. 8.5; Beatson, Light & Billings 2000): with P = Q [R; 0] and
  // w = Q2 z, the side conditions P^T w = 0 hold by construction and z solves
  // (Q2^T K Q2) z = Q2^T d, which is positive definite because U is conditionally positive
  // definite of order 2 and the points are distinct. Then R a = Q1^T (d - K w).
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(p);
  const auto q = qr.householderQ();
  const Eigen::MatrixXd qtkq = (q.transpose() * k) * q;
  const Eigen::MatrixXd qtd = q.transpose() * d;
  const Eigen::Index dof = m - 3;
  Eigen::MatrixXd z = Eigen::MatrixXd::Zero(dof, 2);
  if (dof > 0) {
    const Eigen::LLT<Eigen::MatrixXd> llt(qtkq.bottomRightCorner(dof, dof));
    if (llt.info() == Eigen::Success) {
      z = llt.solve(qtd.bottomRows(dof));
    } else {
      // Only reachable when rounding spoils definiteness, for points barely farther apart
      // than the duplicate tolerance; pivoted LDLT copes with a semidefinite matrix.
      z = qtkq.bottomRightCorner(dof, dof).ldlt().solve(qtd.bottomRows(dof));
    }
  }
  Eigen::MatrixXd wz = Eigen::MatrixXd::Zero(m, 2);
  wz.bottomRows(dof) = z;
  const Eigen::MatrixXd w = q * wz;
  const Eigen::MatrixXd rhs_a = qtd.topRows(3) - qtkq.topRightCorner(3, dof) * z;
  const Eigen::MatrixXd aff = qr.matrixQR().topLeftCorner(3, 3).triangularView<Eigen::Upper>().solve(rhs_a);

  tps.weights_.resize(n);
  for (std::size_t i = 0; i < n; ++i) tps.weights_[i] = {w(Eigen::Index(i), 0), w(Eigen::Index(i), 1)};
  for (int r = 0; r < 3; ++r) tps.affine_[std::size_t(r)] = {aff(r, 0), aff(r, 1)};

  tps.centre_x_.resize(n);
  tps.centre_y_.resize(n);
  tps.half_weight_x_.resize(n);
  tps.half_weight_y_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    tps.centre_x_[i] = tps.centres_[i].x;
    tps.centre_y_[i] = tps.centres_[i].y;
    tps.half_weight_x_[i] = 0.5 * tps.weights_[i].x;
    tps.half_weight_y_[i] = 0.5 * tps.weights_[i].y;
  }
  return tps;
}

glm::dvec2 ThinPlateSpline::eval(glm::dvec2 p) const {
  const glm::dvec2 q = (p - centroid_) / scale_;
  glm::dvec2 f = affine_[0] + affine_[1] * q.x + affine_[2] * q.y;
  for (std::size_t i = 0; i < centres_.size(); ++i) {
    const glm::dvec2 e = q - centres_[i];
    f += weights_[i] * kernel(e.x * e.x + e.y * e.y);
  }
  return f;
}

std::vector<glm::dvec2> ThinPlateSpline::eval_points(std::span<const glm::dvec2> points, int threads) const {
  std::vector<glm::dvec2> out(points.size());
  parallel_for(points.size(), [&](size_t k) { out[k] = eval(points[k]); }, 64, threads > 0 ? unsigned(threads) : 0);
  return out;
}

void ThinPlateSpline::eval_grid(int width, int height, double origin_x, double origin_y, double step,
                                std::vector<float>& out_xy, int threads) const {
  if (width < 0 || height < 0) throw std::invalid_argument("ThinPlateSpline::eval_grid: negative size");
  out_xy.resize(std::size_t(width) * std::size_t(height) * 2);
  if (width == 0 || height == 0) return;

  const double inv_scale = 1.0 / scale_;
  const double q_step = step * inv_scale;
  const std::size_t n = centres_.size();
  // Positions within a block are small offsets from the block origin, which is subtracted from
  // each centre once per block, so the rounding in x - x_i is relative to |x - x_i| rather
  // than to the size of the domain.
  alignas(64) double offsets[kBlock];
  for (int t = 0; t < kBlock; ++t) offsets[t] = t * q_step;

  std::atomic<int> next_row{0};
  auto work = [&]() {
    alignas(64) double acc_x[kBlock];
    alignas(64) double acc_y[kBlock];
    for (int j = next_row.fetch_add(1, std::memory_order_relaxed); j < height;
         j = next_row.fetch_add(1, std::memory_order_relaxed)) {
      const double qy = (origin_y + j * step - centroid_.y) * inv_scale;
      const glm::dvec2 row_affine = affine_[0] + affine_[2] * qy;
      float* out = out_xy.data() + std::size_t(j) * std::size_t(width) * 2;
      for (int i0 = 0; i0 < width; i0 += kBlock) {
        const double qx0 = (origin_x + i0 * step - centroid_.x) * inv_scale;
        std::fill(acc_x, acc_x + kBlock, 0.0);
        std::fill(acc_y, acc_y + kBlock, 0.0);
        for (std::size_t c = 0; c < n; ++c) {
          const double cx = centre_x_[c] - qx0;
          const double ey = qy - centre_y_[c];
          const double ey2 = ey * ey;
          const double wx = half_weight_x_[c], wy = half_weight_y_[c];
          for (int t = 0; t < kBlock; ++t) {
            const double ex = offsets[t] - cx;
            const double r2 = ex * ex + ey2;
            const double u = r2 * fast_log(r2);
            acc_x[t] += wx * u;
            acc_y[t] += wy * u;
          }
        }
        const int count = std::min(kBlock, width - i0);
        for (int t = 0; t < count; ++t) {
          const double qx = qx0 + t * q_step;
          const glm::dvec2 aff = row_affine + affine_[1] * qx;
          out[2 * (i0 + t)] = float(aff.x + acc_x[t]);
          out[2 * (i0 + t) + 1] = float(aff.y + acc_y[t]);
        }
      }
    }
  };

  unsigned thread_count = threads > 0 ? unsigned(threads) : std::thread::hardware_concurrency();
  thread_count = std::clamp(thread_count, 1u, unsigned(height));
  std::vector<std::thread> pool;
  pool.reserve(thread_count - 1);
  for (unsigned t = 1; t < thread_count; ++t) {
    // Rows are handed out dynamically, so if the system refuses a thread the ones already
    // running, and this one, still cover every row.
    try {
      pool.emplace_back(work);
    } catch (const std::system_error&) {
      break;
    }
  }
  work();
  for (std::thread& t : pool) t.join();
}

}  // namespace rw
