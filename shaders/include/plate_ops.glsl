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

layout(push_constant) uniform Push { PlatePush pc; };

vec2 u_at(PlateLevelDesc L, int h, int i, int j) { return u[h * pc.half_stride + L.node_offset + j * L.nx + i]; }
uint mask_at(PlateLevelDesc L, int i, int j) { return mask[L.node_offset + j * L.nx + i]; }

// (A u)_n gathered from the molecules that contain node n, and the l1 norm of A's row n.
vec2 apply_plate(PlateLevelDesc L, int h, int i, int j, out float l1) {
  const float w = L.plate_w, w2 = 2.0 * L.plate_w, e = pc.membrane;
  vec2 acc = vec2(0.0);
  l1 = 0.0;
  const uint m = mask_at(L, i, j);
  if (i > 0 && (mask_at(L, i - 1, j) & PLATE_XX) != 0u) {
    acc += w * (u_at(L, h, i - 2, j) - 2.0 * u_at(L, h, i - 1, j) + u_at(L, h, i, j));
    l1 += 4.0 * w;
  }
  if ((m & PLATE_XX) != 0u) {
    acc -= 2.0 * w * (u_at(L, h, i - 1, j) - 2.0 * u_at(L, h, i, j) + u_at(L, h, i + 1, j));
    l1 += 8.0 * w;
  }
  if (i + 1 < L.nx && (mask_at(L, i + 1, j) & PLATE_XX) != 0u) {
    acc += w * (u_at(L, h, i, j) - 2.0 * u_at(L, h, i + 1, j) + u_at(L, h, i + 2, j));
    l1 += 4.0 * w;
  }
  if (j > 0 && (mask_at(L, i, j - 1) & PLATE_YY) != 0u) {
    acc += w * (u_at(L, h, i, j - 2) - 2.0 * u_at(L, h, i, j - 1) + u_at(L, h, i, j));
    l1 += 4.0 * w;
  }
  if ((m & PLATE_YY) != 0u) {
    acc -= 2.0 * w * (u_at(L, h, i, j - 1) - 2.0 * u_at(L, h, i, j) + u_at(L, h, i, j + 1));
    l1 += 8.0 * w;
  }
  if (j + 1 < L.ny && (mask_at(L, i, j + 1) & PLATE_YY) != 0u) {
    acc += w * (u_at(L, h, i, j) - 2.0 * u_at(L, h, i, j + 1) + u_at(L, h, i, j + 2));
    l1 += 4.0 * w;
  }
  // The four cells around n; n's coefficient in the cell anchored at (ci, cj) is +1 at the
  // anchor and the opposite corner, -1 at the other two.
  for (int b = -1; b <= 0; ++b)
    for (int a = -1; a <= 0; ++a) {
      const int ci = i + a, cj = j + b;
      if (ci < 0 || cj < 0 || (mask_at(L, ci, cj) & PLATE_XY) == 0u) continue;
      const vec2 cell = u_at(L, h, ci, cj) - u_at(L, h, ci + 1, cj) - u_at(L, h, ci, cj + 1) + u_at(L, h, ci + 1, cj + 1);
      const float s = (a == b) ? 1.0 : -1.0;
      acc += w2 * s * cell;
      l1 += 4.0 * w2;
    }
  if (e > 0.0) {
    if (i > 0 && (mask_at(L, i - 1, j) & PLATE_EX) != 0u) { acc += e * (u_at(L, h, i, j) - u_at(L, h, i - 1, j)); l1 += 2.0 * e; }
    if ((m & PLATE_EX) != 0u) { acc -= e * (u_at(L, h, i + 1, j) - u_at(L, h, i, j)); l1 += 2.0 * e; }
    if (j > 0 && (mask_at(L, i, j - 1) & PLATE_EY) != 0u) { acc += e * (u_at(L, h, i, j) - u_at(L, h, i, j - 1)); l1 += 2.0 * e; }
    if ((m & PLATE_EY) != 0u) { acc -= e * (u_at(L, h, i, j + 1) - u_at(L, h, i, j)); l1 += 2.0 * e; }
  }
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

// How many nodes an operation covers (the level it writes).
int op_extent(PlateOp op, PlateLevelDesc L, PlateLevelDesc C) {
  if (op.kind == PLATE_OP_RESTRICT) return C.nx * C.ny;
  return L.nx * L.ny;
}

void run_op_node(PlateOp op, PlateLevelDesc L, PlateLevelDesc C, int n) {
  const int i = n % L.nx, j = n / L.nx;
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
  } else if (op.kind == PLATE_OP_RESTRICT) {
    const int I = n % C.nx, J = n / C.nx;
    vec2 s = vec2(0.0);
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
    f[C.node_offset + n] = s;
  } else if (op.kind == PLATE_OP_ZERO) {
    u[op.u_out * pc.half_stride + L.node_offset + n] = vec2(0.0);
    d[L.node_offset + n] = vec2(0.0);
  } else if (op.kind == PLATE_OP_PROLONG) {
    vec2 s = vec2(0.0);
    for (int J = max(0, j / 2 - 1); J <= min(C.ny - 1, j / 2 + 2); ++J) {
      const float wy = prolong_weight(j, J, C.ny);
      if (wy == 0.0) continue;
      for (int I = max(0, i / 2 - 1); I <= min(C.nx - 1, i / 2 + 2); ++I) {
        const float wx = prolong_weight(i, I, C.nx);
        if (wx != 0.0) s += (wx * wy) * u[op.u_in * pc.half_stride + C.node_offset + J * C.nx + I];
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
