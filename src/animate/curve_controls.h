#pragma once
// Per-curve control of an animation, beyond the thesis: a curve's motion relative to frame 0
// exaggerated or damped (gain), or held still (lock). Applied to the target drawings before the
// solve, so that the warp follows what the user asked for and nothing else changes.
#include <map>
#include <set>
#include <string>
#include <vector>

#include "drawing/drawing.h"

namespace rw {

struct CurveControls {
  std::map<std::string, double> gain;  // a_k ← a_0 + gain · (a_k − a_0)
  std::set<std::string> lock;          // a_k ← a_0
};

// "NAME=F" as --gain takes it. Throws UserError for a missing '=', an empty name, or a factor
// that is not a finite number.
std::pair<std::string, double> parse_gain(const std::string& text);

// Throws UserError naming the curve for a gain or lock on a curve that `curves` lacks (a typo
// would otherwise do nothing, silently), or a curve both gained and locked.
void check_controls(const CurveControls& controls, const std::vector<Curve>& curves);

// `frame` (curves of frame k) moved by the controls relative to `frame0` (the same curves, the
// same point counts, the same order).
// `curves` brought back towards `rest` (the same curves and counts) to `f` of their motion from
// it: exactly `rest` at 0, as they are at 1. The controls' gains, and the fold guard's factor.
void scale_motion(const std::vector<Curve>& rest, std::vector<Curve>& curves, double f);

void apply_controls(const CurveControls& controls, const std::vector<Curve>& frame0, std::vector<Curve>& frame);

}  // namespace rw
