#pragma once
// `--reference auto`: the driver frame that looks most like the target, to stand for its rest
// (First Order Motion offers the same: the driving frame most like the source). Each frame's
// curves that the target also has are resampled by arc length to 16 points a curve, put on the
// target's by the best similarity over all of them (Procrustes: the head's pose and the two
// faces' sizes drop out), and scored by what is left, the RMS over the points relative to the
// target's spread; the least wins. An open mouth, a closed eye or a raised brow the target does
// not have scores high, so that a clip starting mid-word rests on a frame with the target's
// expression.
#include "drawing/drawing.h"
#include "drawing/motion.h"

namespace rw {

// The score of every frame of `motion` against `target`, in the motion's order.
std::vector<double> likeness_to_target(const Motion& motion, const Drawing& target);

// The index of the frame with the least score. UserError if the two share no curve.
int reference_like_target(const Motion& motion, const Drawing& target);

}  // namespace rw
