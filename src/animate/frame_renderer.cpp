#include "animate/frame_renderer.h"

#include <algorithm>
#include <optional>
#include <stdexcept>

#include "gpu/kernels/warp.h"
#include "image/resize.h"
#include "io/elapsed.h"
#include "solve/composite_solve.h"
#include "solve/field_folds.h"

namespace rw {

namespace {

// Whether two drawings ask for the same solve: the same curves, flags and points.
bool same_curves(const Drawing& a, const Drawing& b) {
  if (a.width != b.width || a.height != b.height || a.curves.size() != b.curves.size()) return false;
  for (size_t c = 0; c < a.curves.size(); ++c)
    if (a.curves[c].name != b.curves[c].name || a.curves[c].closed != b.curves[c].closed ||
        a.curves[c].tear != b.curves[c].tear || a.curves[c].points != b.curves[c].points)
      return false;
  return true;
}

}  // namespace

FrameRenderer::FrameRenderer(const gpu::Context& ctx, const Drawing& driver0, const std::string& driver0_path,
                             const Image& target, const Drawing& target_drawing, const std::string& target_path,
                             int out_width, int out_height, const RenderSettings& settings)
    : settings_(settings),
      driver0_(driver0),
      driver0_path_(driver0_path),
      target_path_(target_path),
      width_(out_width),
      height_(out_height),
      solver_(ctx),
      warp_(std::make_unique<gpu::WarpKernel>(ctx)) {
  fit(target_drawing);
  source_ = out_width == target.width && out_height == target.height ? target : resized(target, out_width, out_height);
  if (settings.bgra) source_.swap_red_blue();
}

FrameRenderer::~FrameRenderer() { drop_prefetch(); }

void FrameRenderer::fit(const Drawing& target_drawing) {
  target_ = target_drawing;
  map_ = fit_cross_map(driver0_, target_drawing, driver0_path_, target_path_, settings_.cross);
  a0_ = target_curves_uncontrolled(driver0_.curves);
  check_controls(settings_.controls, a0_);
  from_ = on_output(a0_);
  region_ = rw::head_region(a0_, target_.width, target_.height);
}

std::vector<Curve> FrameRenderer::followed(std::vector<Curve> curves, const HeadMove& head, double f) const {
  if (head.moves()) follow_curves(curves, head.similarity(f), region_);
  return curves;
}

void FrameRenderer::set_target_drawing(const Drawing& target_drawing) {
  if (target_drawing.width != target_.width || target_drawing.height != target_.height)
    throw std::invalid_argument("FrameRenderer: a target drawing on another canvas");
  drop_prefetch();
  fit(target_drawing);
}

std::vector<Curve> FrameRenderer::target_curves_uncontrolled(const std::vector<Curve>& driver) const {
  const std::vector<std::string>& keep = map_.paired;
  std::vector<Curve> out;
  for (const Curve& c : driver) {
    if (std::find(keep.begin(), keep.end(), c.name) == keep.end()) continue;
    const Curve* t = target_.find(c.name);
    const Curve* rest = driver0_.find(c.name);
    Curve m{c.name, t ? t->closed : false, t ? t->tear : false, {}, {}};
    m.points = map_.carry(c.name, c.points, rest ? &rest->points : nullptr);
    out.push_back(std::move(m));
  }
  return out;
}

std::vector<Curve> FrameRenderer::target_curves(const std::vector<Curve>& driver) const {
  std::vector<Curve> a = target_curves_uncontrolled(driver);
  apply_controls(settings_.controls, a0_, a);
  return a;
}

// Pixel centres of a canvas scaled from the target's size to the output's (DESIGN.md: the origin
// is the centre of the top-left pixel), as stb_image_resize samples.
Drawing FrameRenderer::on_output(const std::vector<Curve>& curves) const {
  Drawing d{width_, height_, curves};
  if (width_ == target_.width && height_ == target_.height) return d;
  const double sx = double(width_) / target_.width, sy = double(height_) / target_.height;
  for (Curve& c : d.curves)
    for (glm::dvec2& p : c.points) p = glm::dvec2((p.x + 0.5) * sx - 0.5, (p.y + 0.5) * sy - 0.5);
  return d;
}

DrawingSolve FrameRenderer::solve_settings(bool interactive) const {
  DrawingSolve settings = settings_.solve;
  if (interactive) {
    settings.grid = settings_.interactive_grid;
    settings.composite = 0;  // a drag's frame may be coarser; the device's multigrid keeps up with it
  }
  return settings;
}

void FrameRenderer::drop_prefetch() {
  if (!prefetched_.valid()) return;
  try {
    prefetched_.get();
  } catch (...) {
    // Its error, if any, is the synchronous solve's to report.
  }
}

void FrameRenderer::prefetch(const Drawing& to) {
  if (!settings_.host_prefetch) return;
  drop_prefetch();
  prefetched_to_ = to;
  // Copies: the main thread goes on using the renderer while this runs.
  prefetched_ = std::async(std::launch::async, [from = from_, to, path = driver0_path_, w = width_, h = height_,
                                                settings = solve_settings(true), warm = last_interactive_] {
    return solve_drawings_on_host(from, to, path, path, w, h, settings, warm.d.empty() ? nullptr : &warm);
  });
}

Field FrameRenderer::solve(const Drawing& to, bool interactive, const std::vector<DrawingSolve::Disc>* leave_out) {
  Field field;
  if (!leave_out && interactive && prefetched_.valid() && same_curves(prefetched_to_, to)) {
    field = prefetched_.get();
    ++prefetched_frames_;
  } else {
    drop_prefetch();
    // The solver ignores a warm start on another grid.
    const Field* warm = interactive && !last_interactive_.d.empty() ? &last_interactive_ : nullptr;
    DrawingSolve settings = solve_settings(interactive);
    if (leave_out) settings.leave_out = *leave_out;
    if (settings.composite > 0) {
      CompositeReport r;
      field = solve_drawings_composite(from_, to, driver0_path_, driver0_path_, width_, height_, settings,
                                       settings.composite, &r);
      tally_.add_composite(r.finest_step, r.unknowns);
    } else {
      field = solve_drawings(solver_, from_, to, driver0_path_, driver0_path_, width_, height_, settings, warm);
      (interactive ? interactive_tally_ : tally_).add(solver_.last_stats(), settings.tolerance > 0);
    }
  }
  if (interactive) last_interactive_ = field;
  return field;
}

Field FrameRenderer::followed_field(Field expression, const HeadMove& head, double f, bool& folded) {
  folded = false;
  if (!head.moves() || f == 0) return expression;
  const auto t0 = Clock::now();
  const double sx = double(width_) / target_.width, sy = double(height_) / target_.height;
  std::size_t unresolved = 0;
  Field out = follow_field(expression, on_scaled_canvas(head.similarity(f), sx, sy), region_.scaled(sx, sy), &unresolved);
  follow_ms_ += ms_since(t0);
  folded = unresolved > 0;
  return out;
}

double FrameRenderer::least_det(const Field& field, bool folded) const {
  // A head's move that folds its band over itself leaves nodes with no inverse (follow_field).
  const double d = check_folds(field, settings_.folds.margin).min_det;
  return folded ? std::min(0.0, d) : d;
}

// The constraints round the expression's folds left out, round after round, each disc round a
// cell still under the margin (DrawingSolve::leave_out), while what they carry is at most
// relax_share of the frame's motion: a round that leaves out nothing more (a fold between the
// curves, not at them), or too much (a lip pulled through the other: the fold is the motion
// itself), ends it, and `discs` keeps the rounds before for the motion's scaling back.
std::optional<Field> FrameRenderer::relax_folds(const Drawing& to, bool interactive, const HeadMove& head,
                                                Field expression, std::vector<DrawingSolve::Disc>& discs) {
  const FoldGuard& g = settings_.folds;
  DrawingSolve all = solve_settings(interactive);
  const DrawingProblem problem = drawing_problem(from_, to, driver0_path_, driver0_path_, width_, height_, all);
  const std::vector<PlateConstraint> curves = problem.curve_constraints();
  double motion = 0;
  for (const PlateConstraint& c : curves) motion += glm::length(c.value);
  double radius = g.relax_radius > 0 ? g.relax_radius : 2 * all.spacing + 2 * expression.step;
  Field e = std::move(expression);
  last_left_out_ = 0;
  for (int round = 0; round < g.relax_rounds && motion > 0; ++round, radius *= 1.5) {
    std::vector<glm::dvec2> where;
    check_folds(e, g.margin, &where);
    all.leave_out = discs;
    for (const glm::dvec2 p : where) all.leave_out.push_back({p, radius});
    size_t now = 0;
    double carried = 0;
    for (const PlateConstraint& c : curves)
      if (all.leaves_out(c.pos)) {
        ++now;
        carried += glm::length(c.value);
      }
    if (now <= last_left_out_ || carried > g.relax_share * motion) break;
    discs = all.leave_out;
    last_left_out_ = now;
    e = solve(to, interactive, &discs);
    bool folded = false;
    Field f = followed_field(e, head, 1, folded);
    if (least_det(f, folded) >= g.margin) {
      ++relaxed_frames_;
      last_field_ = f;
      if (interactive) last_interactive_ = e;
      return f;
    }
  }
  return std::nullopt;
}

Field FrameRenderer::guarded_solve(const Drawing& to, bool interactive, const HeadMove& head) {
  auto t0 = Clock::now();
  Field expression = solve(to, interactive);
  solve_ms_ += ms_since(t0);
  bool folded = false;
  Field field = followed_field(expression, head, 1, folded);
  last_field_ = field;
  last_limit_ = last_head_limit_ = 1;
  last_left_out_ = 0;
  const FoldGuard& g = settings_.folds;
  t0 = Clock::now();
  last_min_det_ = least_det(field, folded);
  if (!g.on || last_min_det_ >= g.margin) {
    guard_ms_ += ms_since(t0);
    return field;
  }
  double lo = 0, hi = 1;
  if (head.moves() && check_folds(expression, g.margin).min_det >= g.margin) {
    ++limited_frames_;
    // The expression's field is whole: the head's move alone is scaled back, without a solve.
    Field best = expression;
    for (int k = 0; k < g.steps; ++k) {
      const double mid = 0.5 * (lo + hi);
      Field f = followed_field(expression, head, mid, folded);
      if (least_det(f, folded) >= g.margin) {
        lo = mid;
        best = std::move(f);
      } else {
        hi = mid;
      }
    }
    last_head_limit_ = lo;
    last_field_ = best;
    guard_ms_ += ms_since(t0);
    return best;
  }
  std::vector<DrawingSolve::Disc> discs;
  if (std::optional<Field> relaxed = relax_folds(to, interactive, head, std::move(expression), discs)) {
    guard_ms_ += ms_since(t0);
    return *relaxed;
  }
  ++limited_frames_;
  // The motion from the rest, and the head's move, scaled by f. At f = 0 the curves are the rest
  // itself, whose field is zero (no motion, no fold): the fallback, without a solve.
  auto scaled = [&](double f) {
    Drawing d = to;
    scale_motion(from_.curves, d.curves, f);
    return d;
  };
  Field best(field.nx, field.ny, field.origin_x, field.origin_y, field.step);
  Field best_expression = best;  // the interactive frames' warm start: the solve's own field
  for (int k = 0; k < g.steps; ++k) {
    const double mid = 0.5 * (lo + hi);
    Field e = solve(scaled(mid), interactive, discs.empty() ? nullptr : &discs);
    Field f = followed_field(e, head, mid, folded);
    if (least_det(f, folded) >= g.margin) {
      lo = mid;
      best = std::move(f);
      best_expression = std::move(e);
    } else {
      hi = mid;
    }
  }
  last_limit_ = last_head_limit_ = lo;
  last_field_ = best;
  if (interactive) last_interactive_ = best_expression;
  guard_ms_ += ms_since(t0);
  return best;
}

void FrameRenderer::render(const Drawing& to, Image& out, const HeadMove& head) {
  const Field field = guarded_solve(to, false, head);
  const auto t0 = Clock::now();
  warp_->run(source_, field, out);
  warp_ms_ += ms_since(t0);
}

const gpu::Buffer& FrameRenderer::render_on_device(const Drawing& to, bool interactive, const HeadMove& head) {
  const Field field = guarded_solve(to, interactive, head);
  const auto t0 = Clock::now();
  const gpu::Buffer& b = warp_->run_on_device(source_, field, width_, height_);
  warp_ms_ += ms_since(t0);
  return b;
}

}  // namespace rw
