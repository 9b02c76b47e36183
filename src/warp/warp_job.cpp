#include "warp/warp_job.h"

#include <cmath>

#include "drawing/drawing_io.h"
#include "gpu/kernels/warp.h"
#include "image/flo.h"
#include "image/image_io.h"
#include "io/elapsed.h"
#include "io/output_path.h"
#include "io/user_error.h"
#include "solve/thin_plate.h"

namespace rw {

namespace {


}  // namespace

WarpReport run_warp_job(const gpu::Context& ctx, const WarpJob& job) {
  check_output_path(job.output, ".png", "the output");
  if (!job.flow_out.empty()) check_output_path(job.flow_out, ".flo", "the flow output");
  job.solve.check();

  WarpReport rep;
  auto t0 = Clock::now();
  const Image image = load_image(job.image);
  const Drawing from = read_drawing(job.from);
  const Drawing to = read_drawing(job.to);
  check_same_canvas(from, image.width, image.height, job.from);
  check_same_canvas(to, image.width, image.height, job.to);
  rep.width = image.width;
  rep.height = image.height;
  rep.load_ms = ms_since(t0);

  t0 = Clock::now();
  Field field;
  if (job.solve.composite > 0) {
    field = solve_drawings_composite(from, to, job.from, job.to, image.width, image.height, job.solve,
                                     job.solve.composite, &rep.composite);
    rep.constraints = rep.composite.constraints;
  } else {
    ThinPlateSolver solver(ctx);
    field = solve_drawings(solver, from, to, job.from, job.to, image.width, image.height, job.solve, nullptr,
                           &rep.constraints);
    rep.grid = solver.last_grid();
    rep.stats = solver.last_stats();
  }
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
