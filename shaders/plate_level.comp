#version 450
// One multigrid operation over one fine level (the op in the push constants): the schedule's
// operations on levels too big for one workgroup, one dispatch each.
#extension GL_GOOGLE_include_directive : require
layout(local_size_x_id = 0, local_size_y_id = 1) in;
#include "plate_ops.glsl"

// One pipeline per operation kind: with the kind a constant the compiler drops every other
// branch of run_op_node (lavapipe does not skip them all otherwise).
layout(constant_id = 3) const int OP_KIND = -1;

void main() {
  PlateOp op = pc.op;
  if (OP_KIND >= 0) op.kind = OP_KIND;
  const ivec2 ij = ivec2(gl_GlobalInvocationID.xy);
  const ivec2 extent = op_extent(op, pc.fine, pc.coarse);
  if (ij.x >= extent.x || ij.y >= extent.y) return;
  run_op_node(op, pc.fine, pc.coarse, ij.x, ij.y);
}
