#include "track/region_tracker.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <limits>

#include <glm/geometric.hpp>

#include "gpu/kernels/patch_align.h"
#include "image/gray_frame.h"
#include "io/elapsed.h"
#include "track/curve_ties.h"
#include "track/patch_align.h"

namespace rw {

namespace {

struct Box {
  double x0, y0, x1, y1;
  bool empty() const { return x1 < x0; }
};

// The box around every point, grown by `margin` of its larger side on each side: the region.
Box region_box(const std::vector<Curve>& curves, double margin) {
  Box b{1e300, 1e300, -1e300, -1e300};
  for (const Curve& c : curves)
    for (const glm::dvec2& p : c.points) {
      b.x0 = std::min(b.x0, p.x);
      b.y0 = std::min(b.y0, p.y);
      b.x1 = std::max(b.x1, p.x);
      b.y1 = std::max(b.y1, p.y);
    }
  if (b.empty()) return b;
  const double m = margin * std::max(b.x1 - b.x0, b.y1 - b.y0);
  return {b.x0 - m, b.y0 - m, b.x1 + m, b.y1 + m};
}

std::vector<glm::dvec2> moved(const Affine2& m, const std::vector<glm::dvec2>& points) {
  std::vector<glm::dvec2> out(points.size());
  for (size_t i = 0; i < points.size(); ++i) out[i] = m(points[i]);
  return out;
}

// Whether p is inside the polygon (even–odd rule).
bool inside(const std::vector<glm::dvec2>& poly, glm::dvec2 p) {
  bool in = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++)
    if ((poly[i].y > p.y) != (poly[j].y > p.y) &&
        p.x < (poly[j].x - poly[i].x) * (p.y - poly[i].y) / (poly[j].y - poly[i].y) + poly[i].x)
      in = !in;
  return in;
}

}  // namespace

std::vector<std::vector<glm::dvec2>> window_offsets(const std::vector<Curve>& curves, int radius) {
  std::vector<std::vector<glm::dvec2>> out;
  for (const Curve& c : curves) out.emplace_back(c.points.size(), glm::dvec2(0.0));
  // The loops: each closed curve, and each two open curves that share both end points.
  std::vector<std::pair<std::vector<size_t>, std::vector<glm::dvec2>>> loops;  // curves, polygon
  for (size_t c = 0; c < curves.size(); ++c)
    if (curves[c].closed && curves[c].points.size() >= 3) loops.push_back({{c}, curves[c].points});
  for (size_t a = 0; a < curves.size(); ++a)
    for (size_t b = a + 1; b < curves.size(); ++b) {
      const auto &p = curves[a].points, &q = curves[b].points;
      if (curves[a].closed || curves[b].closed || p.size() < 2 || q.size() < 2) continue;
      std::vector<glm::dvec2> poly = p;
      if (ends_meet(p.back(), q.front()) && ends_meet(p.front(), q.back()))
        poly.insert(poly.end(), q.begin() + 1, q.end() - 1);
      else if (ends_meet(p.back(), q.back()) && ends_meet(p.front(), q.front()))
        poly.insert(poly.end(), q.rbegin() + 1, q.rend() - 1);
      else
        continue;
      loops.push_back({{a, b}, poly});
    }
  for (const auto& [members, poly] : loops) {
    double area = 0;
    for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) area += poly[j].x * poly[i].y - poly[i].x * poly[j].y;
    if (std::abs(area) < 1.0) continue;  // a loop with nothing inside says nothing of sides
    glm::dvec2 mid(0.0);
    for (const glm::dvec2& v : poly) mid += v;
    mid /= double(poly.size());
    for (size_t c : members) {
      const auto& p = curves[c].points;
      const size_t n = p.size();
      for (size_t i = 0; i < n; ++i) {
        const bool closed = curves[c].closed;
        const glm::dvec2 prev = p[i > 0 ? i - 1 : (closed ? n - 1 : 0)], next = p[i + 1 < n ? i + 1 : (closed ? 0 : n - 1)];
        glm::dvec2 normal;
        if (!closed && (i == 0 || i + 1 == n)) {
          normal = p[i] - mid;  // an end the two curves share: outwards is away from the loop's middle
        } else {
          const glm::dvec2 t = next - prev;
          normal = glm::dvec2(-t.y, t.x);
        }
        const double len = glm::length(normal);
        if (len < 1e-9) continue;
        normal /= len;
        if (inside(poly, p[i] + 0.5 * normal)) normal = -normal;
        if (inside(poly, p[i] + 0.5 * normal)) continue;  // neither side is clearly out
        out[c][i] = normal * (0.6 * radius);
      }
    }
  }
  return out;
}

double RegionTracker::region_zncc(const GrayPyramid& prev, const GrayPyramid& next, const Affine2& step) const {
  // On the third level (a quarter of the size): the region's picture as a whole, not its detail.
  const size_t level = std::min<size_t>(2, std::min(prev.levels.size(), next.levels.size()) - 1);
  const double scale = 1.0 / double(1 << level);
  const Box b = region_box(frame_.curves, options_.region_margin);
  std::vector<double> a, c;
  for (double y = b.y0; y <= b.y1; y += 1.0 / scale)
    for (double x = b.x0; x <= b.x1; x += 1.0 / scale) {
      a.push_back(sample(prev.levels[level], glm::dvec2(x, y) * scale));
      c.push_back(sample(next.levels[level], step(glm::dvec2(x, y)) * scale));
    }
  return a.empty() ? 0.0 : zncc(a, c);
}

RegionTracker::~RegionTracker() = default;

RegionTracker::RegionTracker(const Drawing& keyframe, const Image& first, const RegionTrackOptions& options,
                             const gpu::Context* device)
    : options_(options), key_(to_gray(first)), key_curves_(keyframe.curves) {
  options_.flow.threads = options_.threads;
  if (keyframe.width != first.width || keyframe.height != first.height)
    throw std::invalid_argument("RegionTracker: the drawing and the first frame differ in size");
  if (options_.align_on_device && device) aligner_ = std::make_unique<gpu::PatchAlignKernel>(*device);
  prev_ = make_pyramid(key_, options_.pyramid_levels);
  frame_ = keyframe_frame(keyframe.curves);
  const Box b = region_box(key_curves_, options_.region_margin);
  if (!b.empty())
    feature_key_ = good_features(key_, int(std::floor(b.x0)), int(std::floor(b.y0)), int(std::ceil(b.x1)),
                                 int(std::ceil(b.y1)), options_.features);
  feature_now_ = feature_key_;
  offsets_ = window_offsets(key_curves_, options_.point_radius);
  shared_ends_ = shared_ends(key_curves_);
  const Box k = region_box(key_curves_, 0.0);
  if (!k.empty()) key_size_ = std::max(k.x1 - k.x0, k.y1 - k.y0);
}

std::vector<PatchFit> RegionTracker::align(const GrayFrame& ref, const std::vector<PatchRequest>& requests,
                                           const GrayPyramid& next, const PatchAlignOptions& options) {
  if (aligner_) {
    device_windows_ += requests.size();
    return aligner_->run(ref, requests, options);  // in `next`, set by step()
  }
  return align_patches(ref, requests, next, options, options_.threads);
}

bool RegionTracker::track_features(const GrayPyramid& next, Affine2& step_motion) {
  const size_t n = feature_key_.size();
  if (n < 3) {  // too few corners for a motion of the region: the curves' own measurements carry it
    step_motion = Affine2{};
    return false;
  }
  const std::vector<FlowPoint> fwd = lucas_kanade(prev_, next, feature_now_, moved(last_step_, feature_now_), options_.flow);
  const std::vector<double> fb = forward_backward_error(prev_, next, feature_now_, fwd, options_.flow);
  std::vector<glm::dvec2> from, to;
  std::vector<size_t> which;
  for (size_t i = 0; i < n; ++i)
    if (fb[i] < options_.max_forward_backward) {
      from.push_back(feature_now_[i]);
      to.push_back(fwd[i].position);
      which.push_back(i);
    }
  const RansacFit step = ransac_similarity(from, to, options_.ransac_threshold);
  step_motion = double(step.inliers) >= options_.min_inlier_fraction * double(n) ? step.motion : last_step_;
  const double zncc = region_zncc(prev_, next, step_motion);
  frame_.previous_is_outlier = prev_zncc_ < options_.outlier_zncc && zncc < options_.outlier_zncc &&
                               !before_prev_.levels.empty() &&
                               region_zncc(before_prev_, next, before_step_.then(step_motion)) >= options_.outlier_zncc;
  prev_zncc_ = zncc;
  if (zncc < options_.min_region_zncc) return true;
  std::vector<bool> followed(n, false);
  for (size_t k = 0; k < which.size(); ++k) followed[which[k]] = step.inlier[k];

  const Affine2 predicted = region_.then(step_motion);
  PatchAlignOptions corner = options_.patch;
  corner.translation_only = true;
  // The windows are aligned in one batch, then taken in order.
  std::vector<PatchRequest> requests(n);
  for (size_t i = 0; i < n; ++i)
    requests[i] = {feature_key_[i], followed[i] ? fwd[i].position : step_motion(feature_now_[i]), predicted.linear};
  const std::vector<PatchFit> fits = align(key_, requests, next, corner);
  std::vector<glm::dvec2> key, now;
  std::vector<size_t> index;
  for (size_t i = 0; i < n; ++i) {
    const PatchFit& fit = fits[i];
    if (fit.aligned && fit.zncc >= options_.keyframe_zncc &&
        glm::length(fit.position - requests[i].guess) <= options_.max_disagreement) {
      key.push_back(feature_key_[i]);
      now.push_back(fit.position);
      index.push_back(i);
    } else if (followed[i]) {
      key.push_back(feature_key_[i]);
      now.push_back(fwd[i].position);
      index.push_back(i);
    }
  }
  const RansacFit region = ransac_similarity(key, now, options_.ransac_threshold);
  region_ = region.motion;
  // Every corner where the region puts it unless it was measured and agrees: a lost corner is
  // found again from there on the next frame.
  feature_now_ = moved(region_, feature_key_);
  for (size_t k = 0; k < key.size(); ++k)
    if (region.inlier[k]) feature_now_[index[k]] = now[k];
  keep_inliers(key, now, region);
  return false;
}

void RegionTracker::keep_inliers(const std::vector<glm::dvec2>& key, const std::vector<glm::dvec2>& now,
                                 const RansacFit& fit) {
  inlier_key_.clear();
  inlier_now_.clear();
  for (size_t k = 0; k < key.size(); ++k)
    if (fit.inlier[k]) {
      inlier_key_.push_back(key[k]);
      inlier_now_.push_back(now[k]);
    }
}

std::vector<Affine2> RegionTracker::curve_motions() const {
  std::vector<Affine2> out(key_curves_.size(), region_);
  // Below a handful of corners a weighted fit is the few nearest corners' alone: the region's.
  if (options_.local_motion <= 0 || inlier_key_.size() < 8) return out;
  const double sigma = options_.local_motion * key_size_;
  std::vector<double> w(inlier_key_.size());
  for (size_t c = 0; c < key_curves_.size(); ++c) {
    if (key_curves_[c].points.empty()) continue;
    glm::dvec2 mid(0.0);
    for (const glm::dvec2& p : key_curves_[c].points) mid += p;
    mid /= double(key_curves_[c].points.size());
    for (size_t j = 0; j < w.size(); ++j) {
      const glm::dvec2 d = inlier_key_[j] - mid;
      w[j] = std::exp(-glm::dot(d, d) / (2 * sigma * sigma));
    }
    out[c] = fit_similarity(inlier_key_, inlier_now_, w);
  }
  return out;
}

void RegionTracker::track_points(const GrayPyramid& next, const Affine2& step_motion) {
  // Each point's window is followed at its centre (the point, or beside it: window_offsets) and
  // the point put back at the centre's offset, turned and scaled with the region.
  std::vector<glm::dvec2> prev_centres, guesses;
  for (size_t c = 0; c < frame_.curves.size(); ++c)
    for (size_t i = 0; i < frame_.curves[c].points.size(); ++i) {
      const glm::dvec2 centre = frame_.curves[c].points[i] + region_.linear * offsets_[c][i];
      prev_centres.push_back(centre);
      guesses.push_back(step_motion(centre));
    }
  auto t0 = Clock::now();
  LucasKanadeOptions flow = options_.flow;
  flow.levels = options_.point_levels;
  flow.window = 2 * options_.point_radius + 1;
  PatchAlignOptions point_patch = options_.patch;
  point_patch.radius = options_.point_radius;
  const std::vector<FlowPoint> fwd = lucas_kanade(prev_, next, prev_centres, guesses, flow);
  const std::vector<double> fb = forward_backward_error(prev_, next, prev_centres, fwd, flow);
  timings_.prepass_ms += ms_since(t0);
  t0 = Clock::now();
  const std::vector<Affine2> motion = curve_motions();
  CurveMeasurements m;
  m.at.resize(frame_.curves.size());
  m.weight.resize(frame_.curves.size());
  // Each point's window is matched in batches (the same matches as one by one), then the
  // points are taken in order.
  std::vector<std::pair<size_t, size_t>> at;  // (curve, point) of each k
  for (size_t c = 0; c < frame_.curves.size(); ++c)
    for (size_t i = 0; i < key_curves_[c].points.size(); ++i) at.emplace_back(c, i);
  const size_t n = at.size();
  auto centre = [&](size_t k) { return key_curves_[at[k].first].points[at[k].second] + offsets_[at[k].first][at[k].second]; };
  auto followed = [&](size_t k) { return fb[k] < options_.max_forward_backward; };
  auto accepted = [&](const PatchFit& fit, glm::dvec2 guess) {
    return fit.aligned && fit.zncc >= options_.keyframe_zncc && glm::length(fit.position - guess) <= options_.max_disagreement;
  };
  std::vector<PatchFit> fits(n);
  std::vector<char> confirmed_at(n, 0);
  // Against the keyframe from where the prepass followed it; failing that, from where the
  // region puts it, so that a point that drifted while its window was not to be found (a
  // blink, a fast turn) is found again once it is.
  std::vector<PatchRequest> requests;
  std::vector<size_t> which;
  for (size_t k = 0; k < n; ++k)
    if (followed(k)) {
      requests.push_back({centre(k), fwd[k].position, motion[at[k].first].linear});
      which.push_back(k);
    }
  std::vector<PatchFit> got = align(key_, requests, next, point_patch);
  for (size_t j = 0; j < which.size(); ++j) {
    fits[which[j]] = got[j];
    confirmed_at[which[j]] = accepted(got[j], requests[j].guess);
  }
  requests.clear();
  which.clear();
  for (size_t k = 0; k < n; ++k)
    if (!confirmed_at[k]) {
      requests.push_back({centre(k), motion[at[k].first](centre(k)), motion[at[k].first].linear});
      which.push_back(k);
    }
  got = align(key_, requests, next, point_patch);
  for (size_t j = 0; j < which.size(); ++j) {
    fits[which[j]] = got[j];
    confirmed_at[which[j]] = accepted(got[j], requests[j].guess);
  }
  // Against the other keyframes' appearance of the point too, from where the prepass put it,
  // each window turned from its keyframe by its curve's motion through this pass' keyframe;
  // the best match of all stands (an eye closed or a mouth open in this keyframe and not in
  // that one).
  for (const Reference& r : references_) {
    requests.clear();
    which.clear();
    for (size_t k = 0; k < n; ++k)
      if (followed(k)) {
        const auto [c, i] = at[k];
        const glm::dvec2 ro = r.offsets[c][i];
        const glm::dmat2 linear = motion[c].linear * r.to_key.linear;
        requests.push_back({r.curves[c].points[i] + ro, fwd[k].position - motion[c].linear * offsets_[c][i] + linear * ro, linear});
        which.push_back(k);
      }
    got = align(r.frame, requests, next, point_patch);
    for (size_t j = 0; j < which.size(); ++j) {
      const size_t k = which[j];
      const PatchFit& other = got[j];
      if (accepted(other, requests[j].guess) && (!confirmed_at[k] || other.zncc > fits[k].zncc)) {
        // Put back as a window of this keyframe's: the point, then this keyframe's offset.
        const glm::dvec2 ro = r.offsets[at[k].first][at[k].second], o = offsets_[at[k].first][at[k].second];
        fits[k] = other;
        fits[k].position = other.position - other.linear * ro + other.linear * o;
        confirmed_at[k] = 1;
      }
    }
  }
  for (size_t k = 0; k < n; ++k) {
    const auto [c, i] = at[k];
    const glm::dvec2 o = offsets_[c][i], back = motion[c].linear * o;
    const PatchFit& fit = fits[k];
    if (confirmed_at[k]) {
      m.at[c].push_back(fit.position - fit.linear * o);
      m.weight[c].push_back(1.0);
      frame_.source[c][i] = PointSource::Keyframe;
      frame_.confidence[c][i] = fit.zncc;
    } else if (followed(k)) {
      m.at[c].push_back(fwd[k].position - back);
      m.weight[c].push_back(options_.followed_weight);
      frame_.source[c][i] = PointSource::FrameToFrame;
      frame_.confidence[c][i] = options_.followed_weight * std::max(0.0, 1.0 - fb[k] / options_.max_forward_backward);
    } else {
      m.at[c].push_back(motion[c](key_curves_[c].points[i]));
      m.weight[c].push_back(0.0);
      frame_.source[c][i] = PointSource::CurveModel;
      frame_.confidence[c][i] = 0.0;
    }
  }
  timings_.refine_ms += ms_since(t0);
  t0 = Clock::now();
  fit_shapes(m, motion, std::vector<char>(frame_.curves.size(), 1));
  // Then what ties the curves to each other (curve_ties.h): the unconfirmed loop points follow
  // the confirmed ones beyond them, and the ends the curves share are joined.
  std::vector<std::vector<char>> confirmed(frame_.curves.size());
  for (size_t c = 0; c < frame_.curves.size(); ++c)
    for (PointSource s : frame_.source[c]) confirmed[c].push_back(s == PointSource::Keyframe);
  fit_shapes(m, motion,
             follow_points_beyond(key_curves_, offsets_, frame_.curves, confirmed, motion,
                                  options_.follow_beyond * key_size_, options_.follow_weight, m));
  if (options_.join_shared_ends) join_shared_ends(m, motion);
  timings_.shape_ms += ms_since(t0);
}

void RegionTracker::fit_shapes(const CurveMeasurements& m, const std::vector<Affine2>& motion, const std::vector<char>& which) {
  for (size_t c = 0; c < frame_.curves.size(); ++c) {
    if (!which[c]) continue;
    const Curve& key = key_curves_[c];
    frame_.curves[c].points = fit_curve_shape(key.points, m.at[c], m.weight[c], key.closed, motion[c], options_.shape).points;
  }
}

// Each group of shared ends moves as one point (joined_ends), which the curves are fitted to at
// the weight of one confirmed measurement per curve, however its ends were measured: at the sum
// of their weights instead, a corner nothing measured was left to drift with its curves' fits
// (shot 4's mouth r 0.70 → 0.61). The ends then share the best of their confidences (and its
// source), so that where two passes are blended between keyframes (keyframe_tracking.h), both
// ends are blended alike and stay joined.
void RegionTracker::join_shared_ends(CurveMeasurements& m, const std::vector<Affine2>& motion) {
  if (shared_ends_.empty()) return;
  const std::vector<std::vector<glm::dvec2>> joined = joined_ends(shared_ends_, key_curves_, frame_.curves, m, motion);
  std::vector<char> touched(frame_.curves.size(), 0);
  for (size_t g = 0; g < shared_ends_.size(); ++g)
    for (size_t j = 0; j < shared_ends_[g].size(); ++j) {
      const CurvePoint& e = shared_ends_[g][j];
      m.at[e.curve][e.point] = joined[g][j];
      m.weight[e.curve][e.point] = double(shared_ends_[g].size());
      touched[e.curve] = 1;
    }
  fit_shapes(m, motion, touched);
  // The fits pass close to the joined ends, not through them: the ends are put there, where that
  // leaves every curve of the group within curve_shape.h's guard.
  for (size_t g = 0; g < shared_ends_.size(); ++g) {
    const auto& group = shared_ends_[g];
    std::vector<Curve> put;
    bool fine = true;
    for (size_t j = 0; j < group.size(); ++j) {
      const CurvePoint& e = group[j];
      Curve c = frame_.curves[e.curve];
      c.points[e.point] = joined[g][j];
      fine = fine && shape_acceptable(key_curves_[e.curve].points, c.points, c.closed, options_.shape);
      put.push_back(std::move(c));
    }
    if (!fine) continue;
    for (size_t j = 0; j < put.size(); ++j) frame_.curves[group[j].curve] = std::move(put[j]);
    const CurvePoint best = *std::max_element(group.begin(), group.end(), [&](const CurvePoint& a, const CurvePoint& b) {
      return frame_.confidence[a.curve][a.point] < frame_.confidence[b.curve][b.point];
    });
    for (const CurvePoint& e : group) {
      frame_.confidence[e.curve][e.point] = frame_.confidence[best.curve][best.point];
      frame_.source[e.curve][e.point] = frame_.source[best.curve][best.point];
    }
  }
}

void RegionTracker::add_reference(const Drawing& keyframe, const Image& frame) {
  if (keyframe.curves.size() != key_curves_.size())
    throw std::invalid_argument("RegionTracker: a reference with other curves than the keyframe's");
  Reference r;
  r.frame = to_gray(frame);
  r.curves = keyframe.curves;
  r.offsets = window_offsets(r.curves, options_.point_radius);
  std::vector<glm::dvec2> from, to;
  for (size_t c = 0; c < r.curves.size(); ++c) {
    if (r.curves[c].points.size() != key_curves_[c].points.size())
      throw std::invalid_argument("RegionTracker: a reference with other point counts than the keyframe's");
    from.insert(from.end(), r.curves[c].points.begin(), r.curves[c].points.end());
    to.insert(to.end(), key_curves_[c].points.begin(), key_curves_[c].points.end());
  }
  r.to_key = fit_similarity(from, to);
  references_.push_back(std::move(r));
}

bool RegionTracker::find_again(const GrayPyramid& next) {
  std::vector<glm::dvec2> key, now;
  for (const glm::dvec2& p : feature_key_) {
    const PatchFit fit = align_patch(key_, p, next, region_(p), region_.linear, options_.patch);
    if (fit.aligned && fit.zncc >= options_.keyframe_zncc) {
      key.push_back(p);
      now.push_back(fit.position);
    }
  }
  if (double(key.size()) < options_.resume_fraction * double(feature_key_.size())) return false;
  const RansacFit region = ransac_similarity(key, now, options_.ransac_threshold);
  region_ = region.motion;
  feature_now_ = moved(region_, feature_key_);
  keep_inliers(key, now, region);
  return true;
}

const TrackedFrame& RegionTracker::step(const Image& next_image) {
  if (next_image.width != key_.width || next_image.height != key_.height)
    throw std::invalid_argument("RegionTracker: a frame of another size");
  auto t0 = Clock::now();
  const GrayPyramid next = make_pyramid(to_gray(next_image), options_.pyramid_levels);
  if (aligner_) aligner_->set_frame(next);  // once a frame, for every batch of this step
  timings_.pyramid_ms += ms_since(t0);
  ++frame_.index;
  ++timings_.steps;
  frame_.previous_is_outlier = false;
  t0 = Clock::now();
  if (frame_.lost) {
    // Looked for where it was last seen, against the keyframe; the frame before is the last
    // frame it was seen in (prev_ is kept), so the points are followed from there.
    if (!find_again(next)) {
      timings_.prepass_ms += ms_since(t0);
      return frame_;
    }
    frame_.lost = false;
    // The frames before the loss are no neighbours of this one for the outlier check.
    last_step_ = before_step_ = Affine2{};
    before_prev_ = GrayPyramid{};
    prev_zncc_ = 1;
    timings_.prepass_ms += ms_since(t0);
    track_points(next, Affine2{});
    prev_ = next;
    return frame_;
  }
  Affine2 step_motion;
  const bool lost = track_features(next, step_motion);
  timings_.prepass_ms += ms_since(t0);
  if (lost) {
    frame_.lost = true;
    for (auto& c : frame_.confidence) std::fill(c.begin(), c.end(), 0.0);
    for (auto& s : frame_.source) std::fill(s.begin(), s.end(), PointSource::CurveModel);
    return frame_;
  }
  track_points(next, step_motion);
  before_step_ = last_step_;
  last_step_ = step_motion;
  before_prev_ = std::move(prev_);
  prev_ = next;
  return frame_;
}

}  // namespace rw
