#pragma once
// `rotowarp snap` as a library call: a rough drawing of an image in, the same curves moved onto
// the image's edges out (thesis ch. 3). Every input is checked before any work and outputs are
// written atomically, so a failure leaves no file.
#include <string>
#include <vector>

#include "drawing/drawing.h"
#include "snap/snake.h"

namespace rw {

struct SnapOptions {
  SnakeOptions snake;
  // Curves are resampled by arc length to points about this far apart before snapping: the
  // neighbourhood moves a point one pixel per pass, and at 5 px the curvature estimate
  // |vᵢ₋₁ − 2vᵢ + vᵢ₊₁| of a 60 px circle (0.4 px) is still above the pixel rounding.
  double spacing = 5.0;
  // Smoothing of the edge image in px; below 0, chosen from the image's noise
  // (smoothing_for_noise in edge_image.h).
  double sigma = -1.0;
};

// The smoothing a snap of this image uses.
double snap_sigma(const Image& image, const SnapOptions& options);

struct SnapCurveReport {
  std::string name;
  size_t points = 0;
  int iterations = 0;
  bool converged = true;
  size_t corners = 0;
};

// Every curve of `rough` snapped; names, order, `closed` and `tear` kept. A point feature (one
// point) has no contour to score and is kept as it is. With options.snake.fixed_ends, the end
// points of open curves are held exactly where the rough drawing has them.
Drawing snap_drawing(const EdgeImage& edges, const Drawing& rough, const SnapOptions& options,
                     std::vector<SnapCurveReport>* reports = nullptr);

struct SnapJob {
  std::string image, drawing, output;
  std::string overlay;    // optional PNG: rough and snapped curves over the image
  int overlay_scale = 1;  // the overlay enlarged this many times (small features are hard to see)
  SnapOptions options;
};

struct SnapReport {
  int width = 0, height = 0;
  double noise = 0, sigma = 0;  // the image's estimated noise (gray levels), the smoothing used
  std::vector<SnapCurveReport> curves;
  double load_ms = 0, edge_ms = 0, snake_ms = 0, write_ms = 0;
};

SnapReport run_snap_job(const SnapJob& job);

// The overlay: rough curves in orange, snapped ones in green, corners as white squares.
Image snap_overlay(const Image& image, const Drawing& rough, const Drawing& snapped, int scale);

}  // namespace rw
