#ifndef ROTOWARP_PLATE_PARAMS_H
#define ROTOWARP_PLATE_PARAMS_H
#include "shared_types.h"

// Bits of a node's molecule mask (thesis §6.3.3: molecules that leave the grid or cross a cut
// are not summed). Each bit says a molecule anchored at this node is present.
#define PLATE_XX 1u   // u[i-1,j] - 2u[i,j] + u[i+1,j]
#define PLATE_YY 2u   // u[i,j-1] - 2u[i,j] + u[i,j+1]
#define PLATE_XY 4u   // the cell with corners (i,j), (i+1,j), (i,j+1), (i+1,j+1)
#define PLATE_EX 8u   // membrane edge (i,j)-(i+1,j)
#define PLATE_EY 16u  // membrane edge (i,j)-(i,j+1)
// Not part of the energy: some node of the finer level has a tap to this node cut by a tear,
// so the restriction here has to look at the fine nodes' taps (the rest take the fast path).
#define PLATE_CUT_TAPS 32u

// Operations of a multigrid schedule (solve/plate_schedule.h). The same list drives the CPU
// reference, the per-level dispatches and the single-workgroup kernel of the coarse levels.
#define PLATE_OP_SMOOTH 0    // one Chebyshev step: d = a·d + b·D⁻¹(f − A u_in); u_out = u_in + d
#define PLATE_OP_RESIDUAL 1  // r = f − A u
#define PLATE_OP_RESTRICT 2  // f[level+1] = Pᵀ r[level]   (r = f itself when arg = 1)
#define PLATE_OP_ZERO 3      // u = 0 on the level
#define PLATE_OP_PROLONG 4   // u[level] (+)= P u[level+1]; arg = 1 adds
#define PLATE_OP_DIRECT 5    // u = A⁻¹ f on the coarsest level
#define PLATE_OP_APPLY 6     // r = A u (the conjugate-gradient product)

// plate_vector.comp: the vector steps of preconditioned conjugate gradients on the finest
// level, z being the preconditioner's output (u, first half).
#define PLATE_VEC_DOT_RZ 0   // partial sums of r·z
#define PLATE_VEC_P 1        // p = z + s·p
#define PLATE_VEC_DOT_PQ 2   // partial sums of p·q
#define PLATE_VEC_X 3        // x += s·p; r -= s·q

RW_GLSL_NAMESPACE_BEGIN
// Where one level lives in the shared buffers. Node arrays of all levels are packed one after
// the other; u has two halves (ping-pong for the out-of-place smoother).
struct PlateLevelDesc {
  int nx;
  int ny;
  int node_offset;    // first node of the level in every node array
  int spring_offset;  // first float of the level's rows in the spring table
  int spring_radius;  // spring stencils span (2r+1)² nodes
  float plate_w;      // 4^-level
  int pad0;
  int pad1;
};

struct PlateOp {
  int kind;   // PLATE_OP_*
  int level;
  int u_in;   // half of u read (0 or 1)
  int u_out;  // half of u written
  int arg;
  float a;
  float b;
  int pad0;
};

struct PlatePush {
  PlateLevelDesc fine;
  PlateLevelDesc coarse;
  PlateOp op;
  float membrane;
  int half_stride;  // nodes in one half of u (all levels)
  int op_first;     // plate_coarse: the range of ops it runs
  int op_count;
  int last_level;   // index of the coarsest level
  int pad0;
  int pad1;
  int pad2;
};
struct PlateVectorParams {
  int n;      // nodes of the finest level
  int mode;   // PLATE_VEC_*
  float s;
  int pad0;
};

// plate_maxdiff: the finest level's nodes [i0, i1] × [j0, j1] that lie on the canvas.
struct PlateRegion {
  int nx;
  int i0;
  int j0;
  int i1;
  int j1;
  int pad0;
  int pad1;
  int pad2;
};
RW_GLSL_NAMESPACE_END

#ifdef __cplusplus
static_assert(sizeof(rw::gpu::glsl::PlateRegion) == 32);
static_assert(sizeof(rw::gpu::glsl::PlateVectorParams) == 16);
static_assert(sizeof(rw::gpu::glsl::PlateLevelDesc) == 32);
static_assert(sizeof(rw::gpu::glsl::PlateOp) == 32);
static_assert(sizeof(rw::gpu::glsl::PlatePush) == 128);
static_assert(offsetof(rw::gpu::glsl::PlatePush, membrane) == 96);
#endif
#endif
