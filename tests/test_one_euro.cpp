// The One-Euro filter of the driver's curves (retarget/one_euro.h) against a known motion with
// noise: a point at rest loses most of its jitter, a point moving through an expression keeps up
// with it within a frame or two.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <random>

#include "retarget/one_euro.h"

using namespace rw;

namespace {

struct Figures {
  double raw_rms = 0, smoothed_rms = 0;  // px from the truth
  int lag = 0;                           // frames: the shift that best lines the smoothed up with the truth
};

// 240 frames at 24 fps of one point: at rest, or moving `amplitude` px up and down at `hz`, with
// gray noise of σ 1 px; the first 24 frames are left out (the filter settles).
Figures run(double amplitude, double hz, const OneEuroOptions& options) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  OneEuroCurves f(options, 24);
  std::vector<double> truth, smoothed;
  Figures out;
  int n = 0;
  for (int k = 0; k < 240; ++k) {
    const double y = 100 + amplitude * std::sin(2 * std::numbers::pi * hz * k / 24.0);
    const double measured = y + (k == 0 ? 0.0 : noise(rng));
    const std::vector<Curve> got = f.filter({Curve{"p", false, false, {glm::dvec2(50, measured)}}});
    truth.push_back(y);
    smoothed.push_back(got[0].points[0].y);
    if (k < 24) continue;
    out.raw_rms += (measured - y) * (measured - y);
    out.smoothed_rms += (got[0].points[0].y - y) * (got[0].points[0].y - y);
    ++n;
  }
  out.raw_rms = std::sqrt(out.raw_rms / n);
  out.smoothed_rms = std::sqrt(out.smoothed_rms / n);
  double best = 1e30;
  for (int s = 0; s <= 6; ++s) {
    double e = 0;
    for (int k = 24; k < 240; ++k) e += std::pow(smoothed[size_t(k)] - truth[size_t(k - s)], 2);
    if (e < best) {
      best = e;
      out.lag = s;
    }
  }
  return out;
}

}  // namespace

TEST_CASE("one-euro: jitter at rest goes, an expression is followed with little lag", "[cpu][smooth]") {
  const OneEuroOptions defaults;
  const Figures rest = run(0, 0, defaults);
  const Figures talk = run(6, 0.5, defaults);   // a mouth opening 12 px once every 2 s
  const Figures fast = run(6, 2.0, defaults);   // four times a second
  WARN("at rest: " << rest.raw_rms << " px of jitter → " << rest.smoothed_rms << "; 0.5 Hz, ±6 px: " << talk.raw_rms
                   << " → " << talk.smoothed_rms << " px, lag " << talk.lag << " frames; 2 Hz: " << fast.raw_rms << " → "
                   << fast.smoothed_rms << " px, lag " << fast.lag << " frames");
  CHECK(rest.smoothed_rms < rest.raw_rms / 2.5);
  // Moving, what is taken off the noise is about what the lag puts on.
  CHECK(talk.smoothed_rms < 1.25 * talk.raw_rms);
  CHECK(talk.lag <= 2);
  CHECK(fast.lag <= 2);
  // The first frame is the driver's own, and a frame of other curves is refused.
  OneEuroCurves f(defaults, 24);
  const std::vector<Curve> first = {Curve{"a", false, false, {{1, 2}, {3, 4}}}};
  CHECK(f.filter(first)[0].points == first[0].points);
  CHECK_THROWS(f.filter({Curve{"a", false, false, {{1, 2}}}}));
}
