// rotowarp bench animate: what `animate` costs per frame from a stored motion, stage by stage (the
// job's own timers: animate/animate_job.h), at each output size and at 7680×4320; and what the
// head's pose, the expression and the fold guard add to a frame: the same motion rendered with
// them (--pose still, the default, and --pose follow) against without (--pose absolute
// --allow-folds), in the same run. By default the motion is the synthetic drive of the bundled
// astronaut with a head that turns, scales and moves on top of its expression, onto herself.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

#include "animate/animate_job.h"
#include "animate/synthetic_drive.h"
#include "app/commands.h"
#include "drawing/drawing_io.h"
#include "gpu/context.h"
#include "io/user_error.h"

namespace rw::app {

namespace {

struct Stages {
  double read = 0, retarget = 0, pose = 0, solve = 0, guard = 0, warp = 0, encode = 0, total = 0;
};

// Per frame, from the job's report.
Stages per_frame(const AnimateReport& r) {
  const double n = std::max(1, r.rendered);
  return {r.decode_ms / n, r.retarget_ms / n, r.pose_ms / n, r.solve_ms / n, r.guard_ms / n,
          r.warp_ms / n,   r.encode_ms / n,   r.total_ms / n};
}

// The run whose total is the median of `repeat`.
Stages median_run(const gpu::Context& ctx, const AnimateJob& job, int repeat, int& limited) {
  std::vector<Stages> runs;
  for (int k = 0; k < repeat; ++k) {
    const AnimateReport r = run_animate_job(ctx, job);
    limited = r.limited;
    runs.push_back(per_frame(r));
  }
  std::sort(runs.begin(), runs.end(), [](const Stages& a, const Stages& b) { return a.total < b.total; });
  return runs[runs.size() / 2];
}

void print(const char* what, int w, int h, const Stages& s, int limited) {
  std::printf("%-26s %5dx%-5d | %7.2f fps | read %6.2f  retarget %6.2f  pose %6.2f  solve %7.2f  fold guard %6.2f  "
              "warp %7.2f  encode %7.2f | %8.2f ms a frame | %d limited\n",
              what, w, h, 1000 / s.total, s.read, s.retarget, s.pose, s.solve, s.guard, s.warp, s.encode, s.total,
              limited);
  std::fflush(stdout);
}

}  // namespace

void add_bench_animate_command(CLI::App& bench) {
  auto* cmd = bench.add_subcommand(
      "animate", "Benchmark animate from a stored motion: frames per second by stage, at each size and at 7680x4320");
  static std::string motion, target, target_drawing;
  static std::vector<int> sizes = {512, 1024};
  static int frames = 24, repeat = 3, frames_8k = 2;
  cmd->add_option("--motion", motion,
                  "A stored motion (*.motion.json; default: the synthetic drive of the bundled astronaut, its head "
                  "turning 6°, scaling 5 % and moving 10 px on top of its expression)");
  cmd->add_option("--target", target, "The target picture (default: the bundled astronaut)");
  cmd->add_option("--target-drawing", target_drawing, "The target's drawing (default: the bundled astronaut's)");
  cmd->add_option("--sizes", sizes, "Square output sizes, px, comma-separated")->delimiter(',')->capture_default_str()
      ->check(CLI::Range(16, 8192));
  cmd->add_option("--frames", frames, "Frames rendered per run (the motion's first ones)")->capture_default_str()
      ->check(CLI::Range(2, 100000));
  cmd->add_option("--repeat", repeat, "Runs per figure (the run of median total is printed)")->capture_default_str()
      ->check(CLI::Range(1, 100));
  cmd->add_option("--frames-8k", frames_8k, "Frames rendered at 7680x4320 (0: none)")->capture_default_str()
      ->check(CLI::Range(0, 1000));
  cmd->callback([] {
    const std::filesystem::path dir =
        std::filesystem::temp_directory_path() / ("rotowarp_bench_animate_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir);
    struct Cleanup {
      std::filesystem::path dir;
      ~Cleanup() {
        std::error_code e;
        std::filesystem::remove_all(dir, e);
      }
    } cleanup{dir};
    AnimateJob job;
    job.target = target.empty() ? std::string(ROTOWARP_ASSETS_DIR "/astronaut.png") : target;
    job.target_drawing = target_drawing.empty() ? std::string(ROTOWARP_ASSETS_DIR "/astronaut.drawing.json") : target_drawing;
    job.motion = motion;
    if (motion.empty()) {
      SyntheticDrive drive;
      drive.turn_degrees = 6;
      drive.scale = 0.05;
      drive.shift_x = 10;
      drive.shift_y = 6;
      drive.jaw_px = 8;
      drive.blink = 0.6;
      drive.brow_px = 3;
      job.motion = (dir / "drive.motion.json").string();
      write_motion(job.motion, drive.motion(read_drawing(job.target_drawing), frames, 24));
    }
    job.ignore_unmatched = true;
    job.last = frames - 1;
    job.output = (dir / "out.mp4").string();
    gpu::Context ctx;
    std::printf("animate from %s onto %s, %d frames a run, the median of %d runs; per frame, ms (retarget includes "
                "fitting the map once; read, the motion and the target)\n",
                motion.empty() ? "the synthetic drive" : motion.c_str(), job.target.c_str(), frames, repeat);
    for (const int size : sizes) {
      job.out_width = job.out_height = size;
      int limited = 0;
      AnimateJob bare = job;
      bare.pose.mode = PoseMode::Absolute;
      bare.allow_folds = true;
      const Stages plain = median_run(ctx, bare, repeat, limited);
      print("no pose, no fold guard", size, size, plain, limited);
      const Stages still = median_run(ctx, job, repeat, limited);
      print("--pose still (default)", size, size, still, limited);
      AnimateJob follow = job;
      follow.pose.mode = PoseMode::Follow;
      const Stages followed = median_run(ctx, follow, repeat, limited);
      print("--pose follow", size, size, followed, limited);
      // The whole frames' ratio moves by a few per cent from run to run on a shared machine; the
      // stages' own timers are the steadier figure.
      std::printf("  pose, expression and fold guard: %+.1f %% (still), %+.1f %% (follow) on the whole frame; in their "
                  "own stages %.2f ms (%.1f %%) and %.2f ms (%.1f %%) of a frame without them\n",
                  100 * (still.total / plain.total - 1), 100 * (followed.total / plain.total - 1), still.pose + still.guard,
                  100 * (still.pose + still.guard) / plain.total, followed.pose + followed.guard,
                  100 * (followed.pose + followed.guard) / plain.total);
    }
    if (frames_8k > 0) {
      job.out_width = 7680;
      job.out_height = 4320;
      job.last = std::min(frames, frames_8k) - 1;
      int limited = 0;
      const Stages s = median_run(ctx, job, 1, limited);
      print("--pose still, one run", 7680, 4320, s, limited);
      std::printf("  %.2f s a 7680x4320 frame\n", s.total / 1000);
    }
  });
}

}  // namespace rw::app
