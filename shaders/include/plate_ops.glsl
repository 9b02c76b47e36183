// The plate operator and the multigrid operations of one node, shared by plate_level.comp
// (one dispatch per operation on the fine levels) and plate_coarse.comp (one workgroup runs a
// whole run of operations on the coarse levels). Mirrors solve/plate_ref.cpp.
#include "plate_params.h"

#ifndef PLATE_COHERENT
#define PLATE_COHERENT
#endif

layout(std430, binding = 0) readonly buffer Masks { uint mask[]; };
layout(std430, binding = 1) readonly buffer SpringIndex { int spring_index[]; };
layout(std430, binding = 2) readonly buffer SpringTable { float spring_table[]; };
layout(std430, binding = 3) readonly buffer Levels { PlateLevelDesc levels[]; };
layout(std430, binding = 4) readonly buffer Ops { PlateOp ops[]; };
layout(std430, binding = 5) readonly buffer Inverse { float inverse[]; };
layout(std430, binding = 6) PLATE_COHERENT buffer F { vec2 f[]; };
layout(std430, binding = 7) PLATE_COHERENT buffer U { vec2 u[]; };
layout(std430, binding = 8) PLATE_COHERENT buffer D { vec2 d[]; };
layout(std430, binding = 9) PLATE_COHERENT buffer R { vec2 r[]; };
layout(std430, binding = 10) readonly buffer Taps { uint taps[]; };

layout(push_constant) uniform Push { PlatePush pc; };

vec2 u_at(PlateLevelDesc L, int h, int i, int j) { return u[h * pc.half_stride + L.node_offset + j * L.nx + i]; }
uint mask_at(PlateLevelDesc L, int i, int j) { return mask[L.node_offset + j * L.nx + i]; }

float has(uint m, uint bit) { return (m & bit) != 0u ? 1.0 : 0.0; }

// (A u)_n gathered from the molecules that contain node n, and the l1 norm of A's row n.
// Written without branches: every neighbour is loaded (clamped to the grid) and every
// molecule weighted by its mask bit, because lavapipe runs both sides of a branch whose lanes
// disagree, and the border nodes would otherwise pay for every case (measured: 6.5 ms per
// step at 225² with branches, see README).
vec2 apply_plate(PlateLevelDesc L, int h, int i, int j, out float l1) {
  const float w = L.plate_w, w2 = 2.0 * L.plate_w, e = pc.membrane;
  const int il = max(i - 1, 0), ir = min(i + 1, L.nx - 1), il2 = max(i - 2, 0), ir2 = min(i + 2, L.nx - 1);
  const int ju = max(j - 1, 0), jd = min(j + 1, L.ny - 1), ju2 = max(j - 2, 0), jd2 = min(j + 2, L.ny - 1);
  const vec2 c = u_at(L, h, i, j);
  const vec2 l = u_at(L, h, il, j), r = u_at(L, h, ir, j), up = u_at(L, h, i, ju), dn = u_at(L, h, i, jd);
  const vec2 l2 = u_at(L, h, il2, j), r2 = u_at(L, h, ir2, j), up2 = u_at(L, h, i, ju2), dn2 = u_at(L, h, i, jd2);
  const vec2 ul = u_at(L, h, il, ju), ur = u_at(L, h, ir, ju), dl = u_at(L, h, il, jd), dr = u_at(L, h, ir, jd);
  // Masks of the nodes whose molecules reach n; a missing neighbour has no bits.
  const uint m = mask_at(L, i, j);
  const uint ml = i > 0 ? mask_at(L, il, j) : 0u, mr = i + 1 < L.nx ? mask_at(L, ir, j) : 0u;
  const uint mu = j > 0 ? mask_at(L, i, ju) : 0u, md = j + 1 < L.ny ? mask_at(L, i, jd) : 0u;
  const uint mul = (i > 0 && j > 0) ? mask_at(L, il, ju) : 0u;
  const float xl = has(ml, PLATE_XX), xc = has(m, PLATE_XX), xr = has(mr, PLATE_XX);
  const float yu = has(mu, PLATE_YY), yc = has(m, PLATE_YY), yd = has(md, PLATE_YY);
  const float c00 = has(mul, PLATE_XY), c10 = has(mu, PLATE_XY), c01 = has(ml, PLATE_XY), c11 = has(m, PLATE_XY);
  vec2 acc = w * (xl * (l2 - 2.0 * l + c) - 2.0 * xc * (l - 2.0 * c + r) + xr * (c - 2.0 * r + r2));
  acc += w * (yu * (up2 - 2.0 * up + c) - 2.0 * yc * (up - 2.0 * c + dn) + yd * (c - 2.0 * dn + dn2));
  // The four cells around n: its coefficient is +1 in the cells anchored up-left and at n,
  // -1 in the other two.
  acc += w2 * (c00 * (ul - up - l + c) - c10 * (up - ur - c + r) - c01 * (l - c - dl + dn) + c11 * (c - r - dn + dr));
  l1 = w * 4.0 * (xl + 2.0 * xc + xr + yu + 2.0 * yc + yd) + w2 * 4.0 * (c00 + c10 + c01 + c11);
  const float el = has(ml, PLATE_EX), er = has(m, PLATE_EX), eu = has(mu, PLATE_EY), ed = has(m, PLATE_EY);
  acc += e * (el * (c - l) - er * (r - c) + eu * (c - up) - ed * (dn - c));
  l1 += 2.0 * e * (el + er + eu + ed);
  const int slot = spring_index[L.node_offset + j * L.nx + i];
  if (slot >= 0) {
    const int r = L.spring_radius, side = 2 * r + 1;
    const int base = L.spring_offset + slot * (1 + side * side);
    l1 += spring_table[base];
    for (int b = -r; b <= r; ++b)
      for (int a = -r; a <= r; ++a) {
        const float c = spring_table[base + 1 + (b + r) * side + (a + r)];
        if (c != 0.0) acc += c * u_at(L, h, i + a, j + b);
      }
  }
  return acc;
}

// 1-D cubic prolongation weight of coarse node I at fine node fi (plate_system.cpp).
float prolong_weight(int fi, int I, int nc) {
  if ((fi & 1) == 0) return (fi / 2 == I) ? 1.0 : 0.0;
  const int a = fi / 2;
  if (nc == 2) return (I == a || I == a + 1) ? 0.5 : 0.0;
  if (a == 0) return I == 0 ? 0.375 : (I == 1 ? 0.75 : (I == 2 ? -0.125 : 0.0));
  if (a + 1 == nc - 1) return I == a - 1 ? -0.125 : (I == a ? 0.75 : (I == a + 1 ? 0.375 : 0.0));
  if (I == a - 1 || I == a + 2) return -0.0625;
  if (I == a || I == a + 1) return 0.5625;
  return 0.0;
}

// 2-D transfer weight between node (fi, fj) of L and node (I, J) of the coarser C, over the
// taps the node may use (those not across a tear), renormalised (plate_system.cpp).
float transfer_weight(PlateLevelDesc L, PlateLevelDesc C, int fi, int fj, int I, int J) {
  const uint t = taps[L.node_offset + fj * L.nx + fi];
  if (t == 0xFFFFu) return prolong_weight(fi, I, C.nx) * prolong_weight(fj, J, C.ny);
  const int bx = fi / 2 - 1, by = fj / 2 - 1, tx = I - bx, ty = J - by;
  if (tx < 0 || tx > 3 || ty < 0 || ty > 3 || ((t >> uint(4 * ty + tx)) & 1u) == 0u) return 0.0;
  float norm = 0.0;
  for (int b = 0; b < 4; ++b)
    for (int a = 0; a < 4; ++a)
      if (((t >> uint(4 * b + a)) & 1u) != 0u) norm += prolong_weight(fi, bx + a, C.nx) * prolong_weight(fj, by + b, C.ny);
  return prolong_weight(fi, I, C.nx) * prolong_weight(fj, J, C.ny) / norm;
}

// The grid an operation writes: the coarse level for a restriction, its own level otherwise.
ivec2 op_extent(PlateOp op, PlateLevelDesc L, PlateLevelDesc C) {
  return op.kind == PLATE_OP_RESTRICT ? ivec2(C.nx, C.ny) : ivec2(L.nx, L.ny);
}

// Node (i, j) of the level the operation writes (the coarse one for a restriction).
void run_op_node(PlateOp op, PlateLevelDesc L, PlateLevelDesc C, int i, int j) {
  const int n = j * (op.kind == PLATE_OP_RESTRICT ? C.nx : L.nx) + i;
  if (op.kind == PLATE_OP_SMOOTH) {
    float l1;
    const vec2 au = apply_plate(L, op.u_in, i, j, l1);
    const int k = L.node_offset + n;
    const vec2 z = l1 > 0.0 ? (f[k] - au) / l1 : vec2(0.0);
    const vec2 dn = op.a * d[k] + op.b * z;
    d[k] = dn;
    u[op.u_out * pc.half_stride + k] = u[op.u_in * pc.half_stride + k] + dn;
  } else if (op.kind == PLATE_OP_RESIDUAL) {
    float l1;
    const vec2 au = apply_plate(L, op.u_in, i, j, l1);
    const int k = L.node_offset + n;
    r[k] = f[k] - au;
  } else if (op.kind == PLATE_OP_APPLY) {
    float l1;
    r[L.node_offset + n] = apply_plate(L, op.u_in, i, j, l1);
  } else if (op.kind == PLATE_OP_RESTRICT) {
    const int I = i, J = j;
    vec2 s = vec2(0.0);
    if ((mask_at(C, I, J) & PLATE_CUT_TAPS) == 0u) {
      // No tear near: the separable cubic weights, as before cuts existed.
      for (int fj = max(0, 2 * J - 3); fj <= min(L.ny - 1, 2 * J + 3); ++fj) {
        const float wy = prolong_weight(fj, J, C.ny);
        if (wy == 0.0) continue;
        for (int fi = max(0, 2 * I - 3); fi <= min(L.nx - 1, 2 * I + 3); ++fi) {
          const float wx = prolong_weight(fi, I, C.nx);
          if (wx == 0.0) continue;
          const int k = L.node_offset + fj * L.nx + fi;
          s += (wx * wy) * (op.arg == 1 ? f[k] : r[k]);
        }
      }
    } else {
      for (int fj = max(0, 2 * J - 3); fj <= min(L.ny - 1, 2 * J + 3); ++fj)
        for (int fi = max(0, 2 * I - 3); fi <= min(L.nx - 1, 2 * I + 3); ++fi) {
          const float w = transfer_weight(L, C, fi, fj, I, J);
          if (w == 0.0) continue;
          const int k = L.node_offset + fj * L.nx + fi;
          s += w * (op.arg == 1 ? f[k] : r[k]);
        }
    }
    f[C.node_offset + n] = s;
  } else if (op.kind == PLATE_OP_ZERO) {
    u[op.u_out * pc.half_stride + L.node_offset + n] = vec2(0.0);
    d[L.node_offset + n] = vec2(0.0);
  } else if (op.kind == PLATE_OP_PROLONG) {
    vec2 s = vec2(0.0);
    if (taps[L.node_offset + n] == 0xFFFFu) {
      // No tear near: the separable cubic weights. A branch, not a select, so that lavapipe
      // skips the cut path for whole groups of lanes.
      for (int J = max(0, j / 2 - 1); J <= min(C.ny - 1, j / 2 + 2); ++J) {
        const float wy = prolong_weight(j, J, C.ny);
        if (wy == 0.0) continue;
        for (int I = max(0, i / 2 - 1); I <= min(C.nx - 1, i / 2 + 2); ++I) {
          const float wx = prolong_weight(i, I, C.nx);
          if (wx != 0.0) s += (wx * wy) * u[op.u_in * pc.half_stride + C.node_offset + J * C.nx + I];
        }
      }
    } else {
      for (int J = max(0, j / 2 - 1); J <= min(C.ny - 1, j / 2 + 2); ++J)
        for (int I = max(0, i / 2 - 1); I <= min(C.nx - 1, i / 2 + 2); ++I) {
          const float w = transfer_weight(L, C, i, j, I, J);
          if (w != 0.0) s += w * u[op.u_in * pc.half_stride + C.node_offset + J * C.nx + I];
        }
    }
    const int k = op.u_out * pc.half_stride + L.node_offset + n;
    u[k] = op.arg == 1 ? u[k] + s : s;
  } else if (op.kind == PLATE_OP_DIRECT) {
    const int count = L.nx * L.ny;
    vec2 s = vec2(0.0);
    for (int b = 0; b < count; ++b) s += inverse[n * count + b] * f[L.node_offset + b];
    u[op.u_out * pc.half_stride + L.node_offset + n] = s;
  }
}
