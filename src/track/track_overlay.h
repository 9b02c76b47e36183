#pragma once
// A frame with its tracked curves drawn on it, the picture a user checks a motion by: curves in
// white; each point a dot coloured by where it came from: block-matched anchors from red
// (confidence at min_confidence) to green (1), flow-pushed points in yellow.
#include "image/image.h"
#include "track/tracker.h"

namespace rw {

Image track_overlay(const Image& frame, const TrackedFrame& tracked, double min_confidence);

}  // namespace rw
