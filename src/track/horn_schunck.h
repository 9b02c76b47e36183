#pragma once
// Horn–Schunck optical flow (thesis §4.1.2; Horn & Schunck, "Determining optical flow", AI 17,
// 1981): what pushes the inner points of every curve from frame k−1 to frame k. At one level it
// is exactly the thesis' discretisation; a coarse-to-fine pyramid (not in the thesis, switchable)
// lets it follow motions of several pixels per frame, which the single level cannot.
#include <glm/vec2.hpp>

#include <cstddef>
#include <vector>

#include "image/image.h"
#include "image/gray_frame.h"

namespace rw {

// The velocity from frame a (k−1) to frame b (k), in pixels per frame.
//
// Where it sits: Horn and Schunck estimate the derivatives at the centre of the cube of the
// eight samples (x..x+1, y..y+1, k−1..k), so uv[y·width + x] is the flow at the point
// (x + ½, y + ½), halfway between the frames in time; sample_flow() below accounts for the
// half pixel. Borders replicate the frames' edge pixels, so in the last column E_x is 0 (and
// in the last row E_y): there the flow comes from the data across the other axis and from the
// smoothness term. Outside a Region (below), grown by its margin, the field is zero.
struct FlowField {
  int width = 0, height = 0;
  std::vector<glm::vec2> uv;  // width * height, row-major

  glm::vec2 at(int x, int y) const { return uv[size_t(y) * size_t(width) + size_t(x)]; }
};

// The flow at image point p (pixel centres at integers, DESIGN.md), bilinear between the cube
// centres, clamped to the field.
glm::vec2 sample_flow(const FlowField& flow, glm::vec2 p);

// The local average ū, v̄ of the thesis' Laplacian estimate ∇²u ≈ 3(ū − u): 1/6 of each of the
// four edge neighbours plus 1/12 of each of the four corner neighbours (Fig. 4.3 with the OCR
// error corrected, DESIGN.md), borders replicated. The solver's own loops use these weights.
inline constexpr float average_edge_weight = 1.0f / 6.0f;
inline constexpr float average_corner_weight = 1.0f / 12.0f;
glm::vec2 local_average(const FlowField& flow, int x, int y);

struct HornSchunckOptions {
  // The weight of smoothness against brightness constancy, in gray levels per pixel; the thesis
  // gives no value. Where the brightness gradient is well above α the data term decides the
  // flow, where it is below (flat skin, a plain background) the neighbours' average fills it in:
  // 10 leaves edges of 20 levels/px and more to the data, and is five times the noise of E_x
  // for frames with σ = 3 gray levels of noise (σ/√2: E_x is ±1/4 of eight samples). Measured with the pyramid at 100 iterations
  // on blurred noise (σ = 3 px blobs), a 1.5° turn with a 2% zoom: mean error 0.023 / 0.017 /
  // 0.012 px at α = 5 / 10 / 20 where the texture is dense, but 0.030 / 0.028 / 0.064 px where it
  // is sparse (one blob per 300 px²), since a larger α fills in more slowly.
  double alpha = 10.0;
  // Jacobi sweeps of the thesis' update, at every pyramid level. Each sweep carries the flow about
  // one pixel further, so this also bounds how far the smoothness fills in. Measured (same
  // textures): with the pyramid, dense texture has converged by 50; sparse texture needs 100 for
  // a translation, and the turn's mean error goes 0.028 → 0.020 px from 100 to 200. Without the
  // pyramid a translation of (0.4, −0.3) px reads 3.9% off at 100 and 3.4% at 200.
  int iterations = 100;
  // Coarse to fine: solve at 1/2^(levels−1) scale first, then at each finer level start from the
  // coarser flow and solve again about it (horn_schunck.cpp). Off: the thesis' single level, which
  // only sees motions of about a pixel: 5 px reads 36–39% off on the tests' texture, under 0.3%
  // with the pyramid.
  bool pyramid = true;
  // Pyramid levels including the full resolution; 0 picks as many as keep the frame's smaller
  // side at least 32 px at the coarsest level, at most 5 (motions up to ~16 px per frame).
  int levels = 0;
};

// A rectangle of the frame to solve in, [x0, x1) × [y0, y1) in pixels, grown by margin on each
// side (and clipped to the frame): the tracker only needs the flow around its curves. The cut
// has its own replicated border, where its flow differs from the full-frame solve's; the margin
// keeps that away from the rectangle. Measured (100 × 80 px inside 320 × 240 frames of blurred
// noise moved by (2.5, −1.5) px, defaults otherwise), the largest difference inside: margin 16,
// 0.03 px where the texture is dense and 0.12 px where it is sparse (a blob per 300 px²);
// margin 32, 0.0001 and 0.03 px; with no margin, where the motion brings in what the cut left
// out, up to 6 px (13 px with the pyramid).
struct Region {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  int margin = 32;
};

// How a solve is laid out, shared with the device kernel (gpu/kernels/horn_schunck.h): the
// pyramid's level count, which follows the whole frame rather than the cut so that a region
// sees the same pyramid as the full-frame solve, and the cut [x0, x1) × [y0, y1) it runs in (the
// region grown by its margin and clipped, started on a pixel every level keeps; the whole frame
// without a region).
struct FlowLayout {
  int levels = 1;
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool empty() const { return x1 <= x0 || y1 <= y0; }
};

// Checks the arguments as horn_schunck() does (the same std::invalid_argument) and lays it out.
FlowLayout flow_layout(const GrayFrame& a, const GrayFrame& b, const HornSchunckOptions& options,
                       const Region* region, const FlowField* initial);

// The flow from a to b (same size). Starts from zero velocity everywhere, as the thesis does,
// or from `initial` (a field of the frames' size, e.g. the flow from a to the frame before b):
// then the coarsest level starts from it, shrunk to that level's scale, and linearises about it,
// so that a flow of any size that is already close is refined rather than found again.
// Throws std::invalid_argument for frames of different sizes, an initial flow of another size,
// or alpha ≤ 0 (a flat frame would divide 0 by 0).
FlowField horn_schunck(const GrayFrame& a, const GrayFrame& b, const HornSchunckOptions& options,
                       const Region* region = nullptr, const FlowField* initial = nullptr);

}  // namespace rw
