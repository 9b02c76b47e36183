// rotowarp bench snap: what snapping costs, the figures tracking's per-frame budget is judged
// by: the edge image, one curve of 40 points and a whole drawing, on the bundled astronaut.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "app/bench_timing.h"
#include "app/commands.h"
#include "drawing/drawing_io.h"
#include "drawing/resample.h"
#include "gpu/context.h"
#include "gpu/kernels/edge.h"
#include "image/image_io.h"
#include "snap/snap_job.h"

namespace rw::app {


void add_bench_snap_command(CLI::App& bench) {
  auto* cmd = bench.add_subcommand("snap", "Benchmark the edge image and the snake (one core)");
  static std::string image_path = ROTOWARP_ASSETS_DIR "/astronaut.png";
  static std::string drawing_path = ROTOWARP_ASSETS_DIR "/astronaut.drawing.json";
  static int repeat = 21;
  cmd->add_option("--image", image_path, "Image")->capture_default_str();
  cmd->add_option("--drawing", drawing_path, "Rough drawing of it")->capture_default_str();
  cmd->add_option("--repeat", repeat, "Runs per figure (the median is printed)")->capture_default_str()->check(CLI::Range(1, 1000));
  cmd->callback([] {
    const Image image = load_image(image_path);
    const Drawing rough = read_drawing(drawing_path);
    check_same_canvas(rough, image.width, image.height, drawing_path);
    const SnapOptions opt;
    std::printf("snap on %s (%dx%d), one thread, medians of %d runs\n", image_path.c_str(), image.width, image.height,
                repeat);
    EdgeImage edges;
    double sigma = 0;
    const double noise_ms = median_ms(repeat, [&] { sigma = snap_sigma(image, opt); });
    const double edge_ms = median_ms(repeat, [&] { edges = edge_image(image, sigma); });
    std::printf("  noise estimate (Immerkaer), smoothing %.2f px:           %8.3f ms\n", sigma, noise_ms);
    std::printf("  edge image (gray, Gaussian, Sobel):                        %8.3f ms\n", edge_ms);
    {
      gpu::Context ctx;
      const auto t0 = BenchClock::now();
      gpu::EdgeKernel kernel(ctx);
      EdgeImage on_device;
      kernel.run(image, sigma, on_device);  // compiles the pipeline for this radius
      const double first_ms = ms_since(t0);
      const double device_ms = median_ms(repeat, [&] { kernel.run(image, sigma, on_device); });
      std::printf("  the same on %s: %.3f ms (the first call, compiling its pipeline: %.0f ms)\n",
                  ctx.device_name().c_str(), device_ms, first_ms);
      size_t differ = 0;
      for (size_t k = 0; k < edges.mag.size(); ++k) differ += edges.mag[k] != on_device.mag[k];
      std::printf("  pixels where the two differ: %zu of %zu\n", differ, edges.mag.size());
    }
    // The longest curve, resampled to 40 points.
    const Curve* longest = &rough.curves.front();
    for (const Curve& c : rough.curves)
      if (curve_length(c.points, c.closed) > curve_length(longest->points, longest->closed)) longest = &c;
    const std::vector<glm::dvec2> forty = resample_by_arc_length(longest->points, longest->closed, 40);
    SnakeResult one;
    const double curve_ms = median_ms(repeat, [&] { one = snap_curve(edges, forty, longest->closed, opt.snake); });
    std::printf("  one curve of 40 points (%s, %d passes):              %8.3f ms\n", longest->name.c_str(),
                one.iterations, curve_ms);
    std::vector<SnapCurveReport> reports;
    const double drawing_ms = median_ms(repeat, [&] { snap_drawing(edges, rough, opt, &reports); });
    size_t points = 0;
    int passes = 0;
    for (const SnapCurveReport& r : reports) {
      points += r.points;
      passes = std::max(passes, r.iterations);
    }
    std::printf("  the whole drawing: %zu curves, %zu points, at most %d passes: %8.3f ms   (target 5 ms)\n",
                reports.size(), points, passes, drawing_ms);
    std::printf("  a frame of tracking's refinement (edge image + drawing):    %8.3f ms\n", edge_ms + drawing_ms);
  });
}

}  // namespace rw::app
