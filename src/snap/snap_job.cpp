#include "snap/snap_job.h"


#include "drawing/drawing_io.h"
#include "drawing/resample.h"
#include "image/draw.h"
#include "image/image_io.h"
#include "io/output_path.h"
#include "io/elapsed.h"
#include "io/user_error.h"
#include "snap/edge_image.h"

namespace rw {

namespace {


}  // namespace

double snap_sigma(const Image& image, const SnapOptions& o) {
  return o.sigma >= 0 ? o.sigma : smoothing_for_noise(estimate_noise(image));
}

Drawing snap_drawing(const EdgeImage& edges, const Drawing& rough, const SnapOptions& o,
                     std::vector<SnapCurveReport>* reports) {
  Drawing out = rough;
  if (reports) reports->clear();
  for (Curve& c : out.curves) {
    SnapCurveReport rep{c.name, c.points.size(), 0, true, 0};
    c.corners.clear();
    if (c.points.size() >= 2) {
      const int count = point_count_for_length(curve_length(c.points, c.closed), c.closed, o.spacing);
      const SnakeResult r = snap_curve(edges, resample_by_arc_length(c.points, c.closed, count), c.closed, o.snake);
      c.points = r.points;
      c.corners = r.corners;
      rep = SnapCurveReport{c.name, c.points.size(), r.iterations, r.converged, r.corners.size()};
    }
    if (reports) reports->push_back(rep);
  }
  return out;
}

Image snap_overlay(const Image& image, const Drawing& rough, const Drawing& snapped, int scale) {
  Image out = enlarge(image, scale);
  const auto scaled = [scale](std::vector<glm::dvec2> pts) {
    // Pixel centres: pixel x of the original covers [x·s, x·s + s) of the enlargement.
    for (glm::dvec2& p : pts) p = (p + 0.5) * double(scale) - 0.5;
    return pts;
  };
  const double width = std::max(1.0, 0.75 * scale);
  for (const Curve& c : rough.curves) draw_polyline(out, scaled(c.points), c.closed, Rgba8{255, 140, 0, 220}, width);
  for (const Curve& c : snapped.curves) {
    const std::vector<glm::dvec2> pts = scaled(c.points);
    draw_polyline(out, pts, c.closed, Rgba8{40, 230, 60, 230}, width);
    for (const glm::dvec2& p : pts) draw_marker(out, p, Rgba8{40, 230, 60, 255}, 1.5 * width + 1);
    for (int k : c.corners) draw_marker(out, pts[size_t(k)], Rgba8{255, 255, 255, 255}, 3 * width + 1);
  }
  return out;
}

SnapReport run_snap_job(const SnapJob& job) {
  check_output_path(job.output, ".json", "the output drawing");
  if (!job.overlay.empty()) check_output_path(job.overlay, ".png", "the overlay");
  const SnakeOptions& s = job.options.snake;
  if (s.neighbourhood < 3 || s.neighbourhood % 2 == 0 || s.neighbourhood > 15)
    throw UserError("--neighbourhood must be odd and in [3, 15]");
  if (s.max_iterations < 1) throw UserError("--max-iterations must be at least 1");
  if (!(job.options.spacing >= 1)) throw UserError("--spacing must be at least 1 px");
  if (!(job.options.sigma <= 10)) throw UserError("--sigma must be at most 10 px (or negative: from the noise)");
  if (job.overlay_scale < 1 || job.overlay_scale > 16) throw UserError("--overlay-scale must be in [1, 16]");

  SnapReport rep;
  auto t0 = Clock::now();
  const Image image = load_image(job.image);
  const Drawing rough = read_drawing(job.drawing);
  check_same_canvas(rough, image.width, image.height, job.drawing);
  if (int64_t(image.width) * image.height * job.overlay_scale * job.overlay_scale > (int64_t(1) << 28))
    throw UserError("--overlay-scale " + std::to_string(job.overlay_scale) + ": the overlay would be over 2^28 pixels");
  rep.width = image.width;
  rep.height = image.height;
  rep.load_ms = ms_since(t0);

  t0 = Clock::now();
  rep.noise = estimate_noise(image);
  rep.sigma = job.options.sigma >= 0 ? job.options.sigma : smoothing_for_noise(rep.noise);
  const EdgeImage edges = edge_image(image, rep.sigma);
  rep.edge_ms = ms_since(t0);
  t0 = Clock::now();
  const Drawing snapped = snap_drawing(edges, rough, job.options, &rep.curves);
  rep.snake_ms = ms_since(t0);

  t0 = Clock::now();
  if (!job.overlay.empty()) save_png(job.overlay, snap_overlay(image, rough, snapped, job.overlay_scale));
  write_drawing(job.output, snapped);
  rep.write_ms = ms_since(t0);
  return rep;
}

}  // namespace rw
