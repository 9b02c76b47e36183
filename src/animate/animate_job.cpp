#include "animate/animate_job.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>

#include "animate/contact_sheet.h"
#include "animate/frame_renderer.h"
#include "animate/frame_record.h"
#include "drawing/drawing_io.h"
#include "gpu/context.h"
#include "image/flo.h"
#include "image/image_io.h"
#include "io/output_path.h"
#include "io/elapsed.h"
#include "io/user_error.h"
#include "retarget/reference_frame.h"
#include "track/track_job.h"
#include "video/frame_source.h"
#include "video/video_writer.h"


namespace rw {

namespace {


// Bumped whenever a change makes the same inputs render other bytes, so that --resume does not
// keep frames an older build made.
constexpr const char* kRecipeVersion = "rotowarp.animate/3";  // 2: --pose still and the fold guard; 3: its constraints left out round folds

// Where the driver's curves come from, frame after frame.
class Driver {
 public:
  virtual ~Driver() = default;
  // The next frame: its index, its curves and (for a video) its picture. False after the last.
  virtual bool next(int& index, std::vector<Curve>& curves, const Image*& picture) = 0;

  Drawing frame0;           // the driver's frame 0, with the flags the map needs
  std::string frame0_path;  // the file it came from, for messages
  bool pose_removed = false;  // the curves given are the expression alone (PoseTransfer)
  int reference = -1;  // the frame --reference auto picked
  // Where the pose is taken out: the head's pose of the frame given (from the driver's first
  // frame) and of the reference frame, for --pose follow.
  Affine2 head, reference_head;
  std::vector<Curve> shown;  // the frame's curves as tracked, head motion and all (the contact sheet's)
  int first_index = 0, last_index = -1;  // −1: not known
  double fps = 25;
  double decode_ms = 0, track_ms = 0;
  double pose_ms = 0;  // taking the head's pose out (and finding --reference auto's frame)
};

class MotionDriver : public Driver {
 public:
  // The map is fitted on the motion's first frame as it is; what the frames carry is the motion
  // as `transfer` says (the expression alone, by default).
  MotionDriver(const std::string& path, const Drawing& target, const PoseTransfer& transfer) : motion_(read_motion(path)) {
    if (motion_.frames.empty()) throw file_error(path, "no frames");
    frame0 = motion_frame_drawing(motion_, motion_.frames.front(), target);
    frame0_path = path;
    take_range();
    take(std::move(motion_), transfer, target);
  }
  bool next(int& index, std::vector<Curve>& curves, const Image*& picture) override {
    if (at_ >= motion_.frames.size()) return false;
    index = motion_.frames[at_].index;
    curves = motion_.frames[at_].curves;
    shown = as_tracked_.frames[at_].curves;
    if (!poses_.empty()) head = poses_[at_];
    picture = nullptr;
    ++at_;
    return true;
  }

 protected:
  MotionDriver() = default;  // for a motion tracked here (KeyframedVideoDriver)
  // The motion as tracked (kept for the contact sheet) and as `transfer` passes it on, with
  // --reference auto's frame found against the target.
  void take(Motion tracked, const PoseTransfer& transfer, const Drawing& target) {
    const auto t0 = Clock::now();
    pose_removed = removes_pose(tracked.frames.front().curves, transfer);
    PoseTransfer t = transfer;
    if (t.auto_reference && t.takes_pose_out()) {
      reference = t.reference = reference_like_target(tracked, target);
      t.auto_reference = false;
    }
    TransferredMotion expression = transferred_motion(tracked, t);
    motion_ = std::move(expression.motion);
    if (pose_removed && t.mode == PoseMode::Follow) {
      poses_ = std::move(expression.poses);
      reference_head = poses_[expression.reference];
    }
    as_tracked_ = std::move(tracked);
    pose_ms += ms_since(t0);
  }
  void take_range() {
    first_index = motion_.frames.front().index;
    last_index = motion_.frames.back().index;
    fps = motion_.fps;
  }
  Motion motion_, as_tracked_;
  std::vector<Affine2> poses_;  // as_tracked_'s, for --pose follow

 private:
  size_t at_ = 0;
};

class VideoDriver : public Driver {
 public:
  VideoDriver(const gpu::Context& ctx, const AnimateJob& job, int last) {
    const Drawing rough = read_drawing(job.source_drawing);
    auto t0 = Clock::now();
    source_.emplace(FrameSource::open(job.video, FrameRange{0, last}));
    if (!source_->next(frame_)) throw file_error(job.video, "no frames");
    decode_ms += ms_since(t0);
    check_drawing_on_frames(rough, job.source_drawing, frame_.image, job.video);
    t0 = Clock::now();
    TrackOptions opt = job.track;
    frame0 = first_frame_drawing(rough, frame_.image, job.snap_first, opt);
    tracker_ = make_tracker(frame0, frame_.image, opt, &ctx);
    track_ms += ms_since(t0);
    frame0_path = job.source_drawing;
    // The expression alone, frame by frame: each frame's curves brought back from the pose of
    // the first frame's rigid points (its reference; another one needs the range tracked first,
    // KeyframedVideoDriver).
    pose_removed = removes_pose(frame0.curves, job.pose);
    if (pose_removed) {
      head_ = job.pose.head;
      rigid_ = rigid_points(frame0.curves, head_.rigid);
    }
    fps = source_->fps();
    const int hint = source_->frame_count_hint();
    if (hint > 0) last_index = last >= 0 ? std::min(last, hint - 1) : hint - 1;
  }
  bool next(int& index, std::vector<Curve>& curves, const Image*& picture) override {
    if (started_) {
      const auto t0 = Clock::now();
      const bool more = source_->next(frame_);
      decode_ms += ms_since(t0);
      if (!more) return false;
      const auto t1 = Clock::now();
      tracker_->step(frame_.image);
      track_ms += ms_since(t1);
    }
    started_ = true;
    index = frame_.index;
    curves = tracker_->current().curves;
    shown = curves;
    if (pose_removed) {
      const auto t0 = Clock::now();
      head = fit_head_pose(frame0.curves, curves, rigid_, head_).pose;
      const Affine2 back = head.inverse();
      for (Curve& c : curves)
        for (glm::dvec2& p : c.points) p = back(p);
      pose_ms += ms_since(t0);
    }
    picture = &frame_.image;
    return true;
  }

 private:
  HeadPoseOptions head_;
  std::vector<RigidPoint> rigid_;
  std::optional<FrameSource> source_;
  std::unique_ptr<CurveTracker> tracker_;
  Frame frame_;
  bool started_ = false;
};

// A video tracked with keyframes (`animate --keyframe`), or whose --reference is not its first
// frame: the passes between keyframes run both ways, and the reference may come after the first
// frame rendered, so the range is tracked whole first (track_motion, as `track --keyframe`), then rendered
// frame by frame with the video decoded again beside it for the contact sheet's pictures.
class KeyframedVideoDriver : public MotionDriver {
 public:
  KeyframedVideoDriver(const gpu::Context& ctx, const AnimateJob& job, int last, const Drawing& target,
                       const std::function<void(int, int)>& progress) {
    TrackJob t;
    t.video = job.video;
    t.drawing = job.source_drawing;
    t.keyframes = job.keyframes;
    t.range = FrameRange{0, last};
    t.snap_first = job.snap_first;
    t.options = job.track;
    const auto t0 = Clock::now();
    TrackedMotion tracked = track_motion(t, progress, &ctx);
    decode_ms += tracked.report.decode_ms;
    track_ms += ms_since(t0) - tracked.report.decode_ms;
    take(std::move(tracked.motion), job.pose, target);
    frame0 = std::move(tracked.first);
    frame0_path = job.source_drawing;
    take_range();
    source_.emplace(FrameSource::open(job.video, FrameRange{0, last}));
  }
  bool next(int& index, std::vector<Curve>& curves, const Image*& picture) override {
    if (!MotionDriver::next(index, curves, picture)) return false;
    const auto t0 = Clock::now();
    if (!source_->next(frame_)) return false;
    decode_ms += ms_since(t0);
    picture = &frame_.image;
    return true;
  }

 private:
  std::optional<FrameSource> source_;
  Frame frame_;
};

// The "A:B" range against what the driver holds.
void check_range(const AnimateJob& job, const Driver& d, const std::string& driver_path) {
  if (job.first < 0) throw UserError("--frames: the first frame must be 0 or more");
  if (job.last >= 0 && job.last < job.first) throw UserError("--frames: the last frame comes before the first");
  if (d.last_index < 0) return;  // a video that does not say its length: checked as it ends
  const std::string holds =
      driver_path + " holds frames " + std::to_string(d.first_index) + " to " + std::to_string(d.last_index);
  if (job.first > d.last_index || (job.last >= 0 && job.last > d.last_index) || (job.last >= 0 && job.last < d.first_index))
    throw UserError("--frames " + std::to_string(job.first) + ":" + (job.last >= 0 ? std::to_string(job.last) : "") +
                    " is outside the driver: " + holds);
}

void output_size(const AnimateJob& job, int w, int h, int& ow, int& oh) {
  if (job.scale < 0 || !std::isfinite(job.scale)) throw UserError("--scale must be a positive number");
  if ((job.out_width > 0) != (job.out_height > 0)) throw UserError("--size needs both a width and a height");
  if (job.out_width > 0 && job.scale > 0) throw UserError("--size and --scale are one or the other");
  ow = w;
  oh = h;
  if (job.out_width > 0) {
    ow = job.out_width;
    oh = job.out_height;
  } else if (job.scale > 0) {
    ow = std::max(1, int(std::lround(w * job.scale)));
    oh = std::max(1, int(std::lround(h * job.scale)));
  }
  const ImageLimits& limits = ImageLimits::process_default();
  if (ow > limits.max_side || oh > limits.max_side || int64_t(ow) * oh > limits.max_pixels)
    throw UserError("the output of " + std::to_string(ow) + "x" + std::to_string(oh) + " is over the limit of " +
                    std::to_string(limits.max_side) + " px a side and " + std::to_string(limits.max_pixels) + " pixels");
}

void add_drawing(RecipeHash& h, const Drawing& d) {
  h.add(int64_t(d.width));
  h.add(int64_t(d.height));
  for (const Curve& c : d.curves) {
    h.add(c.name);
    h.add(int64_t(c.closed) * 2 + int64_t(c.tear));
    h.add(int64_t(c.points.size()));
    for (const glm::dvec2& p : c.points) h.add(p);
  }
}

}  // namespace

AnimateReport run_animate_job(const gpu::Context& ctx, const AnimateJob& job,
                              const std::function<void(int, int)>& progress,
                              const std::function<void(int, int)>& track_progress) {
  const auto start = Clock::now();
  // The arguments, before any file is read.
  const bool from_motion = !job.motion.empty();
  if (from_motion && (!job.video.empty() || !job.source_drawing.empty()))
    throw UserError("--motion replaces --video and --source-drawing: give one or the other");
  if (!from_motion && (job.video.empty() || job.source_drawing.empty()))
    throw UserError("give --video with --source-drawing, or --motion");
  if (from_motion && !job.keyframes.empty())
    throw UserError("--keyframe corrects the tracking of --video; a --motion is tracked already (track it again with "
                    "`rotowarp track --keyframe`)");
  const bool to_video = lower_extension(job.output) == ".mp4";
  if (to_video) {
    check_output_path(job.output, ".mp4", "the output video");
    if (job.resume) throw UserError(job.output + ": --resume needs a folder of PNG frames as the output (a video is one file)");
  } else {
    if (!lower_extension(job.output).empty() && lower_extension(job.output) != ".")
      throw file_error(job.output, "the output must be a .mp4 video or a folder (for numbered PNG frames)");
    check_output_folder(job.output, "the output");
  }
  if (!job.contact_sheet.empty()) check_output_path(job.contact_sheet, ".png", "the contact sheet");
  if (!job.motion_out.empty()) check_output_path(job.motion_out, ".json", "--motion-out");
  if (!job.flow_out.empty()) {
    if (!lower_extension(job.flow_out).empty() && lower_extension(job.flow_out) != ".")
      throw file_error(job.flow_out, "--flow-out is a folder (for numbered .flo fields)");
    check_output_folder(job.flow_out, "--flow-out");
  }
  job.solve.check();
  if (job.smooth && !(job.smoothing.min_cutoff > 0 && std::isfinite(job.smoothing.min_cutoff) && job.smoothing.beta >= 0 &&
                      std::isfinite(job.smoothing.beta)))
    throw UserError("--smooth-cutoff must be a positive number of Hz and --smooth-beta a number >= 0");

  AnimateReport rep;
  auto t0 = Clock::now();
  const Image target_image = load_image(job.target);
  const Drawing target = read_drawing(job.target_drawing);
  check_same_canvas(target, target_image.width, target_image.height, job.target_drawing);
  int ow = 0, oh = 0;
  output_size(job, target_image.width, target_image.height, ow, oh);
  rep.width = ow;
  rep.height = oh;

  std::unique_ptr<Driver> driver;
  // A reference other than the video's first frame needs the range tracked before the first
  // frame is rendered, as keyframes do.
  const bool whole_range =
      !job.keyframes.empty() || (job.pose.takes_pose_out() && (job.pose.reference >= 0 || job.pose.auto_reference));
  if (from_motion)
    driver = std::make_unique<MotionDriver>(job.motion, target, job.pose);
  else if (whole_range)
    driver = std::make_unique<KeyframedVideoDriver>(ctx, job, job.last, target, track_progress);
  else
    driver = std::make_unique<VideoDriver>(ctx, job, job.last);
  const std::string driver_path = from_motion ? job.motion : job.video;
  check_range(job, *driver, driver_path);
  rep.fps = driver->fps;
  rep.pose_removed = driver->pose_removed;
  rep.reference = driver->reference;
  // Reading the files; what the driver timed itself (its first frame decoded, tracked, its pose
  // taken out) is added from its own figures at the end.
  rep.decode_ms += ms_since(t0) - driver->decode_ms - driver->track_ms - driver->pose_ms;

  // The map, and the curves it carries: those of the driver that the target has too.
  t0 = Clock::now();
  RenderSettings settings;
  settings.solve = job.solve;
  settings.controls = job.controls;
  settings.cross = job.cross;
  settings.cross.ignore_unmatched = job.ignore_unmatched;
  settings.folds.on = !job.allow_folds;
  FrameRenderer renderer(ctx, driver->frame0, driver->frame0_path, target_image, target, job.target_drawing, ow, oh,
                         settings);
  const std::vector<std::string>& keep = renderer.kept();
  for (const Curve& c : driver->frame0.curves)
    if (std::find(keep.begin(), keep.end(), c.name) == keep.end()) rep.dropped.push_back(c.name);
  // --pose follow: the driver's pose carried onto the target's head.
  const bool follow = driver->pose_removed && job.pose.mode == PoseMode::Follow;
  HeadCarry carry;
  if (follow) carry = head_carry(driver->frame0.curves, rigid_points(driver->frame0.curves, job.pose.head.rigid), renderer.map());
  rep.retarget_ms += ms_since(t0);

  // What every frame's recipe shares.
  RecipeHash base;
  base.add(std::string(kRecipeVersion));
  base.add(ctx.device_name());
  base.add(std::span<const uint8_t>(renderer.source().rgba));
  add_drawing(base, renderer.from());
  base.add(int64_t(job.solve.grid));
  base.add(job.solve.beta);
  base.add(job.solve.spacing);
  base.add(int64_t(job.solve.pin_border));
  // Whatever else changes the field changes the frame: a render resumed with other settings
  // renders its frames again.
  base.add(job.solve.tolerance);
  base.add(job.solve.composite);
  base.add(int64_t(job.solve.polylines));
  if (job.allow_folds) base.add(std::string("allow-folds"));  // the guard's frames are the default's

  const int last = job.last >= 0 ? job.last : driver->last_index;
  const int total = last >= 0 ? std::max(0, last - std::max(job.first, driver->first_index) + 1) : -1;
  std::vector<int> sheet_frames = job.sheet_frames;
  if (!job.contact_sheet.empty() && sheet_frames.empty()) {
    if (last < 0) throw UserError("--contact-sheet: " + driver_path + " does not say how many frames it has; give --frames A:B");
    sheet_frames = evenly_spaced_frames(std::max(job.first, driver->first_index), last);
  }
  if (!job.contact_sheet.empty() && last >= 0) {
    // A frame the render never reaches would leave a hole, or no sheet at all.
    const int first = std::max(job.first, driver->first_index);
    for (const int k : sheet_frames)
      if (k < first || k > last)
        throw UserError("--sheet-frames: frame " + std::to_string(k) + " is not among the frames rendered (" +
                        std::to_string(first) + "-" + std::to_string(last) + ")");
  }

  std::optional<VideoWriter> video;
  if (to_video) {
    video.emplace(VideoWriter::open(job.output, ow, oh, driver->fps));
  } else {
    make_output_folder(job.output, "the output");
    if (job.resume) remove_stale_temporaries(job.output);
  }

  if (!job.flow_out.empty()) make_output_folder(job.flow_out, "--flow-out");
  Motion rendered{target.width, target.height, driver->fps, {}};
  Image out = Image::blank(ow, oh);
  ContactSheet sheet;
  int done = 0, index = 0, seen_last = -1;
  std::vector<Curve> curves;
  const Image* picture = nullptr;
  std::optional<OneEuroCurves> smoother;
  if (job.smooth) smoother.emplace(job.smoothing, driver->fps);
  while (driver->next(index, curves, picture)) {
    seen_last = index;
    if (smoother) curves = smoother->filter(curves);
    if (index < job.first) continue;
    if (last >= 0 && index > last) break;
    t0 = Clock::now();
    const std::vector<Curve> a = renderer.target_curves(curves);
    const Drawing to = renderer.on_output(a);
    RecipeHash recipe = base;
    add_drawing(recipe, to);
    rep.retarget_ms += ms_since(t0);
    t0 = Clock::now();
    HeadMove move;
    if (follow) {
      move = carry_pose(carry, driver->head, driver->reference_head, job.pose.follow);
      recipe.add(move.angle);
      recipe.add(move.scale);
      recipe.add(move.shift);
      recipe.add(move.centre);
    }
    rep.pose_ms += ms_since(t0);
    const std::string hash = recipe.hex();

    // A frame resumed is not solved again: its field and guarded curves are not known here.
    std::vector<Curve> shown = a;  // where the frame shows the target's curves
    const bool skip = job.resume && (job.motion_out.empty() && job.flow_out.empty()) && frame_is_done(job.output, index, hash);
    if (skip) {
      ++rep.skipped;
      if (std::find(sheet_frames.begin(), sheet_frames.end(), index) != sheet_frames.end())
        out = load_image(frame_png_path(job.output, index));
    } else {
      renderer.render(to, out, move);
      const FoldGuard& g = renderer.settings().folds;
      rep.least_det = std::min(rep.least_det, renderer.last_min_det());
      if (renderer.last_min_det() < g.margin) ++rep.under_margin;
      if (renderer.last_left_out() > 0) {
        ++rep.relaxed;
        rep.most_left_out = std::max(rep.most_left_out, renderer.last_left_out());
      }
      if (renderer.last_limit() < 1 || renderer.last_head_limit() < 1) {
        ++rep.limited;
        rep.least_limit = std::min(rep.least_limit, renderer.last_limit());
        rep.least_head_limit = std::min(rep.least_head_limit, renderer.last_head_limit());
      }
      if (!g.on && renderer.last_min_det() <= 0) ++rep.folded;
      // The curves the kept field was solved towards, the rest moved by the guard's factor, then
      // the head's move at its factor.
      scale_motion(renderer.rest(), shown, renderer.last_limit());
      shown = renderer.followed(std::move(shown), move, renderer.last_head_limit());
      t0 = Clock::now();
      if (!job.motion_out.empty()) rendered.frames.push_back(MotionFrame{index, shown});
      if (!job.flow_out.empty())
        write_flo(frame_flo_path(job.flow_out, index), ow, oh, renderer.last_field().per_pixel(ow, oh));
      if (video) {
        video->write(out);
      } else {
        save_png(frame_png_path(job.output, index), out);
        record_frame(job.output, index, hash);
      }
      rep.encode_ms += ms_since(t0);
      ++rep.rendered;
    }
    if (std::find(sheet_frames.begin(), sheet_frames.end(), index) != sheet_frames.end())
      sheet.add_column(picture, driver->frame0.width, driver->frame0.height, driver->shown, target_image, shown, out);
    ++done;
    if (progress) progress(done, total);
  }
  if (last >= 0 && seen_last < last)
    throw file_error(driver_path, "ended at frame " + std::to_string(seen_last) + ", before frame " + std::to_string(last) +
                                      " (the frames before it are written)");
  t0 = Clock::now();
  if (!job.motion_out.empty() && !rendered.frames.empty()) write_motion(job.motion_out, rendered);
  if (video) video->close();
  if (!job.contact_sheet.empty() && !sheet.empty()) {
    save_png(job.contact_sheet, sheet.compose());
    rep.sheet_written = true;
  }
  rep.encode_ms += ms_since(t0);
  rep.decode_ms += driver->decode_ms;
  rep.track_ms += driver->track_ms;
  rep.pose_ms += driver->pose_ms;
  rep.solve_ms = renderer.solve_ms();
  rep.solves = renderer.solve_tally();
  rep.pose_ms += renderer.follow_ms();
  rep.guard_ms = renderer.guard_ms();
  rep.warp_ms = renderer.warp_ms();
  rep.total_ms = ms_since(start);
  return rep;
}

}  // namespace rw
