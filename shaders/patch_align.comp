#version 450
// align_patch (track/patch_align.h) for a batch of requests, in float: forwards-additive affine
// Lucas–Kanade of a (2R + 1)² window, both windows brightness-normalised, Gaussian weights, a
// ridge holding A to its guess, the step cut to max_step, the epsilon stop, then the window's
// ZNCC. One workgroup (the device's subgroup, where it can be) aligns one request: each
// invocation samples a strided share of the window, the step's sums are subgroup sums, and
// every invocation solves the same small system and moves its copy of the warp identically.
// The host has made each request's normalised template and the flatness and in-frame checks
// of the guess, and re-aligns in double the requests this kernel marks RW_PATCH_UNSURE.
// Layouts measured: gpu/kernels/patch_align.cpp.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#include "patch_align_params.h"

layout(local_size_x_id = 0) in;
layout(constant_id = 3) const int R = 7;  // radius
layout(constant_id = 4) const int K = 4;  // samples per invocation: ⌈(2R + 1)² / local size⌉
const int SIDE = 2 * R + 1;
const int N = SIDE * SIDE;

// Level 0's values, then its dx, then its dy, each width × height.
layout(std430, binding = 0) readonly buffer Frame { float frame[]; };
// The window's N Gaussian weights, then each request's N normalised template values.
layout(std430, binding = 1) readonly buffer Templates { float tpl[]; };
layout(std430, binding = 2) readonly buffer Requests { PatchAlignRequest requests[]; };
layout(std430, binding = 3) writeonly buffer Results { PatchAlignResult results[]; };

layout(push_constant) uniform Push { PatchAlignParams p; };

// The raw sums of one step (see main): 15 for the position alone, 49 for the affine warp.
const int SUMS = 49;
shared float partial[SUMS * gl_WorkGroupSize.x];

// The sums of the first m of v over the workgroup, the same in every invocation (each adds the
// subgroups' sums in the same order): every invocation then solves the same small system to
// the same step, so that no decision needs a broadcast or a barrier of its own. Where the
// workgroup is one subgroup (the local size is the device's subgroup size), no barrier at all.
void sum_all(inout float v[SUMS], int m) {
  [[unroll]] for (int j = 0; j < m; ++j) v[j] = subgroupAdd(v[j]);
  if (gl_NumSubgroups == 1) return;
  barrier();  // the last sums' partials are read
  if (subgroupElect())
    [[unroll]] for (int j = 0; j < m; ++j) partial[j * gl_WorkGroupSize.x + gl_SubgroupID] = v[j];
  barrier();
  [[unroll]] for (int j = 0; j < m; ++j) {
    float t = 0.0;
    for (uint i = 0; i < gl_NumSubgroups; ++i) t += partial[j * gl_WorkGroupSize.x + i];
    v[j] = t;
  }
}

// track/gray_pyramid.h's sample3() at origin + q, edges repeated: the value and its derivatives.
// One path for the whole frame: sample()'s rule at the edge (the position clamped to the frame,
// the cell to its last whole one) is the plain bilinear cell inside it, and llvmpipe runs both
// sides of a branch that any lane takes (without the branch: 28 → 23 ms for 200 windows, on a
// noisy machine).
void cell(vec2 q, ivec2 o, out int k, out vec2 a) {
  const int W = p.width, H = p.height;
  const vec2 c = clamp(q, vec2(-o), vec2(W - 1, H - 1) - vec2(o));
  const ivec2 x0 = clamp(o + ivec2(floor(c)), ivec2(0), max(ivec2(W - 2, H - 2), ivec2(0)));
  a = vec2(W > 1 ? c.x - float(x0.x - o.x) : 0.0, H > 1 ? c.y - float(x0.y - o.y) : 0.0);
  k = x0.y * W + x0.x;
}

void sample3(vec2 q, ivec2 o, out float v, out float vx, out float vy) {
  int k;
  vec2 a;
  cell(q, o, k, a);
  const int W = p.width, plane = W * p.height;
  const int dx = p.width > 1 ? 1 : 0, dy = p.height > 1 ? W : 0;
  const float w00 = (1 - a.x) * (1 - a.y), w10 = a.x * (1 - a.y), w01 = (1 - a.x) * a.y, w11 = a.x * a.y;
  v = w00 * frame[k] + w10 * frame[k + dx] + w01 * frame[k + dy] + w11 * frame[k + dy + dx];
  k += plane;
  vx = w00 * frame[k] + w10 * frame[k + dx] + w01 * frame[k + dy] + w11 * frame[k + dy + dx];
  k += plane;
  vy = w00 * frame[k] + w10 * frame[k + dx] + w01 * frame[k + dy] + w11 * frame[k + dy + dx];
}

// sample(): the value alone.
float sample1(vec2 q, ivec2 o) {
  int k;
  vec2 a;
  cell(q, o, k, a);
  const int dx = p.width > 1 ? 1 : 0, dy = p.height > 1 ? p.width : 0;
  const float top = frame[k] + (frame[k + dx] - frame[k]) * a.x;
  const float bottom = frame[k + dy] + (frame[k + dy + dx] - frame[k + dy]) * a.x;
  return top + (bottom - top) * a.y;
}

// Distance of origin + c inside the in-frame bounds [−0.5, size − 0.5] (negative outside,
// NaN for a position that is not finite).
float inside_by(vec2 c, ivec2 o) {
  const vec2 lo = c - (vec2(-0.5) - vec2(o)), hi = (vec2(p.width, p.height) - 0.5 - vec2(o)) - c;
  return min(min(lo.x, lo.y), min(hi.x, hi.y));
}

bool in_frame(vec2 c, ivec2 o) {
  if (any(isnan(c)) || any(isinf(c))) return false;
  return inside_by(c, o) >= 0.0;
}

const int GO_ON = 0, CONVERGED = 1, FAILED = 2;

// The warp as every invocation holds it: the same in all of them.
struct Warp {
  vec2 c;  // − origin
  vec4 a;  // a11, a12, a21, a22
  int state;
  uint status;  // RW_PATCH_UNSURE or 0
};

// The step's end. Out of the frame ends it unaligned, a step under epsilon ends it converged;
// either decided within its band of the threshold is unsure.
void moved(inout Warp w, vec2 c, float step, ivec2 o) {
  w.c = c;
  const float by = inside_by(c, o);
  if (!in_frame(c, o)) {
    w.state = FAILED;
    if (!(by < -p.edge_band)) w.status |= RW_PATCH_UNSURE;
    return;
  }
  if (by <= p.edge_band) w.status |= RW_PATCH_UNSURE;
  if (abs(step - p.epsilon) <= p.step_band) w.status |= RW_PATCH_UNSURE;
  if (step < p.epsilon) w.state = CONVERGED;
}

// The 2 × 2 system of the position alone, from the raw sums (main): align_patch's sums of the
// normalised windows are these over ws or ws², the mean um of u taken out.
void solve_translation(inout Warp w, float v[SUMS], float ws, float um, ivec2 o) {
  const float n = float(N), sw = p.sum_weight, ws2 = ws * ws;
  const float mx = v[2] / (n * ws), my = v[3] / (n * ws);
  const float sx = v[7] / ws, sy = v[8] / ws;
  const float gx = v[9] / ws - (v[11] - um * v[7]) / ws2, gy = v[10] / ws - (v[12] - um * v[8]) / ws2;
  const float se = v[13] - (v[14] - um * sw) / ws;
  const float hxx = v[4] / ws2 - 2 * mx * sx + sw * mx * mx;
  const float hyy = v[6] / ws2 - 2 * my * sy + sw * my * my;
  const float hxy = v[5] / ws2 - mx * sy - my * sx + sw * mx * my;
  const float bx = gx - se * mx, by = gy - se * my;
  const float det = hxx * hyy - hxy * hxy;
  // Float's det carries about 2⁻²⁴·hxx·hyy of rounding per operation; under 1e-4 of hxx·hyy
  // the step's relative error could exceed 1e-3 (and the 1e-12 threshold be decided by it).
  if (!(det > 1e-4 * abs(hxx * hyy)) || !(det > 1e-10)) w.status |= RW_PATCH_UNSURE;
  if (!(det > 1e-12)) {
    w.state = FAILED;
    return;
  }
  vec2 dc = vec2((hyy * bx - hxy * by) / det, (hxx * by - hxy * bx) / det);
  const float len = length(dc);
  if (len > p.max_step) dc *= p.max_step / len;
  moved(w, w.c + dc, min(len, p.max_step), o);
}

// The 6 × 6 system in (c, A) with the ridge on A − A_guess, by Cholesky.
void solve_affine(inout Warp w, float v[SUMS], float ws, float um, vec4 a_guess, ivec2 o) {
  const float n = float(N), sw = p.sum_weight, ws2 = ws * ws;
  const float se = v[26] - (v[27] - um * sw) / ws;
  float m[6], sj[6], h[6][6], g[6];
  [[unroll]] for (int i = 0; i < 6; ++i) {
    m[i] = v[2 + i] / (n * ws);
    sj[i] = v[8 + i] / ws;
    g[i] = v[14 + i] / ws - (v[20 + i] - um * v[8 + i]) / ws2 - se * m[i];
  }
  int u = 28;
  [[unroll]] for (int i = 0; i < 6; ++i)
    [[unroll]] for (int j = i; j < 6; ++j, ++u) {
      h[i][j] = v[u] / ws2 - m[i] * sj[j] - sj[i] * m[j] + sw * m[i] * m[j];
      h[j][i] = h[i][j];
    }
  const float lambda = p.stiffness * ((h[2][2] + h[3][3] + h[4][4] + h[5][5]) / 4.0 + 1e-9);
  const vec4 da = w.a - a_guess;
  [[unroll]] for (int q = 0; q < 4; ++q) {
    h[2 + q][2 + q] += lambda;
    g[2 + q] -= lambda * da[q];
  }
  // H = L Lᵀ in place (lower triangle). A pivot that loses more than four digits of its
  // diagonal to cancellation leaves the step to float's rounding: unsure.
  bool ok = true;
  [[unroll]] for (int j = 0; j < 6; ++j) {
    float d = h[j][j];
    [[unroll]] for (int k = 0; k < j; ++k) d -= h[j][k] * h[j][k];
    if (!(d > 1e-4 * abs(h[j][j]))) w.status |= RW_PATCH_UNSURE;
    if (!(d > 0.0)) ok = false;
    const float l = sqrt(max(d, 1e-30));
    h[j][j] = l;
    [[unroll]] for (int i = j + 1; i < 6; ++i) {
      float s = h[i][j];
      [[unroll]] for (int k = 0; k < j; ++k) s -= h[i][k] * h[j][k];
      h[i][j] = s / l;
    }
  }
  if (!ok) {
    w.state = FAILED;
    return;
  }
  float y[6], x[6];
  [[unroll]] for (int i = 0; i < 6; ++i) {
    float s = g[i];
    [[unroll]] for (int k = 0; k < i; ++k) s -= h[i][k] * y[k];
    y[i] = s / h[i][i];
  }
  [[unroll]] for (int i = 5; i >= 0; --i) {
    float s = y[i];
    [[unroll]] for (int k = i + 1; k < 6; ++k) s -= h[k][i] * x[k];
    x[i] = s / h[i][i];
  }
  const vec2 dc = vec2(x[0], x[1]);
  const float len = length(dc);
  const float cut = len > p.max_step ? p.max_step / len : 1.0;
  w.a += cut * vec4(x[2], x[3], x[4], x[5]);
  moved(w, w.c + dc * cut, len * cut, o);
}

void main() {
  if (int(gl_WorkGroupID.x) >= p.count) return;  // the whole workgroup
  const int req = p.first + int(gl_WorkGroupID.x);
  const uint lid = gl_LocalInvocationID.x;
  const PatchAlignRequest rq = requests[req];
  const ivec2 o = ivec2(rq.origin_x, rq.origin_y);
  const vec4 a_guess = vec4(rq.a11, rq.a12, rq.a21, rq.a22);
  const bool translation_only = p.translation_only != 0;

  vec2 d[K];
  float t[K], wt[K];
  bool has[K];
  [[unroll]] for (int k = 0; k < K; ++k) {
    const int idx = int(lid) + k * int(gl_WorkGroupSize.x);
    has[k] = idx < N;
    d[k] = vec2(idx % SIDE - R, idx / SIDE - R);
    t[k] = has[k] ? tpl[N + req * N + idx] : 0.0;
    wt[k] = has[k] ? tpl[idx] : 0.0;
  }

  // One pass a step: the window's samples v as u = v − v0, v0 the last step's window mean (the
  // host's sample at the guess for the first), so that Σu and Σu² give its spread without the
  // cancellation of raw gray levels, and the sums of the normalised windows follow from raw
  // sums of u, its gradients and the template. Measured against two passes (align_patch's
  // order), the same fits within the tests' tolerances at half the barriers.
  Warp w = Warp(vec2(rq.guess_x, rq.guess_y), a_guess, GO_ON, 0u);
  float v0 = rq.v0;
  float sums[SUMS];
  for (int it = 0; it < p.iterations; ++it) {
    [[unroll]] for (int j = 0; j < SUMS; ++j) sums[j] = 0.0;
    [[unroll]] for (int k = 0; k < K; ++k) {
      if (!has[k]) continue;
      float v, gx, gy;
      sample3(w.c + vec2(w.a.x * d[k].x + w.a.y * d[k].y, w.a.z * d[k].x + w.a.w * d[k].y), o, v, gx, gy);
      const float u = v - v0, wk = wt[k], wu = wk * u, wtk = wk * t[k];
      sums[0] += u;
      sums[1] += u * u;
      if (translation_only) {
        sums[2] += gx;
        sums[3] += gy;
        sums[4] += wk * gx * gx;
        sums[5] += wk * gx * gy;
        sums[6] += wk * gy * gy;
        sums[7] += wk * gx;
        sums[8] += wk * gy;
        sums[9] += wtk * gx;
        sums[10] += wtk * gy;
        sums[11] += wu * gx;
        sums[12] += wu * gy;
        sums[13] += wtk;
        sums[14] += wu;
      } else {
        const float j[6] = float[6](gx, gy, gx * d[k].x, gx * d[k].y, gy * d[k].x, gy * d[k].y);
        [[unroll]] for (int i = 0; i < 6; ++i) {
          sums[2 + i] += j[i];
          sums[8 + i] += wk * j[i];
          sums[14 + i] += wtk * j[i];
          sums[20 + i] += wu * j[i];
        }
        sums[26] += wtk;
        sums[27] += wu;
        int u2 = 28;
        [[unroll]] for (int i = 0; i < 6; ++i)
          [[unroll]] for (int jj = i; jj < 6; ++jj, ++u2) sums[u2] += wk * j[i] * j[jj];
      }
    }
    if (translation_only)
      sum_all(sums, 15);
    else
      sum_all(sums, SUMS);
    const float um = sums[0] / float(N);
    const float ws = sqrt(max(sums[1] / float(N) - um * um, 0.0));
    if (ws < 2e-3) w.status |= RW_PATCH_UNSURE;
    if (ws < 1e-3) {
      w.state = FAILED;
      break;
    }
    if (translation_only)
      solve_translation(w, sums, ws, um, o);
    else
      solve_affine(w, sums, ws, um, a_guess, o);
    v0 += um;
    if (w.state != GO_ON) break;
  }

  float zncc = 0.0;
  if (w.state != FAILED) {
    // The frame's window at the final warp, against the template's double moments.
    [[unroll]] for (int j = 0; j < 4; ++j) sums[j] = 0.0;
    [[unroll]] for (int k = 0; k < K; ++k) {
      if (!has[k]) continue;
      const float u = sample1(w.c + vec2(w.a.x * d[k].x + w.a.y * d[k].y, w.a.z * d[k].x + w.a.w * d[k].y), o) - v0;
      const float tc = t[k] - rq.t_mean;
      sums[0] += u;
      sums[1] += u * u;
      sums[2] += tc * u;
      sums[3] += tc;
    }
    sum_all(sums, 4);
    const float um = sums[0] / float(N);
    const float bs = sqrt(max(sums[1] / float(N) - um * um, 0.0));
    if (bs < 1e-5) w.status |= RW_PATCH_UNSURE;
    if (!(rq.t_sd < 1e-6 || bs < 1e-6)) zncc = (sums[2] - um * sums[3]) / (float(N) * rq.t_sd * bs);
  }
  if (lid == 0) {
    PatchAlignResult r;
    r.a11 = w.a.x;
    r.a12 = w.a.y;
    r.a21 = w.a.z;
    r.a22 = w.a.w;
    r.x = w.c.x;
    r.y = w.c.y;
    r.zncc = zncc;
    r.status = w.status | (w.state == FAILED ? 0u : RW_PATCH_ALIGNED);
    results[req] = r;
  }
}
