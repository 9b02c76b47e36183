#version 450
// The backward warp of warp.comp with the source read through a linear sampler instead of four
// storage-buffer loads: the same field sampling, the filtering done by the device (llvmpipe
// has a fixed-point path for RGBA8 with linear filtering). The filter's weights are quantised
// to the device's subTexelPrecisionBits (8 on lavapipe), which keeps it within 1 LSB of the
// float-weighted CPU reference.
#extension GL_GOOGLE_include_directive : require
#include "warp_params.h"

layout(local_size_x_id = 0, local_size_y_id = 1) in;

layout(binding = 0) uniform sampler2D src;
layout(std430, binding = 1) readonly buffer Field { vec2 field[]; };
layout(std430, binding = 2) writeonly buffer Dest { uint dst[]; };

layout(push_constant) uniform Push { WarpParams p; };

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
  const vec2 d = mix(mix(field_at(i0, j0), field_at(i1, j0), fx), mix(field_at(i0, j1), field_at(i1, j1), fx), fy);

  // Clamped to the image as in warp.comp, then addressed in the band: texel centres sit at +0.5.
  const float sx = clamp(float(x) + d.x, 0.0, float(p.in_w - 1));
  const float sy = clamp(float(y) + d.y, 0.0, float(p.in_h - 1));
  const vec4 c = textureLod(src, vec2(sx + 0.5, sy - float(p.in_y0) + 0.5), 0.0);
  const uvec4 u = uvec4(clamp(floor(c * 255.0 + 0.5), 0.0, 255.0));
  dst[ty * p.out_w + x] = u.r | (u.g << 8) | (u.b << 16) | (u.a << 24);
}
