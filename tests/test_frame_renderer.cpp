// The frame renderer's interactive paths, held to its plain one: a frame prefetched on the host
// (what the preview played before its playback cache) is the frame solved on the device, and a B, G, R, A output is the
// R, G, B, A one with red and blue exchanged.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include <glm/geometric.hpp>

#include "animate/frame_renderer.h"
#include "animate/synthetic_drive.h"
#include "drawing/drawing_io.h"
#include "gpu/buffer.h"
#include "gpu_context.h"
#include "image/image_io.h"
#include "solve/field_folds.h"

using namespace rw;

namespace {

const std::string kFace = ROTOWARP_ASSETS "/astronaut.png";
const std::string kFaceDrawing = ROTOWARP_ASSETS "/astronaut.drawing.json";

struct Setup {
  Image target = load_image(kFace);
  Drawing face = read_drawing(kFaceDrawing);
  Motion motion;
  Drawing driver0;
  Setup() {
    SyntheticDrive drive;
    drive.period = 8;
    motion = drive.motion(face, 6, 24);
    driver0 = motion_frame_drawing(motion, motion.frames.front(), face);
  }
  FrameRenderer renderer(const RenderSettings& settings) const {
    return FrameRenderer(test::gpu_context(), driver0, "m", target, face, "t", target.width, target.height, settings);
  }
};

Image downloaded(const gpu::Buffer& b, int w, int h) {
  Image out = Image::blank(w, h);
  b.download(test::gpu_context(), out.rgba.data(), out.rgba.size());
  return out;
}

int max_difference(const Image& a, const Image& b) {
  REQUIRE(a.rgba.size() == b.rgba.size());
  int worst = 0;
  for (size_t i = 0; i < a.rgba.size(); ++i) worst = std::max(worst, std::abs(int(a.rgba[i]) - int(b.rgba[i])));
  return worst;
}

float field_gap(const Field& a, const Field& b) {
  REQUIRE(a.d.size() == b.d.size());
  float worst = 0;
  for (size_t i = 0; i < a.d.size(); ++i) worst = std::max(worst, glm::length(a.d[i] - b.d[i]));
  return worst;
}

}  // namespace

TEST_CASE("frame renderer: prefetched interactive frames are the device's", "[gpu][animate]") {
  const Setup s;
  RenderSettings with, without;
  with.host_prefetch = true;
  FrameRenderer a = s.renderer(with);
  FrameRenderer b = s.renderer(without);
  const int w = s.target.width, h = s.target.height;
  const auto to = [&](const FrameRenderer& r, int k) {
    return r.frame_target(s.motion.frames[size_t(k)].curves);
  };
  for (int k = 0; k < 4; ++k) {
    a.prefetch(to(a, k));
    const Image ia = downloaded(a.render_on_device(to(a, k), true), w, h);
    const Image ib = downloaded(b.render_on_device(to(b, k), true), w, h);
    CHECK(field_gap(a.last_field(), b.last_field()) < 1e-3f);
    CHECK(max_difference(ia, ib) <= 1);
  }
  CHECK(a.prefetched_frames() == 4);
  CHECK(b.prefetched_frames() == 0);
  // A prefetch of another frame is dropped: frame 5 is solved as it would be without one.
  a.prefetch(to(a, 2));
  const Image ia = downloaded(a.render_on_device(to(a, 5), true), w, h);
  const Image ib = downloaded(b.render_on_device(to(b, 5), true), w, h);
  CHECK(a.prefetched_frames() == 4);
  CHECK(max_difference(ia, ib) <= 1);
  // Without host_prefetch, prefetch does nothing.
  b.prefetch(to(b, 1));
  b.render_on_device(to(b, 1), true);
  CHECK(b.prefetched_frames() == 0);
}

TEST_CASE("frame renderer: a B, G, R, A output is the same frame, red and blue exchanged", "[gpu][animate]") {
  const Setup s;
  RenderSettings bgra;
  bgra.bgra = true;
  FrameRenderer a = s.renderer(RenderSettings{});
  FrameRenderer b = s.renderer(bgra);
  const Drawing to = a.frame_target(s.motion.frames[3].curves);
  Image ia = downloaded(a.render_on_device(to), s.target.width, s.target.height);
  const Image ib = downloaded(b.render_on_device(to), s.target.width, s.target.height);
  CHECK(max_difference(ia, ib) > 0);
  ia.swap_red_blue();
  CHECK(ia.rgba == ib.rgba);
}

// A lower lip pulled up through the upper one folds the picture over itself: the guard scales
// that frame's motion back until the field's Jacobian determinant stays above its margin, and
// off (--allow-folds) the fold is rendered.
TEST_CASE("frame renderer: the fold guard keeps the field one-to-one", "[gpu][animate][folds]") {
  const Setup s;
  std::vector<Curve> driver = s.driver0.curves;
  for (Curve& c : driver)
    if (c.name == "mouth_lower")
      for (glm::dvec2& p : c.points) p.y -= 30;  // 30 px up, through the upper lip (at y 140)
  for (bool on : {true, false}) {
    INFO((on ? "guarded" : "--allow-folds"));
    RenderSettings settings;
    settings.folds.on = on;
    FrameRenderer r = s.renderer(settings);
    Image out = Image::blank(s.target.width, s.target.height);
    r.render(r.frame_target(driver), out);
    CHECK(r.last_min_det() <= 0);  // as first solved, it folds
    const FoldCheck after = check_folds(r.last_field(), settings.folds.margin);
    if (on) {
      CHECK(after.min_det >= settings.folds.margin);
      CHECK(r.last_limit() < 1);
      CHECK(r.last_limit() > 0.1);  // scaled back, not dropped: part of the motion is left
      // The fold is the lip's whole motion: leaving out the constraints round it would leave
      // out more than the guard's share of the motion, so none is.
      CHECK(r.relaxed_frames() == 0);
      WARN("fold guard: least determinant " << r.last_min_det() << " as solved, " << after.min_det << " at "
           << 100 * r.last_limit() << " % of the motion");
    } else {
      CHECK(after.min_det <= 0);
      CHECK(r.last_limit() == 1);
    }
  }
  // A frame that does not fold is rendered as asked.
  RenderSettings settings;
  FrameRenderer r = s.renderer(settings);
  Image out = Image::blank(s.target.width, s.target.height);
  r.render(r.frame_target(s.motion.frames[3].curves), out);
  CHECK(r.last_limit() == 1);
  CHECK(r.last_min_det() >= settings.folds.margin);
  CHECK(r.relaxed_frames() == 0);
}

// A tracked curve that doubles back on itself in a hook (Megamind shot 4's mouth corners and eye
// corners, README) asks for a fold that a field honouring it cannot avoid: the guard leaves out
// the constraints round the fold and keeps the frame's motion whole, every other constraint
// honoured as before, rather than scaling the whole frame back.
TEST_CASE("frame renderer: the fold guard leaves a hook's constraints out, not the frame's motion", "[gpu][animate][folds]") {
  const Setup s;
  RenderSettings settings;
  settings.solve.composite = 1;  // honours the hook, as it honours the drawing
  FrameRenderer r = s.renderer(settings);
  std::vector<Curve> driver = s.motion.frames[3].curves;
  glm::dvec2 hook{};
  for (Curve& c : driver)
    if (c.name == "brow_left") {
      // Its first point moved past the second, 1 px off the curve: the brow starts by running
      // backwards.
      REQUIRE(c.points.size() >= 3);
      const glm::dvec2 a = c.points[1], b = c.points[2];
      const glm::dvec2 along = glm::normalize(b - a), across(-along.y, along.x);
      c.points[0] = a + 0.5 * glm::length(b - a) * along + 1.0 * across;
      hook = c.points[0];
    }
  const Drawing to = r.frame_target(driver);
  Image out = Image::blank(s.target.width, s.target.height);
  r.render(to, out);
  CHECK(r.last_min_det() < settings.folds.margin);  // as first solved, it folds
  CHECK(check_folds(r.last_field(), settings.folds.margin).min_det >= settings.folds.margin);
  CHECK(r.last_limit() == 1);  // not scaled back
  CHECK(r.relaxed_frames() == 1);
  CHECK(r.limited_frames() == 0);
  const DrawingProblem p = drawing_problem(r.from(), to, "m", "m", s.target.width, s.target.height, settings.solve);
  const std::vector<PlateConstraint> curves = p.curve_constraints();
  CHECK(r.last_left_out() > 0);
  CHECK(r.last_left_out() < curves.size() / 10);
  // The constraints away from the hook are honoured as the composite solve honours a drawing.
  double worst = 0, far = 0;
  size_t checked = 0;
  for (const PlateConstraint& c : curves) {
    if (glm::length(c.pos - hook) < 16) continue;
    const glm::dvec2 v(r.last_field().sample(float(c.pos.x), float(c.pos.y)));
    worst = std::max(worst, glm::length(v - c.value));
    far = std::max(far, glm::length(c.value));
    ++checked;
  }
  CHECK(checked > curves.size() / 2);
  CHECK(far > 1);  // the frame moves
  CHECK(worst < 0.05);
  WARN("hook: " << r.last_left_out() << " of " << curves.size() << " curve constraints left out; least determinant "
                << r.last_min_det() << " as solved; the rest met within " << worst << " px");
}

// A drag in the preview: the target's lower lip pulled 8.5 px down in four steps, each frame
// interactive (warm-started from the one before). Each is within 0.5 px of field, at every pixel,
// of the frame at rest that follows once the point is let go (`animate`'s), where both are solved
// to a tolerance (--tolerance 0.01: measured 0.008 px). Under the fixed schedule they part by up to
// 1.4 px: neither is converged, and a warm start and a cold one stop at different places.
TEST_CASE("frame renderer: an interactive frame while dragging is within 0.5 px of the final one", "[gpu][animate]") {
  const Setup s;
  RenderSettings settings;
  settings.solve.tolerance = 0.01;
  FrameRenderer r = s.renderer(settings);
  const std::vector<Curve>& driver = s.motion.frames[3].curves;
  Drawing edited = s.face;
  Curve* lip = nullptr;
  for (Curve& c : edited.curves)
    if (c.name == "mouth_lower") lip = &c;
  REQUIRE(lip);
  const glm::dvec2 from = lip->points[3], to = from + glm::dvec2(0, 8.5);
  float worst = 0;
  for (int step = 1; step <= 4; ++step) {
    lip->points[3] = from + (to - from) * (step / 4.0);
    r.set_target_drawing(edited);
    r.render_on_device(r.frame_target(driver), true);
    const std::vector<float> moving = r.last_field().per_pixel(s.target.width, s.target.height);
    FrameRenderer rest = s.renderer(settings);
    rest.set_target_drawing(edited);
    rest.render_on_device(rest.frame_target(driver), false);
    const std::vector<float> final_field = rest.last_field().per_pixel(s.target.width, s.target.height);
    for (size_t k = 0; k < moving.size(); k += 2)
      worst = std::max(worst, std::hypot(moving[k] - final_field[k], moving[k + 1] - final_field[k + 1]));
  }
  INFO("worst gap " << worst << " px");
  CHECK(worst <= 0.5f);
}
