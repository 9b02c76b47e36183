#version 450
// Block matching's scores (track/block_match.h): C(δ) = Σ(f − f̄)(h − h̄) / √(Σ(f − f̄)² Σ(h − h̄)²)
// for every whole-pixel offset of every point's search window, with the reference's two-pass
// centred sums, in float. One invocation scores one row of one point's window (the `search`
// offsets of one δy), so that each window pixel it loads serves every offset of the row; the
// host has gathered each point's window of the next frame (edges repeated) and its centred
// template with Σ(f − f̄)², and takes the argmax.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "block_match_params.h"

layout(local_size_x_id = 0) in;
layout(constant_id = 3) const int B = 13;  // block side
layout(constant_id = 4) const int S = 9;   // search side
const int W = B + S - 1;                   // window side
const int T = B * B + 1;                   // a template record: B² centred values, then Σ(f − f̄)²

layout(std430, binding = 0) readonly buffer Windows { float win[]; };
layout(std430, binding = 1) readonly buffer Templates { float tpl[]; };
layout(std430, binding = 2) writeonly buffer Scores { float score[]; };

layout(push_constant) uniform Push { BlockMatchParams p; };

void main() {
  const int id = int(gl_GlobalInvocationID.x);
  if (id >= p.rows) return;
  const int point = id / S, dy = id - point * S;
  const int w0 = (point * W + dy) * W;  // the first window row this δy's blocks cover
  const int t0 = point * T;

  // Pass 1: each candidate's mean.
  float mean[S];
  [[unroll]] for (int k = 0; k < S; ++k) mean[k] = 0.0;
  for (int y = 0; y < B; ++y) {
    float row[W];
    [[unroll]] for (int j = 0; j < W; ++j) row[j] = win[w0 + y * W + j];
    [[unroll]] for (int k = 0; k < S; ++k) {
      float r = 0.0;
      [[unroll]] for (int x = 0; x < B; ++x) r += row[k + x];
      mean[k] += r;
    }
  }
  [[unroll]] for (int k = 0; k < S; ++k) mean[k] /= float(B * B);

  // Pass 2: Σ(h − h̄)² and Σ(f − f̄)(h − h̄).
  float ss[S], cross[S];
  [[unroll]] for (int k = 0; k < S; ++k) {
    ss[k] = 0.0;
    cross[k] = 0.0;
  }
  for (int y = 0; y < B; ++y) {
    float row[W], f[B];
    [[unroll]] for (int j = 0; j < W; ++j) row[j] = win[w0 + y * W + j];
    [[unroll]] for (int x = 0; x < B; ++x) f[x] = tpl[t0 + y * B + x];
    [[unroll]] for (int k = 0; k < S; ++k) {
      [[unroll]] for (int x = 0; x < B; ++x) {
        const float d = row[k + x] - mean[k];
        ss[k] += d * d;
        cross[k] += f[x] * d;
      }
    }
  }

  const float tss = tpl[t0 + B * B];
  const int o = (point * S + dy) * S;
  [[unroll]] for (int k = 0; k < S; ++k) {
    float c = ss[k] >= p.flat_ss ? cross[k] / sqrt(tss * ss[k]) : 0.0;
    if (abs(ss[k] - p.flat_ss) <= p.band) c = RW_BLOCK_MATCH_UNSURE;
    score[o + k] = c;
  }
}
