#ifndef ROTOWARP_PATCH_ALIGN_PARAMS_H
#define ROTOWARP_PATCH_ALIGN_PARAMS_H
#include "shared_types.h"

// Bits of PatchAlignResult::status.
#define RW_PATCH_ALIGNED 1u  // PatchFit::aligned
// A decision of the iteration (the epsilon stop, the in-frame test, a threshold on the window's
// spread or the system's determinant) came so near its threshold, or the system was so badly
// conditioned, that float rounding could make it differently from align_patch's doubles: the
// host aligns that request itself.
#define RW_PATCH_UNSURE 2u

RW_GLSL_NAMESPACE_BEGIN
// One dispatch aligns `count` requests, one workgroup each, from `first` on (a batch of at most
// maxComputeWorkGroupCount[0]). The radius is specialisation constant 3.
struct PatchAlignParams {
  int first;
  int count;
  int width;   // of the frame's level 0 (and its dx, dy planes)
  int height;
  int iterations;
  int translation_only;
  float epsilon;
  float stiffness;
  float max_step;
  float sum_weight;  // Σ of the window's Gaussian, summed in double on the host
  // Bands of the RW_PATCH_UNSURE tests (patch_align.cpp says how they were chosen).
  float step_band;   // px about epsilon
  float edge_band;   // px about the in-frame bounds
};

// The requests, std430 and all scalars so that C++ sees the same layout. Positions are relative
// to `origin`, the guess rounded, so that float holds them to about 1e-6 px anywhere in a frame.
struct PatchAlignRequest {
  float a11, a12, a21, a22;  // A's guess, row by row
  float guess_x, guess_y;    // c's guess − origin
  int origin_x, origin_y;
  float t_mean, t_sd;  // moments of the normalised template, in double, for the final ZNCC
  float v0;  // the frame at the guess: where the first step's sums of the window are taken from
  int pad0;
};

struct PatchAlignResult {
  float a11, a12, a21, a22;
  float x, y;  // c − origin
  float zncc;
  uint status;  // RW_PATCH_* bits
};
RW_GLSL_NAMESPACE_END

#ifdef __cplusplus
static_assert(sizeof(rw::gpu::glsl::PatchAlignParams) == 48);
static_assert(offsetof(rw::gpu::glsl::PatchAlignParams, sum_weight) == 36);
static_assert(offsetof(rw::gpu::glsl::PatchAlignParams, edge_band) == 44);
static_assert(sizeof(rw::gpu::glsl::PatchAlignRequest) == 48);
static_assert(offsetof(rw::gpu::glsl::PatchAlignRequest, origin_x) == 24);
static_assert(offsetof(rw::gpu::glsl::PatchAlignRequest, t_mean) == 32);
static_assert(sizeof(rw::gpu::glsl::PatchAlignResult) == 32);
static_assert(offsetof(rw::gpu::glsl::PatchAlignResult, zncc) == 24);
#endif
#endif
