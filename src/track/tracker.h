#pragma once
// Tracking a drawing through frames (thesis ch. 4, after Litwinowicz & Hoch), frame k−1 → k:
// the anchors of each curve are found again by block matching; every other point is pushed by
// Horn–Schunck optical flow; then, if asked (TrackOptions::refine), the snake of `rotowarp snap`
// refines the curve on frame k with its anchors held. Every curve keeps its point count over the
// whole motion.
//
// Unlike the thesis, both the matching and the flow measure frame k against the first frame,
// starting from where frame k−1 left the points, so that no error is carried from frame to
// frame. Measured on the synthetic sequence of tests/test_tracker.cpp over two periods of its
// motion (frames 1–30, then 31–60): 0.186 / 0.186 px mean error; with the flow frame to frame,
// 0.36 / 0.49 px; with the flow and the matching frame to frame (the thesis'), 0.48 / 0.73 px.
//
// Anchors: the two end points of an open curve (the thesis' end points, which stop a snake
// sliding along its edge from frame to frame), and the corners `snap` flagged on a closed curve
// (a closed curve has no ends; its corners are where a block has a pattern to find). A closed
// curve without corners is carried by the flow alone. An anchor whose block is flat or whose
// match is weaker than min_confidence is pushed by the flow like the rest, and held anyway.
#include <memory>
#include <vector>

#include "drawing/drawing.h"
#include "image/image.h"
#include "snap/edge_image.h"
#include "snap/snake.h"
#include "track/block_match.h"
#include "track/curve_tracker.h"
#include "track/region_tracker.h"
#include "image/gray_frame.h"
#include "track/horn_schunck.h"

namespace rw {

namespace gpu {
class Context;
class BlockMatchKernel;
class EdgeKernel;
class HornSchunckKernel;
}  // namespace gpu

// The region tracker (the default) or the thesis' scheme (`track --method thesis`), kept for
// comparison.
enum class TrackMethod { Region, Thesis };

struct TrackOptions {
  TrackMethod method = TrackMethod::Region;
  RegionTrackOptions region;
  // The rest is the thesis' scheme's.
  BlockMatchOptions match;
  HornSchunckOptions flow;
  SnakeOptions snake;           // fixed_ends is forced on: the anchors are held
  // Run the snake on every frame (the thesis' last step). Off by default: measured on the
  // synthetic sequence of tests/test_tracker.cpp it takes the mean error from 0.19 to 0.69 px,
  // even with its move cut to across the curve, because snapping an already snapped curve
  // moves its points again (0.19 px on average on the same image, 0.57 after one pass).
  bool refine = false;
  double sigma = 1.0;           // smoothing of the snake's edge image (snap_job.h picks it per video)
  double min_confidence = 0.5;  // weaker block matches fall back to the flow
  // Anchors are matched against the first frame's blocks, searched around where the flow put
  // them, rather than against the previous frame's (the thesis'), so that their error does not
  // build up over the frames.
  bool anchors_from_first = true;
  // The flow likewise: from the first frame to frame k, started from the flow to frame k−1,
  // rather than from frame k−1 to frame k (the thesis'), whose errors the points sum up.
  bool flow_from_first = true;
  // With a device, compute the flow on it too (gpu/kernels/horn_schunck.h, the CPU's flow bit
  // for bit on lavapipe). Off by default: on lavapipe it measured 4–8× slower than the CPU's
  // vectorised loops (`rotowarp bench track`); a real GPU is the case for it.
  bool flow_on_device = false;
};

class Tracker : public CurveTracker {
 public:
  // `frame0` is the drawing of the first frame, already on its edges (snapped). With a device,
  // block matching runs on it (gpu/kernels/block_match.h, the same matches as on the CPU), and
  // so does the refinement's edge image (gpu/kernels/edge.h).
  Tracker(const Drawing& frame0, const Image& first, const TrackOptions& options, const gpu::Context* device = nullptr);
  ~Tracker() override;

  // The drawing on the next frame, from the previous one. Frames must keep the first's size.
  const TrackedFrame& step(const Image& next) override;
  const TrackedFrame& current() const override { return frame_; }

  // The anchor indices of a curve (see the header comment).
  static std::vector<int> anchors(const Curve& c);
  const TrackTimings& timings() const override { return timings_; }

 private:
  TrackOptions options_;
  GrayFrame first_, prev_;
  std::vector<Curve> curves0_;
  FlowField total_;  // from the first frame to the current one (flow_from_first)
  TrackedFrame frame_;
  TrackTimings timings_;
  std::unique_ptr<gpu::BlockMatchKernel> matcher_;
  std::unique_ptr<gpu::EdgeKernel> edge_kernel_;
  std::unique_ptr<gpu::HornSchunckKernel> flow_kernel_;
  EdgeImage edges_;  // kept: the device fills it in place frame after frame
};

// The tracker options.method asks for. The region tracker runs on the CPU (its dense work is
// sparse windows: see region_tracker.h) unless options.region.align_on_device gives its windows
// to `device`; the thesis' matches on `device` where one is given.
std::unique_ptr<CurveTracker> make_tracker(const Drawing& frame0, const Image& first, const TrackOptions& options,
                                           const gpu::Context* device = nullptr);

}  // namespace rw
