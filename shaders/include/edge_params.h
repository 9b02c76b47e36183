#ifndef ROTOWARP_EDGE_PARAMS_H
#define ROTOWARP_EDGE_PARAMS_H
#include "shared_types.h"

// One invocation of edge_image.comp computes a tile of EDGE_TILE_W × EDGE_TILE_H pixels (for
// large radii a narrower one, gpu/kernels/edge.cpp). Widths are multiples of 4, for four pixels
// per load and per output uint, and divide EDGE_TILE_W. Measured at 512², σ = 2, the dispatch
// alone, variants interleaved: 16×64 ran 8% faster than 16×32 (fewer halo rows per tile), which
// beat 16×16 by 25% and 32×32 by 30% (register spills); taller tiles gained little more and
// leave fewer workgroups.
#define EDGE_TILE_W 16
#define EDGE_TILE_H 64
#define EDGE_MAX_RADIUS 30  // ⌈3σ⌉ for σ ≤ 10

RW_GLSL_NAMESPACE_BEGIN
// The source holds height rows of in_stride RGBA8 pixels: the image's row at offset
// pad = 4·⌈(radius + 1)/4⌉ with its edge pixels replicated on both sides, then on to
// stride + 2·pad, where stride is the width rounded up to EDGE_TILE_W. The output holds height
// rows of stride / 4 uints, four 8-bit magnitudes each, the leftmost pixel in the low byte.
struct EdgeParams {
  int width;
  int height;
  int stride;
  int in_stride;
};
RW_GLSL_NAMESPACE_END

#ifdef __cplusplus
static_assert(sizeof(rw::gpu::glsl::EdgeParams) == 16);
static_assert(EDGE_TILE_W % 4 == 0);
#endif
#endif
