#version 450
// The vector steps of preconditioned conjugate gradients on the finest level (plate_params.h,
// PLATE_VEC_*). Dot products leave one partial sum per workgroup, reduced in a fixed order
// here and summed in order on the host, so the result does not depend on scheduling.
#extension GL_GOOGLE_include_directive : require
#include "plate_params.h"
layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer Z { vec2 z[]; };
layout(std430, binding = 1) buffer X { vec2 x[]; };
layout(std430, binding = 2) buffer R { vec2 r[]; };
layout(std430, binding = 3) buffer P { vec2 p[]; };
layout(std430, binding = 4) readonly buffer Q { vec2 q[]; };
layout(std430, binding = 5) writeonly buffer Partial { float partial[]; };
layout(push_constant) uniform Push { PlateVectorParams pc; };

shared float sums[256];

void main() {
  const int k = int(gl_GlobalInvocationID.x), lid = int(gl_LocalInvocationID.x);
  const bool live = k < pc.n;
  if (pc.mode == PLATE_VEC_P) {
    if (live) p[k] = z[k] + pc.s * p[k];
    return;
  }
  if (pc.mode == PLATE_VEC_X) {
    if (live) {
      x[k] += pc.s * p[k];
      r[k] -= pc.s * q[k];
    }
    return;
  }
  float v = 0.0;
  if (live) v = pc.mode == PLATE_VEC_DOT_RZ ? dot(r[k], z[k]) : dot(p[k], q[k]);
  sums[lid] = v;
  barrier();
  for (int s = 128; s > 0; s >>= 1) {  // the workgroup is 256 wide (plate.cpp)
    if (lid < s) sums[lid] += sums[lid + s];
    barrier();
  }
  if (lid == 0) partial[gl_WorkGroupID.x] = sums[0];
}
