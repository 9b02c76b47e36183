#version 450
// A run of multigrid operations on the coarse levels in ONE workgroup: a barrier between
// operations instead of a dispatch. Coarse levels hold a few thousand nodes at most, where a
// dispatch (30–90 µs on lavapipe) costs more than the work, and a W-cycle visits them often.
#extension GL_GOOGLE_include_directive : require
layout(local_size_x_id = 0) in;
#define PLATE_COHERENT coherent
#include "plate_ops.glsl"

void main() {
  const int lid = int(gl_LocalInvocationID.x), size = int(gl_WorkGroupSize.x);
  for (int k = 0; k < pc.op_count; ++k) {
    const PlateOp op = ops[pc.op_first + k];
    const PlateLevelDesc L = levels[op.level];
    const PlateLevelDesc C = levels[min(op.level + 1, pc.last_level)];
    const ivec2 extent = op_extent(op, L, C);
    for (int n = lid; n < extent.x * extent.y; n += size) run_op_node(op, L, C, n % extent.x, n / extent.x);
    memoryBarrierBuffer();
    barrier();
  }
}
