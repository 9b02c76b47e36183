#include "warp/warp_job.h"

#include <cmath>

#include "drawing/drawing_io.h"
#include "drawing/resample.h"
#include "gpu/kernels/warp.h"
#include "image/flo.h"
#include "image/image_io.h"
#include "io/output_path.h"
#include "io/elapsed.h"
#include "io/user_error.h"
#include "solve/thin_plate.h"

namespace rw {

namespace {


}  // namespace

void check_solve_settings(int grid, double beta, double spacing) {
  if (grid < 0 || grid == 1) throw UserError("--grid must be at least 2 nodes (or 0 for the default)");
  if (!(beta > 0) || !std::isfinite(beta)) throw UserError("--beta must be a positive number");
  if (!(spacing > 0) || !std::isfinite(spacing)) throw UserError("--spacing must be a positive number");
}

WarpReport run_warp_job(const gpu::Context& ctx, const WarpJob& job) {
  check_output_path(job.output, ".png", "the output");
  if (!job.flow_out.empty()) check_output_path(job.flow_out, ".flo", "the flow output");
  check_solve_settings(job.grid, job.beta, job.spacing);

  WarpReport rep;
  auto t0 = Clock::now();
  const Image image = load_image(job.image);
  const Drawing from = read_drawing(job.from);
  const Drawing to = read_drawing(job.to);
  check_same_canvas(from, image.width, image.height, job.from);
  check_same_canvas(to, image.width, image.height, job.to);
  const std::vector<CurvePair> pairs = pair_curves(from, to, job.from, job.to, job.spacing);
  rep.width = image.width;
  rep.height = image.height;
  rep.load_ms = ms_since(t0);

  t0 = Clock::now();
  std::vector<PlateConstraint> constraints = constraints_from_pairs(pairs);
  if (job.pin_border) pin_border(constraints, image.width, image.height);
  rep.constraints = constraints.size();
  ThinPlateOptions opt;
  opt.grid = job.grid;
  opt.plate.beta = job.beta;
  ThinPlateSolver solver(ctx);
  const Field field = solver.solve(image.width, image.height, constraints, tears_from_pairs(pairs), opt);
  rep.grid = solver.last_grid();
  rep.stats = solver.last_stats();
  rep.solve_ms = ms_since(t0);

  t0 = Clock::now();
  gpu::WarpKernel warp(ctx);
  const Image out = warp.run(image, field, image.width, image.height);
  rep.warp_ms = ms_since(t0);

  t0 = Clock::now();
  save_png(job.output, out);
  if (!job.flow_out.empty()) write_flo(job.flow_out, image.width, image.height, field.per_pixel(image.width, image.height));
  rep.write_ms = ms_since(t0);
  return rep;
}

}  // namespace rw
