#version 450
// A level's cube terms and starting flow (track/horn_schunck.cpp: expand, then cube_terms).
// The thesis' estimates (§4.1.2, Fig. 4.2): E_x, E_y, E_t the means of the four first
// differences along each axis over the cube (x..x+1, y..y+1) of frames a and b, edges repeated;
// b read with the cube moved by the starting flow rounded to whole pixels, (s_u, s_v), and E_t
// taking − E_x s_u − E_y s_v for it. Written as p = (E_x, E_y, E_t) / √(α² + E_x² + E_y²), what
// the sweep needs. Every expression is the reference's, in its order, and precise (no
// contraction), so that on an IEEE device (lavapipe) the terms are its float terms exactly.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "horn_schunck_params.h"

layout(local_size_x_id = 0, local_size_y_id = 1) in;

layout(std430, binding = 0) readonly buffer Frames { float frames[]; };
layout(std430, binding = 1) readonly buffer FlowIn { float flow_in[]; };
layout(std430, binding = 2) writeonly buffer Terms { float terms[]; };
layout(std430, binding = 3) writeonly buffer FlowOut { float flow_out[]; };

layout(push_constant) uniform Push { HornSchunckTermsParams p; };

// The coarse level's flow at coarse cube point (x, y), bilinear, clamped (sample_plane).
vec2 sample_coarse(float x, float y) {
  const HornSchunckLevel c = p.coarse;
  x = clamp(x, 0.0, float(c.width - 1));
  y = clamp(y, 0.0, float(c.height - 1));
  const int x0 = int(x), y0 = int(y);
  const int x1 = min(x0 + 1, c.width - 1), y1 = min(y0 + 1, c.height - 1);
  precise const float fx = x - float(x0), fy = y - float(y0);
  vec2 r;
  [[unroll]] for (int k = 0; k < 2; ++k) {
    const int o = k * c.plane;
    const float f00 = flow_in[o + y0 * c.stride + x0], f01 = flow_in[o + y0 * c.stride + x1];
    const float f10 = flow_in[o + y1 * c.stride + x0], f11 = flow_in[o + y1 * c.stride + x1];
    precise const float top = f00 + fx * (f01 - f00);
    precise const float bottom = f10 + fx * (f11 - f10);
    precise const float s = top + fy * (bottom - top);
    r[k] = s;
  }
  return r;
}

// std::lround: to the nearest integer, halves away from zero. (floor(x + 0.5) would take
// 0.49999997 to 1: the sum rounds up to 1.0.) x − trunc(x) is exact.
float round_half_away(float x) {
  const float t = trunc(x);
  return abs(x - t) >= 0.5 ? t + sign(x) : t;
}

void main() {
  const int x = int(gl_GlobalInvocationID.x), y = int(gl_GlobalInvocationID.y);
  const int w = p.level.width, h = p.level.height, stride = p.level.stride, plane = p.level.plane;
  if (x >= w || y >= h) return;
  const int k = y * stride + x;

  vec2 start = vec2(0.0);
  if (p.start == HS_START_EXPAND) {
    // Fine cube x is centred on coarse cube x/2 − ¼; the velocity doubles with the scale.
    precise const float cx = 0.5 * float(x) - 0.25, cy = 0.5 * float(y) - 0.25;
    precise const vec2 s = 2.0 * sample_coarse(cx, cy);
    start = s;
  } else if (p.start == HS_START_GIVEN) {
    start = vec2(flow_in[k], flow_in[plane + k]);
  }
  if (p.start != HS_START_GIVEN) {
    flow_out[k] = start.x;
    flow_out[plane + k] = start.y;
  }
  const float su = round_half_away(start.x), sv = round_half_away(start.y);

  const int x1 = min(x + 1, w - 1), y1 = min(y + 1, h - 1);
  const int bx0 = clamp(x + int(su), 0, w - 1), bx1 = clamp(x1 + int(su), 0, w - 1);
  const int by0 = clamp(y + int(sv), 0, h - 1), by1 = clamp(y1 + int(sv), 0, h - 1);
  const int a = p.frame_base, b = p.frame_base + plane;
  // aRC, bRC: R the row (y, then y + 1), C the column (x, then x + 1).
  const float a00 = frames[a + y * stride + x], a01 = frames[a + y * stride + x1];
  const float a10 = frames[a + y1 * stride + x], a11 = frames[a + y1 * stride + x1];
  const float b00 = frames[b + by0 * stride + bx0], b01 = frames[b + by0 * stride + bx1];
  const float b10 = frames[b + by1 * stride + bx0], b11 = frames[b + by1 * stride + bx1];
  precise const float ex = 0.25 * ((a01 - a00) + (a11 - a10) + (b01 - b00) + (b11 - b10));
  precise const float ey = 0.25 * ((a10 - a00) + (a11 - a01) + (b10 - b00) + (b11 - b01));
  precise const float et = 0.25 * ((b00 - a00) + (b10 - a10) + (b01 - a01) + (b11 - a11)) - (ex * su + ey * sv);
  precise const float s = 1.0 / sqrt(p.alpha2 + ex * ex + ey * ey);
  precise const float px = s * ex, py = s * ey, pt = s * et;
  terms[k] = px;
  terms[plane + k] = py;
  terms[2 * plane + k] = pt;
}
