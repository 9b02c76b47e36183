// The region tracker's fits (track/robust_fit.h): Procrustes, RANSAC through outliers, and the
// affine map held towards a prior.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include <glm/geometric.hpp>

#include "track/robust_fit.h"

using namespace rw;

TEST_CASE("ransac_similarity: the motion of 70 % of the points, whatever the rest do", "[cpu][track]") {
  const double a = 0.3, s = 0.85;
  const Affine2 truth{glm::dmat2(s * std::cos(a), s * std::sin(a), -s * std::sin(a), s * std::cos(a)), {12.5, -7.25}};
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(0, 200);
  std::vector<glm::dvec2> src, dst;
  for (int i = 0; i < 100; ++i) {
    src.emplace_back(u(rng), u(rng));
    dst.push_back(i % 10 < 7 ? truth(src.back()) : glm::dvec2(u(rng), u(rng)));
  }
  const RansacFit fit = ransac_similarity(src, dst, 1.0);
  CHECK(fit.inliers == 70);
  for (int i = 0; i < 2; ++i) {
    CHECK(fit.motion.shift[i] == Approx(truth.shift[i]).margin(1e-9));
    for (int j = 0; j < 2; ++j) CHECK(fit.motion.linear[i][j] == Approx(truth.linear[i][j]).margin(1e-12));
  }
  // The plain fit is pulled away by the outliers.
  CHECK(std::abs(fit_similarity(src, dst).shift.x - truth.shift.x) > 1.0);
}

// With noise on the inliers, two good samples count nearly the same pairs as inliers and a refit
// on each one's inliers parts by a fraction of a pixel, which a tracker amplifies after a fast
// nod; the biweight refinement ends at the same motion from whichever samples are drawn.
TEST_CASE("ransac_similarity: the same motion whatever the samples", "[cpu][track]") {
  const double a = -0.2, s = 1.1;
  const Affine2 truth{glm::dmat2(s * std::cos(a), s * std::sin(a), -s * std::sin(a), s * std::cos(a)), {-4.0, 9.5}};
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 300);
  std::normal_distribution<double> noise(0, 1.0);  // px, as tracked corners are
  std::vector<glm::dvec2> src, dst;
  for (int i = 0; i < 150; ++i) {
    src.emplace_back(u(rng), u(rng));
    dst.push_back(i % 10 < 6 ? truth(src.back()) + glm::dvec2(noise(rng), noise(rng)) : glm::dvec2(u(rng), u(rng)));
  }
  const RansacFit first = ransac_similarity(src, dst, 3.0, 200, 1);
  for (std::uint32_t seed = 2; seed <= 12; ++seed) {
    INFO("seed " << seed);
    const RansacFit other = ransac_similarity(src, dst, 3.0, 200, seed);
    CHECK(glm::length(other.motion.shift - first.motion.shift) < 1e-6);
    CHECK(glm::length(other.motion.linear[0] - first.motion.linear[0]) < 1e-9);
    CHECK(glm::length(other.motion.linear[1] - first.motion.linear[1]) < 1e-9);
  }
  CHECK(glm::length(first.motion.shift - truth.shift) < 1.0);
}

TEST_CASE("fit_affine_towards: points on a line take the prior across it", "[cpu][track]") {
  const glm::dmat2 prior(1.1, 0.0, 0.0, 1.1);
  // A straight brow stretched along itself by 1.3 and moved: across, it says nothing.
  std::vector<glm::dvec2> src, dst;
  for (int i = 0; i < 5; ++i) {
    src.emplace_back(10.0 * i, 0.0);
    dst.emplace_back(13.0 * i + 4, 2.0);
  }
  const Affine2 m = fit_affine_towards(src, dst, std::vector<double>(5, 1.0), prior, 1.0);
  CHECK(m.linear[0][0] == Approx(1.3).margin(0.01));
  CHECK(m.linear[1][1] == Approx(1.1).margin(1e-9));
  for (size_t i = 0; i < src.size(); ++i) CHECK(glm::length(m(src[i]) - dst[i]) < 0.2);
  // Too few points for a similarity: the identity's rotation and scale with the translation.
  const Affine2 one = fit_similarity({{3, 4}}, {{5, 1}});
  CHECK(one(glm::dvec2(3, 4)) == glm::dvec2(5, 1));
  CHECK(one.linear == glm::dmat2(1.0));
}
