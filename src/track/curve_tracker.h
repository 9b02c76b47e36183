#pragma once
// What every tracker of a drawing's curves gives frame after frame, and the interface both
// trackers have: the thesis' scheme (tracker.h) and the region tracker (region_tracker.h).
#include <vector>

#include "drawing/drawing.h"
#include "image/image.h"

namespace rw {

// What the tracker knows of one point in one frame. The thesis' scheme: Frame0, BlockMatch,
// Flow. The region tracker (region_tracker.h): Frame0 (a keyframe), Keyframe (found again
// against its keyframe's appearance), FrameToFrame (followed from the frame before, not
// confirmed against the keyframe), CurveModel (no measurement held: it follows its curve's and
// the region's motion).
enum class PointSource { Frame0, BlockMatch, Flow, Keyframe, FrameToFrame, CurveModel };

struct TrackedFrame {
  int index = 0;
  std::vector<Curve> curves;                         // the drawing's curves, moved
  // Per point: the thesis' block-match peak, or −1 (flow); the region tracker's, in [0, 1] (0: no
  // measurement held).
  std::vector<std::vector<double>> confidence;
  std::vector<std::vector<PointSource>> source;
  // The region tracker lost the region (a shot cut, the face gone): the curves are held where
  // they were last seen.
  bool lost = false;
  // The region tracker found the frame before this one unlike both its neighbours, which are
  // like each other (a damaged or misplaced frame): its curves are not to be trusted.
  bool previous_is_outlier = false;
  // Between keyframes (keyframe_tracking.h), where either pass found this frame unlike both its
  // neighbours: the passes run both ways, so the flag is put on the frame itself.
  bool outlier = false;
};

// A keyframe as a tracked frame: every point given, with confidence 1.
inline TrackedFrame keyframe_frame(const std::vector<Curve>& curves) {
  TrackedFrame f;
  f.curves = curves;
  for (const Curve& c : curves) {
    f.confidence.emplace_back(c.points.size(), 1.0);
    f.source.emplace_back(c.points.size(), PointSource::Frame0);
  }
  return f;
}

// Where a step's time went, summed over the steps so far (for `rotowarp bench track`).
struct TrackTimings {
  double gray_ms = 0, flow_ms = 0, match_ms = 0, snake_ms = 0;
  // The region tracker's stages: the gray frame's pyramid; the prepass (features and points
  // followed from the frame before, the region's motion fitted); the refinement against the
  // keyframe; the curves' shape.
  double pyramid_ms = 0, prepass_ms = 0, refine_ms = 0, shape_ms = 0;
  int steps = 0;

  // The time of the steps since `earlier`.
  TrackTimings since(const TrackTimings& earlier) const {
    return {gray_ms - earlier.gray_ms,       flow_ms - earlier.flow_ms,       match_ms - earlier.match_ms,
            snake_ms - earlier.snake_ms,     pyramid_ms - earlier.pyramid_ms, prepass_ms - earlier.prepass_ms,
            refine_ms - earlier.refine_ms,   shape_ms - earlier.shape_ms,     steps - earlier.steps};
  }
};

// A tracker of a drawing's curves, frame after frame.
class CurveTracker {
 public:
  virtual ~CurveTracker() = default;
  // The drawing on the next frame. Frames must keep the first's size.
  virtual const TrackedFrame& step(const Image& next) = 0;
  virtual const TrackedFrame& current() const = 0;
  virtual const TrackTimings& timings() const = 0;
};

}  // namespace rw
