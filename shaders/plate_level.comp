#version 450
// One multigrid operation over one fine level (the op in the push constants): the schedule's
// operations on levels too big for one workgroup, one dispatch each.
#extension GL_GOOGLE_include_directive : require
layout(local_size_x_id = 0) in;
#include "plate_ops.glsl"

void main() {
  const int n = int(gl_GlobalInvocationID.x);
  if (n >= op_extent(pc.op, pc.fine, pc.coarse)) return;
  run_op_node(pc.op, pc.fine, pc.coarse, n);
}
