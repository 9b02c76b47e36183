#pragma once
// A motion (DESIGN.md, Files): the curves of a drawing in every frame of a driving video, the
// reusable unit of the motion library. Every frame holds every curve, in the same order and
// with the same point count; curves carry names and points only (a target's drawing says
// which are closed or tears).
#include <optional>
#include <vector>

#include "drawing/drawing.h"

namespace rw {

// The driver's head pose in a frame (retarget/head_pose.h): the similarity taking the motion's
// first frame to this one, p ↦ scale · R(rotation) · p + translation, the rotation in degrees
// from +x towards +y.
struct MotionPose {
  double rotation = 0, scale = 1;
  glm::dvec2 translation{0.0};
};

struct MotionFrame {
  int index = 0;              // the frame's index in its video, ascending
  std::vector<Curve> curves;  // name and points
  // Optional, from the tracker (`"confidence"` beside a curve's `"points"`): per curve, how sure
  // the tracker is of each point, in [0, 1]; an empty vector where the file has none. The
  // preview colours driver points by it.
  std::vector<std::vector<double>> confidence;
  // Optional (`"lost": true`): the tracker lost the region here and held the curves.
  bool lost = false;
  // Optional (`"pose": {"rotation": …, "scale": …, "translation": [x, y]}`), written by `track`.
  std::optional<MotionPose> pose;
};

struct Motion {
  int width = 0, height = 0;
  double fps = 25.0;
  std::vector<MotionFrame> frames;
};

}  // namespace rw
