#include "track/tracker.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include <glm/geometric.hpp>

#include "gpu/kernels/block_match.h"
#include "gpu/kernels/edge.h"
#include "gpu/kernels/horn_schunck.h"
#include "io/elapsed.h"
#include "snap/edge_image.h"

namespace rw {

namespace {

// The rectangle around every point, for the flow.
Region region_of(const std::vector<Curve>& curves, int w, int h, int margin) {
  double x0 = w, y0 = h, x1 = 0, y1 = 0;
  for (const Curve& c : curves)
    for (const glm::dvec2& p : c.points) {
      x0 = std::min(x0, p.x);
      y0 = std::min(y0, p.y);
      x1 = std::max(x1, p.x);
      y1 = std::max(y1, p.y);
    }
  Region r;
  r.x0 = std::clamp(int(std::floor(x0)) - margin, 0, w);
  r.y0 = std::clamp(int(std::floor(y0)) - margin, 0, h);
  r.x1 = std::clamp(int(std::ceil(x1)) + margin + 1, r.x0, w);
  r.y1 = std::clamp(int(std::ceil(y1)) + margin + 1, r.y0, h);
  return r;
}

// Frame b with its brightness and contrast inside r matched to a's (mean and standard deviation).
// Horn–Schunck assumes brightness constancy, and a global change breaks it everywhere at once:
// measured on the synthetic sequence of tests/test_tracker.cpp, a ±8 % gain swing made the flow
// carry points up to 18 px off (on the head outline, where bright background meets hair) and
// back as the gain swung back; matched first, the flow follows the motion alone.
GrayFrame match_brightness(const GrayFrame& a, const GrayFrame& b, const Region& r) {
  double sa = 0, sb = 0, qa = 0, qb = 0, n = 0;
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x) {
      const double va = a.at(x, y), vb = b.at(x, y);
      sa += va;
      sb += vb;
      qa += va * va;
      qb += vb * vb;
      ++n;
    }
  if (n < 2) return b;
  const double ma = sa / n, mb = sb / n;
  const double da = std::sqrt(std::max(0.0, qa / n - ma * ma)), db = std::sqrt(std::max(0.0, qb / n - mb * mb));
  const double gain = db > 1e-6 ? da / db : 1.0;
  GrayFrame out = b;
  for (float& v : out.v) v = float(ma + gain * (v - mb));
  return out;
}

}  // namespace

std::vector<int> Tracker::anchors(const Curve& c) {
  const int n = int(c.points.size());
  if (n == 0) return {};
  if (!c.closed) return n == 1 ? std::vector<int>{0} : std::vector<int>{0, n - 1};
  return c.corners;
}

Tracker::Tracker(const Drawing& frame0, const Image& first, const TrackOptions& options, const gpu::Context* device)
    : options_(options), first_(to_gray(first)), prev_(first_), curves0_(frame0.curves) {
  if (device) {
    matcher_ = std::make_unique<gpu::BlockMatchKernel>(*device);
    if (options_.refine) edge_kernel_ = std::make_unique<gpu::EdgeKernel>(*device);
    if (options_.flow_on_device) flow_kernel_ = std::make_unique<gpu::HornSchunckKernel>(*device);
  }
  if (frame0.width != first.width || frame0.height != first.height)
    throw std::invalid_argument("Tracker: the drawing and the first frame differ in size");
  frame_ = keyframe_frame(frame0.curves);
}

Tracker::~Tracker() = default;

const TrackedFrame& Tracker::step(const Image& next_image) {
  if (next_image.width != prev_.width || next_image.height != prev_.height)
    throw std::invalid_argument("Tracker: a frame of another size");
  auto t0 = Clock::now();
  const GrayFrame next = to_gray(next_image);
  timings_.gray_ms += ms_since(t0);
  t0 = Clock::now();
  // The flow only where the curves are, with room for how far they may move: from the first
  // frame, around where they were and where they are now.
  std::vector<Curve> around = frame_.curves;
  if (options_.flow_from_first) around.insert(around.end(), curves0_.begin(), curves0_.end());
  const Region region = region_of(around, next.width, next.height, options_.match.block);
  const GrayFrame& from = options_.flow_from_first ? first_ : prev_;
  if (options_.flow_from_first && total_.uv.empty())
    total_ = FlowField{next.width, next.height, std::vector<glm::vec2>(size_t(next.width) * size_t(next.height))};
  const GrayFrame matched = match_brightness(from, next, region);
  const FlowField* start = options_.flow_from_first ? &total_ : nullptr;
  FlowField flow = flow_kernel_ ? flow_kernel_->run(from, matched, options_.flow, &region, start)
                                : horn_schunck(from, matched, options_.flow, &region, start);

  timings_.flow_ms += ms_since(t0);
  t0 = Clock::now();
  std::vector<std::pair<size_t, int>> anchor_of;  // (curve, point) of each anchor
  std::vector<glm::dvec2> before;                 // where each was in frame k−1
  for (size_t c = 0; c < frame_.curves.size(); ++c)
    for (int k : anchors(frame_.curves[c])) {
      anchor_of.emplace_back(c, k);
      before.push_back(frame_.curves[c].points[size_t(k)]);
    }

  for (size_t c = 0; c < frame_.curves.size(); ++c) {
    Curve& curve = frame_.curves[c];
    for (size_t k = 0; k < curve.points.size(); ++k) {
      if (options_.flow_from_first)
        curve.points[k] = curves0_[c].points[k] + glm::dvec2(sample_flow(flow, glm::vec2(curves0_[c].points[k])));
      else
        curve.points[k] += glm::dvec2(sample_flow(flow, glm::vec2(curve.points[k])));
      frame_.confidence[c][k] = -1.0;
      frame_.source[c][k] = PointSource::Flow;
    }
  }
  // The block of each anchor (in the first frame, or in frame k−1 as the thesis has it) and
  // where to search for it in frame k (around the flow's guess, or where it was).
  std::vector<glm::dvec2> refs, search;
  for (size_t a = 0; a < anchor_of.size(); ++a) {
    const auto [c, k] = anchor_of[a];
    refs.push_back(options_.anchors_from_first ? curves0_[c].points[size_t(k)] : before[a]);
    search.push_back(options_.anchors_from_first ? frame_.curves[c].points[size_t(k)] : before[a]);
  }
  const GrayFrame& ref = options_.anchors_from_first ? first_ : prev_;
  const std::vector<BlockMatch> matches = matcher_ ? matcher_->run(ref, refs, next, search, options_.match)
                                                   : block_match_ref(ref, refs, next, search, options_.match);
  for (size_t a = 0; a < matches.size(); ++a) {
    const BlockMatch& m = matches[a];
    if (!m.trackable || m.confidence < options_.min_confidence) continue;
    const auto [c, k] = anchor_of[a];
    frame_.curves[c].points[size_t(k)] = search[a] + m.offset;
    frame_.confidence[c][size_t(k)] = m.confidence;
    frame_.source[c][size_t(k)] = PointSource::BlockMatch;
  }
  timings_.match_ms += ms_since(t0);
  t0 = Clock::now();
  if (options_.refine) {
    if (edge_kernel_)
      edge_kernel_->run(next_image, options_.sigma, edges_);
    else
      edges_ = edge_image(next, options_.sigma);
    const EdgeImage& edges = edges_;
    SnakeOptions snake = options_.snake;
    snake.fixed_ends = true;
    for (Curve& curve : frame_.curves) {
      if (curve.points.size() < 2) continue;
      const SnakeResult r = snap_curve(edges, curve.points, curve.closed, snake, anchors(curve));
      // Only across the curve: along it the snake's even spacing would slide points off the
      // features the flow carried them with (measured on the synthetic sequence: the snake's
      // whole move took the mean error from 0.37 to 3.0 px).
      const size_t n = curve.points.size();
      std::vector<glm::dvec2> moved = curve.points;
      for (size_t k = 0; k < n; ++k) {
        const glm::dvec2 a = curve.points[k > 0 ? k - 1 : (curve.closed ? n - 1 : 0)];
        const glm::dvec2 b = curve.points[k + 1 < n ? k + 1 : (curve.closed ? 0 : n - 1)];
        const glm::dvec2 t = b - a;
        const double len = std::hypot(t.x, t.y);
        if (len == 0) continue;
        const glm::dvec2 normal(-t.y / len, t.x / len);
        moved[k] = curve.points[k] + normal * glm::dot(r.points[k] - curve.points[k], normal);
      }
      curve.points = moved;
    }
  }
  timings_.snake_ms += ms_since(t0);
  ++timings_.steps;
  prev_ = next;
  if (options_.flow_from_first) total_ = std::move(flow);
  ++frame_.index;
  return frame_;
}

}  // namespace rw

namespace rw {

std::unique_ptr<CurveTracker> make_tracker(const Drawing& frame0, const Image& first, const TrackOptions& options,
                                           const gpu::Context* device) {
  if (options.method == TrackMethod::Region) return std::make_unique<RegionTracker>(frame0, first, options.region, device);
  return std::make_unique<Tracker>(frame0, first, options, device);
}

}  // namespace rw
