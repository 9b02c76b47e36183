#pragma once
// Block matching (thesis §4.1.1, after Litwinowicz et al.): each point's block in frame k−1
// is found again in frame k by the variance-normalised correlation of the thesis' equation 4,
//   C(δ) = Σ (f − f̄)(h_δ − h̄_δ) / √(Σ (f − f̄)² · Σ (h_δ − h̄_δ)²),
// the same measure as OpenCV's TM_CCOEFF_NORMED, over every whole-pixel offset δ of the search
// window; the best offset is refined to sub-pixel by a parabola through it and its two
// neighbours along x and along y.
//
// Choices the thesis leaves open:
// - Blocks are centred on the pixel nearest the point, and pixels beyond the frame repeat its
//   edge pixels, so a point at the border is still matched.
// - A block whose standard deviation is under min_std gray levels has no pattern to find: it
//   is reported untrackable (the tracker then leaves the point to the flow) instead of matched
//   at random. A candidate block that flat scores 0.
// - The peak's value is its confidence; a peak on the window's edge gets no sub-pixel step
//   (the motion may go on beyond the window).
#include <vector>

#include <glm/vec2.hpp>

#include "image/gray_frame.h"

namespace rw {

struct BlockMatchOptions {
  int block = 13;         // block side in px, odd
  int search = 9;         // search window side in px, odd: offsets up to ±search/2
  double min_std = 2.0;   // gray levels
};

struct BlockMatch {
  glm::ivec2 peak{0};         // best whole-pixel offset
  glm::dvec2 offset{0.0};     // with the sub-pixel step
  double confidence = 0;      // C at the peak, in [−1, 1]
  bool trackable = false;
};

// Matches for every point, on the CPU: the reference the device kernel is held to.
std::vector<BlockMatch> block_match_ref(const GrayFrame& prev, const GrayFrame& next,
                                        const std::vector<glm::dvec2>& points, const BlockMatchOptions& options);

// The blocks of `ref` centred at ref_points, each searched for in `next` around its guess (the
// tracker's: the first frame's blocks around where the flow put each point, so that an anchor's
// error does not build up from frame to frame). `offset` is from the guess: the match is at
// guess + offset. With ref = prev and guesses = points this is the call above.
std::vector<BlockMatch> block_match_ref(const GrayFrame& ref, const std::vector<glm::dvec2>& ref_points,
                                        const GrayFrame& next, const std::vector<glm::dvec2>& guesses,
                                        const BlockMatchOptions& options);

// C(δ) for one point over its whole window, row by row (δy outer), as block_match_ref scores it.
std::vector<double> correlation_window(const GrayFrame& prev, const GrayFrame& next, glm::dvec2 point,
                                       const BlockMatchOptions& options);

// The pieces of the measure, for the device kernel (gpu/kernels/block_match.h) to score again on
// the host exactly as the reference does.
// The pixel a block is centred on: the one nearest p.
glm::ivec2 block_centre(glm::dvec2 p);
// Mean and Σ(x − mean)² of the block of f of radius r centred at c, edges repeated.
void block_stats(const GrayFrame& f, glm::ivec2 c, int r, double& mean, double& ss);
// C of the block of ref at cr (its stats given) against the block of next at d; 0 where either
// block has Σ(x − mean)² under `flat`.
double block_score(const GrayFrame& ref, glm::ivec2 cr, const GrayFrame& next, glm::ivec2 d, int r, double tmean,
                   double tss, double flat);
// Throws std::invalid_argument for an even or non-positive block or search side.
void check_block_match_options(const BlockMatchOptions& options);

// The sub-pixel offset of a parabola's vertex through (−1, l), (0, c), (1, r), within ±0.5.
double parabola_peak(double l, double c, double r);

}  // namespace rw
