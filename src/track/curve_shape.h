#pragma once
// Curves that keep their shape (Agarwala et al., "Keyframe-based tracking for rotoscoping and
// animation", SIGGRAPH 2004, §4: shape terms): a curve's tracked points are taken as its
// keyframe shape moved by the curve's own affine motion plus a smooth non-rigid residual, so that
// a blink may close an eye and a mouth may open, but a wrong measurement is smoothed over by
// its neighbours, a point that lost its measurement follows its curve, and the curve never gains
// a self-crossing it did not have, nor a gap between neighbours outside [min_gap, max_gap] × its
// keyframe length: where the residual would break either, it is scaled back until it does not.
#include <vector>

#include <glm/vec2.hpp>

#include "track/robust_fit.h"

namespace rw {

struct CurveShapeOptions {
  // The residual's smoothness along the curve: first and second differences, against a
  // measurement of weight 1. Small, so that measured points keep their place; they matter where
  // measurements are missing or weak.
  double stretch = 0.05;
  double bend = 0.2;
  // The ridge holding the curve's affine map towards the region's motion, per px² of the curve's
  // spread: a curve whose points span a line (a brow) takes its scale across from the region.
  double ridge = 0.05;
  // A curve's own scale (singular values of its map) within these factors of the region's.
  double min_scale = 0.3, max_scale = 3.0;
  double min_gap = 0.4, max_gap = 2.5;
};

struct CurveShape {
  std::vector<glm::dvec2> points;
  Affine2 motion;        // the curve's own affine map from its keyframe shape
  double residual_scale = 1;  // 1: as measured; less where the guard scaled it back
};

// `key` the curve in its keyframe, `measured` its points now with weights ≥ 0 (1: a point
// confirmed against its keyframe; 0: no measurement), `region` the region's motion from the
// keyframe (the map's prior, and the whole motion of a curve with no measurement at all).
CurveShape fit_curve_shape(const std::vector<glm::dvec2>& key, const std::vector<glm::dvec2>& measured,
                           const std::vector<double>& weights, bool closed, const Affine2& region,
                           const CurveShapeOptions& options);

// Pairs of segments that cross (neighbouring segments, which share a point, do not count).
int self_crossings(const std::vector<glm::dvec2>& points, bool closed);

// Whether every gap between neighbours is within [min_gap, max_gap] × its length in `key`.
bool gaps_within(const std::vector<glm::dvec2>& key, const std::vector<glm::dvec2>& points, bool closed,
                 double min_gap, double max_gap);

// The guard fit_curve_shape keeps: no self-crossing that `key` does not have, every gap within
// options' range.
bool shape_acceptable(const std::vector<glm::dvec2>& key, const std::vector<glm::dvec2>& points, bool closed,
                      const CurveShapeOptions& options);

}  // namespace rw
