#pragma once
// `rotowarp track` as a library call: a driving video and a drawing of its first frame in, a
// motion file out (DESIGN.md). Inputs are checked before any frame is tracked, and the motion
// is written once, atomically, at the end: an interrupted or failed run leaves no partial file.
#include <functional>
#include <string>

#include "track/tracker.h"
#include "video/frame_source.h"

namespace rw {

struct TrackJob {
  std::string video, drawing, output;
  FrameRange range;
  bool snap_first = true;  // snap the drawing onto the first frame before tracking (no: take it as snapped)
  std::string overlay;     // optional: the frames with their curves drawn on them, a .mp4 or a folder (%06d.png)
  TrackOptions options;
  // Block-match on the Vulkan device (the same matches as on the CPU, gpu/kernels/block_match.h).
  bool on_device = true;
};

struct TrackReport {
  int width = 0, height = 0, frames = 0;
  double fps = 0;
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

// progress(frames done, frames expected or −1) is called after every frame. With on_device, the
// matching runs on `device`, or on a context of its own made once the inputs are checked (on
// lavapipe that takes ~0.5 s, which a refused input should not wait for).
TrackReport run_track_job(const TrackJob& job, const std::function<void(int, int)>& progress = {},
                          const gpu::Context* device = nullptr);

}  // namespace rw
