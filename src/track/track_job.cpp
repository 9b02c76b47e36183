#include "track/track_job.h"

#include <cstdio>
#include <filesystem>
#include <optional>

#include "drawing/drawing_io.h"
#include "gpu/context.h"
#include "image/image_io.h"
#include "io/output_path.h"
#include "io/elapsed.h"
#include "io/user_error.h"
#include "snap/edge_image.h"
#include "snap/snap_job.h"
#include "track/track_overlay.h"
#include "video/video_writer.h"

namespace rw {

namespace {

MotionFrame motion_frame(const TrackedFrame& f, int index) {
  MotionFrame m;
  m.index = index;
  for (const Curve& c : f.curves) m.curves.push_back(Curve{c.name, false, false, c.points, {}});
  return m;
}
// The overlay: into a video when it names an .mp4, else frame by frame into a folder.
class OverlayOut {
 public:
  OverlayOut(const std::string& where, int width, int height, double fps, double min_confidence)
      : where_(where), min_confidence_(min_confidence) {
    if (where.empty()) return;
    if (lower_extension(where) == ".mp4")
      video_.emplace(VideoWriter::open(where, width, height, fps));
    else
      make_output_folder(where, "the overlay");
  }
  void add(const Image& frame, const TrackedFrame& f, int index) {
    if (where_.empty()) return;
    const Image picture = track_overlay(frame, f, min_confidence_);
    if (video_) {
      video_->write(picture);
      return;
    }
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", index);
    save_png((std::filesystem::path(where_) / name).string(), picture);
  }
  void close() {
    if (video_) video_->close();
  }

 private:
  std::string where_;
  double min_confidence_;
  std::optional<VideoWriter> video_;
};

}  // namespace

void check_drawing_on_frames(const Drawing& d, const std::string& drawing_path, const Image& frame,
                             const std::string& video_path) {
  if (d.width != frame.width || d.height != frame.height)
    throw file_error(drawing_path, "drawing is " + std::to_string(d.width) + "x" + std::to_string(d.height) +
                                       " but the frames of " + video_path + " are " + std::to_string(frame.width) +
                                       "x" + std::to_string(frame.height));
}

Drawing first_frame_drawing(const Drawing& rough, const Image& first, bool snap, TrackOptions& options) {
  const SnapOptions s;
  options.sigma = snap_sigma(first, s);
  return snap ? snap_drawing(edge_image(first, options.sigma), rough, s) : rough;
}

TrackReport run_track_job(const TrackJob& job, const std::function<void(int, int)>& progress,
                          const gpu::Context* device) {
  check_output_path(job.output, ".json", "the output motion");
  if (job.range.first < 0) throw UserError("--first must be 0 or more");
  if (job.range.last >= 0 && job.range.last < job.range.first) throw UserError("--last comes before --first");
  TrackReport rep;
  auto t0 = Clock::now();
  const Drawing rough = read_drawing(job.drawing);
  FrameSource source = FrameSource::open(job.video, job.range);
  Frame frame;
  if (!source.next(frame)) throw file_error(job.video, "no frames in the range");
  check_drawing_on_frames(rough, job.drawing, frame.image, job.video);
  rep.width = frame.image.width;
  rep.height = frame.image.height;
  rep.fps = source.fps();
  rep.decode_ms += ms_since(t0);

  t0 = Clock::now();
  std::optional<gpu::Context> own;
  if (job.on_device && !device) device = &own.emplace();
  rep.device_ms = ms_since(t0);

  t0 = Clock::now();
  TrackOptions opt = job.options;
  const Drawing first = first_frame_drawing(rough, frame.image, job.snap_first, opt);
  const std::unique_ptr<CurveTracker> tracker_owner =
      make_tracker(first, frame.image, opt, job.on_device ? device : nullptr);
  CurveTracker& tracker = *tracker_owner;
  Motion motion;
  motion.width = rep.width;
  motion.height = rep.height;
  motion.fps = rep.fps;
  motion.frames.push_back(motion_frame(tracker.current(), frame.index));
  rep.track_ms += ms_since(t0);
  OverlayOut overlay(job.overlay, rep.width, rep.height, rep.fps, opt.min_confidence);
  overlay.add(frame.image, tracker.current(), frame.index);
  rep.frames = 1;
  const int expected = source.frame_count_hint();
  if (progress) progress(rep.frames, expected);
  for (;;) {
    t0 = Clock::now();
    const bool more = source.next(frame);
    rep.decode_ms += ms_since(t0);
    if (!more) break;
    t0 = Clock::now();
    motion.frames.push_back(motion_frame(tracker.step(frame.image), frame.index));
    rep.track_ms += ms_since(t0);
    overlay.add(frame.image, tracker.current(), frame.index);
    ++rep.frames;
    if (progress) progress(rep.frames, expected);
  }

  t0 = Clock::now();
  overlay.close();
  write_motion(job.output, motion);
  rep.write_ms = ms_since(t0);
  return rep;
}

}  // namespace rw
