#version 450
// align_patch (track/patch_align.h) for a batch of requests, in float: forwards-additive affine
// Lucas–Kanade of a (2R + 1)² window, both windows brightness-normalised, Gaussian weights, a
// ridge holding A to its guess, the step cut to max_step, the epsilon stop, then the window's
// ZNCC. One workgroup aligns one request: each invocation samples a strided share of the window
// and keeps it in registers, the sums are subgroup sums gathered in shared memory, and
// invocation 0 solves the small system and moves the warp. The host has made each request's
// normalised template and made the flatness and in-frame checks of the guess, and re-aligns in
// double the requests this kernel marks RW_PATCH_UNSURE.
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

// Sums of the normal equations: 10 for the position alone, 40 for the affine warp.
const int SUMS = 40;
shared float partial[SUMS * gl_WorkGroupSize.x];
shared vec2 partial2[gl_WorkGroupSize.x];
shared vec2 s_pos;
shared vec4 s_a;   // a11, a12, a21, a22
shared int s_state;  // 0 go on, 1 converged, 2 not aligned
shared uint s_status;

const int GO_ON = 0, CONVERGED = 1, FAILED = 2;

// The sum over the workgroup, the same in every invocation.
vec2 sum_all(vec2 x) {
  const vec2 s = subgroupAdd(x);
  if (subgroupElect()) partial2[gl_SubgroupID] = s;
  barrier();
  vec2 t = vec2(0.0);
  for (uint i = 0; i < gl_NumSubgroups; ++i) t += partial2[i];
  barrier();  // partial2 is read before the next sum writes it
  return t;
}

// The sums of the first m of v over the workgroup, into v of invocation 0.
void sum_to_first(inout float v[SUMS], int m) {
  for (int j = 0; j < m; ++j) {
    const float s = subgroupAdd(v[j]);
    if (subgroupElect()) partial[j * gl_WorkGroupSize.x + gl_SubgroupID] = s;
  }
  barrier();
  if (gl_LocalInvocationID.x == 0)
    for (int j = 0; j < m; ++j) {
      float t = 0.0;
      for (uint i = 0; i < gl_NumSubgroups; ++i) t += partial[j * gl_WorkGroupSize.x + i];
      v[j] = t;
    }
}

// track/gray_pyramid.h's sample() of plane `plane` at origin + q, edges repeated; the lerp form.
float sample1(int plane, vec2 q, ivec2 o) {
  const int W = p.width, H = p.height;
  const vec2 fl = floor(q);
  int x0 = o.x + int(fl.x), y0 = o.y + int(fl.y);
  float ax = q.x - fl.x, ay = q.y - fl.y;
  if (x0 < 0 || y0 < 0 || x0 >= W - 1 || y0 >= H - 1) {
    const float x = clamp(q.x, float(-o.x), float(W - 1 - o.x)), y = clamp(q.y, float(-o.y), float(H - 1 - o.y));
    x0 = max(0, min(o.x + int(floor(x)), W - 2));
    y0 = max(0, min(o.y + int(floor(y)), H - 2));
    ax = W > 1 ? x - float(x0 - o.x) : 0.0;
    ay = H > 1 ? y - float(y0 - o.y) : 0.0;
  }
  const int x1 = min(x0 + 1, W - 1), y1 = min(y0 + 1, H - 1);
  const int r0 = plane * W * H + y0 * W, r1 = plane * W * H + y1 * W;
  const float top = frame[r0 + x0] + (frame[r0 + x1] - frame[r0 + x0]) * ax;
  const float bottom = frame[r1 + x0] + (frame[r1 + x1] - frame[r1 + x0]) * ax;
  return top + (bottom - top) * ay;
}

// sample3(): the value and its derivatives, the bilinear weights found once inside the frame.
void sample3(vec2 q, ivec2 o, out float v, out float vx, out float vy) {
  const int W = p.width, H = p.height;
  const vec2 fl = floor(q);
  const int x0 = o.x + int(fl.x), y0 = o.y + int(fl.y);
  if (x0 < 0 || y0 < 0 || x0 >= W - 1 || y0 >= H - 1) {
    v = sample1(0, q, o);
    vx = sample1(1, q, o);
    vy = sample1(2, q, o);
    return;
  }
  const float ax = q.x - fl.x, ay = q.y - fl.y;
  const float w00 = (1 - ax) * (1 - ay), w10 = ax * (1 - ay), w01 = (1 - ax) * ay, w11 = ax * ay;
  const int k = y0 * W + x0, k1 = k + W, plane = W * H;
  v = w00 * frame[k] + w10 * frame[k + 1] + w01 * frame[k1] + w11 * frame[k1 + 1];
  vx = w00 * frame[plane + k] + w10 * frame[plane + k + 1] + w01 * frame[plane + k1] + w11 * frame[plane + k1 + 1];
  vy = w00 * frame[2 * plane + k] + w10 * frame[2 * plane + k + 1] + w01 * frame[2 * plane + k1] +
       w11 * frame[2 * plane + k1 + 1];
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

// Invocation 0: the step's end. Out of the frame ends it unaligned, a step under epsilon ends it
// converged; either decided within its band of the threshold is unsure.
void moved(vec2 c, float step, ivec2 o) {
  s_pos = c;
  const float by = inside_by(c, o);
  if (!in_frame(c, o)) {
    s_state = FAILED;
    if (!(by < -p.edge_band)) s_status |= RW_PATCH_UNSURE;
    return;
  }
  if (by <= p.edge_band) s_status |= RW_PATCH_UNSURE;
  if (abs(step - p.epsilon) <= p.step_band) s_status |= RW_PATCH_UNSURE;
  if (step < p.epsilon) s_state = CONVERGED;
}

// Invocation 0: the 2 × 2 system of the position alone.
void solve_translation(float v[SUMS], ivec2 o) {
  const float n = float(N), sw = p.sum_weight;
  const float mx = v[0] / n, my = v[1] / n;
  const float hxx = v[2] - 2 * mx * v[5] + sw * mx * mx;
  const float hyy = v[4] - 2 * my * v[6] + sw * my * my;
  const float hxy = v[3] - mx * v[6] - my * v[5] + sw * mx * my;
  const float gx = v[7] - v[9] * mx, gy = v[8] - v[9] * my;
  const float det = hxx * hyy - hxy * hxy;
  // Float's det carries about 2⁻²⁴·hxx·hyy of rounding per operation; under 1e-4 of hxx·hyy
  // the step's relative error could exceed 1e-3 (and the 1e-12 threshold be decided by it).
  if (!(det > 1e-4 * abs(hxx * hyy)) || !(det > 1e-10)) s_status |= RW_PATCH_UNSURE;
  if (!(det > 1e-12)) {
    s_state = FAILED;
    return;
  }
  vec2 dc = vec2((hyy * gx - hxy * gy) / det, (hxx * gy - hxy * gx) / det);
  const float len = length(dc);
  if (len > p.max_step) dc *= p.max_step / len;
  moved(s_pos + dc, min(len, p.max_step), o);
}

// Invocation 0: the 6 × 6 system in (c, A) with the ridge on A − A_guess, by Cholesky.
void solve_affine(float v[SUMS], vec4 a_guess, ivec2 o) {
  const float n = float(N), sw = p.sum_weight, se = v[18];
  float m[6], h[6][6], g[6];
  [[unroll]] for (int i = 0; i < 6; ++i) m[i] = v[i] / n;
  int u = 19;
  [[unroll]] for (int i = 0; i < 6; ++i)
    [[unroll]] for (int j = i; j < 6; ++j, ++u) {
      h[i][j] = v[u] - m[i] * v[6 + j] - v[6 + i] * m[j] + sw * m[i] * m[j];
      h[j][i] = h[i][j];
    }
  [[unroll]] for (int i = 0; i < 6; ++i) g[i] = v[12 + i] - se * m[i];
  const float lambda = p.stiffness * ((h[2][2] + h[3][3] + h[4][4] + h[5][5]) / 4.0 + 1e-9);
  const vec4 da = s_a - a_guess;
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
    if (!(d > 1e-4 * abs(h[j][j]))) s_status |= RW_PATCH_UNSURE;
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
    s_state = FAILED;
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
  s_a += cut * vec4(x[2], x[3], x[4], x[5]);
  moved(s_pos + dc * cut, len * cut, o);
}

void main() {
  const int req = p.first + int(gl_WorkGroupID.x);
  if (int(gl_WorkGroupID.x) >= p.count) return;  // the whole workgroup
  const uint lid = gl_LocalInvocationID.x;
  const PatchAlignRequest rq = requests[req];
  const ivec2 o = ivec2(rq.origin_x, rq.origin_y);
  const vec4 a_guess = vec4(rq.a11, rq.a12, rq.a21, rq.a22);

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
  if (lid == 0) {
    s_pos = vec2(rq.guess_x, rq.guess_y);
    s_a = a_guess;
    s_state = GO_ON;
    s_status = 0;
  }
  barrier();

  float v[K], gx[K], gy[K];
  for (int it = 0; it < p.iterations; ++it) {
    const vec2 c = s_pos;
    const vec4 a = s_a;
    float s = 0.0;
    [[unroll]] for (int k = 0; k < K; ++k) {
      v[k] = gx[k] = gy[k] = 0.0;
      if (has[k]) {
        sample3(c + vec2(a.x * d[k].x + a.y * d[k].y, a.z * d[k].x + a.w * d[k].y), o, v[k], gx[k], gy[k]);
        s += v[k];
      }
    }
    const float wm = sum_all(vec2(s, 0.0)).x / float(N);
    float q = 0.0;
    [[unroll]] for (int k = 0; k < K; ++k)
      if (has[k]) q += (v[k] - wm) * (v[k] - wm);
    const float ws = sqrt(sum_all(vec2(q, 0.0)).x / float(N));
    if (ws < 2e-3 && lid == 0) s_status |= RW_PATCH_UNSURE;
    if (ws < 1e-3) {
      if (lid == 0) s_state = FAILED;
      break;
    }

    float sums[SUMS];
    [[unroll]] for (int j = 0; j < SUMS; ++j) sums[j] = 0.0;
    if (p.translation_only != 0) {
      [[unroll]] for (int k = 0; k < K; ++k) {
        if (!has[k]) continue;
        const float ax = gx[k] / ws, ay = gy[k] / ws, w = wt[k];
        const float e = t[k] - (v[k] - wm) / ws;
        sums[0] += ax;
        sums[1] += ay;
        sums[2] += w * ax * ax;
        sums[3] += w * ax * ay;
        sums[4] += w * ay * ay;
        sums[5] += w * ax;
        sums[6] += w * ay;
        sums[7] += w * e * ax;
        sums[8] += w * e * ay;
        sums[9] += w * e;
      }
      sum_to_first(sums, 10);
      if (lid == 0) solve_translation(sums, o);
    } else {
      [[unroll]] for (int k = 0; k < K; ++k) {
        if (!has[k]) continue;
        const float ax = gx[k] / ws, ay = gy[k] / ws, w = wt[k];
        const float e = t[k] - (v[k] - wm) / ws;
        const float j[6] = float[6](ax, ay, ax * d[k].x, ax * d[k].y, ay * d[k].x, ay * d[k].y);
        [[unroll]] for (int i = 0; i < 6; ++i) {
          sums[i] += j[i];
          sums[6 + i] += w * j[i];
          sums[12 + i] += w * e * j[i];
        }
        sums[18] += w * e;
        int u = 19;
        [[unroll]] for (int i = 0; i < 6; ++i)
          [[unroll]] for (int jj = i; jj < 6; ++jj, ++u) sums[u] += w * j[i] * j[jj];
      }
      sum_to_first(sums, SUMS);
      if (lid == 0) solve_affine(sums, a_guess, o);
    }
    barrier();
    if (s_state != GO_ON) break;
  }
  barrier();

  const vec2 c = s_pos;
  const vec4 a = s_a;
  const bool failed = s_state == FAILED;
  float zncc = 0.0;
  if (!failed) {
    // The frame's window at the final warp, against the template's double moments.
    float s = 0.0;
    [[unroll]] for (int k = 0; k < K; ++k) {
      v[k] = 0.0;
      if (has[k]) {
        v[k] = sample1(0, c + vec2(a.x * d[k].x + a.y * d[k].y, a.z * d[k].x + a.w * d[k].y), o);
        s += v[k];
      }
    }
    const float bm = sum_all(vec2(s, 0.0)).x / float(N);
    vec2 qc = vec2(0.0);
    [[unroll]] for (int k = 0; k < K; ++k)
      if (has[k]) qc += vec2((v[k] - bm) * (v[k] - bm), (t[k] - rq.t_mean) * (v[k] - bm));
    qc = sum_all(qc);
    const float bs = sqrt(qc.x / float(N));
    if (bs < 1e-5 && lid == 0) s_status |= RW_PATCH_UNSURE;
    if (!(rq.t_sd < 1e-6 || bs < 1e-6)) zncc = qc.y / (float(N) * rq.t_sd * bs);
  }
  if (lid == 0) {
    PatchAlignResult r;
    r.a11 = a.x;
    r.a12 = a.y;
    r.a21 = a.z;
    r.a22 = a.w;
    r.x = c.x;
    r.y = c.y;
    r.zncc = zncc;
    r.status = s_status | (failed ? 0u : RW_PATCH_ALIGNED);
    results[req] = r;
  }
}
