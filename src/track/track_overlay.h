#pragma once
// A frame with its tracked curves drawn on it, the picture a user checks a motion by: curves in
// white; each point a dot coloured by where it came from: points matched (the thesis' anchors,
// the region tracker's points confirmed against their keyframe) from red (confidence at
// min_confidence) to green (1), points pushed by the flow or followed from the frame before in
// yellow, points without a measurement (following their curve) in violet, keyframes in blue.
#include "image/image.h"
#include "track/tracker.h"

namespace rw {

Image track_overlay(const Image& frame, const TrackedFrame& tracked, double min_confidence);

}  // namespace rw
