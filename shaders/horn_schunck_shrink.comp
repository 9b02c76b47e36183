#version 450
// A fine flow carried to the next coarser level for a solve that starts from a given flow
// (track/horn_schunck.cpp, shrink): coarse cube X is centred between fine cubes 2X and 2X + 1,
// so it is the mean of those four (edges repeated), the velocity halved; summed in the
// reference's order (precise: no contraction).
#extension GL_GOOGLE_include_directive : require
#include "horn_schunck_params.h"

layout(local_size_x_id = 0, local_size_y_id = 1) in;

layout(std430, binding = 0) readonly buffer FlowIn { float flow_in[]; };
layout(std430, binding = 1) writeonly buffer FlowOut { float flow_out[]; };

layout(push_constant) uniform Push { HornSchunckShrinkParams p; };

void main() {
  const int x = int(gl_GlobalInvocationID.x), y = int(gl_GlobalInvocationID.y);
  if (x >= p.coarse.width || y >= p.coarse.height) return;
  const int i0 = min(2 * x, p.fine.width - 1), i1 = min(2 * x + 1, p.fine.width - 1);
  const int j0 = min(2 * y, p.fine.height - 1) * p.fine.stride, j1 = min(2 * y + 1, p.fine.height - 1) * p.fine.stride;
  const int v = p.fine.plane;
  precise float su = flow_in[j0 + i0];
  su += flow_in[j0 + i1];
  su += flow_in[j1 + i0];
  su += flow_in[j1 + i1];
  precise float sv = flow_in[v + j0 + i0];
  sv += flow_in[v + j0 + i1];
  sv += flow_in[v + j1 + i0];
  sv += flow_in[v + j1 + i1];
  const int k = y * p.coarse.stride + x;
  flow_out[k] = 0.125 * su;
  flow_out[p.coarse.plane + k] = 0.125 * sv;
}
