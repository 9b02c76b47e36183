#pragma once
// Sparse optical flow: pyramidal Lucas–Kanade (Bouguet 2000) for the region tracker's prepass
// (region_tracker.h), each point's window followed from frame a to frame b, coarse to fine,
// with the window's mean taken out of both frames so that a change of brightness between them
// is not read as motion. And the features it follows: Shi–Tomasi corners ("Good features to
// track", CVPR 1994), the windows whose structure tensor's smaller eigenvalue is largest.
//
// OpenCV's cv::calcOpticalFlowPyrLK and cv::goodFeaturesToTrack compute the same; the tests
// hold these to them.
#include <vector>

#include <glm/vec2.hpp>

#include "image/gray_frame.h"
#include "track/gray_pyramid.h"

namespace rw {

struct LucasKanadeOptions {
  int window = 15;          // side in px, odd
  int iterations = 20;      // Gauss–Newton steps a level at most
  double epsilon = 0.01;    // px: a step shorter than this ends the finest level
  // Coarser levels only pass a start to the next, which refines it: they stop at a step shorter
  // than this, in their own pixels.
  double coarse_epsilon = 0.05;
  int levels = 0;           // at most this many pyramid levels (0: all the pyramids have)
  // The structure tensor's smaller eigenvalue over the window's pixel count, in gray levels² per
  // px²: below it the window has no pattern to follow (a flat patch, or an edge along one axis
  // only where even that direction is faint) and the point is reported lost.
  double min_eigen = 1.0;
  // The points are followed on this many threads (0: the machine's cores), the same answer on any.
  unsigned threads = 0;
};

struct FlowPoint {
  glm::dvec2 position{0.0};  // in frame b
  bool found = false;        // false: too flat, or it left the frame
  double residual = 0;       // mean |a − b| over the window at the end, gray levels (means taken out)
};

// Every point of frame a (its pyramid), followed into frame b, starting from `guesses` (where b's
// point is expected; the points themselves when empty). The pyramids must have the same levels.
std::vector<FlowPoint> lucas_kanade(const GrayPyramid& a, const GrayPyramid& b, const std::vector<glm::dvec2>& points,
                                    const std::vector<glm::dvec2>& guesses, const LucasKanadeOptions& options);

// The forward–backward error of each point (Kalal et al., "Forward-backward error", ICPR 2010):
// followed from a to b (forward[i]) and back from there to a, its distance from where it
// started; infinite where either way lost it.
std::vector<double> forward_backward_error(const GrayPyramid& a, const GrayPyramid& b,
                                           const std::vector<glm::dvec2>& points, const std::vector<FlowPoint>& forward,
                                           const LucasKanadeOptions& options);

struct FeatureOptions {
  int max_features = 200;
  double quality = 0.01;      // of the best corner's eigenvalue
  double min_distance = 6.0;  // px between two features
  int block = 5;              // the structure tensor's window side, odd
};

// Corners inside [x0, x1) × [y0, y1), strongest first.
std::vector<glm::dvec2> good_features(const GrayFrame& f, int x0, int y0, int x1, int y1, const FeatureOptions& options);

}  // namespace rw
