#include "track/keyframe_tracking.h"

#include <algorithm>
#include <memory>

#include "track/curve_shape.h"
#include "track/curve_ties.h"
#include "track/region_tracker.h"

namespace rw {

// Agarwala et al. 2004 solve the two passes jointly; a blend of two independent passes carries
// a correction at a keyframe to both sides in the same way and needs no solver.
TrackedFrame blend_passes(const TrackedFrame& fwd, const TrackedFrame& bwd, double w, const std::vector<Curve>& key) {
  TrackedFrame out = fwd;
  out.lost = fwd.lost && bwd.lost;
  out.outlier = fwd.outlier || bwd.outlier;
  std::vector<char> nearer(out.curves.size(), 0);  // the curves that take the nearer pass' shape
  for (size_t c = 0; c < out.curves.size(); ++c) {
    for (size_t i = 0; i < out.curves[c].points.size(); ++i) {
      // Floored: two passes both unsure of a point still give a position between them.
      const double a = w * std::max(0.05, fwd.confidence[c][i]), b = (1 - w) * std::max(0.05, bwd.confidence[c][i]);
      out.curves[c].points[i] = (a * fwd.curves[c].points[i] + b * bwd.curves[c].points[i]) / (a + b);
      out.confidence[c][i] = w * fwd.confidence[c][i] + (1 - w) * bwd.confidence[c][i];
      out.source[c][i] = a >= b ? fwd.source[c][i] : bwd.source[c][i];
    }
    nearer[c] = self_crossings(out.curves[c].points, key[c].closed) > self_crossings(key[c].points, key[c].closed);
  }
  // So do the curves that share an end with one that does, and theirs: the pass joined them
  // (curve_ties.h), and a blend beside the pass' shape would part them.
  const auto groups = shared_ends(key);
  for (bool spread = true; spread;) {
    spread = false;
    for (const auto& g : groups) {
      const bool any = std::any_of(g.begin(), g.end(), [&](const CurvePoint& e) { return nearer[e.curve] != 0; });
      for (const CurvePoint& e : g)
        if (any && !nearer[e.curve]) nearer[e.curve] = spread = true;
    }
  }
  for (size_t c = 0; c < out.curves.size(); ++c)
    if (nearer[c]) out.curves[c].points = (w >= 0.5 ? fwd : bwd).curves[c].points;
  return out;
}

namespace {

// The frames lo..hi of `frames` (positions in the range) tracked from frame `from` with drawing d,
// forwards (from < lo) or backwards (from > hi); out[k − lo].
std::vector<TrackedFrame> track_pass(const std::vector<Image>& frames, int from, int lo, int hi, const Drawing& d,
                                     const TrackOptions& opt, const gpu::Context* device, const std::function<void()>& tick,
                                     const std::vector<KeyframeRef>& all) {
  std::vector<TrackedFrame> out(size_t(std::max(0, hi - lo + 1)));
  if (hi < lo) return out;
  const std::unique_ptr<CurveTracker> tracker = make_tracker(d, frames[size_t(from)], opt, device);
  if (auto* region = dynamic_cast<RegionTracker*>(tracker.get()))
    for (const KeyframeRef& k : all)
      if (k.at != from) region->add_reference(*k.drawing, frames[size_t(k.at)]);
  const int dir = from < lo ? 1 : -1;
  for (int k = from + dir; k >= lo && k <= hi; k += dir) {
    out[size_t(k - lo)] = tracker->step(frames[size_t(k)]);
    // The frame before in this pass' direction; a keyframe is never one (it is given).
    const int before = k - dir;
    if (out[size_t(k - lo)].previous_is_outlier && before >= lo && before <= hi) out[size_t(before - lo)].outlier = true;
    if (tick) tick();
  }
  return out;
}

}  // namespace

std::vector<TrackedFrame> track_between(const std::vector<Image>& frames, int a, const Drawing& da, int b,
                                        const Drawing* db, const TrackOptions& options, const gpu::Context* device,
                                        const std::function<void()>& tick, const std::vector<KeyframeRef>& all) {
  const std::vector<TrackedFrame> fwd = track_pass(frames, a, a + 1, b - 1, da, options, device, tick, all);
  if (!db) return fwd;
  const std::vector<TrackedFrame> bwd = track_pass(frames, b, a + 1, b - 1, *db, options, device, tick, all);
  std::vector<TrackedFrame> out(fwd.size());
  for (int k = a + 1; k < b; ++k) {
    const double w = double(b - k) / double(b - a);
    out[size_t(k - a - 1)] = blend_passes(fwd[size_t(k - a - 1)], bwd[size_t(k - a - 1)], w, (w >= 0.5 ? da : *db).curves);
  }
  return out;
}

void mend_from_neighbours(TrackedFrame& bad, const TrackedFrame& a, const TrackedFrame& b) {
  for (size_t c = 0; c < bad.curves.size(); ++c)
    for (size_t i = 0; i < bad.curves[c].points.size(); ++i) {
      bad.curves[c].points[i] = 0.5 * (a.curves[c].points[i] + b.curves[c].points[i]);
      bad.confidence[c][i] = 0.0;
      bad.source[c][i] = PointSource::CurveModel;
    }
  bad.lost = false;
}

std::vector<int> mend_outliers(std::vector<TrackedFrame>& frames) {
  std::vector<int> mended;
  for (size_t k = 1; k + 1 < frames.size(); ++k) {
    if (!frames[k].outlier || frames[k - 1].outlier || frames[k + 1].outlier) continue;
    mend_from_neighbours(frames[k], frames[k - 1], frames[k + 1]);
    mended.push_back(int(k));
  }
  return mended;
}

}  // namespace rw
