#pragma once
// One frame of an animation from the driver's curves (DESIGN.md, steps 3–5), shared by
// `rotowarp animate` and the preview: the driver's curves through the cross map onto the target
// (aᵏ = M(sᵏ)), the per-curve controls, the thin-plate solve from a⁰ to aᵏ (the border held
// still unless asked otherwise) and the warp of the target, to the host or left on the device.
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "animate/curve_controls.h"
#include "drawing/drawing.h"
#include "image/image.h"
#include "retarget/cross_map.h"
#include "retarget/head_follow.h"
#include "solve/field.h"
#include "solve/thin_plate.h"

namespace rw {
namespace gpu {
class Buffer;
class Context;
class WarpKernel;
}  // namespace gpu

// After the solve, the field's Jacobian determinant (solve/field_folds.h) is held above `margin`.
// Where it falls below, first the curve constraints round the fold are left out and the frame
// solved again (`relax_rounds` times at most, each round's discs round the cells still under the
// margin, `relax_radius` px and half as wide again each round, while the constraints left out
// carry at most `relax_share` of the frame's motion): tracked curves that cross, or
// double back on themselves in a hook, ask for a fold that no field honouring them can avoid, and
// a solve that honours the drawing (--composite) honours it there. What is left folded, the
// frame's motion from the rest (every curve's points from a⁰ towards aᵏ, those constraints still
// left out) is scaled back by bisection, `steps` solves at most, to the largest factor that keeps
// it above (0 at worst: the target at rest). With `--pose follow`, where the expression's field
// is whole and the head's move folds it, the move alone is scaled back (no solve). Off
// (`animate --allow-folds`): the field as solved.
struct FoldGuard {
  bool on = true;
  // 0.1: no fold, and the target stretched at most ten times over in any direction's product.
  double margin = 0.1;
  int steps = 6;  // the factor to 1/64
  int relax_rounds = 3;
  double relax_radius = 0;   // px on the output; 0: twice the spacing and two of the field's nodes
  double relax_share = 0.5;  // of the frame's motion (its curve constraints' displacements, summed)
};

struct RenderSettings {
  DrawingSolve solve{.pin_border = true};  // as `warp --pin-border`
  // The solve grid of an interactive frame (render_on_device with interactive set: the preview
  // while a point is dragged), warm-started from the interactive frame before; 0: the frame's
  // own (solve.grid). Measured on the astronaut, her lower lip dragged 8.5 px down in 8 steps
  // (test_frame_renderer.cpp): on a 65-node grid the frames were up to 1.5 px of field from the
  // frame at rest that follows, on the frame's own grid 1.4 px under the fixed schedule (neither
  // converged) and 0.008 px with --tolerance 0.01.
  int interactive_grid = 0;
  FoldGuard folds;
  CurveControls controls;
  CrossMapOptions cross;
  // Interactive frames asked for ahead (prefetch) are solved on the host while the device
  // presents the frame before: worth it where the device is the CPU itself (lavapipe), whose
  // solve runs on the same cores as the host's but cannot share the queue with presenting.
  bool host_prefetch = false;
  // The output's bytes in B, G, R, A order, for a window's swapchain (the warp treats the four
  // channels alike, so the target is swapped once instead of every frame).
  bool bgra = false;
};

class FrameRenderer {
 public:
  // `driver0`: the driver's frame 0 with the flags the map needs; the target and its drawing;
  // the output size. Fits the map and checks the controls: UserErrors name the files
  // (`driver0_path`, `target_path`) or the curve.
  FrameRenderer(const gpu::Context& ctx, const Drawing& driver0, const std::string& driver0_path, const Image& target,
                const Drawing& target_drawing, const std::string& target_path, int out_width, int out_height,
                const RenderSettings& settings);
  ~FrameRenderer();

  // A new drawing of the target (edited in the preview): the map fitted again, the solver and
  // the warp kept.
  void set_target_drawing(const Drawing& target_drawing);

  // The target's curves of a driver frame: mapped, with the target's flags, the controls applied;
  // on the target's canvas, the curves the map carries, in the driver's order.
  std::vector<Curve> target_curves(const std::vector<Curve>& driver) const;
  // The same on the output canvas: what the frame is solved towards.
  Drawing on_output(const std::vector<Curve>& curves) const;
  // Both: the drawing a driver frame's curves are solved towards.
  Drawing frame_target(const std::vector<Curve>& driver) const { return on_output(target_curves(driver)); }

  // Solve and warp towards `to` (on the output canvas): into `out` (its size the output's), or
  // left on the device (gpu::WarpKernel::run_on_device). Interactive: on interactive_grid,
  // warm-started; otherwise exactly as `animate` renders the frame. `head`
  // (`--pose follow`, on the target's canvas) moves the head region after the expression.
  void render(const Drawing& to, Image& out, const HeadMove& head = {});
  const gpu::Buffer& render_on_device(const Drawing& to, bool interactive = false, const HeadMove& head = {});

  // The region `--pose follow` moves, on the target's canvas (around the rest a⁰), and the
  // target's curves moved by `head` at `f` of it (the fold guard's factor), as the frame shows them.
  const HeadRegion& head_region() const { return region_; }
  std::vector<Curve> followed(std::vector<Curve> curves, const HeadMove& head, double f = 1) const;
  // With settings().host_prefetch: starts solving the interactive frame towards `to` on a host
  // thread, warm-started from the last interactive frame; an interactive render_on_device of the
  // same drawing then waits for it instead of solving. Any other solve, and a new target
  // drawing, drop it. Without host_prefetch, nothing.
  void prefetch(const Drawing& to);

  const CrossMap& map() const { return map_; }
  const std::vector<std::string>& kept() const { return map_.paired; }
  const Drawing& from() const { return from_; }  // a⁰ on the output canvas
  const std::vector<Curve>& rest() const { return a0_; }  // a⁰ on the target's canvas
  const Image& source() const { return source_; }  // the target at the output's size, in its byte order
  const RenderSettings& settings() const { return settings_; }
  // The displacement of the last frame rendered (for the preview's field overlay).
  const Field& last_field() const { return last_field_; }
  double solve_ms() const { return solve_ms_; }  // the first solve of each frame
  double follow_ms() const { return follow_ms_; }  // the head's move composed with the field
  // The fold guard: its checks of the determinant and the solves it asked for.
  double guard_ms() const { return guard_ms_; }
  double warp_ms() const { return warp_ms_; }
  // The fold guard of the last frame rendered: the factor its motion was scaled by (1: as
  // asked) and the least determinant of the field as first solved.
  double last_limit() const { return last_limit_; }
  // The share of the head's move (`--pose follow`) kept: the guard scales it back alone where
  // the expression's own field is whole, or with the motion (then last_limit()).
  double last_head_limit() const { return last_head_limit_; }
  double last_min_det() const { return last_min_det_; }
  int limited_frames() const { return limited_frames_; }  // renders the guard scaled back
  // Renders whose folds leaving out constraints round them undid, without scaling back; the
  // curve constraints the guard left out of the last frame rendered (0: none).
  int relaxed_frames() const { return relaxed_frames_; }
  size_t last_left_out() const { return last_left_out_; }
  // The cycles and work units of the device's solves (the fold guard's included): of rendered
  // frames, and of interactive ones (the preview's drags).
  const SolveTally& solve_tally() const { return tally_; }
  const SolveTally& interactive_tally() const { return interactive_tally_; }
  // Frames whose field came from prefetch (solve_ms then counts only the wait for it).
  int prefetched_frames() const { return prefetched_frames_; }

 private:
  // The field towards `to`, its curve constraints in `leave_out` left out (DrawingSolve's).
  Field solve(const Drawing& to, bool interactive = false, const std::vector<DrawingSolve::Disc>* leave_out = nullptr);
  // solve, the head's move, then the fold guard (settings().folds), which scales both back.
  Field guarded_solve(const Drawing& to, bool interactive, const HeadMove& head);
  // The guard's first resort (FoldGuard): the expression's field solved again without the
  // constraints round its folds; nullopt where that does not undo them.
  std::optional<Field> relax_folds(const Drawing& to, bool interactive, const HeadMove& head, Field expression,
                                   std::vector<DrawingSolve::Disc>& discs);
  // The expression's field followed by `f` of the head's move; `folded` where the move folds its
  // band over itself.
  Field followed_field(Field expression, const HeadMove& head, double f, bool& folded);
  // The field's least Jacobian determinant, 0 at most where its move `folded`.
  double least_det(const Field& field, bool folded) const;
  DrawingSolve solve_settings(bool interactive) const;
  void drop_prefetch();
  std::vector<Curve> target_curves_uncontrolled(const std::vector<Curve>& driver) const;

  void fit(const Drawing& target_drawing);

  RenderSettings settings_;
  Drawing driver0_;
  std::string driver0_path_, target_path_;
  Drawing target_;
  int width_, height_;  // of the output
  CrossMap map_;
  std::vector<Curve> a0_;  // on the target's canvas
  Drawing from_;
  HeadRegion region_;  // on the target's canvas
  Image source_;
  ThinPlateSolver solver_;
  std::unique_ptr<gpu::WarpKernel> warp_;
  double solve_ms_ = 0, follow_ms_ = 0, guard_ms_ = 0, warp_ms_ = 0;
  int prefetched_frames_ = 0;
  Field last_interactive_, last_field_;
  double last_limit_ = 1, last_head_limit_ = 1, last_min_det_ = 1;
  int limited_frames_ = 0, relaxed_frames_ = 0;
  size_t last_left_out_ = 0;
  SolveTally tally_, interactive_tally_;
  std::future<Field> prefetched_;
  Drawing prefetched_to_;
};

}  // namespace rw
