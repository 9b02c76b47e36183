#version 450
// One multigrid operation over one fine level (the op in the push constants): the schedule's
// operations on levels too big for one workgroup, one dispatch each.
#extension GL_GOOGLE_include_directive : require
layout(local_size_x_id = 0, local_size_y_id = 1) in;
#include "plate_ops.glsl"

void main() {
  const ivec2 ij = ivec2(gl_GlobalInvocationID.xy);
  const ivec2 extent = op_extent(pc.op, pc.fine, pc.coarse);
  if (ij.x >= extent.x || ij.y >= extent.y) return;
  run_op_node(pc.op, pc.fine, pc.coarse, ij.x, ij.y);
}
