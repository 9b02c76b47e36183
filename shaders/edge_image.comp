#version 450
// The snake's edge image (snap/edge_image.cpp) in one pass: each invocation reads the RGBA
// rows its tile and halo need and does gray, the Gaussian along x, along y and Sobel, in the
// CPU's order of operations (the two differ only where float contraction rounds otherwise).
//
// On lavapipe each storage-buffer access is a loop over the SIMD lanes, so loads dominate:
// no intermediate plane goes through memory, pixels are read four to a load, and the borders
// are replicated by padding, clamped row indices and selects rather than branches. RADIUS and
// the tile are specialisation constants, so the loops over taps and columns unroll.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "edge_params.h"

layout(local_size_x_id = 0, local_size_y_id = 1) in;
layout(constant_id = 3) const int RADIUS = 1;  // 0: no smoothing
layout(constant_id = 4) const int TILE_W = EDGE_TILE_W;
layout(constant_id = 5) const int TILE_H = EDGE_TILE_H;

const int TAPS = 2 * RADIUS + 1;
const int PAD = (RADIUS + 4) / 4 * 4;  // replicated pixels each side of a source row
const int COLS = TILE_W + 2;           // the tile and Sobel's neighbour on either side

layout(std430, binding = 0) readonly buffer Source { uvec4 src[]; };  // four RGBA8 pixels
layout(std430, binding = 1) readonly buffer Taps { float taps[]; };
layout(std430, binding = 2) writeonly buffer Dest { uint dst[]; };    // four 8-bit magnitudes

layout(push_constant) uniform Push { EdgeParams p; };

float gray(uint v) {
  return 0.299 * float(v & 0xffu) + 0.587 * float((v >> 8) & 0xffu) + 0.114 * float((v >> 16) & 0xffu);
}

// Gray smoothed along x on row y (clamped), columns x0 - 1 .. x0 + TILE_W. The source row
// starts PAD pixels left of the image's, so g[i] is column x0 - PAD + i.
void smooth_row(int y, int x0, float k[TAPS], out float a[COLS]) {
  const int base = (clamp(y, 0, p.height - 1) * p.in_stride + x0) / 4;
  float g[TILE_W + 2 * PAD];
  [[unroll]] for (int i = 0; i < TILE_W / 4 + PAD / 2; ++i) {
    const uvec4 q = src[base + i];
    g[4 * i] = gray(q.x);
    g[4 * i + 1] = gray(q.y);
    g[4 * i + 2] = gray(q.z);
    g[4 * i + 3] = gray(q.w);
  }
  [[unroll]] for (int c = 0; c < COLS; ++c) {
    const int j = PAD - 1 + c;
    float acc = 0.0;
    [[unroll]] for (int t = 0; t < TAPS; ++t) acc += k[t] * g[j - RADIUS + t];
    a[c] = RADIUS == 0 ? g[j] : acc;
  }
}

// The Gaussian along y as a pipeline of partial sums: acc[d] holds the row completed d rows
// from now, so each input row costs one multiply-add per tap and acc[0] is the row just done.
// (A window of input rows would cost the same and need copies.)
void feed(int y, int x0, float k[TAPS], inout float acc[TAPS][COLS]) {
  float a[COLS];
  smooth_row(y, x0, k, a);
  [[unroll]] for (int c = 0; c < COLS; ++c) {
    [[unroll]] for (int d = 0; d < TAPS - 1; ++d) acc[d][c] = acc[d + 1][c] + k[TAPS - 1 - d] * a[c];
    acc[TAPS - 1][c] = RADIUS == 0 ? a[c] : k[0] * a[c];
  }
}

void main() {
  const int x0 = int(gl_GlobalInvocationID.x) * TILE_W, y0 = int(gl_GlobalInvocationID.y) * TILE_H;
  const int w = p.width, h = p.height, q = p.stride / 4;
  if (x0 >= p.stride || y0 >= h) return;
  float k[TAPS];
  [[unroll]] for (int t = 0; t < TAPS; ++t) k[t] = taps[t];
  float acc[TAPS][COLS];
  float up[COLS], mid[COLS], dn[COLS];
  [[unroll]] for (int c = 0; c < COLS; ++c) {
    [[unroll]] for (int d = 0; d < TAPS; ++d) acc[d][c] = 0.0;
    dn[c] = 0.0;
  }
  // Rows loop rather than unroll: unrolled, a 16×8 tile at radius 6 took 1.9 s to compile.
  // The first 2·RADIUS + 2 input rows fill the pipeline up to smoothed rows y0 - 1 and y0.
  int next = y0 - 1 - RADIUS;  // the next input row
  [[dont_unroll]] for (int i = 0; i < 2 * RADIUS + 2; ++i) {
    feed(next++, x0, k, acc);
    [[unroll]] for (int c = 0; c < COLS; ++c) {
      mid[c] = dn[c];
      dn[c] = acc[0][c];
    }
  }
  [[dont_unroll]] for (int y = y0; y < min(y0 + TILE_H, h); ++y) {
    feed(next++, x0, k, acc);
    // Rows -1 and h, and columns -1 and w, were smoothed as if they were in the image; Sobel
    // takes the edge row or column itself in their place.
    float u[COLS], m[COLS], d[COLS];
    [[unroll]] for (int c = 0; c < COLS; ++c) {
      up[c] = mid[c];
      mid[c] = dn[c];
      dn[c] = acc[0][c];
      u[c] = y == 0 ? mid[c] : up[c];
      m[c] = mid[c];
      d[c] = y + 1 >= h ? mid[c] : dn[c];
    }
    uint packed[TILE_W / 4];
    [[unroll]] for (int c = 1; c <= TILE_W; ++c) {  // pixel x0 + c - 1
      const bool first = c == 1 && x0 == 0, last = x0 + c >= w;
      const float ul = first ? u[c] : u[c - 1], ml = first ? m[c] : m[c - 1], dl = first ? d[c] : d[c - 1];
      const float ur = last ? u[c] : u[c + 1], mr = last ? m[c] : m[c + 1], dr = last ? d[c] : d[c + 1];
      const float gx = (ur - ul) + 2.0 * (mr - ml) + (dr - dl);
      const float gy = (dl - ul) + 2.0 * (d[c] - u[c]) + (dr - ur);
      const uint b = uint(min(255.0, floor(sqrt(gx * gx + gy * gy) + 0.5)));
      const int v = (c - 1) / 4, sh = 8 * ((c - 1) % 4);
      packed[v] = sh == 0 ? b : packed[v] | (b << sh);
    }
    [[unroll]] for (int v = 0; v < TILE_W / 4; ++v) dst[y * q + x0 / 4 + v] = packed[v];
  }
}
