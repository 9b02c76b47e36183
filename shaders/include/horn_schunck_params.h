#ifndef ROTOWARP_HORN_SCHUNCK_PARAMS_H
#define ROTOWARP_HORN_SCHUNCK_PARAMS_H
#include "shared_types.h"

// The 1/6 and 1/12 of the local average (track/horn_schunck.h) as float bits, so that the device
// multiplies by exactly the host's constants whatever its compiler folds 1.0 / 6.0 to.
#define HS_EDGE_WEIGHT_BITS 0x3e2aaaabu
#define HS_CORNER_WEIGHT_BITS 0x3daaaaabu

// Where horn_schunck_terms.comp takes a level's starting flow from (it also reads the flow for
// the rounded shift of frame b, horn_schunck.cpp's cube_terms).
#define HS_START_ZERO 0    // zero velocity, no shift: writes zeros to flow_out
#define HS_START_GIVEN 1   // flow_in as it is (the initial flow, shrunk): nothing written
#define HS_START_EXPAND 2  // flow_in is the coarser level's: expanded into flow_out

RW_GLSL_NAMESPACE_BEGIN
// One pyramid level's planes: rows of `stride` floats (the width rounded up to 4, so that the
// sweep reads four columns a load), `plane` = stride · height floats each. In a flow buffer u
// is at 0 and v at `plane`; in the terms buffer p_x, p_y, p_t at 0, plane, 2·plane; in the
// frames buffer a level's a at its base and b at base + plane.
struct HornSchunckLevel {
  int width;
  int height;
  int stride;
  int plane;
};

// horn_schunck_reduce.comp: frames of `fine` (at fine_base) into `coarse` (at coarse_base).
struct HornSchunckReduceParams {
  HornSchunckLevel fine;
  HornSchunckLevel coarse;
  int fine_base;
  int coarse_base;
  int pad0;
  int pad1;
};

// horn_schunck_shrink.comp: flow_in at `fine` into flow_out at `coarse`.
struct HornSchunckShrinkParams {
  HornSchunckLevel fine;
  HornSchunckLevel coarse;
};

// horn_schunck_terms.comp: the cube terms of `level` from its frames (at frame_base), and its
// starting flow (`start`, HS_START_*; `coarse` is the level expanded from).
struct HornSchunckTermsParams {
  HornSchunckLevel level;
  HornSchunckLevel coarse;
  int frame_base;
  int start;
  float alpha2;
  int pad0;
};

// horn_schunck_sweep.comp: SWEEPS Jacobi sweeps of `level`, flow_in to flow_out.
struct HornSchunckSweepParams {
  HornSchunckLevel level;
};
RW_GLSL_NAMESPACE_END

#ifdef __cplusplus
static_assert(sizeof(rw::gpu::glsl::HornSchunckLevel) == 16);
static_assert(sizeof(rw::gpu::glsl::HornSchunckReduceParams) == 48);
static_assert(offsetof(rw::gpu::glsl::HornSchunckReduceParams, coarse_base) == 36);
static_assert(sizeof(rw::gpu::glsl::HornSchunckShrinkParams) == 32);
static_assert(sizeof(rw::gpu::glsl::HornSchunckTermsParams) == 48);
static_assert(offsetof(rw::gpu::glsl::HornSchunckTermsParams, alpha2) == 40);
static_assert(sizeof(rw::gpu::glsl::HornSchunckSweepParams) == 16);
#endif
#endif
