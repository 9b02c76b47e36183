// rotowarp bench preview: what the preview's interactive frames cost to solve, the figures its
// frame rate on a CPU device rests on. Each frame of the synthetic drive of the bundled astronaut
// is solved as the preview's interactive frames are (the interactive grid, warm-started from the
// frame before, the border pinned): on the host, as FrameRenderer::prefetch does, and on the
// device; and the host's system built both ways its coarsest level may be solved. The preview
// played frames this way until it played `animate`'s frames from its playback cache; its drags
// still solve so on the device.
#include <cstdio>
#include <vector>

#include "animate/frame_renderer.h"
#include "animate/synthetic_drive.h"
#include "app/bench_timing.h"
#include "app/commands.h"
#include "drawing/drawing_io.h"
#include "gpu/context.h"
#include "image/image_io.h"
#include "solve/plate_system.h"
#include "solve/thin_plate.h"

namespace rw::app {

namespace {

// The median over the frames of `solve(frame, warm)`, each warm-started from the field before.
template <class Solve>
double median_warm_ms(int frames, int rounds, Solve&& solve) {
  std::vector<double> t;
  Field warm;
  for (int r = 0; r < rounds; ++r)
    for (int k = 0; k < frames; ++k) {
      const auto t0 = BenchClock::now();
      Field f = solve(k, warm.d.empty() ? nullptr : &warm);
      t.push_back(ms_since(t0));
      warm = std::move(f);
    }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

}  // namespace

void add_bench_preview_command(CLI::App& bench) {
  auto* cmd = bench.add_subcommand("preview", "Benchmark the preview's interactive solve, on the host and on the device");
  static int frames = 24, rounds = 3;
  cmd->add_option("--frames", frames, "Frames of the synthetic drive")->capture_default_str()->check(CLI::Range(2, 1000));
  cmd->add_option("--rounds", rounds, "Times through them (the median of all is printed)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  cmd->callback([] {
    const Image face = load_image(ROTOWARP_ASSETS_DIR "/astronaut.png");
    const Drawing drawing = read_drawing(ROTOWARP_ASSETS_DIR "/astronaut.drawing.json");
    const Motion motion = SyntheticDrive{}.motion(drawing, frames, 24);
    gpu::Context ctx;
    RenderSettings settings;  // the preview's (app/preview/cmd_preview.cpp), on the target's canvas
    settings.cross.ignore_unmatched = true;
    const FrameRenderer renderer(ctx, motion_frame_drawing(motion, motion.frames.front(), drawing), "drive", face,
                                 drawing, "astronaut", face.width, face.height, settings);
    std::vector<Drawing> to;
    for (const MotionFrame& f : motion.frames) to.push_back(renderer.frame_target(f.curves));
    DrawingSolve solve = settings.solve;
    solve.grid = settings.interactive_grid;
    const Drawing& from = renderer.from();
    const int w = face.width, h = face.height;

    // Each frame's problem as the solvers are handed it.
    std::vector<DrawingProblem> problems;
    for (const Drawing& d : to) problems.push_back(drawing_problem(from, d, "drive", "drive", w, h, solve));
    const PlateGrid grid = solve_grid(w, h, problems.front().options);
    std::printf("the preview's interactive solve on the astronaut (%dx%d), %d frames of the synthetic drive, "
                "grid %dx%d in %d levels (coarsest %dx%d), medians of %d solves\n",
                w, h, frames, grid.nx, grid.ny, grid.levels, ((grid.nx - 1) >> (grid.levels - 1)) + 1,
                ((grid.ny - 1) >> (grid.levels - 1)) + 1, frames * rounds);
    const double host_ms = median_warm_ms(frames, rounds, [&](int k, const Field* warm) {
      return solve_drawings_on_host(from, to[size_t(k)], "drive", "drive", w, h, solve, warm);
    });
    std::printf("  on the host (the prefetch, one thread): %8.2f ms\n", host_ms);
    ThinPlateSolver device(ctx);
    solve_drawings(device, from, to[0], "drive", "drive", w, h, solve);  // compiles the kernels
    const double device_ms = median_warm_ms(frames, rounds, [&](int k, const Field* warm) {
      return solve_drawings(device, from, to[size_t(k)], "drive", "drive", w, h, solve, warm);
    });
    std::printf("  on the device (%s): %8.2f ms\n", ctx.device_name().c_str(), device_ms);

    // The system alone, its coarsest level made ready both ways.
    for (const CoarseSolve c : {CoarseSolve::factor, CoarseSolve::inverse}) {
      size_t k = 0;
      const double ms = median_ms(frames * rounds, [&] {
        const DrawingProblem& p = problems[k++ % problems.size()];
        build_plate_system(grid, p.constraints, p.tears, p.options.plate, c);
      });
      std::printf("  its system built, the coarsest level %s: %8.2f ms\n",
                  c == CoarseSolve::factor ? "factored (the host's)" : "inverted (the device's)", ms);
    }
  });
}

}  // namespace rw::app
