#pragma once
// The region tracker, `rotowarp track`'s default: a motion model for the whole tracked region,
// curves that keep their shape, and failure checks, after Agarwala et al. ("Keyframe-based
// tracking for rotoscoping and animation", SIGGRAPH 2004) and Blender's tracker ("prepass, then
// refine"). The thesis' scheme (tracker.h: anchors ±4 px, Horn–Schunck for the rest) crumpled on
// real footage that turns, scales and talks (issue 16).
//
// Frame k−1 → k:
// 1. Prepass. Corners of the region around the drawing (lucas_kanade.h: Shi–Tomasi, found on
//    the keyframe) and every curve point are followed from frame k−1 by pyramidal Lucas–Kanade,
//    each kept only where its forward–backward error is small; a similarity fitted to the
//    corners by RANSAC is the region's motion from frame k−1 (and the guess for the next frame).
// 2. Refine. Each corner and point is found again against its keyframe's appearance
//    (patch_align.h: an affine window, brightness-normalised), starting where the prepass put it
//    with its curve's rotation and scale: measured against the keyframe, no error is carried
//    from frame to frame. Where that match is weak (the mouth opened, an eye closed: the
//    keyframe's window is not there to find) the prepass' position stands, followed but not
//    confirmed; where both fail, the point has no measurement. The region's motion from the
//    keyframe is the RANSAC similarity of the corners' keyframe positions to their positions now;
//    each curve's, the similarity of those corners weighted by their nearness to it
//    (local_motion: a head is no plane).
// 3. Shape (curve_shape.h). Each curve is its keyframe shape moved by its own affine map (held
//    towards the curve's motion) plus a smooth residual through its measured points, weighted by
//    how each was measured; no curve gains a self-crossing or a gap outside 0.4–2.5× its
//    keyframe length. Then the curves are tied to each other (curve_ties.h): an unconfirmed
//    inner lip follows its lip's confirmed outer edge, and ends drawn to meet are one point.
// 4. Loss. Where too few corners follow the region (a shot cut, the face gone), the frame is
//    marked lost and the curves are held; on each later frame the corners are looked for again
//    against the keyframe where they were last seen, and tracking resumes once most are found.
//
// Everything is sparse (a few hundred small windows a frame), shared among the CPU's cores. The
// keyframe alignments, its densest part, can run on the device instead (align_on_device,
// gpu/kernels/patch_align.h, align_patch within float rounding): `rotowarp bench track` times
// both; on lavapipe the device is 4–5× slower, so the CPU is the default.
#include <memory>
#include <vector>

#include "track/curve_shape.h"
#include "track/curve_ties.h"
#include "track/curve_tracker.h"
#include "track/gray_pyramid.h"
#include "track/lucas_kanade.h"
#include "track/patch_align.h"
#include "track/robust_fit.h"

namespace rw {

namespace gpu {
class Context;
class PatchAlignKernel;
}  // namespace gpu

struct RegionTrackOptions {
  LucasKanadeOptions flow;
  // The curve points start from the region's motion, close already: their prepass needs fewer
  // pyramid levels than the corners', which start from the frame before's motion.
  int point_levels = 3;
  int pyramid_levels = 4;  // with the 15 px window, motions up to ~50 px a frame
  PatchAlignOptions patch;
  int point_radius = 7;  // the curve points' windows (the corners' are patch.radius)
  FeatureOptions features;
  CurveShapeOptions shape;
  double region_margin = 0.5;         // the corners' region: the drawing's box grown by this much of its size a side
  double max_forward_backward = 1.0;  // px
  // px. A head is no plane: as it nods or turns, its corners at other depths (the nose, the
  // glasses, the cheeks) part from one similarity by more than 2 px, and with 2 px the region's
  // motion in Megamind shot 4's nod (frames 227–231) rested on a third of its corners and on the
  // samples drawn (95th percentile of drift 0.090–0.143 over RANSAC seeds 1–8, 4 of 8 within
  // 0.12); with 3 px, 0.091–0.116, all 8 (shot 2: 0.094–0.109 and 0.093–0.108; both measured
  // before local_motion and ransac_similarity's biweight refinement).
  double ransac_threshold = 3.0;
  // The motion each curve starts from (the guess for its windows, and its points' where they are
  // not measured) is the similarity of the region's corners weighted by their nearness to the
  // curve: Gaussian, σ this fraction of the drawing's larger side (0: the region's one motion for
  // every curve). A head that nods moves its mouth farther than its brow; one motion for both
  // left shot 4's mouth 15–25 px from where its windows could be found again. Over RANSAC seeds
  // 1–8 (before the biweight refinement), shot 4's mouth r went from 0.04–0.52 to 0.43–0.63 and
  // shot 2's from 0.60–0.81 to 0.50–0.80; σ 0.2–0.6 all raised shot 4's mean r, and only 0.3
  // kept every seed's 95th percentile of drift within 0.12 on both shots.
  double local_motion = 0.3;
  // A keyframe match with a ZNCC at least this is the point's position (if it is within
  // max_disagreement px of the prepass'); under it, the point is followed but not confirmed.
  double keyframe_zncc = 0.75;
  double max_disagreement = 3.0;  // px
  // The weight of a point followed but not confirmed, against a confirmed one's 1.
  double followed_weight = 0.5;
  // An unconfirmed loop point follows the confirmed loop points beyond it (curve_ties.h): σ this
  // fraction of the drawing's larger side (about a lip's thickness; 0: off), at most this weight
  // (a confirmed measurement's). Measured on Megamind shots 2 and 4 over RANSAC seeds 1–8 (against
  // the trusted landmarks; mouth r of shot 2, mean r of shot 4): neither tie 0.71, 0.56; shared
  // ends joined alone 0.46, 0.40 (the lower inner lip, pinned at the corners, kept its wrong
  // windows); points followed alone 0.74, 0.62; both 0.73, 0.68, with the 95th percentile of
  // drift 0.100 → 0.086 (shot 2) and 0.092–0.105 → 0.088–0.095 (shot 4). σ 0.035–0.1 changed
  // the r by 0.05 at most, weight 2 by 0.02. Taking every confirmed point beyond (the nose over
  // the upper lip, the brows over the lids), not only loop points, gave shot 4 0.79 and shot 2
  // 0.64: this cartoon's upper lip rises to show the teeth, and its nose does not.
  double follow_beyond = 0.05;
  double follow_weight = 1.0;
  // The ends two curves share move as one point (curve_ties.h): fitted apart, a mouth's corners
  // parted by up to 25 px on Megamind shots 2 and 4.
  bool join_shared_ends = true;
  // The region's motion from the frame before is the corners' where at least this fraction of
  // them agree on it, else the frame before's motion again.
  double min_inlier_fraction = 0.3;
  // Lost: the region's picture in the frame before, moved by that motion, correlates with this
  // frame's (ZNCC at a quarter of the size) less than this. A shot cut or the face gone.
  double min_region_zncc = 0.5;
  // A frame is an outlier (damaged, or out of place) where it correlates with both neighbours
  // less than this and they with each other at least this.
  double outlier_zncc = 0.9;
  // Found again: at least this fraction of the corners matched against the keyframe.
  double resume_fraction = 0.5;
  // The keyframe alignments (corners and points) on the device given to the tracker, in
  // batches; without one, or off, on the CPU.
  bool align_on_device = false;
  // The windows on the CPU on this many threads (0: the machine's cores; flow.threads too), the
  // same motion on any.
  unsigned threads = 0;
};

// Where each point's window is centred, from the point, in the keyframe. A curve that bounds a
// loop (a closed curve; two open curves that share both ends, as upper and lower lips do) has
// what moves apart from it inside the loop: the mouth's gap that opens, the eyeball that turns
// under a lid. A centred window there straddles the point's own side and the inside, and as the
// inside changes it follows neither; so the window moves out of the loop, 0.6·radius along the
// point's normal, onto what the point is on. Measured on Megamind shots 2 and 4 against dlib: the
// mouth opening's correlation went from 0.10 and 0.15 (windows centred) to 0.63 and 0.58. 0 for
// a point on no loop.
std::vector<std::vector<glm::dvec2>> window_offsets(const std::vector<Curve>& curves, int radius);

class RegionTracker : public CurveTracker {
 public:
  // `keyframe` is the drawing of `first`, the frame tracking starts from (it may run backwards).
  // With options.align_on_device, `device` aligns the windows.
  RegionTracker(const Drawing& keyframe, const Image& first, const RegionTrackOptions& options,
                const gpu::Context* device = nullptr);
  ~RegionTracker() override;

  const TrackedFrame& step(const Image& next) override;
  const TrackedFrame& current() const override { return frame_; }
  const TrackTimings& timings() const override { return timings_; }
  // The corners that carry the region's motion, found in the keyframe (for the bench's batches).
  const std::vector<glm::dvec2>& corners() const { return feature_key_; }
  // Windows aligned on the device so far (0 without align_on_device).
  size_t device_windows() const { return device_windows_; }

  // Another keyframe's drawing and frame (of the same curves): where a point is not confirmed
  // against this tracker's keyframe, it is looked for with that one's appearance too
  // (keyframe_tracking.h gives each pass every other keyframe).
  void add_reference(const Drawing& keyframe, const Image& frame);

 private:
  bool track_features(const GrayPyramid& next, Affine2& step_motion);
  void track_points(const GrayPyramid& next, const Affine2& step_motion);
  // Each curve in `which` fitted to its measurements (curve_shape.h).
  void fit_shapes(const CurveMeasurements& m, const std::vector<Affine2>& motion, const std::vector<char>& which);
  void join_shared_ends(CurveMeasurements& m, const std::vector<Affine2>& motion);
  // The corners that agree with the region's motion just fitted (for curve_motions).
  void keep_inliers(const std::vector<glm::dvec2>& key, const std::vector<glm::dvec2>& now, const RansacFit& fit);
  // Each curve's motion from the keyframe (local_motion), from the region's corners now.
  std::vector<Affine2> curve_motions() const;
  bool find_again(const GrayPyramid& next);
  double region_zncc(const GrayPyramid& prev, const GrayPyramid& next, const Affine2& step) const;
  // align_patch for each request, against `ref`, in `next`: on the device, or on every core.
  std::vector<PatchFit> align(const GrayFrame& ref, const std::vector<PatchRequest>& requests,
                              const GrayPyramid& next, const PatchAlignOptions& options);

  struct Reference {
    GrayFrame frame;
    std::vector<Curve> curves;
    std::vector<std::vector<glm::dvec2>> offsets;
    Affine2 to_key;  // similarity of its drawing to the keyframe's
  };

  RegionTrackOptions options_;
  GrayFrame key_;
  std::vector<Reference> references_;
  GrayPyramid prev_, before_prev_;  // frames k−1 and k−2
  Affine2 before_step_;             // the region's motion from k−2 to k−1
  double prev_zncc_ = 1;            // region_zncc from k−2 to k−1
  std::vector<Curve> key_curves_;
  std::vector<glm::dvec2> feature_key_, feature_now_;
  std::vector<std::vector<glm::dvec2>> offsets_;  // window_offsets of the keyframe's curves
  std::vector<std::vector<CurvePoint>> shared_ends_;
  double key_size_ = 0;  // px: the keyframe drawing's larger side (local_motion's and follow_beyond's unit)
  Affine2 region_, last_step_;
  std::vector<glm::dvec2> inlier_key_, inlier_now_;  // the corners that agree with region_, then and now
  TrackedFrame frame_;
  TrackTimings timings_;
  std::unique_ptr<gpu::PatchAlignKernel> aligner_;  // with align_on_device and a device
  size_t device_windows_ = 0;
};

}  // namespace rw
