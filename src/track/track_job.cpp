#include "track/track_job.h"

#include <algorithm>
#include <cstdio>
#include <memory>
#include <filesystem>
#include <optional>

#include "drawing/drawing_io.h"
#include "gpu/context.h"
#include "image/image_io.h"
#include "io/output_path.h"
#include "io/elapsed.h"
#include "io/user_error.h"
#include "retarget/head_pose.h"
#include "snap/edge_image.h"
#include "snap/snap_job.h"
#include "track/curve_shape.h"
#include "track/keyframe_tracking.h"
#include "track/track_overlay.h"
#include "video/video_writer.h"

namespace rw {

namespace {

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

MotionFrame motion_frame(const TrackedFrame& f, int index, bool confidence) {
  MotionFrame m;
  m.index = index;
  for (const Curve& c : f.curves) m.curves.push_back(Curve{c.name, false, false, c.points, {}});
  if (confidence) {
    for (const auto& c : f.confidence) {
      std::vector<double> v(c.size());
      for (size_t i = 0; i < c.size(); ++i) v[i] = std::clamp(c[i], 0.0, 1.0);
      m.confidence.push_back(std::move(v));
    }
    m.lost = f.lost;
  }
  return m;
}

namespace {

// A keyframe's drawing, held to the first frame's: on the frames' canvas, the same curves in the
// same order with the same point counts (a motion holds every curve in every frame).
Drawing read_keyframe(const Keyframe& k, const Drawing& first, const std::string& first_path, const Image& frame,
                      const std::string& video) {
  Drawing d = read_drawing(k.drawing);
  check_drawing_on_frames(d, k.drawing, frame, video);
  if (d.curves.size() != first.curves.size())
    throw file_error(k.drawing, std::to_string(d.curves.size()) + " curves, but " + first_path + " has " +
                                    std::to_string(first.curves.size()));
  for (size_t c = 0; c < d.curves.size(); ++c) {
    if (d.curves[c].name != first.curves[c].name)
      throw file_error(k.drawing, "curves[" + std::to_string(c) + "] is \"" + d.curves[c].name + "\", but \"" +
                                      first.curves[c].name + "\" in " + first_path);
    if (d.curves[c].points.size() != first.curves[c].points.size())
      throw file_error(k.drawing, "curve \"" + d.curves[c].name + "\" has " + std::to_string(d.curves[c].points.size()) +
                                      " points, but " + std::to_string(first.curves[c].points.size()) + " in " + first_path);
    d.curves[c].closed = first.curves[c].closed;
    d.curves[c].tear = first.curves[c].tear;
    d.curves[c].corners = first.curves[c].corners;
  }
  return d;
}

// The frames where some curve's mean confidence is under `threshold`, in runs.
std::vector<LowConfidence> low_confidence_runs(const Motion& m, double threshold) {
  std::vector<LowConfidence> runs;
  for (const MotionFrame& f : m.frames) {
    std::vector<std::string> low;
    for (size_t c = 0; c < f.confidence.size(); ++c) {
      if (f.confidence[c].empty()) continue;
      double mean = 0;
      for (double v : f.confidence[c]) mean += v;
      if (mean / double(f.confidence[c].size()) < threshold) low.push_back(f.curves[c].name);
    }
    if (low.empty()) continue;
    if (!runs.empty() && runs.back().last + 1 == f.index) {
      runs.back().last = f.index;
      for (const std::string& n : low)
        if (std::find(runs.back().curves.begin(), runs.back().curves.end(), n) == runs.back().curves.end())
          runs.back().curves.push_back(n);
    } else {
      runs.push_back({f.index, f.index, low});
    }
  }
  return runs;
}

}  // namespace

TrackedMotion track_motion(const TrackJob& job, const std::function<void(int, int)>& progress,
                           const gpu::Context* device) {
  if (job.range.first < 0) throw UserError("--first must be 0 or more");
  if (job.range.last >= 0 && job.range.last < job.range.first) throw UserError("--last comes before --first");
  TrackedMotion result;
  TrackReport& rep = result.report;
  Motion& motion = result.motion;
  auto t0 = Clock::now();
  const Drawing rough = read_drawing(job.drawing);
  if (!job.rigid.empty()) rigid_points(rough.curves, job.rigid);  // named curves that are not there: said now
  FrameSource source = FrameSource::open(job.video, job.range);
  Frame frame;
  if (!source.next(frame)) throw file_error(job.video, "no frames in the range");
  check_drawing_on_frames(rough, job.drawing, frame.image, job.video);
  // Keyframes, checked before anything is tracked.
  std::vector<std::pair<int, Drawing>> keys;
  for (const Keyframe& k : job.keyframes) {
    if (k.index <= frame.index)
      throw UserError("--keyframe " + std::to_string(k.index) + ": a keyframe must come after the first frame (" +
                      std::to_string(frame.index) + "), whose drawing is --drawing");
    if (job.range.last >= 0 && k.index > job.range.last)
      throw UserError("--keyframe " + std::to_string(k.index) + ": after --last " + std::to_string(job.range.last));
    for (const auto& [i, d] : keys)
      if (i == k.index) throw UserError("--keyframe " + std::to_string(k.index) + " is given twice");
    keys.emplace_back(k.index, read_keyframe(k, rough, job.drawing, frame.image, job.video));
  }
  std::sort(keys.begin(), keys.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  rep.width = frame.image.width;
  rep.height = frame.image.height;
  rep.fps = source.fps();
  rep.decode_ms += ms_since(t0);

  t0 = Clock::now();
  // The thesis' scheme block-matches on the device; the region tracker needs one only to align
  // its windows there (align_on_device).
  std::optional<gpu::Context> own;
  const bool wants_device =
      job.options.method == TrackMethod::Thesis || job.options.region.align_on_device;
  if (job.on_device && !device && wants_device) device = &own.emplace();
  rep.device_ms = ms_since(t0);

  t0 = Clock::now();
  TrackOptions opt = job.options;
  result.first = first_frame_drawing(rough, frame.image, job.snap_first, opt);
  const Drawing& first = result.first;
  const bool region = opt.method == TrackMethod::Region;
  const gpu::Context* match_device = job.on_device ? device : nullptr;
  motion.width = rep.width;
  motion.height = rep.height;
  motion.fps = rep.fps;
  rep.track_ms += ms_since(t0);
  OverlayOut overlay(job.overlay, rep.width, rep.height, rep.fps, opt.min_confidence);
  const int expected = source.frame_count_hint();
  // Whether frame f (a tracked frame) ends the motion: the region lost there, with --stop-at-loss.
  auto note_loss = [&](const TrackedFrame& f, int index) {
    if (f.lost && rep.lost_at < 0) rep.lost_at = index;
    if (!f.lost && rep.lost_at >= 0 && rep.found_again_at < 0) rep.found_again_at = index;
    return f.lost && job.stop_at_loss;
  };

  if (keys.empty()) {
    // Streaming: one pass forwards, a frame in memory at a time.
    t0 = Clock::now();
    const std::unique_ptr<CurveTracker> tracker = make_tracker(first, frame.image, opt, match_device);
    motion.frames.push_back(motion_frame(tracker->current(), frame.index, region));
    // The last two frames pushed, as tracked: a damaged one is mended from its neighbours.
    TrackedFrame before, previous = tracker->current();
    rep.track_ms += ms_since(t0);
    overlay.add(frame.image, tracker->current(), frame.index);
    rep.frames = 1;
    if (progress) progress(rep.frames, expected);
    for (;;) {
      t0 = Clock::now();
      const bool more = source.next(frame);
      rep.decode_ms += ms_since(t0);
      if (!more) break;
      t0 = Clock::now();
      const TrackedFrame& f = tracker->step(frame.image);
      rep.track_ms += ms_since(t0);
      if (f.previous_is_outlier && motion.frames.size() >= 2) {
        // The frame before was unlike both its neighbours (damaged or misplaced): mended as
        // the keyframe passes mend theirs, and reported.
        MotionFrame& bad = motion.frames.back();
        mend_from_neighbours(previous, before, f);
        bad = motion_frame(previous, bad.index, region);
        if (rep.lost_at == bad.index) rep.lost_at = -1, rep.found_again_at = -1;
        rep.outliers.push_back(bad.index);
      }
      if (note_loss(f, frame.index)) break;
      before = std::move(previous);
      previous = f;
      motion.frames.push_back(motion_frame(f, frame.index, region));
      overlay.add(frame.image, f, frame.index);
      ++rep.frames;
      if (progress) progress(rep.frames, expected);
    }
  } else {
    // Keyframes: the range is held in memory, each stretch between two keyframes tracked from
    // both ends and blended, the stretch after the last forwards.
    std::vector<Image> images{frame.image};
    std::vector<int> indices{frame.index};
    t0 = Clock::now();
    while (source.next(frame)) {
      images.push_back(frame.image);
      indices.push_back(frame.index);
    }
    rep.decode_ms += ms_since(t0);
    t0 = Clock::now();
    const int n = int(images.size());
    std::vector<std::pair<int, Drawing>> anchors{{0, first}};  // positions in `images`
    for (const auto& [index, d] : keys) {
      const int at = index - indices.front();
      if (at >= n || indices[size_t(at)] != index)
        throw UserError("--keyframe " + std::to_string(index) + ": " + job.video + " has no such frame in the range");
      anchors.emplace_back(at, d);
    }
    std::vector<TrackedFrame> tracked(static_cast<size_t>(n));
    int done = 0;
    const int work = [&] {
      int w = 0;
      for (size_t a = 0; a < anchors.size(); ++a)
        w += a + 1 < anchors.size() ? 2 * (anchors[a + 1].first - anchors[a].first - 1) : n - 1 - anchors[a].first;
      return w;
    }();
    auto tick = [&] {
      if (progress) progress(++done, work);
    };
    std::vector<KeyframeRef> all;
    for (const auto& [at, d] : anchors) all.push_back({at, &d});
    for (size_t a = 0; a < anchors.size(); ++a) {
      const auto& [at, d] = anchors[a];
      tracked[size_t(at)] = keyframe_frame(d.curves);
      const bool last = a + 1 == anchors.size();
      const int bt = last ? n : anchors[a + 1].first;
      const auto between =
          track_between(images, at, d, bt, last ? nullptr : &anchors[a + 1].second, opt, match_device, tick, all);
      for (size_t k = 0; k < between.size(); ++k) tracked[size_t(at + 1) + k] = between[k];
    }
    rep.track_ms += ms_since(t0);
    // Damaged frames, as in the streaming pass: the mean of the neighbours, no confidence (both
    // neighbours are tracked frames or keyframes here, as the passes run both ways).
    std::vector<int> mended = mend_outliers(tracked);
    for (int k = 0; k < n; ++k) {
      if (note_loss(tracked[size_t(k)], indices[size_t(k)])) break;
      motion.frames.push_back(motion_frame(tracked[size_t(k)], indices[size_t(k)], region));
      overlay.add(images[size_t(k)], tracked[size_t(k)], indices[size_t(k)]);
      ++rep.frames;
    }
    // Named only where they are in the motion (--stop-at-loss may end it before them).
    for (int k : mended)
      if (k < rep.frames) rep.outliers.push_back(indices[size_t(k)]);
  }
  if (region) rep.low_confidence = low_confidence_runs(motion, opt.min_confidence);
  HeadPoseOptions pose;
  pose.rigid = job.rigid;
  rep.pose = add_head_poses(motion, pose);
  t0 = Clock::now();
  overlay.close();
  rep.write_ms = ms_since(t0);
  return result;
}

TrackReport run_track_job(const TrackJob& job, const std::function<void(int, int)>& progress,
                          const gpu::Context* device) {
  check_output_path(job.output, ".json", "the output motion");
  TrackedMotion t = track_motion(job, progress, device);
  const auto t0 = Clock::now();
  write_motion(job.output, t.motion);
  t.report.write_ms += ms_since(t0);
  return t.report;
}

}  // namespace rw
