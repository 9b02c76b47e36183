#ifndef ROTOWARP_WARP_PARAMS_H
#define ROTOWARP_WARP_PARAMS_H
#include "shared_types.h"

RW_GLSL_NAMESPACE_BEGIN
// One output tile: rows [out_y0, out_y0 + tile_h) of a out_w × out_h image. The source band
// held in the input buffer is rows [in_y0, in_y0 + in_rows) of an in_w × in_h image; the field
// buffer holds grid rows [grid_j0, grid_j0 + grid_rows) of an nx × ny grid whose node (i, j)
// sits at pixel (grid_ox + i·step, grid_oy + j·step).
struct WarpParams {
  int out_w;
  int out_h;
  int out_y0;
  int tile_h;
  int in_w;
  int in_h;
  int in_y0;
  int in_rows;
  int grid_nx;
  int grid_ny;
  int grid_j0;
  int grid_rows;
  float grid_ox;
  float grid_oy;
  float grid_step;
  int pad0;
};
RW_GLSL_NAMESPACE_END

#ifdef __cplusplus
static_assert(sizeof(rw::gpu::glsl::WarpParams) == 64);
static_assert(offsetof(rw::gpu::glsl::WarpParams, grid_ox) == 48);
#endif
#endif
