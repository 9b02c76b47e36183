#version 450
// max |u − snapshot| over the finest level: how much the last cycle changed the field, the
// solver's stopping test. Reduced in the workgroup, then one atomicMax per workgroup on the
// float's bits (non-negative floats order like their bit patterns), so the result does not
// depend on scheduling.
#extension GL_GOOGLE_include_directive : require
#include "plate_params.h"
layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer U { vec2 u[]; };
layout(std430, binding = 1) readonly buffer Snap { vec2 snap[]; };
layout(std430, binding = 2) buffer Out { uint result[]; };
layout(push_constant) uniform Push { PlatePush pc; };

shared float partial[256];

void main() {
  const int n = int(gl_GlobalInvocationID.x), lid = int(gl_LocalInvocationID.x);
  const int count = pc.fine.nx * pc.fine.ny;
  float m = 0.0;
  if (n < count) {
    const vec2 diff = abs(u[pc.fine.node_offset + n] - snap[n]);
    m = max(diff.x, diff.y);
  }
  partial[lid] = m;
  barrier();
  for (int s = int(gl_WorkGroupSize.x) / 2; s > 0; s >>= 1) {
    if (lid < s) partial[lid] = max(partial[lid], partial[lid + s]);
    barrier();
  }
  if (lid == 0) atomicMax(result[0], floatBitsToUint(partial[0]));
}
