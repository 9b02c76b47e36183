#version 450
// max |u − snapshot| over the finest level's nodes on the canvas: how much the last cycle
// changed the field there, the solver's stopping test (the margin, discarded, converges
// slowest and matters least). Reduced in the workgroup, then one atomicMax per workgroup on the
// float's bits (non-negative floats order like their bit patterns), so the result does not
// depend on scheduling.
#extension GL_GOOGLE_include_directive : require
#include "plate_params.h"
layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer U { vec2 u[]; };
layout(std430, binding = 1) readonly buffer Snap { vec2 snap[]; };
layout(std430, binding = 2) buffer Out { uint result[]; };
layout(push_constant) uniform Push { PlateRegion pc; };

shared float partial[256];

void main() {
  const int n = int(gl_GlobalInvocationID.x), lid = int(gl_LocalInvocationID.x);
  const int w = pc.i1 - pc.i0 + 1, count = w * (pc.j1 - pc.j0 + 1);
  float m = 0.0;
  if (n < count) {
    const int k = (pc.j0 + n / w) * pc.nx + pc.i0 + n % w;
    const vec2 diff = abs(u[k] - snap[k]);
    m = max(diff.x, diff.y);
  }
  partial[lid] = m;
  barrier();
  for (int s = 128; s > 0; s >>= 1) {  // the workgroup is 256 wide (plate.cpp)
    if (lid < s) partial[lid] = max(partial[lid], partial[lid + s]);
    barrier();
  }
  if (lid == 0) atomicMax(result[0], floatBitsToUint(partial[0]));
}
