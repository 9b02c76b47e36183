#include "animate/curve_controls.h"

#include <cmath>
#include <stdexcept>

#include "drawing/drawing_io.h"
#include "io/user_error.h"

namespace rw {

std::pair<std::string, double> parse_gain(const std::string& text) {
  const size_t eq = text.rfind('=');
  if (eq == std::string::npos || eq == 0)
    throw UserError("--gain " + text + ": expected NAME=FACTOR, e.g. mouth_outer=1.5");
  const std::string name = text.substr(0, eq), value = text.substr(eq + 1);
  size_t used = 0;
  double f = 0;
  try {
    f = std::stod(value, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != value.size() || !std::isfinite(f))
    throw UserError("--gain " + text + ": the factor \"" + value + "\" is not a finite number");
  return {name, f};
}

void check_controls(const CurveControls& controls, const std::vector<Curve>& curves) {
  const auto has = [&](const std::string& name) {
    for (const Curve& c : curves)
      if (c.name == name) return true;
    return false;
  };
  for (const auto& [name, g] : controls.gain) {
    if (!has(name)) throw UserError("--gain: the motion has no curve " + quote_name(name));
    if (controls.lock.count(name)) throw UserError("--gain and --lock both name the curve " + quote_name(name));
  }
  for (const std::string& name : controls.lock)
    if (!has(name)) throw UserError("--lock: the motion has no curve " + quote_name(name));
}

namespace {

void scale_curve_motion(const Curve& rest, Curve& curve, double g) {
  if (rest.points.size() != curve.points.size()) throw std::invalid_argument("scale_motion: point counts differ");
  // Exactly the rest at 0, not within rounding of it, so that a locked curve does not move.
  for (size_t i = 0; i < curve.points.size(); ++i)
    curve.points[i] = g == 0.0 ? rest.points[i] : rest.points[i] + g * (curve.points[i] - rest.points[i]);
}

}  // namespace

void scale_motion(const std::vector<Curve>& rest, std::vector<Curve>& curves, double f) {
  if (rest.size() != curves.size()) throw std::invalid_argument("scale_motion: frames of different curves");
  if (f == 1.0) return;
  for (size_t c = 0; c < curves.size(); ++c) scale_curve_motion(rest[c], curves[c], f);
}

void apply_controls(const CurveControls& controls, const std::vector<Curve>& frame0, std::vector<Curve>& frame) {
  if (frame0.size() != frame.size()) throw std::invalid_argument("apply_controls: frames of different curves");
  for (size_t c = 0; c < frame.size(); ++c) {
    Curve& curve = frame[c];
    const Curve& rest = frame0[c];
    if (rest.points.size() != curve.points.size()) throw std::invalid_argument("apply_controls: point counts differ");
    double g = 1.0;
    if (controls.lock.count(curve.name)) g = 0.0;
    if (const auto it = controls.gain.find(curve.name); it != controls.gain.end()) g = it->second;
    if (g != 1.0) scale_curve_motion(rest, curve, g);
  }
}

}  // namespace rw
