#include "track/track_overlay.h"

#include <algorithm>

#include "drawing/smooth_curve.h"
#include "image/draw.h"

namespace rw {

Image track_overlay(const Image& frame, const TrackedFrame& f, double min_confidence) {
  Image out = frame;
  for (size_t c = 0; c < f.curves.size(); ++c) {
    const Curve& curve = f.curves[c];
    draw_polyline(out, curve_as_drawn(curve), curve.closed, Rgba8{255, 255, 255, 200}, 1.0);
    for (size_t k = 0; k < curve.points.size(); ++k) {
      Rgba8 colour{255, 220, 0, 255};  // pushed by the flow, or followed from the frame before
      const PointSource source = f.source[c][k];
      if (source == PointSource::CurveModel) {
        colour = Rgba8{200, 80, 255, 255};  // no measurement: where its curve's motion puts it
      } else if (source == PointSource::BlockMatch || source == PointSource::Keyframe) {
        const double t = std::clamp((f.confidence[c][k] - min_confidence) / std::max(1e-9, 1 - min_confidence), 0.0, 1.0);
        colour = Rgba8{uint8_t(255 * (1 - t)), uint8_t(255 * t), 0, 255};
      } else if (source == PointSource::Frame0) {
        colour = Rgba8{80, 160, 255, 255};
      }
      draw_marker(out, curve.points[k], colour, 3.0);
    }
  }
  return out;
}

}  // namespace rw
