#pragma once
// The global motions the region tracker fits (region_tracker.h): a similarity (rotation, uniform
// scale, translation) by weighted Procrustes (Umeyama 1991), the same found robustly by RANSAC
// (Fischler & Bolles 1981; scored as MSAC, Torr & Zisserman 2000) over many tracked points some of
// which are wrong, and an affine map held towards a given linear part by a ridge, for a curve's
// own motion where its few points leave some of the map undetermined (a straight brow says
// nothing of the scale across it).
#include <cstdint>
#include <vector>

#include <glm/mat2x2.hpp>
#include <glm/matrix.hpp>
#include <glm/vec2.hpp>

namespace rw {

// x ↦ linear·x + shift.
struct Affine2 {
  glm::dmat2 linear{1.0};
  glm::dvec2 shift{0.0};
  glm::dvec2 operator()(glm::dvec2 p) const { return linear * p + shift; }
  Affine2 then(const Affine2& next) const { return {next.linear * linear, next.linear * shift + next.shift}; }
  Affine2 inverse() const;
  double scale() const;  // √|det|
};

// The points' RMS distance from their centroid (0 for none): the size that thresholds and scores
// of a set of points are taken relative to.
double rms_spread(const std::vector<glm::dvec2>& points);

// The similarity taking src to dst best in the weighted least squares; the identity's scale and
// rotation where the points coincide (a translation only).
Affine2 fit_similarity(const std::vector<glm::dvec2>& src, const std::vector<glm::dvec2>& dst,
                       const std::vector<double>& weights = {});

struct RansacFit {
  Affine2 motion;
  std::vector<bool> inlier;
  int inliers = 0;
};

// The similarity that most pairs agree with within `threshold` px, refined on them by Tukey's
// biweight (iterated to convergence, so that any good sample ends at the same motion). Samples
// are drawn from a generator seeded with `seed`, so that a run repeats exactly.
RansacFit ransac_similarity(const std::vector<glm::dvec2>& src, const std::vector<glm::dvec2>& dst, double threshold,
                            int iterations = 200, std::uint32_t seed = 1);

// The affine map taking src to dst in the weighted least squares, plus ridge·‖linear − prior‖²
// (ridge in px², so that it counts as much as that many unit-weight points one px from the
// centre; 0 for a plain fit where the points determine it).
Affine2 fit_affine_towards(const std::vector<glm::dvec2>& src, const std::vector<glm::dvec2>& dst,
                           const std::vector<double>& weights, const glm::dmat2& prior, double ridge);

}  // namespace rw
