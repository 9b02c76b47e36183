#version 450
// One level of the Horn–Schunck pyramid (track/horn_schunck.cpp, reduce): Burt & Adelson's REDUCE
// with a = 3/8, the 5-tap binomial [1 4 6 4 1]/16 along x, then along y, borders replicated,
// coarse pixel X on fine pixel 2X. Both passes in one: each coarse pixel sums its five rows'
// x-filtered values in the reference's order, so the result is its float result bit for bit
// (precise: no contraction). z = 0 reduces frame a, z = 1 frame b.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "horn_schunck_params.h"

layout(local_size_x_id = 0, local_size_y_id = 1) in;

// Read and written: a level is reduced from the one before it in the same buffer.
layout(std430, binding = 0) buffer Frames { float frames[]; };

layout(push_constant) uniform Push { HornSchunckReduceParams p; };

void main() {
  const int X = int(gl_GlobalInvocationID.x), Y = int(gl_GlobalInvocationID.y), z = int(gl_GlobalInvocationID.z);
  if (X >= p.coarse.width || Y >= p.coarse.height || z > 1) return;
  const float taps[5] = float[5](1.0 / 16.0, 4.0 / 16.0, 6.0 / 16.0, 4.0 / 16.0, 1.0 / 16.0);
  const int src = p.fine_base + z * p.fine.plane, w = p.fine.width, h = p.fine.height;
  int cols[5];
  [[unroll]] for (int k = 0; k < 5; ++k) cols[k] = clamp(2 * X + k - 2, 0, w - 1);
  precise float s = 0.0;
  [[unroll]] for (int j = 0; j < 5; ++j) {
    const int row = src + clamp(2 * Y + j - 2, 0, h - 1) * p.fine.stride;
    precise float along_x = 0.0;
    [[unroll]] for (int k = 0; k < 5; ++k) along_x += taps[k] * frames[row + cols[k]];
    s += taps[j] * along_x;
  }
  frames[p.coarse_base + z * p.coarse.plane + Y * p.coarse.stride + X] = s;
}
