#include "track/horn_schunck.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace rw {

namespace {

// What the update needs of each cube's brightness derivatives, as separate planes so that a
// sweep reads each as one contiguous row. With s = 1 / √(α² + E_x² + E_y²) and
// p_x = s E_x, p_y = s E_y, p_t = s E_t, the thesis' correction
// E_x (E_x ū + E_y v̄ + E_t) / (α² + E_x² + E_y²) is p_x (p_x ū + p_y v̄ + p_t): one plane fewer
// to hold and to read than with E_x, E_y, E_t and the divisor (a sweep's time did not change
// measurably, 0.47 ms at 720×528 either way; the memory did).
struct CubeTerms {
  int width = 0, height = 0;
  std::vector<float> px, py, pt;
};

// The flow as two planes, u and v apart, for the same reason.
struct FlowPlanes {
  int width = 0, height = 0;
  std::vector<float> u, v;
};

template <class T>
inline T average(const T* up, const T* mid, const T* down, int left, int x, int right) {
  return average_edge_weight * (up[x] + down[x] + mid[left] + mid[right]) +
         average_corner_weight * (up[left] + up[right] + down[left] + down[right]);
}

// The thesis' estimates (§4.1.2, Fig. 4.2): each of E_x, E_y, E_t is the mean of the four first
// differences along its axis over the cube of samples (x..x+1, y..y+1) of frames a and b, j
// being x and i being y (DESIGN.md). Past the last column or row the edge sample is repeated.
//
// With a flow w from the coarser level, frame b is read with each cube moved by w rounded to
// whole pixels, (s_u, s_v), so that its samples are b's own, and brightness constancy is
// linearised about that shift: E_x (u − s_u) + E_y (v − s_v) + E_t = 0, which is the thesis'
// constraint on the whole flow (u, v) with E_t − E_x s_u − E_y s_v in place of E_t. The update and
// its smoothness then apply to the whole flow unchanged, and what is left to the linearisation
// is at most half a pixel, which the single level recovers to ~3.5% (tests). Where the coarse flow
// is below half a pixel the level is the thesis' own problem, started from the coarse flow.
// Measured against warping b by the unrounded flow, on translations by (0.4, −0.3), (3.5, −4) and
// (1.7, 2.2) px and a 1.5° turn of a sum of sines and of blurred noise (256², 200 iterations):
// a bilinear warp, whose interpolation smooths b but not a, left 0.033–0.053 px of mean error,
// the rounded shift 0.013–0.017 px, Keys' cubic (16 reads a sample) 0.013–0.015 px.
CubeTerms cube_terms(const GrayFrame& a, const GrayFrame& b, const FlowPlanes* coarse_flow, float alpha2) {
  const int w = a.width, h = a.height;
  CubeTerms t;
  t.width = w;
  t.height = h;
  const size_t n = size_t(w) * size_t(h);
  t.px.resize(n);
  t.py.resize(n);
  t.pt.resize(n);
  for (int y = 0; y < h; ++y) {
    const int y1 = std::min(y + 1, h - 1);
    for (int x = 0; x < w; ++x) {
      const int x1 = std::min(x + 1, w - 1);
      const size_t k = size_t(y) * size_t(w) + size_t(x);
      int su = 0, sv = 0;
      if (coarse_flow) {
        su = int(std::lround(coarse_flow->u[k]));
        sv = int(std::lround(coarse_flow->v[k]));
      }
      // b's cube, shifted; a sample past the frame's edge repeats the edge.
      const int bx0 = std::clamp(x + su, 0, w - 1), bx1 = std::clamp(x1 + su, 0, w - 1);
      const int by0 = std::clamp(y + sv, 0, h - 1), by1 = std::clamp(y1 + sv, 0, h - 1);
      // aRC, bRC: R the row (y, then y + 1), C the column (x, then x + 1).
      const float a00 = a.at(x, y), a01 = a.at(x1, y), a10 = a.at(x, y1), a11 = a.at(x1, y1);
      const float b00 = b.at(bx0, by0), b01 = b.at(bx1, by0), b10 = b.at(bx0, by1), b11 = b.at(bx1, by1);
      const float ex = 0.25f * ((a01 - a00) + (a11 - a10) + (b01 - b00) + (b11 - b10));
      const float ey = 0.25f * ((a10 - a00) + (a11 - a01) + (b10 - b00) + (b11 - b01));
      const float et = 0.25f * ((b00 - a00) + (b10 - a10) + (b01 - a01) + (b11 - a11)) - (ex * float(su) + ey * float(sv));
      const float s = 1.0f / std::sqrt(alpha2 + ex * ex + ey * ey);
      t.px[k] = s * ex;
      t.py[k] = s * ey;
      t.pt[k] = s * et;
    }
  }
  return t;
}

// The thesis' update (§4.1.2), Jacobi: every (uⁿ⁺¹, vⁿ⁺¹) from the averages of (uⁿ, vⁿ),
//   u = ū − E_x (E_x ū + E_y v̄ + E_t) / (α² + E_x² + E_y²),   v likewise with E_y.
// One row at a time, from the rows above (u_up, v_up) and below: the interior of the row is one
// branch-free loop over contiguous floats, which GCC vectorises at -O3, and the two border
// columns, whose neighbours are clamped, are done apart. The top and bottom rows pass their own
// row for the missing one. Out of line on purpose: inlined into sweep(), GCC 12 drops the
// parameters' __restrict and leaves the loop scalar (-fopt-info-vec-missed).
// On x86-64 Linux a second copy built for AVX2 is picked at load time where the CPU has it
// (8 floats a step, not SSE2's 4): measured 0.48 → 0.32 ms a sweep of 720×528, bit for bit the
// same flow (AVX2 without FMA, so nothing is contracted).
#if defined(__x86_64__) && defined(__linux__)
#define ROW_CLONES gnu::target_clones("avx2", "default"),
#else
#define ROW_CLONES
#endif
[[ROW_CLONES gnu::noinline]] void update_row(const float* __restrict u_up, const float* __restrict u_mid,
                                  const float* __restrict u_down, const float* __restrict v_up,
                                  const float* __restrict v_mid, const float* __restrict v_down,
                                  const float* __restrict px, const float* __restrict py,
                                  const float* __restrict pt, float* __restrict u_out, float* __restrict v_out,
                                  int w) {
  for (int x = 1; x < w - 1; ++x) {
    const float ub = average(u_up, u_mid, u_down, x - 1, x, x + 1);
    const float vb = average(v_up, v_mid, v_down, x - 1, x, x + 1);
    const float r = px[x] * ub + py[x] * vb + pt[x];
    u_out[x] = ub - px[x] * r;
    v_out[x] = vb - py[x] * r;
  }
  for (int x : {0, w - 1}) {
    const int left = std::max(x - 1, 0), right = std::min(x + 1, w - 1);
    const float ub = average(u_up, u_mid, u_down, left, x, right);
    const float vb = average(v_up, v_mid, v_down, left, x, right);
    const float r = px[x] * ub + py[x] * vb + pt[x];
    u_out[x] = ub - px[x] * r;
    v_out[x] = vb - py[x] * r;
  }
}
#undef ROW_CLONES

void sweep(const CubeTerms& t, FlowPlanes& f, int iterations) {
  const int w = t.width, h = t.height;
  std::vector<float> u_next(f.u.size()), v_next(f.v.size());
  for (int it = 0; it < iterations; ++it) {
    for (int y = 0; y < h; ++y) {
      const size_t row = size_t(y) * size_t(w);
      const size_t up = size_t(std::max(y - 1, 0)) * size_t(w);
      const size_t down = size_t(std::min(y + 1, h - 1)) * size_t(w);
      update_row(&f.u[up], &f.u[row], &f.u[down], &f.v[up], &f.v[row], &f.v[down], &t.px[row], &t.py[row],
                 &t.pt[row], &u_next[row], &v_next[row], w);
    }
    std::swap(f.u, u_next);
    std::swap(f.v, v_next);
  }
}

// Burt & Adelson's REDUCE ("The Laplacian pyramid as a compact image code", 1983) with a = 3/8,
// i.e. the 5-tap binomial [1 4 6 4 1]/16 along x and y, borders replicated, keeping the even
// samples: coarse pixel X sits on fine pixel 2X, and an odd side keeps its last pixel.
GrayFrame reduce(const GrayFrame& f) {
  static constexpr float taps[5] = {1.0f / 16, 4.0f / 16, 6.0f / 16, 4.0f / 16, 1.0f / 16};
  const int w = f.width, h = f.height, wc = (w + 1) / 2, hc = (h + 1) / 2;
  GrayFrame along_x{wc, h, std::vector<float>(size_t(wc) * size_t(h))};
  for (int y = 0; y < h; ++y)
    for (int X = 0; X < wc; ++X) {
      float s = 0;
      for (int k = -2; k <= 2; ++k) s += taps[k + 2] * f.at(std::clamp(2 * X + k, 0, w - 1), y);
      along_x.v[size_t(y) * size_t(wc) + size_t(X)] = s;
    }
  GrayFrame c{wc, hc, std::vector<float>(size_t(wc) * size_t(hc))};
  for (int Y = 0; Y < hc; ++Y)
    for (int X = 0; X < wc; ++X) {
      float s = 0;
      for (int k = -2; k <= 2; ++k) s += taps[k + 2] * along_x.at(X, std::clamp(2 * Y + k, 0, h - 1));
      c.v[size_t(Y) * size_t(wc) + size_t(X)] = s;
    }
  return c;
}

float sample_plane(const std::vector<float>& p, int w, int h, float x, float y) {
  x = std::clamp(x, 0.0f, float(w - 1));
  y = std::clamp(y, 0.0f, float(h - 1));
  const int x0 = int(x), y0 = int(y);
  const int x1 = std::min(x0 + 1, w - 1), y1 = std::min(y0 + 1, h - 1);
  const float fx = x - float(x0), fy = y - float(y0);
  auto at = [&](int i, int j) { return p[size_t(j) * size_t(w) + size_t(i)]; };
  const float top = at(x0, y0) + fx * (at(x1, y0) - at(x0, y0));
  const float bottom = at(x0, y1) + fx * (at(x1, y1) - at(x0, y1));
  return top + fy * (bottom - top);
}

// The coarse flow carried to the next finer level, as the start of its solve. Fine cube x is
// centred on fine point x + ½, which is coarse point (x + ½)/2 (coarse X on fine 2X, reduce),
// which is coarse cube x/2 − ¼; the velocity doubles with the scale.
FlowPlanes expand(const FlowPlanes& c, int w, int h) {
  FlowPlanes f{w, h, std::vector<float>(size_t(w) * size_t(h)), std::vector<float>(size_t(w) * size_t(h))};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float cx = 0.5f * float(x) - 0.25f, cy = 0.5f * float(y) - 0.25f;
      const size_t k = size_t(y) * size_t(w) + size_t(x);
      f.u[k] = 2.0f * sample_plane(c.u, c.width, c.height, cx, cy);
      f.v[k] = 2.0f * sample_plane(c.v, c.width, c.height, cx, cy);
    }
  return f;
}

int auto_levels(int width, int height) {
  const int side = std::min(width, height);
  int levels = 1;
  while (levels < 5 && (side >> levels) >= 32) ++levels;
  return levels;
}

// A fine flow carried to the next coarser level, for a solve that starts from a given flow:
// coarse cube X is centred on coarse point X + ½, fine point 2X + 1 (reduce), which is halfway
// between fine cubes 2X and 2X + 1; so it takes the mean of those four, the velocity halved.
FlowPlanes shrink(const FlowPlanes& f, int w, int h) {
  FlowPlanes c{w, h, std::vector<float>(size_t(w) * size_t(h)), std::vector<float>(size_t(w) * size_t(h))};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float su = 0, sv = 0;
      for (int j : {2 * y, 2 * y + 1})
        for (int i : {2 * x, 2 * x + 1}) {
          const size_t k = size_t(std::min(j, f.height - 1)) * size_t(f.width) + size_t(std::min(i, f.width - 1));
          su += f.u[k];
          sv += f.v[k];
        }
      c.u[size_t(y) * size_t(w) + size_t(x)] = 0.125f * su;
      c.v[size_t(y) * size_t(w) + size_t(x)] = 0.125f * sv;
    }
  return c;
}

FlowPlanes solve(const GrayFrame& a, const GrayFrame& b, const HornSchunckOptions& o, int levels,
                 FlowPlanes* initial) {
  std::vector<GrayFrame> coarse_a, coarse_b;  // levels 1, 2, …; level 0 is a and b themselves
  coarse_a.reserve(size_t(levels));
  coarse_b.reserve(size_t(levels));
  for (int l = 1; l < levels; ++l) {
    coarse_a.push_back(reduce(l == 1 ? a : coarse_a.back()));
    coarse_b.push_back(reduce(l == 1 ? b : coarse_b.back()));
  }
  const float alpha2 = float(o.alpha * o.alpha);
  FlowPlanes f;
  if (initial) {
    f = std::move(*initial);
    for (int l = 1; l < levels; ++l) f = shrink(f, coarse_a[size_t(l - 1)].width, coarse_a[size_t(l - 1)].height);
  }
  for (int l = levels - 1; l >= 0; --l) {
    const GrayFrame& la = l == 0 ? a : coarse_a[size_t(l - 1)];
    const GrayFrame& lb = l == 0 ? b : coarse_b[size_t(l - 1)];
    const bool coarsest = l == levels - 1;
    const size_t n = size_t(la.width) * size_t(la.height);
    if (!coarsest) f = expand(f, la.width, la.height);
    else if (!initial) f = FlowPlanes{la.width, la.height, std::vector<float>(n, 0.0f), std::vector<float>(n, 0.0f)};
    const CubeTerms t = cube_terms(la, lb, coarsest && !initial ? nullptr : &f, alpha2);
    sweep(t, f, o.iterations);
  }
  return f;
}

GrayFrame crop(const GrayFrame& f, int x0, int y0, int x1, int y1) {
  GrayFrame c{x1 - x0, y1 - y0, {}};
  c.v.reserve(size_t(c.width) * size_t(c.height));
  for (int y = y0; y < y1; ++y) {
    const float* row = &f.v[size_t(y) * size_t(f.width)];
    c.v.insert(c.v.end(), row + x0, row + x1);
  }
  return c;
}

}  // namespace

glm::vec2 sample_flow(const FlowField& flow, glm::vec2 p) {
  if (flow.width == 0 || flow.height == 0) return glm::vec2(0);
  const float x = std::clamp(p.x - 0.5f, 0.0f, float(flow.width - 1));
  const float y = std::clamp(p.y - 0.5f, 0.0f, float(flow.height - 1));
  const int x0 = int(x), y0 = int(y);
  const int x1 = std::min(x0 + 1, flow.width - 1), y1 = std::min(y0 + 1, flow.height - 1);
  const float fx = x - float(x0), fy = y - float(y0);
  const glm::vec2 top = flow.at(x0, y0) + fx * (flow.at(x1, y0) - flow.at(x0, y0));
  const glm::vec2 bottom = flow.at(x0, y1) + fx * (flow.at(x1, y1) - flow.at(x0, y1));
  return top + fy * (bottom - top);
}

glm::vec2 local_average(const FlowField& flow, int x, int y) {
  const int w = flow.width, h = flow.height;
  const glm::vec2* up = &flow.uv[size_t(std::max(y - 1, 0)) * size_t(w)];
  const glm::vec2* mid = &flow.uv[size_t(y) * size_t(w)];
  const glm::vec2* down = &flow.uv[size_t(std::min(y + 1, h - 1)) * size_t(w)];
  return average(up, mid, down, std::max(x - 1, 0), x, std::min(x + 1, w - 1));
}

FlowLayout flow_layout(const GrayFrame& a, const GrayFrame& b, const HornSchunckOptions& options,
                       const Region* region, const FlowField* initial) {
  if (a.width != b.width || a.height != b.height)
    throw std::invalid_argument("horn_schunck: frames of different sizes");
  if (a.width < 0 || a.height < 0 || a.v.size() != size_t(a.width) * size_t(a.height) || b.v.size() != a.v.size())
    throw std::invalid_argument("horn_schunck: a frame's pixels do not match its size");
  if (!(options.alpha > 0)) throw std::invalid_argument("horn_schunck: alpha must be positive");
  if (options.iterations < 0 || options.levels < 0)
    throw std::invalid_argument("horn_schunck: negative iterations or levels");
  const int w = a.width, h = a.height;
  if (initial && (initial->width != w || initial->height != h || initial->uv.size() != size_t(w) * size_t(h)))
    throw std::invalid_argument("horn_schunck: the initial flow is not the frames' size");
  FlowLayout l;
  if (w == 0 || h == 0) return l;
  l.levels = !options.pyramid ? 1 : options.levels > 0 ? options.levels : auto_levels(w, h);
  l.x1 = w;
  l.y1 = h;
  if (region) {
    l.x0 = std::max(region->x0 - region->margin, 0);
    l.y0 = std::max(region->y0 - region->margin, 0);
    l.x1 = std::min(region->x1 + region->margin, w);
    l.y1 = std::min(region->y1 + region->margin, h);
    if (l.empty()) return l;
    // The cut starts on a pixel every level keeps, so its pyramid samples the same points as the
    // whole frame's.
    const int step = 1 << (l.levels - 1);
    l.x0 -= l.x0 % step;
    l.y0 -= l.y0 % step;
  }
  return l;
}

FlowField horn_schunck(const GrayFrame& a, const GrayFrame& b, const HornSchunckOptions& options,
                       const Region* region, const FlowField* initial) {
  const FlowLayout l = flow_layout(a, b, options, region, initial);
  const int w = a.width, h = a.height;
  FlowField out{w, h, std::vector<glm::vec2>(size_t(w) * size_t(h), glm::vec2(0))};
  if (l.empty()) return out;
  const int levels = l.levels, x0 = l.x0, y0 = l.y0, x1 = l.x1, y1 = l.y1;
  const bool whole = x0 == 0 && y0 == 0 && x1 == w && y1 == h;
  FlowPlanes start;
  if (initial) {
    start = FlowPlanes{x1 - x0, y1 - y0, {}, {}};
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) {
        start.u.push_back(initial->at(x, y).x);
        start.v.push_back(initial->at(x, y).y);
      }
  }
  FlowPlanes* from = initial ? &start : nullptr;
  const FlowPlanes f = whole ? solve(a, b, options, levels, from)
                             : solve(crop(a, x0, y0, x1, y1), crop(b, x0, y0, x1, y1), options, levels, from);
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const size_t k = size_t(y - y0) * size_t(f.width) + size_t(x - x0);
      out.uv[size_t(y) * size_t(w) + size_t(x)] = glm::vec2(f.u[k], f.v[k]);
    }
  return out;
}

}  // namespace rw
