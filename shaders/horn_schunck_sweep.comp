#version 450
// SWEEPS Jacobi sweeps of the thesis' update (§4.1.2; track/horn_schunck.cpp, update_row) in one
// dispatch: with ū, v̄ the 1/6–1/12 local average of the flow (edges repeated) and p the cube
// terms, u ← ū − p_x (p_x ū + p_y v̄ + p_t), v ← v̄ − p_y (…), every cell from the sweep before.
//
// Each invocation owns COLS columns × ROWS rows of the output and walks down its rows once,
// carrying the flow through the sweeps as a pipeline held in registers: sweep s of row r needs
// sweep s − 1 of rows r − 1..r + 1, so each loaded row feeds sweep 1 one row behind it, sweep 2
// two rows behind, and so on. The overlap with the neighbouring invocations (HALO ≥ SWEEPS columns
// each side, SWEEPS rows above and below) is computed twice instead of exchanged, so no cell
// waits on another invocation and the result is each sweep's own, exactly as one sweep a
// dispatch would give it. Cells past the frame's edge are computed from clamped loads but never
// read: a cell on the edge takes itself for its missing neighbour, as the reference does.
// On lavapipe every storage-buffer load is a loop over the SIMD lanes; here a cell is loaded
// once for SWEEPS sweeps, and what the pipeline holds stays in registers or on the stack.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "horn_schunck_params.h"

layout(local_size_x_id = 0, local_size_y_id = 1) in;
layout(constant_id = 3) const int SWEEPS = 4;
layout(constant_id = 4) const int COLS = 8;   // a multiple of 4
layout(constant_id = 5) const int ROWS = 64;

const int HALO = (SWEEPS + 3) / 4 * 4;  // whole float4 loads either side
const int N = COLS + 2 * HALO;          // columns held, from x0 − HALO
const int Q = N / 4;

layout(std430, binding = 0) readonly buffer Terms { vec4 terms[]; };
layout(std430, binding = 1) readonly buffer FlowIn { vec4 flow_in[]; };
layout(std430, binding = 2) writeonly buffer FlowOut { vec4 flow_out[]; };

layout(push_constant) uniform Push { HornSchunckSweepParams p; };

// Row `row` (clamped) of the plane at float4 `base`, float4 columns q0.. (clamped: what lies
// past the edge is never used).
void load_row(bool from_terms, int base, int row, int q0, out float r[N]) {
  const int qs = p.level.stride / 4;
  const int at = base + clamp(row, 0, p.level.height - 1) * qs;
  [[unroll]] for (int j = 0; j < Q; ++j) {
    const int q = at + clamp(q0 + j, 0, qs - 1);
    const vec4 v = from_terms ? terms[q] : flow_in[q];
    r[4 * j] = v.x;
    r[4 * j + 1] = v.y;
    r[4 * j + 2] = v.z;
    r[4 * j + 3] = v.w;
  }
}

void main() {
  const int x0 = int(gl_GlobalInvocationID.x) * COLS, y0 = int(gl_GlobalInvocationID.y) * ROWS;
  const int w = p.level.width, h = p.level.height, pq = p.level.plane / 4, qs = p.level.stride / 4;
  if (x0 >= w || y0 >= h) return;
  const float W6 = uintBitsToFloat(HS_EDGE_WEIGHT_BITS), W12 = uintBitsToFloat(HS_CORNER_WEIGHT_BITS);
  const int q0 = (x0 - HALO) / 4;
  bool left_edge[N], right_edge[N];
  [[unroll]] for (int c = 0; c < N; ++c) {
    left_edge[c] = x0 - HALO + c == 0;
    right_edge[c] = x0 - HALO + c == w - 1;
  }

  // win_u[s][0..2]: rows r − 1, r, r + 1 of sweep s, where r is the row sweep s + 1 does next.
  float win_u[SWEEPS][3][N], win_v[SWEEPS][3][N];
  // terms of the rows sweeps 1..SWEEPS do next: tx[s] for sweep s + 1.
  float tx[SWEEPS][N], ty[SWEEPS][N], tt[SWEEPS][N];
  [[unroll]] for (int s = 0; s < SWEEPS; ++s)
    [[unroll]] for (int c = 0; c < N; ++c) {
      [[unroll]] for (int k = 0; k < 3; ++k) {
        win_u[s][k][c] = 0.0;
        win_v[s][k][c] = 0.0;
      }
      tx[s][c] = 0.0;
      ty[s][c] = 0.0;
      tt[s][c] = 0.0;
    }

  const int y_end = min(y0 + ROWS, h);
  [[dont_unroll]] for (int i = y0 - SWEEPS; i < y_end + SWEEPS; ++i) {
    // (Arrays sized by specialisation constants are copied element by element.)
    [[unroll]] for (int s = SWEEPS - 1; s > 0; --s)
      [[unroll]] for (int c = 0; c < N; ++c) {
        tx[s][c] = tx[s - 1][c];
        ty[s][c] = ty[s - 1][c];
        tt[s][c] = tt[s - 1][c];
      }
    load_row(true, 0, i - 1, q0, tx[0]);
    load_row(true, pq, i - 1, q0, ty[0]);
    load_row(true, 2 * pq, i - 1, q0, tt[0]);
    [[unroll]] for (int c = 0; c < N; ++c) {
      win_u[0][0][c] = win_u[0][1][c];
      win_u[0][1][c] = win_u[0][2][c];
      win_v[0][0][c] = win_v[0][1][c];
      win_v[0][1][c] = win_v[0][2][c];
    }
    load_row(false, 0, i, q0, win_u[0][2]);
    load_row(false, pq, i, q0, win_v[0][2]);

    [[unroll]] for (int s = 1; s <= SWEEPS; ++s) {
      const int r = i - s;
      const bool top = r == 0, bottom = r == h - 1;
      float nu[N], nv[N];
      // Sweep s is needed over lo ..< N − lo. The loops over c run over constant bounds with
      // the range as a condition: a loop whose bounds depend on s is not unrolled before the
      // loop over s, which then keeps its nested loops and is not unrolled either, and every
      // array here becomes memory indexed lane by lane. Measured at 394² on lavapipe, 4 sweeps
      // a dispatch: 15 ms a sweep with such bounds, about 1 ms with these.
      const int lo = HALO - SWEEPS + s;
      [[unroll]] for (int c = 1; c < N - 1; ++c) {
        if (c < lo || c >= N - lo) {
          nu[c] = 0.0;
          nv[c] = 0.0;
        } else {
          const bool l = left_edge[c], rt = right_edge[c];
          const int cl = c - 1, cr = c + 1;
          // up, mid, down rows with the frame's edge repeated, then left, centre, right
          float uu[3], um[3], ud[3], vu[3], vm[3], vd[3];
          [[unroll]] for (int k = 0; k < 3; ++k) {
            const int cc = k == 0 ? cl : k == 1 ? c : cr;
            um[k] = win_u[s - 1][1][cc];
            vm[k] = win_v[s - 1][1][cc];
            uu[k] = top ? um[k] : win_u[s - 1][0][cc];
            vu[k] = top ? vm[k] : win_v[s - 1][0][cc];
            ud[k] = bottom ? um[k] : win_u[s - 1][2][cc];
            vd[k] = bottom ? vm[k] : win_v[s - 1][2][cc];
          }
          if (l) {
            uu[0] = uu[1]; um[0] = um[1]; ud[0] = ud[1];
            vu[0] = vu[1]; vm[0] = vm[1]; vd[0] = vd[1];
          }
          if (rt) {
            uu[2] = uu[1]; um[2] = um[1]; ud[2] = ud[1];
            vu[2] = vu[1]; vm[2] = vm[1]; vd[2] = vd[1];
          }
          precise const float ub = W6 * (uu[1] + ud[1] + um[0] + um[2]) + W12 * (uu[0] + uu[2] + ud[0] + ud[2]);
          precise const float vb = W6 * (vu[1] + vd[1] + vm[0] + vm[2]) + W12 * (vu[0] + vu[2] + vd[0] + vd[2]);
          const float px = tx[s - 1][c], py = ty[s - 1][c], pt = tt[s - 1][c];
          precise const float res = px * ub + py * vb + pt;
          precise const float un = ub - px * res, vn = vb - py * res;
          nu[c] = un;
          nv[c] = vn;
        }
      }
      if (s < SWEEPS) {
        [[unroll]] for (int c = 1; c < N - 1; ++c) {
          win_u[s][0][c] = win_u[s][1][c];
          win_u[s][1][c] = win_u[s][2][c];
          win_u[s][2][c] = nu[c];
          win_v[s][0][c] = win_v[s][1][c];
          win_v[s][1][c] = win_v[s][2][c];
          win_v[s][2][c] = nv[c];
        }
      } else if (r >= y0 && r < y_end) {
        [[unroll]] for (int j = 0; j < COLS / 4; ++j) {
          if (x0 + 4 * j < w) {
            const int q = r * qs + x0 / 4 + j;
            const int c = HALO + 4 * j;
            flow_out[q] = vec4(nu[c], nu[c + 1], nu[c + 2], nu[c + 3]);
            flow_out[pq + q] = vec4(nv[c], nv[c + 1], nv[c + 2], nv[c + 3]);
          }
        }
      }
    }
  }
}
