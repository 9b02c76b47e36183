#pragma once
// What ties a drawing's curves to each other while they are tracked (region_tracker.h, step 3).
// curve_shape.h keeps each curve's own shape; these two keep the curves together:
//
// - Shared ends. Two open curves drawn to meet (the upper and lower lip at a mouth corner) meet
//   in every frame. Fitted apart, each curve's shape bent its end its own way: on Megamind shots
//   2 and 4 the two ends of a mouth corner parted by up to 25 px, in 109 of shot 2's 224
//   frame-corners and 101 of shot 4's 280.
// - Points beyond. A point on a loop (an inner lip) whose own window was not confirmed (the teeth
//   came into it as the mouth opened) follows the confirmed points of the other loops just beyond
//   it, on the side its window looks at (the outer lip: the same lip's body). Its window and the
//   prepass both followed the closed mouth's dark line onto the teeth; the lip's outer edge,
//   6–13 px away, was followed to within 2 px.
#include <cstddef>
#include <vector>

#include <glm/vec2.hpp>

#include "drawing/drawing.h"
#include "track/robust_fit.h"

namespace rw {

struct CurvePoint {
  size_t curve, point;
};

// Whether two curve ends are one point of the drawing (within 1.5 px).
bool ends_meet(glm::dvec2 a, glm::dvec2 b);

// The groups of open-curve ends that meet in `curves` (two or more each; ends of one curve never
// alone make a group), each end in one group at most: ends that meet, and ends that meet those.
std::vector<std::vector<CurvePoint>> shared_ends(const std::vector<Curve>& curves);

// Per point of the curves: the positions and weights the shape fit takes (curve_shape.h).
struct CurveMeasurements {
  std::vector<std::vector<glm::dvec2>> at;
  std::vector<std::vector<double>> weight;
};

// Adds to each unconfirmed loop point (a non-zero window offset, region_tracker.h's
// window_offsets) a measurement from the confirmed loop points of other curves on its offset's
// side (more than 0.5 px along its offset: shot 2's upper lip is 2 px thick, and with 1.5 px its
// mouth r fell 0.73 → 0.65): the point where its curve's motion puts
// it, moved as they moved beyond that motion (their Gaussian-weighted mean, σ `sigma` px in the
// keyframe), of weight `weight` × the sum of their Gaussian weights, at most `weight`, added to
// its own (so that a weight may exceed 1). `now` the curves as fitted this frame. Returns which
// curves were given one.
std::vector<char> follow_points_beyond(const std::vector<Curve>& key, const std::vector<std::vector<glm::dvec2>>& offsets,
                                       const std::vector<Curve>& now, const std::vector<std::vector<char>>& confirmed,
                                       const std::vector<Affine2>& motion, double sigma, double weight,
                                       CurveMeasurements& m);

// Where each group of shared ends is put, one position per end: the group moves as one point,
// from the ends' measurements weighted by how each was measured (where none was, from the
// curves' fitted ends), and each end keeps its keyframe offset from the group's centre, moved by
// its curve's `motion`, so that ends drawn a pixel apart stay so.
std::vector<std::vector<glm::dvec2>> joined_ends(const std::vector<std::vector<CurvePoint>>& groups,
                                                 const std::vector<Curve>& key, const std::vector<Curve>& now,
                                                 const CurveMeasurements& m, const std::vector<Affine2>& motion);

}  // namespace rw
