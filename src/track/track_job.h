#pragma once
// `rotowarp track` as a library call: a driving video and a drawing of its first frame in, a
// motion file out (DESIGN.md). Inputs are checked before any frame is tracked, and the motion
// is written once, atomically, at the end: an interrupted or failed run leaves no partial file.
#include <functional>
#include <string>
#include <vector>

#include "drawing/motion.h"
#include "track/tracker.h"
#include "video/frame_source.h"

namespace rw {

// A user's drawing of one frame (`track --keyframe N=FILE`): the motion passes exactly through
// it, and the frames between two keyframes blend the tracks from both (track_job.cpp).
struct Keyframe {
  int index = 0;
  std::string drawing;
};

struct TrackJob {
  std::string video, drawing, output;
  std::vector<Keyframe> keyframes;
  bool stop_at_loss = false;  // end the motion at the first frame where the region is lost
  FrameRange range;
  bool snap_first = true;  // snap the drawing onto the first frame before tracking (no: take it as snapped)
  std::string overlay;     // optional: the frames with their curves drawn on them, a .mp4 or a folder (%06d.png)
  TrackOptions options;
  // The curves the head's pose is found from (retarget/head_pose.h; empty: the brows', eyes' and
  // nose's by name), written into the motion per frame.
  std::vector<std::string> rigid;
  // Block-match on the Vulkan device (the same matches as on the CPU, gpu/kernels/block_match.h).
  bool on_device = true;
};

// Frames first..last (video indices) where some curve's mean confidence fell under the job's
// min_confidence, and which curves.
struct LowConfidence {
  int first = 0, last = 0;
  std::vector<std::string> curves;
};

struct TrackReport {
  int width = 0, height = 0, frames = 0;
  double fps = 0;
  std::vector<LowConfidence> low_confidence;
  int lost_at = -1;  // the first frame where the region was lost (-1: never)
  int found_again_at = -1;  // the first frame after lost_at where it was found again
  bool pose = false;        // the head's pose was written (the drawing has rigid curves)
  std::vector<int> outliers; // frames unlike both neighbours (damaged or misplaced), their curves mended
  double decode_ms = 0, device_ms = 0, track_ms = 0, write_ms = 0;  // device_ms: making a context
};

// Throws "DRAWING: drawing is WxH but the frames of VIDEO are WxH" unless the drawing of a
// video's first frame is on the frames' canvas.
void check_drawing_on_frames(const Drawing& drawing, const std::string& drawing_path, const Image& frame,
                             const std::string& video_path);

// The drawing of a video's first frame made ready to track from, as `track`, `animate` and the
// preview start: snapped onto the frame unless `snap` is false, and options.sigma (the snake's
// smoothing) set from the frame's noise.
Drawing first_frame_drawing(const Drawing& rough, const Image& first, bool snap, TrackOptions& options);

// A tracked frame as the motion file's frame `index`; with `confidence` (the region tracker's,
// in [0, 1]) its per-point confidence and its loss go with it. The preview's re-tracked frames
// are written with it too, so that a motion saved there keeps its confidence.
MotionFrame motion_frame(const TrackedFrame& f, int index, bool confidence);

// The tracking of run_track_job without the motion file (job.output is not used): the motion,
// the drawing of the first frame it was tracked from (snapped unless job.snap_first is false),
// and the report. `animate --keyframe` renders from it.
struct TrackedMotion {
  Motion motion;
  Drawing first;
  TrackReport report;
};
TrackedMotion track_motion(const TrackJob& job, const std::function<void(int, int)>& progress = {},
                           const gpu::Context* device = nullptr);

// progress(frames done, frames expected or −1) is called after every frame. With on_device, the
// matching runs on `device`, or on a context of its own made once the inputs are checked (on
// lavapipe that takes ~0.5 s, which a refused input should not wait for).
TrackReport run_track_job(const TrackJob& job, const std::function<void(int, int)>& progress = {},
                          const gpu::Context* device = nullptr);

}  // namespace rw
