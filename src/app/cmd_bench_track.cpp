// rotowarp bench track: frames per second of the trackers over the same frames: the thesis'
// scheme split into decode, flow, matching and the snake, with block matching on the CPU and on
// the device; the region tracker (the default) split into its pyramid, prepass, refinement and
// shape. Without
// --video it tracks the bundled astronaut moving on a 720×528 canvas, encoded to a temporary
// H.264 file first so that decoding is measured as `track` does it; with --video, the video's
// own frames and a drawing of its first.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <unistd.h>

#include "app/bench_timing.h"
#include "app/commands.h"
#include "drawing/drawing_io.h"
#include "image/image_io.h"
#include "snap/edge_image.h"
#include "snap/snap_job.h"
#include "track/tracker.h"
#include "io/parallel_for.h"
#include "io/user_error.h"
#include "gpu/context.h"
#include "gpu/kernels/patch_align.h"
#include "image/gray_frame.h"
#include "track/region_tracker.h"
#include "video/frame_source.h"
#include "video/video_writer.h"

namespace rw::app {

namespace {

// The astronaut at (104, 8) on a 720×528 gray canvas, moved by a smooth wobble of up to 3 px.
Image moving_astronaut(const Image& face, int k) {
  Image out = Image::blank(720, 528);
  const double dx = 3 * std::sin(k * 0.21), dy = 2 * std::sin(k * 0.13 + 1);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) {
      const double sx = x - 104 - dx, sy = y - 8 - dy;
      uint8_t* o = out.pixel(x, y);
      if (sx < 0 || sy < 0 || sx > face.width - 1 || sy > face.height - 1) {
        o[0] = o[1] = o[2] = 128;
        o[3] = 255;
        continue;
      }
      const int x0 = std::min(int(sx), face.width - 2), y0 = std::min(int(sy), face.height - 2);
      const double fx = sx - x0, fy = sy - y0;
      for (int c = 0; c < 4; ++c)
        o[c] = uint8_t(std::lround((1 - fy) * ((1 - fx) * face.pixel(x0, y0)[c] + fx * face.pixel(x0 + 1, y0)[c]) +
                                   fy * ((1 - fx) * face.pixel(x0, y0 + 1)[c] + fx * face.pixel(x0 + 1, y0 + 1)[c])));
    }
  return out;
}

// Frames decoded one by one, as `track` reads them; the time is decoding alone.
std::vector<Image> decode(const std::string& path, int frames, double& decode_ms) {
  FrameSource src = FrameSource::open(path, FrameRange{0, frames - 1});
  std::vector<Image> out;
  Frame f;
  const auto t0 = BenchClock::now();
  while (src.next(f)) out.push_back(f.image);
  decode_ms = ms_since(t0);
  return out;
}

struct TrackRun {
  TrackTimings t;   // from the second step on: the first compiles the device's pipeline
  double wall_ms = 0;
};

TrackRun track(const Drawing& first, const std::vector<Image>& frames, const TrackOptions& opt,
               const gpu::Context* device) {
  const std::unique_ptr<CurveTracker> tracker = make_tracker(first, frames.front(), opt, device);
  tracker->step(frames[1]);
  const TrackTimings warm = tracker->timings();
  const auto t0 = BenchClock::now();
  for (size_t k = 2; k < frames.size(); ++k) tracker->step(frames[k]);
  TrackRun r;
  r.wall_ms = ms_since(t0);
  r.t = tracker->timings().since(warm);
  return r;
}

// The region tracker's keyframe alignments of one frame, as it asks for them: its corners,
// translation only, and every curve point's window, affine; each looked for in frame 2 where it
// was in the keyframe. Timed on one CPU thread and on the device, interleaved.
gpu::PatchAlignTiming time_keyframe_alignment(const gpu::Context& ctx, const Drawing& first,
                                              const std::vector<Image>& frames, size_t& corners, size_t& points) {
  const RegionTrackOptions o;
  const RegionTracker tracker(first, frames.front(), o);
  const GrayFrame key = to_gray(frames.front());
  const GrayPyramid next = make_pyramid(to_gray(frames[2]), o.pyramid_levels);
  std::vector<PatchRequest> corner, point;
  for (const glm::dvec2& p : tracker.corners()) corner.push_back({p, p, glm::dmat2(1.0)});
  const auto offsets = window_offsets(first.curves, o.point_radius);
  for (size_t c = 0; c < first.curves.size(); ++c)
    for (size_t i = 0; i < first.curves[c].points.size(); ++i) {
      const glm::dvec2 centre = first.curves[c].points[i] + offsets[c][i];
      point.push_back({centre, centre, glm::dmat2(1.0)});
    }
  corners = corner.size();
  points = point.size();
  PatchAlignOptions t = o.patch, a = o.patch;
  t.translation_only = true;
  a.radius = o.point_radius;
  const gpu::PatchAlignTiming ct = gpu::time_patch_align(ctx, key, corner, next, t);
  const gpu::PatchAlignTiming pt = gpu::time_patch_align(ctx, key, point, next, a);
  return {ct.cpu_ms + pt.cpu_ms, ct.device_ms + pt.device_ms, ct.realigned + pt.realigned};
}

}  // namespace

void add_bench_track_command(CLI::App& bench) {
  auto* cmd = bench.add_subcommand("track", "Benchmark the tracker: frames per second, split by stage");
  static std::string video, drawing_path;
  static int frames = 60;
  static bool refine = false;
  cmd->add_option("--video", video, "Track this video (with --drawing) instead of the built-in 720x528 sequence");
  cmd->add_option("--drawing", drawing_path, "Drawing of the video's first frame");
  cmd->add_option("--frames", frames, "Frames to track")->capture_default_str()->check(CLI::Range(3, 100000));
  cmd->add_flag("--refine", refine, "With the snake on every frame");
  cmd->callback([] {
    double decode_ms = 0;
    std::vector<Image> sequence;
    Drawing d;
    if (video.empty()) {
      const Image face = load_image(ROTOWARP_ASSETS_DIR "/astronaut.png");
      d = read_drawing(ROTOWARP_ASSETS_DIR "/astronaut.drawing.json");
      d.width = 720;
      d.height = 528;
      for (Curve& c : d.curves)
        for (glm::dvec2& p : c.points) p += glm::dvec2(104, 8);
      const std::string clip =
          (std::filesystem::temp_directory_path() / ("rotowarp-bench-track-" + std::to_string(getpid()) + ".mp4")).string();
      {
        VideoWriter w = VideoWriter::open(clip, 720, 528, 30);
        for (int k = 0; k < frames; ++k) w.write(moving_astronaut(face, k));
        w.close();
      }
      try {
        sequence = decode(clip, frames, decode_ms);
      } catch (...) {
        std::filesystem::remove(clip);
        throw;
      }
      std::filesystem::remove(clip);
    } else {
      if (drawing_path.empty()) throw UserError("bench track --video needs --drawing");
      d = read_drawing(drawing_path);
      sequence = decode(video, frames, decode_ms);
    }
    if (sequence.size() < 3) throw UserError("bench track needs a video of 3 frames or more");
    check_same_canvas(d, sequence.front().width, sequence.front().height, video.empty() ? "the drawing" : drawing_path);
    const SnapOptions snap;
    TrackOptions opt;
    opt.sigma = snap_sigma(sequence.front(), snap);
    opt.refine = refine;
    const Drawing first = snap_drawing(edge_image(sequence.front(), opt.sigma), d, snap);
    size_t points = 0, anchors = 0;
    for (const Curve& c : first.curves) {
      points += c.points.size();
      anchors += Tracker::anchors(c).size();
    }
    const gpu::Context ctx;
    opt.method = TrackMethod::Thesis;
    TrackOptions region = opt;
    region.method = TrackMethod::Region;
    TrackOptions flow_too = opt;
    flow_too.flow_on_device = true;
    // The three ways to run it over the same frames: all on the CPU, block matching (and the
    // refinement's edges) on the device (`track`'s default), the flow on the device too.
    const TrackRun runs[3] = {track(first, sequence, opt, nullptr), track(first, sequence, opt, &ctx),
                              track(first, sequence, flow_too, &ctx)};
    const double n = double(runs[0].t.steps), decode = decode_ms / double(sequence.size());
    std::printf("track %dx%d, %zu curves, %zu points (%zu block-matched), %d frame steps timed, one thread%s\n",
                sequence.front().width, sequence.front().height, first.curves.size(), points, anchors, runs[0].t.steps,
                video.empty() ? " (the built-in sequence, H.264)" : "");
    std::printf("  device: %s\n", ctx.device_name().c_str());
    std::printf("  ms a frame               all on the CPU   matching on the device   flow too\n");
    const auto row = [&](const char* label, auto value) {
      std::printf("  %-24s %8.2f         %8.2f                 %8.2f\n", label, value(runs[0]), value(runs[1]), value(runs[2]));
    };
    row("decode:", [&](const TrackRun&) { return decode; });
    row("gray:", [&](const TrackRun& r) { return r.t.gray_ms / n; });
    row("flow (Horn-Schunck):", [&](const TrackRun& r) { return r.t.flow_ms / n; });
    row("block matching:", [&](const TrackRun& r) { return r.t.match_ms / n; });
    row("snake:", [&](const TrackRun& r) { return r.t.snake_ms / n; });
    row("all, with decoding:", [&](const TrackRun& r) { return decode + r.wall_ms / n; });
    row("frames/s (target 30):", [&](const TrackRun& r) { return 1000.0 / (decode + r.wall_ms / n); });
    // The region tracker (`track`'s default): sparse work on the CPU's cores, or with its
    // keyframe alignments on the device (--align-on-device).
    TrackOptions region_device = region;
    region_device.region.align_on_device = true;
    const TrackRun regs[2] = {track(first, sequence, region, nullptr), track(first, sequence, region_device, &ctx)};
    const double m = double(regs[0].t.steps);
    std::printf("  the region tracker (track's default), its windows on %u threads: ms a frame\n", parallel_threads());
    std::printf("                           all on the CPU   alignments on the device\n");
    const auto region_row = [&](const char* label, auto value) {
      std::printf("  %-24s %8.2f         %8.2f\n", label, value(regs[0]), value(regs[1]));
    };
    region_row("decode:", [&](const TrackRun&) { return decode; });
    region_row("gray and pyramid:", [&](const TrackRun& r) { return r.t.pyramid_ms / m; });
    region_row("prepass (LK, RANSAC):", [&](const TrackRun& r) { return r.t.prepass_ms / m; });
    region_row("refine (keyframe):", [&](const TrackRun& r) { return r.t.refine_ms / m; });
    region_row("shape:", [&](const TrackRun& r) { return r.t.shape_ms / m; });
    region_row("all, with decoding:", [&](const TrackRun& r) { return decode + r.wall_ms / m; });
    region_row("frames/s (target 30):", [&](const TrackRun& r) { return 1000.0 / (decode + r.wall_ms / m); });
    // Its densest work, the keyframe alignments, held against the device kernel: the tracker
    // runs them where they measure faster (on lavapipe, the CPU; gpu/kernels/patch_align.cpp).
    size_t corners = 0, aligned_points = 0;
    const gpu::PatchAlignTiming pa = time_keyframe_alignment(ctx, first, sequence, corners, aligned_points);
    std::printf("  keyframe alignment of one frame (%zu corners, translation only; %zu points, affine), median of 21:\n",
                corners, aligned_points);
    std::printf("  %-24s %8.2f\n", "on the CPU, one thread:", pa.cpu_ms);
    std::printf("  %-24s %8.2f   (%.2fx the CPU's; %d windows redone on the host)\n", "on the device:", pa.device_ms,
                pa.device_ms / std::max(1e-9, pa.cpu_ms), pa.realigned);
  });
}

}  // namespace rw::app
