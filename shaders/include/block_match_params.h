#ifndef ROTOWARP_BLOCK_MATCH_PARAMS_H
#define ROTOWARP_BLOCK_MATCH_PARAMS_H
#include "shared_types.h"

// What block_match.comp writes for a candidate whose Σ(h − h̄)² lies so near the flatness
// threshold that float rounding could decide it the other way from the double reference: the
// host then scores that point's window itself. Outside [−1, 1], so never taken for a score.
#define RW_BLOCK_MATCH_UNSURE 8.0

RW_GLSL_NAMESPACE_BEGIN
// One dispatch scores every (point, window row): `rows` = points × search invocations. The
// block side and the search side are specialisation constants 3 and 4.
struct BlockMatchParams {
  int rows;
  float flat_ss;  // min_std² · block²: a candidate with Σ(h − h̄)² under it scores 0
  float band;  // |Σ(h − h̄)² − flat_ss| ≤ band: RW_BLOCK_MATCH_UNSURE instead of a score
  int pad0;
};
RW_GLSL_NAMESPACE_END

#ifdef __cplusplus
static_assert(sizeof(rw::gpu::glsl::BlockMatchParams) == 16);
static_assert(offsetof(rw::gpu::glsl::BlockMatchParams, band) == 8);
#endif
#endif
