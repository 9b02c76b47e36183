// rotowarp bench: the figures the thin-plate solve and the warp are judged by, measured in one
// run so that they compare on the same (shared, noisy) machine. Medians of several runs.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <random>
#include <thread>

#include "app/bench_timing.h"
#include "app/commands.h"
#include "gpu/context.h"
#include "gpu/kernels/plate.h"
#include "gpu/kernels/warp.h"
#include "solve/composite_solve.h"
#include "solve/field_accuracy.h"
#include "solve/plate_composite.h"
#include "solve/plate_ref.h"
#include "solve/thin_plate.h"
#include "solve/tps_exact.h"

#ifdef ROTOWARP_HAVE_OPENCV
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#endif

namespace rw::app {

namespace {

// 300 points over the central 80 %, displaced by a smooth random field of up to 20 px.
std::vector<PlateConstraint> bench_constraints(int size, int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.1, 0.9), phase(0, 6.283);
  const double p1 = phase(rng), p2 = phase(rng);
  std::vector<PlateConstraint> out;
  for (int k = 0; k < n; ++k) {
    const glm::dvec2 p(u(rng) * (size - 1), u(rng) * (size - 1));
    const double x = p.x / size, y = p.y / size;
    out.push_back({p, 20.0 / std::sqrt(2.0) * glm::dvec2(std::sin(3.1 * x + 1.3 * y + p1), std::cos(2.7 * y - 1.7 * x + p2))});
  }
  return out;
}

// The next frame: every point moved by up to 1 px, its displacement following the same field.
std::vector<PlateConstraint> perturbed(const std::vector<PlateConstraint>& cs, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<PlateConstraint> out = cs;
  for (auto& c : out) {
    const glm::dvec2 d(u(rng), u(rng));
    c.pos += d;
    c.value += 0.05 * d;
  }
  return out;
}

// |f − A u| / |f| over the finest level, on the host (plate_ref.h), for the figure only.
double relative_residual(const PlateSystem& sys, const Field& field) {
  std::vector<glm::vec2> r;
  plate_residual_ref(sys.levels[0], sys.options.membrane, sys.levels[0].f, field.d, r);
  double rr = 0, ff = 0;
  for (size_t k = 0; k < r.size(); ++k) {
    rr += double(r[k].x) * r[k].x + double(r[k].y) * r[k].y;
    ff += double(sys.levels[0].f[k].x) * sys.levels[0].f[k].x + double(sys.levels[0].f[k].y) * sys.levels[0].f[k].y;
  }
  return ff > 0 ? std::sqrt(rr / ff) : 0.0;
}

std::string corrections_text(const SolveStats& s) {
  std::string t;
  for (double c : s.corrections) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%s%.3g", t.empty() ? "" : " ", c);
    t += buf;
  }
  return t;
}

void bench_solve(const gpu::Context& ctx, const std::vector<int>& sizes, const std::vector<int>& grids, int points,
                 int repeat, int fixed_cycles, int gamma, int gamma_levels, double beta, double tolerance, int coarsest,
                 double composite, double density) {
  ThinPlateSolver solver(ctx);
  std::printf("\nthin-plate solve, %d constraints, displacements up to 20 px, medians of %d runs\n", points, repeat);
  std::printf("exact TPS: dense solve in double + per-pixel evaluation on %u threads, vectorised\n",
              std::thread::hardware_concurrency());
  std::printf("%-6s %-5s %-11s %-5s | %9s %7s %6s %-24s | %9s %6s %6s | %8s %8s %8s %8s\n", "output", "grid", "nodes",
              "step", "cold ms", "WU", "cycles", "max change per pass (px)", "warm ms", "WU", "cycles", "rms80%",
              "maxhull", "maxout", "maxcons");
  for (int size : sizes) {
    const auto cs = bench_constraints(size, points, 17u + size);
    std::vector<glm::dvec2> pts, vals;
    for (const auto& c : cs) {
      pts.push_back(c.pos);
      vals.push_back(c.value);
    }
    std::vector<float> tps_pixels;
    ThinPlateSpline tps;
    const double tps_ms = median_ms(std::max(1, repeat / 2), [&] {
      tps = ThinPlateSpline::fit(pts, vals);
      tps.eval_grid(size, size, 0, 0, 1, tps_pixels);
    });
    std::printf("%-6d exact TPS %.1f ms\n", size, tps_ms);
    const auto next = perturbed(cs, 99u + size);
    if (composite > 0) {
      // The composite grid's direct solve of the same points, refined round each of them.
      CompositeGrid g = composite_grid(size, size, composite);
      g.options.density = density;
      std::optional<CompositePlate> cp;
      const double ms = median_ms(std::max(1, repeat / 2), [&] { cp = CompositePlate::solve(g.grid, cs, {}, {}, g.options); });
      const FieldAccuracy acc = field_accuracy(composite_field(*cp, size, size), tps_pixels, size, size, cs);
      std::printf("%-6d composite grid to %.2f px, %zu unknowns, solved directly: %.1f ms (exact TPS %.1fx that) | "
                  "rms80%% %.4f maxhull %.4f maxout %.4f maxcons %.4f\n",
                  size, cp->step(cp->levels() - 1), cp->unknowns(), ms, tps_ms / ms, acc.rms_central, acc.max_hull,
                  acc.max_outside, acc.max_constraint);
    }

    for (int grid : grids) {
      if (grid > 2 * size) continue;
      ThinPlateOptions opt;
      opt.grid = grid;
      if (fixed_cycles >= 0) {
        opt.multigrid.min_cycles = opt.multigrid.max_cycles = fixed_cycles;
      }
      if (gamma > 0) opt.multigrid.schedule.gamma = gamma;
      if (gamma_levels > 0) opt.multigrid.schedule.gamma_levels = gamma_levels;
      if (beta > 0) opt.plate.beta = beta;
      if (coarsest > 0) opt.plate.coarsest_nodes = coarsest;
      if (tolerance > 0) {
        opt.multigrid.min_cycles = 1;
        opt.multigrid.max_cycles = 60;
        opt.multigrid.tolerance = tolerance;
      }
      Field cold;
      const double cold_ms = median_ms(repeat, [&] { cold = solver.solve(size, size, cs, {}, opt); });
      const SolveStats cold_stats = solver.last_stats();
      const PlateGrid g = solver.last_grid();
      const FieldAccuracy acc = field_accuracy(cold, tps_pixels, size, size, cs);
      const double residual = relative_residual(build_plate_system(g, cs, {}, opt.plate), cold);
      Field warm;
      const double warm_ms = median_ms(repeat, [&] { warm = solver.solve(size, size, next, {}, opt, &cold); });
      const SolveStats warm_stats = solver.last_stats();
      // The warm start is held to the cold solve of the same constraints: what it saves must
      // not cost accuracy.
      ThinPlateOptions tight = opt;
      tight.multigrid.min_cycles = 1;
      tight.multigrid.max_cycles = 30;
      tight.multigrid.tolerance = 1e-4;
      const std::vector<float> converged = solver.solve(size, size, next, {}, tight).per_pixel(size, size);
      const FieldAccuracy warm_acc = field_accuracy(warm, converged, size, size, next);
      char nodes[32];
      std::snprintf(nodes, sizeof nodes, "%dx%d", g.nx, g.ny);
      gpu::PlateSolver& dev = solver.device_solver();
      const double smooth_ms = dev.time_operation(PLATE_OP_SMOOTH, 0, 20);
      const double restrict_ms = dev.time_operation(PLATE_OP_RESTRICT, 0, 20);
      const double prolong_ms = dev.time_operation(PLATE_OP_PROLONG, 0, 20);
      std::printf("%-6d %-5d %-11s %-5.2f | %9.1f %7.1f %6d %-24s | %9.1f %6.1f %6d | %8.4f %8.4f %8.4f %8.4f   %.1fx vs TPS\n",
                  size, grid, nodes, g.step, cold_ms, cold_stats.work_units, cold_stats.cycles,
                  corrections_text(cold_stats).c_str(), warm_ms, warm_stats.work_units, warm_stats.cycles,
                  acc.rms_central, acc.max_hull, acc.max_outside, acc.max_constraint, tps_ms / cold_ms);
      std::printf("       relative residual of the cold solve |f - A u| / |f| on the finest level: %.2e\n", residual);
      std::printf("       warm start against the converged solve of its constraints: rms80%% %.4f, maxhull %.4f, "
                  "max %.4f\n",
                  warm_acc.rms_central, warm_acc.max_hull, std::max(warm_acc.max_hull, warm_acc.max_outside));
      std::printf("       finest level, one dispatch each: smoothing step %.2f ms (%.1f Mnode/s), restriction %.2f ms, "
                  "prolongation %.2f ms\n",
                  smooth_ms, double(g.nx) * g.ny / smooth_ms / 1e3, restrict_ms, prolong_ms);
    }
  }
}

void bench_warp(const gpu::Context& ctx, int size, int repeat) {
  Image in = Image::blank(size, size);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      uint8_t* p = in.pixel(x, y);
      p[0] = uint8_t((x * 7) ^ (y * 3));
      p[1] = uint8_t(x + y);
      p[2] = uint8_t(128 + 100 * std::sin(x * 0.01) * std::cos(y * 0.013));
      p[3] = 255;
    }
  const double step = 16;
  const int n = int((size - 1) / step) + 2;
  Field f(n, n, 0, 0, step);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      f.at(i, j) = 12.0f * glm::vec2(std::sin(i * 0.05f + j * 0.02f), std::cos(j * 0.04f - i * 0.03f));
  gpu::WarpKernel kernel(ctx);
  Image out = kernel.run(in, f, size, size);  // the first run compiles the pipeline
  const double gpu_ms = median_ms(repeat, [&] { kernel.run(in, f, out); });
  std::printf("\nwarp %dx%d RGBA8, field on a %dx%d grid, medians of %d runs\n", size, size, n, n, repeat);
  std::printf("  rotowarp storage-buffer warp (upload + kernel + download into a kept image): %8.1f ms\n", gpu_ms);
  gpu::WarpKernel sampled(ctx, gpu::WarpSource::SampledImage);
  sampled.run(in, f, out);
  const double sampled_ms = median_ms(repeat, [&] { sampled.run(in, f, out); });
  std::printf("  rotowarp sampled-image warp (upload + kernel + download):  %8.1f ms   (sampled/storage %.2f)\n",
              sampled_ms, sampled_ms / gpu_ms);
#ifdef ROTOWARP_HAVE_OPENCV
  cv::setNumThreads(2);
  cv::Mat src(size, size, CV_8UC4, in.rgba.data()), dst;
  cv::Mat map(size, size, CV_32FC2);
  const std::vector<float> d = f.per_pixel(size, size);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const size_t k = (size_t(y) * size + x) * 2;
      map.at<cv::Vec2f>(y, x) = cv::Vec2f(float(x) + d[k], float(y) + d[k + 1]);
    }
  const double cv_ms =
      median_ms(repeat, [&] { cv::remap(src, dst, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_REPLICATE); });
  std::printf("  cv::remap INTER_LINEAR, 2 threads, map precomputed:          %8.1f ms   (rotowarp/OpenCV %.2f, sampled %.2f)\n",
              cv_ms, gpu_ms / cv_ms, sampled_ms / cv_ms);
#else
  std::printf("  cv::remap: not built (OpenCV not found)\n");
#endif
}

}  // namespace

void add_bench_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("bench", "Benchmark the thin-plate solve against the exact spline, and the warp against OpenCV");
  static std::vector<int> sizes = {512, 1024, 2048}, grids = {129, 257, 513};
  static int points = 300, repeat = 5, warp_size = 4096, cycles = -1, gamma = 0;
  static double beta = 0, tolerance = 0, composite = 0;
  static int gamma_levels = 0, coarsest = 0;
  static bool no_warp = false, no_solve = false, no_drawings = false;
  static DrawingBench drawings;
  cmd->add_option("--sizes", sizes, "Output sizes (square), comma-separated")->delimiter(',')->capture_default_str();
  cmd->add_option("--grids", grids, "Solve grids (nodes on the long side), comma-separated")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--points", points, "Constraints per solve")->capture_default_str();
  cmd->add_option("--repeat", repeat, "Runs per figure (the median is printed)")->capture_default_str()->check(CLI::Range(1, 100));
  cmd->add_option("--warp-size", warp_size, "Side of the warped image")->capture_default_str();
  cmd->add_option("--cycles", cycles, "Run exactly this many cycles after FMG (default: until converged)");
  cmd->add_option("--gamma", gamma, "Coarse visits per cycle below the finest level (1: V, 2: W; default 2)");
  cmd->add_option("--gamma-levels", gamma_levels, "Levels below the finest that get --gamma visits (deeper: one)");
  cmd->add_option("--beta", beta, "Spring stiffness, of both tables (default 10)");
  cmd->add_option("--coarsest", coarsest, "Coarsest level, solved directly: at most this many nodes (default 300)");
  cmd->add_option("--tolerance", tolerance,
                  "Iterate until a step changes no canvas node by more than this (px), at most 60 steps");
  cmd->add_option("--composite", composite,
                  "Also solve the scattered points on the composite grid refined round them to at most PX px a node, "
                  "directly on the host (0: not)")
      ->capture_default_str();
  cmd->add_option("--composite-density", drawings.density,
                  "With --composite or --drawing-composite: a constraint d px from its nearest refines to d / D px a "
                  "node, no finer (0: every constraint to the finest)")
      ->capture_default_str();
  cmd->add_option("--drawing-sizes", drawings.sizes,
                  "Canvases the real drawings are solved on (N or WxH, comma-separated; the drawings scaled)")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--drawing-grid", drawings.grid, "The real drawings' solve grid (0: default)");
  cmd->add_flag("--drawing-polylines", drawings.polylines,
                "Read the real drawings' curves as the polylines through their points, not smooth curves");
  cmd->add_option("--drawing-spacing", drawings.spacing, "Pixels between the real drawings' resampled points (0: default)");
  cmd->add_option("--drawing-composite", drawings.fine,
                  "Also solve the real drawings on a composite grid refined round the curves to about this many px a "
                  "node, directly (sparse Cholesky on the host; 0: not)")
      ->capture_default_str();
  cmd->add_option("--drawing-band", drawings.band,
                  "With --drawing-composite: px from the curves the finest level reaches (0: 6 nodes at 512², "
                  "growing with the square root of the canvas)")
      ->capture_default_str();
  cmd->add_option("--drawing-composite-beta", drawings.composite_beta,
                  "With --drawing-composite: spring stiffness in node units of the finest level")
      ->capture_default_str();
  cmd->add_flag("--no-drawings", no_drawings, "Skip the real drawings");
  cmd->add_flag("--no-warp", no_warp, "Skip the warp benchmark");
  cmd->add_flag("--no-solve", no_solve, "Skip the solve benchmark");
  add_bench_snap_command(*cmd);
  add_bench_track_command(*cmd);
  add_bench_retarget_command(*cmd);
  add_bench_preview_command(*cmd);
  add_bench_animate_command(*cmd);
  cmd->callback([cmd] {
    if (!cmd->get_subcommands().empty()) return;  // bench snap, track, retarget or preview ran instead
    gpu::Context ctx;
    std::printf("device: %s (%s)\n", ctx.device_name().c_str(), ctx.driver_info().c_str());
    std::printf("work unit (WU): one smoothing step over the finest grid; residuals count 1, transfers 0.5\n");
    if (!no_solve) bench_solve(ctx, sizes, grids, points, repeat, cycles, gamma, gamma_levels, beta, tolerance, coarsest,
                                composite, drawings.density);
    drawings.repeat = repeat;
    drawings.beta = beta;
    if (!no_drawings) bench_drawings(ctx, drawings);
    if (!no_warp) bench_warp(ctx, warp_size, repeat);
  });
}

}  // namespace rw::app
