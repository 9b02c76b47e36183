// rotowarp bench track: frames per second of the tracker, split into decode, flow, matching
// and the snake. Without --video it tracks the bundled astronaut moving on a 720×528 canvas,
// made in memory (no decoding); with --video, the video's own frames and a drawing of its first.
#include <cmath>
#include <cstdio>

#include "app/bench_timing.h"
#include "app/commands.h"
#include "drawing/drawing_io.h"
#include "image/image_io.h"
#include "snap/edge_image.h"
#include "snap/snap_job.h"
#include "track/tracker.h"
#include "io/user_error.h"
#include "video/frame_source.h"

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

}  // namespace

void add_bench_track_command(CLI::App& bench) {
  auto* cmd = bench.add_subcommand("track", "Benchmark the tracker: frames per second, split by stage");
  static std::string video, drawing_path;
  static int frames = 60;
  static bool refine = false;
  cmd->add_option("--video", video, "Track this video (with --drawing) instead of the built-in 720x528 sequence");
  cmd->add_option("--drawing", drawing_path, "Drawing of the video's first frame");
  cmd->add_option("--frames", frames, "Frames to track")->capture_default_str()->check(CLI::Range(2, 100000));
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
      for (int k = 0; k < frames; ++k) sequence.push_back(moving_astronaut(face, k));
    } else {
      if (drawing_path.empty()) throw UserError("bench track --video needs --drawing");
      d = read_drawing(drawing_path);
      FrameSource src = FrameSource::open(video, FrameRange{0, frames - 1});
      Frame f;
      const auto t0 = BenchClock::now();
      while (src.next(f)) sequence.push_back(f.image);
      decode_ms = ms_since(t0);
    }
    check_same_canvas(d, sequence.front().width, sequence.front().height, video.empty() ? "the drawing" : drawing_path);
    const SnapOptions snap;
    TrackOptions opt;
    opt.sigma = snap_sigma(sequence.front(), snap);
    opt.refine = refine;
    const Drawing first = snap_drawing(edge_image(sequence.front(), opt.sigma), d, snap);
    size_t points = 0;
    for (const Curve& c : first.curves) points += c.points.size();
    Tracker tracker(first, sequence.front(), opt);
    const auto t0 = BenchClock::now();
    for (size_t k = 1; k < sequence.size(); ++k) tracker.step(sequence[k]);
    const double total = ms_since(t0);
    const TrackTimings& t = tracker.timings();
    const double n = double(t.steps);
    std::printf("track %dx%d, %zu curves, %zu points, %d frame steps, one thread%s\n", sequence.front().width,
                sequence.front().height, first.curves.size(), points, t.steps, video.empty() ? " (frames made in memory)" : "");
    if (!video.empty()) std::printf("  decode:                %8.2f ms a frame\n", decode_ms / double(sequence.size()));
    std::printf("  gray:                  %8.2f ms a frame\n", t.gray_ms / n);
    std::printf("  flow (Horn-Schunck):   %8.2f ms a frame\n", t.flow_ms / n);
    std::printf("  block matching:        %8.2f ms a frame\n", t.match_ms / n);
    std::printf("  snake:                 %8.2f ms a frame\n", t.snake_ms / n);
    std::printf("  all:                   %8.2f ms a frame, %.1f frames/s   (target 30)\n", total / n,
                1000.0 * n / (total + decode_ms * n / double(sequence.size())));
  });
}

}  // namespace rw::app
