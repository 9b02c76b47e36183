#pragma once
// Tracking between keyframes (`track --keyframe`, the preview's edits of driver frames): the
// frames between two keyframes are tracked from both and blended, so that a correction at a
// keyframe reaches the frames on both sides up to the neighbouring keyframes; after the last
// keyframe, from it alone.
#include <functional>
#include <vector>

#include "drawing/drawing.h"
#include "image/image.h"
#include "track/tracker.h"

namespace rw {

// A keyframe: its position in the frames and its drawing.
struct KeyframeRef {
  int at = 0;
  const Drawing* drawing = nullptr;
};

// Frames a+1 .. b−1 of `frames` (positions), tracked forwards from frame a (drawing da) and, with
// db, backwards from frame b (drawing db) and blended: out[k − a − 1]. Without db, b is the end
// (frames.size()) and only the forward pass runs. The region tracker of each pass also looks for
// the points with the appearance of every keyframe in `all` other than its own
// (RegionTracker::add_reference). tick() is called after every tracked frame of either pass.
// A frame either pass found unlike both its neighbours has `outlier` set (the caller mends it).
std::vector<TrackedFrame> track_between(const std::vector<Image>& frames, int a, const Drawing& da, int b,
                                        const Drawing* db, const TrackOptions& options, const gpu::Context* device,
                                        const std::function<void()>& tick = {},
                                        const std::vector<KeyframeRef>& all = {});

// Between keyframes a and b, frame k's points from the pass forward from a (weight w, the
// nearer a is, the more) and the pass backward from b, each also weighted by its confidence, so
// that a pass that lost a point or the region leaves it to the other. A curve that would gain a
// self-crossing takes the nearer pass' shape, and so does every curve that shares an end with it
// (`key`: the nearer keyframe's curves).
TrackedFrame blend_passes(const TrackedFrame& fwd, const TrackedFrame& bwd, double w, const std::vector<Curve>& key);

// A damaged frame's curves become the mean of its neighbours' a and b, with no confidence.
void mend_from_neighbours(TrackedFrame& bad, const TrackedFrame& a, const TrackedFrame& b);

// Every frame of `frames` flagged as an outlier whose neighbours are not becomes their mean, with
// no confidence (a frame of a damaged run has no trustworthy neighbour and stays as tracked);
// returns the positions mended, in order. `track --keyframe` and the preview's edits.
std::vector<int> mend_outliers(std::vector<TrackedFrame>& frames);

}  // namespace rw
