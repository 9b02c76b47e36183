#version 450
// Backward warp: out(q) = in(q + Δ(q)), Δ sampled bilinearly from the solve grid, the source
// sampled bilinearly with float weights and clamped at its borders. Mirrors warp_ref.cpp
// operation for operation so the two agree within 1 LSB.
#extension GL_GOOGLE_include_directive : require
#include "warp_params.h"

layout(local_size_x_id = 0, local_size_y_id = 1) in;

layout(std430, binding = 0) readonly buffer Source { uint src[]; };
layout(std430, binding = 1) readonly buffer Field { vec2 field[]; };
layout(std430, binding = 2) writeonly buffer Dest { uint dst[]; };

layout(push_constant) uniform Push { WarpParams p; };

vec4 unpack(uint v) { return vec4(v & 0xffu, (v >> 8) & 0xffu, (v >> 16) & 0xffu, v >> 24); }

vec4 texel(int x, int y) { return unpack(src[(y - p.in_y0) * p.in_w + x]); }

vec2 field_at(int i, int j) { return field[(j - p.grid_j0) * p.grid_nx + i]; }

void main() {
  const int x = int(gl_GlobalInvocationID.x);
  const int ty = int(gl_GlobalInvocationID.y);
  if (x >= p.out_w || ty >= p.tile_h) return;
  const int y = p.out_y0 + ty;

  const float gx = clamp((float(x) - p.grid_ox) / p.grid_step, 0.0, float(p.grid_nx - 1));
  const float gy = clamp((float(y) - p.grid_oy) / p.grid_step, 0.0, float(p.grid_ny - 1));
  const int i0 = min(int(gx), p.grid_nx - 1), j0 = min(int(gy), p.grid_ny - 1);
  const int i1 = min(i0 + 1, p.grid_nx - 1), j1 = min(j0 + 1, p.grid_ny - 1);
  const float fx = gx - float(i0), fy = gy - float(j0);
  const vec2 d0 = mix(field_at(i0, j0), field_at(i1, j0), fx);
  const vec2 d1 = mix(field_at(i0, j1), field_at(i1, j1), fx);
  const vec2 d = mix(d0, d1, fy);

  const float sx = clamp(float(x) + d.x, 0.0, float(p.in_w - 1));
  const float sy = clamp(float(y) + d.y, 0.0, float(p.in_h - 1));
  const int x0 = min(int(sx), p.in_w - 1), y0 = min(int(sy), p.in_h - 1);
  const int x1 = min(x0 + 1, p.in_w - 1), y1 = min(y0 + 1, p.in_h - 1);
  const float ax = sx - float(x0), ay = sy - float(y0);
  const vec4 top = mix(texel(x0, y0), texel(x1, y0), ax);
  const vec4 bottom = mix(texel(x0, y1), texel(x1, y1), ax);
  const uvec4 c = uvec4(clamp(floor(mix(top, bottom, ay) + 0.5), 0.0, 255.0));
  dst[ty * p.out_w + x] = c.r | (c.g << 8) | (c.b << 16) | (c.a << 24);
}
