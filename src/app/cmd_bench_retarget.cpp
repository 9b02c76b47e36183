// rotowarp bench retarget: what the cross map's multilevel B-splines cost, on the figures the
// issue quotes for ddemidov/mba (fit for 300 and 2000 points, a 1024² grid), and how far the
// interpolant is from the exact thin-plate spline of the same data.
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <glm/geometric.hpp>

#include "app/bench_data.h"
#include "app/bench_timing.h"
#include "app/commands.h"
#include "retarget/mba.h"
#include "solve/field_accuracy.h"
#include "solve/tps_exact.h"

namespace rw::app {

namespace {

void bench_one(int size, int n, int repeat, bool affine_first, int tps_step, double threshold) {
  const ScatteredData d = smooth_scattered(size, n, 29u + n);
  MbaOptions opt;
  opt.affine_first = affine_first;
  opt.threshold = threshold;
  const glm::dvec2 hi(size - 1.0);
  MultilevelBspline f;
  const double fit_ms = median_ms(repeat, [&] { f = MultilevelBspline::fit(d.points, d.values, glm::dvec2(0.0), hi, opt); });
  double miss = 0;
  for (int c = 0; c < n; ++c) miss = std::max(miss, glm::length(f.eval(d.points[c]) - d.values[c]));

  // One evaluation per point at a million random positions (their order random too, so the
  // lattice is read as scattered data would read it).
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, size - 1.0);
  std::vector<glm::dvec2> at(1 << 20);
  for (glm::dvec2& p : at) p = glm::dvec2(u(rng), u(rng));
  glm::dvec2 sum(0.0);
  const double points_ms = median_ms(repeat, [&] {
    for (const glm::dvec2& p : at) sum += f.eval(p);
  });
  volatile double keep = sum.x + sum.y;  // so that the loop is not optimised away
  (void)keep;
  std::vector<float> grid;
  f.eval_grid(1024, 1024, 0, 0, (size - 1) / 1023.0, grid);  // allocates the output once
  const double grid_ms = median_ms(repeat, [&] { f.eval_grid(1024, 1024, 0, 0, (size - 1) / 1023.0, grid); });

  // Against the exact thin-plate spline on the same data, every tps_step px inside the hull
  // (the exact spline costs n kernel terms per pixel).
  const ThinPlateSpline tps = ThinPlateSpline::fit(d.points, d.values);
  const std::vector<glm::dvec2> hull = convex_hull(d.points);
  double max_diff = 0, sum2 = 0;
  std::size_t count = 0;
  for (int y = 0; y < size; y += tps_step)
    for (int x = 0; x < size; x += tps_step) {
      const glm::dvec2 p(x, y);
      if (!inside_convex(hull, p)) continue;
      const double e = glm::length(f.eval(p) - tps.eval(p));
      max_diff = std::max(max_diff, e);
      sum2 += e * e;
      ++count;
    }
  std::printf("%-16s %5d | %2d levels, %6.3f to %5.3f px, lattice %4dx%-4d, miss %.4f px | fit %7.2f ms | "
              "%5.1f ns/point | 1024² grid %6.2f ms | vs TPS in hull: max %.3f, rms %.3f px\n",
              affine_first ? "MBA + affine" : "MBA (paper)", n, f.levels(), f.coarsest_spacing(), f.finest_spacing(),
              f.lattice_columns(), f.lattice_rows(), miss, fit_ms, points_ms * 1e6 / double(at.size()), grid_ms,
              max_diff, count ? std::sqrt(sum2 / double(count)) : 0.0);
}

}  // namespace

void add_bench_retarget_command(CLI::App& bench) {
  auto* cmd = bench.add_subcommand("retarget", "Benchmark the cross map's multilevel B-splines (one thread)");
  static std::vector<int> counts = {300, 2000};
  static int size = 1024, repeat = 9, tps_step = 4;
  static double threshold = 0.05;
  cmd->add_option("--points", counts, "Scattered point counts, comma-separated")->delimiter(',')->capture_default_str();
  cmd->add_option("--size", size, "Side of the square canvas the points lie on, px")->capture_default_str()
      ->check(CLI::Range(16, 8192));
  cmd->add_option("--repeat", repeat, "Runs per figure (the median is printed)")->capture_default_str()
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--tps-step", tps_step, "Pixels between the positions compared with the exact spline")
      ->capture_default_str()->check(CLI::Range(1, 64));
  cmd->add_option("--threshold", threshold,
                  "Residual at which the fit stops adding levels, px (0: every level down to 1 px)")
      ->capture_default_str()->check(CLI::Range(0.0, 100.0));
  cmd->callback([] {
    std::printf("multilevel B-splines on a %dx%d canvas, points over its central 80 %%, smooth displacements up to "
                "20 px, threshold %.3g px, one thread, medians of %d runs\n", size, size, threshold, repeat);
    std::printf("ddemidov/mba, as the issue quotes it for this machine class (not in Debian, not run here): fit "
                "4-26 ms, 1024² grid 26-53 ms for these counts\n");
    for (int n : counts) {
      if (n < 3) continue;
      bench_one(size, n, repeat, true, tps_step, threshold);
      bench_one(size, n, repeat, false, tps_step, threshold);
    }
  });
}

}  // namespace rw::app
