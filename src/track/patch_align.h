#pragma once
// A reference patch found again in another frame under an affine warp (Baker & Matthews,
// "Lucas-Kanade 20 years on", 2004, forwards additive), normalised for brightness: both the
// reference's window and the frame's warped window have their mean taken out and are divided
// by their standard deviation, so that what is matched is the pattern, not its gain or offset,
// and the result's confidence is their zero-mean normalised cross-correlation (ZNCC, the
// measure of block_match.h) in [−1, 1]. The region tracker's refinement against its keyframe
// (region_tracker.h, Blender's "prepass, then refine").
//
// The warp is x ↦ c + A·(x − c₀) for the window's offsets x − c₀ around the reference point c₀;
// A starts at the guess and is held to it by a ridge (`stiffness`), so that a window on a plain
// edge, which says nothing of the motion along it, keeps the guess's rotation and scale.
#include <vector>

#include <glm/mat2x2.hpp>
#include <glm/vec2.hpp>

#include "image/gray_frame.h"
#include "track/gray_pyramid.h"

namespace rw {

struct PatchAlignOptions {
  int radius = 7;           // the window is (2·radius + 1)² px
  int iterations = 10;      // Gauss–Newton steps at most
  double epsilon = 0.01;    // px: a shorter step ends it
  double stiffness = 2.0;   // ridge on A − A_guess, against the data's (normalised) curvature per pixel
  double max_step = 2.0;    // px a step
  double min_std = 2.0;     // gray levels: a flatter reference window is not aligned
  // Hold A at its guess and find the position alone: for the region's corners, which move with
  // the region (its rotation and scale are their A), at a third of the cost.
  bool translation_only = false;
};

struct PatchFit {
  glm::dvec2 position{0.0};   // c: where the reference point is in the frame
  glm::dmat2 linear{1.0};     // A
  double zncc = 0;            // at the end, over the whole window
  bool aligned = false;       // false: flat reference, or the window left the frame
};

// `frame` is matched at its finest level (with its derivatives).
PatchFit align_patch(const GrayFrame& ref, glm::dvec2 ref_point, const GrayPyramid& frame, glm::dvec2 guess,
                     const glm::dmat2& linear_guess, const PatchAlignOptions& options);

// One call of align_patch against a batch's reference and frame (the region tracker aligns its
// windows in batches: on every core, or on the device, gpu/kernels/patch_align.h).
struct PatchRequest {
  glm::dvec2 ref_point{0.0}, guess{0.0};
  glm::dmat2 linear_guess{1.0};
};

// align_patch for each request in turn, shared among `threads` threads (0: the machine's cores;
// the same fits on any): the region tracker's batches on the CPU, and the device kernel's
// reference (gpu/kernels/patch_align.h) on one.
std::vector<PatchFit> align_patches(const GrayFrame& ref, const std::vector<PatchRequest>& requests,
                                    const GrayPyramid& frame, const PatchAlignOptions& options, unsigned threads = 0);

// A window's mean and standard deviation (two passes, in double), as align_patch normalises it,
// and whether it takes a position as inside the frame (pixel centres at integers, half a pixel
// beyond them): the device kernel's host side makes the same checks (gpu/kernels/patch_align.h).
void window_moments(const std::vector<double>& v, double& mean, double& sd);
bool patch_in_frame(const GrayFrame& f, glm::dvec2 p);

// The ZNCC of two equal-length lists of samples; 0 where either is flat.
double zncc(const std::vector<double>& a, const std::vector<double>& b);

// The ZNCC of the reference window at ref_point with the frame's window warped by (c, A).
double patch_zncc(const GrayFrame& ref, glm::dvec2 ref_point, const GrayFrame& frame, glm::dvec2 c,
                  const glm::dmat2& linear, int radius);

}  // namespace rw
