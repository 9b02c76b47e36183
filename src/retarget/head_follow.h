#pragma once
// `--pose follow` (issue 17): the target's head moves by the driver's pose, carried into the
// target's frame, on top of the expression. The driver's pose from its reference frame to frame k,
// Q = P_k·P_r⁻¹ (retarget/head_pose.h), becomes on the target
//   S(y) = c_t + λ·Δ + s·R(θ)·(y − c_t),
// θ and s Q's rotation and scale (s clamped), Δ how far Q moves the driver's head centre c_d (the
// rigid points' centroid), λ the ratio of the two heads' sizes (the rigid points' spreads on the
// target, through the map, and on the driver) and c_t the target's head centre, M(c_d). First
// Order Motion scales its keypoints' displacements by the same ratio of face sizes.
//
// The head region is an ellipse around the target's drawn features: it moves by S whole, and the
// move fades to nothing over a band outside it (smoothstep in the ellipse's radius), so that the
// border stays held: T(y) = y + w(y)·(S(y) − y). The frame is the expression first, then T; its
// backward field at output pixel q is the expression's at x = T⁻¹(q) (follow_field).
#include <cstddef>
#include <vector>

#include <glm/vec2.hpp>

#include "drawing/drawing.h"
#include "retarget/cross_map.h"
#include "retarget/head_pose.h"
#include "solve/field.h"
#include "track/robust_fit.h"

namespace rw {

// The carried similarity, on the target's canvas, and its share `f` (the fold guard's factor).
struct HeadMove {
  double angle = 0;  // degrees, as MotionPose
  double scale = 1;
  glm::dvec2 shift{0.0};   // of the centre
  glm::dvec2 centre{0.0};  // the target's head centre at rest
  bool moves() const { return angle != 0 || scale != 1 || shift != glm::dvec2(0.0); }
  // The similarity at `f` of the move: angle·f, scale^f, shift·f (1: the whole, 0: the identity).
  Affine2 similarity(double f = 1) const;
};

// What carries a driver pose onto the target: the driver's head centre and the target's, and
// the ratio of their sizes.
struct HeadCarry {
  glm::dvec2 driver_centre{0.0}, target_centre{0.0};
  double size_ratio = 1;
};

// From the driver's frame-0 curves and rigid points, through the map (driver canvas → target's).
HeadCarry head_carry(const std::vector<Curve>& driver0, const std::vector<RigidPoint>& rigid, const CrossMap& map);

// Q = now·reference⁻¹ on the target (both driver poses from its frame 0), `strength` of it (the
// angle, the log of the scale, the shift), the scale then clamped to [min_scale, max_scale].
HeadMove carry_pose(const HeadCarry& carry, const Affine2& now, const Affine2& reference, const FollowOptions& options);

// The region the head moves in: inside the ellipse (centre, radii) whole; beyond it the move
// fades out (smoothstep in the ellipse's radius ρ) by ρ = 1 + `reach`, or sooner where the
// canvas' held border is nearer: by the box `lo`–`hi` (2 px inside the canvas) along each ray from
// the centre, so that the fade takes all the room there is on each side, up to `reach`.
struct HeadRegion {
  glm::dvec2 centre{0.0}, radii{1.0};
  double reach = 1.0;
  glm::dvec2 lo{0.0}, hi{0.0};
  // 1 inside, 0 beyond the band; smoothstep between.
  double weight(glm::dvec2 p) const;
  // The region on a canvas `sx`, `sy` times as large (pixel centres, as FrameRenderer::on_output).
  HeadRegion scaled(double sx, double sy) const;
};

// The ellipse around the curves' box, its radii 1.2 times the box's half sides, shrunk where
// needed so that the band is at least 0.3 of them deep on every side.
HeadRegion head_region(const std::vector<Curve>& rest, int width, int height);

// `s` on a canvas `sx`, `sy` times as large (A·s·A⁻¹, A the pixel-centre scaling).
Affine2 on_scaled_canvas(const Affine2& s, double sx, double sy);

// T(p) = p + w(p)·(S(p) − p).
glm::dvec2 follow_point(glm::dvec2 p, const Affine2& s, const HeadRegion& region);
void follow_curves(std::vector<Curve>& curves, const Affine2& s, const HeadRegion& region);

// The backward field of the expression (`expression`, output pixel q samples the target at
// q + Δ(q)) followed by T: at every node, q samples where the expression's field takes
// x = T⁻¹(q) (Newton's method from q). Where the move folds the band over itself T has no single
// inverse and Newton may find none: such nodes are counted in `unresolved` (the fold guard
// takes any as a fold).
Field follow_field(const Field& expression, const Affine2& s, const HeadRegion& region,
                   std::size_t* unresolved = nullptr);

}  // namespace rw
