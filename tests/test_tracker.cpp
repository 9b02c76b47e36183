// The tracker (track/tracker.h) on a synthetic driving sequence whose motion is known exactly:
// the astronaut deformed frame by frame by a smooth backward field (a translation, a small
// rotation, the jaw opening, a blink), with a brightness change of ±8 % and gray noise of
// σ = 2 on top. The truth of each drawn point is where the field carries it.
#include <catch2/catch.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include "drawing/drawing_io.h"
#include "image/image_io.h"
#include "snap/edge_image.h"
#include "snap/snap_job.h"
#include "track/tracker.h"

using namespace rw;

namespace {

constexpr int kFrames = 30;

double bump(glm::dvec2 q, glm::dvec2 c, double s) { return std::exp(-glm::dot(q - c, q - c) / (2 * s * s)); }

// Frame k samples the first frame at q + D_k(q).
glm::dvec2 backward_field(int k, glm::dvec2 q) {
  const double t = double(k) / kFrames;
  const glm::dvec2 shift(2.5 * std::sin(2 * M_PI * t), 1.5 * (1 - std::cos(2 * M_PI * t)));
  const double angle = 2.0 * M_PI / 180 * std::sin(2 * M_PI * t);
  const glm::dvec2 c(225, 120), d = q - c;
  const glm::dvec2 turned(std::cos(angle) * d.x + std::sin(angle) * d.y, -std::sin(angle) * d.x + std::cos(angle) * d.y);
  const double jaw = 4.0 * std::pow(std::sin(M_PI * t), 2);
  const double blink = 0.35 * std::pow(std::sin(2 * M_PI * t), 2);
  glm::dvec2 out = shift + (turned - d);
  out.y -= jaw * bump(q, {224, 168}, 22);
  for (const glm::dvec2 eye : {glm::dvec2(203, 100), glm::dvec2(248, 102)}) out.y += blink * (q.y - eye.y) * bump(q, eye, 9);
  return out;
}

// Where point p0 of the first frame is in frame k: the p with p + D_k(p) = p0.
glm::dvec2 truth(int k, glm::dvec2 p0) {
  glm::dvec2 p = p0;
  for (int i = 0; i < 50; ++i) p = p0 - backward_field(k, p);
  return p;
}

Image make_frame(const Image& first, int k, std::mt19937& rng) {
  Image out = Image::blank(first.width, first.height);
  std::normal_distribution<double> noise(0, 2);
  const double gain = 1 + 0.08 * std::sin(2 * M_PI * k / 20.0);
  for (int y = 0; y < first.height; ++y)
    for (int x = 0; x < first.width; ++x) {
      const glm::dvec2 s = glm::dvec2(x, y) + backward_field(k, glm::dvec2(x, y));
      const double sx = std::clamp(s.x, 0.0, first.width - 1.0), sy = std::clamp(s.y, 0.0, first.height - 1.0);
      const int x0 = std::min(int(sx), first.width - 2), y0 = std::min(int(sy), first.height - 2);
      const double fx = sx - x0, fy = sy - y0;
      uint8_t* o = out.pixel(x, y);
      for (int ch = 0; ch < 3; ++ch) {
        const double v = (1 - fy) * ((1 - fx) * first.pixel(x0, y0)[ch] + fx * first.pixel(x0 + 1, y0)[ch]) +
                         fy * ((1 - fx) * first.pixel(x0, y0 + 1)[ch] + fx * first.pixel(x0 + 1, y0 + 1)[ch]);
        o[ch] = uint8_t(std::clamp(std::lround(gain * v + noise(rng)), 0L, 255L));
      }
      o[3] = 255;
    }
  return out;
}


// Per frame 1..frames, the distance of every tracked point from its truth.
std::vector<std::vector<double>> track_errors(const TrackOptions& base, int frames) {
  const Image first = load_image(ROTOWARP_ASSETS "/astronaut.png");
  const SnapOptions snap;
  const double sigma = snap_sigma(first, snap);
  const Drawing frame0 = snap_drawing(edge_image(first, sigma), read_drawing(ROTOWARP_ASSETS "/astronaut.drawing.json"), snap);
  TrackOptions opt = base;
  opt.sigma = sigma;
  Tracker tracker(frame0, first, opt);
  std::mt19937 rng(21);
  std::vector<std::vector<double>> errors(size_t(frames) + 1);
  for (int k = 1; k <= frames; ++k) {
    const TrackedFrame& f = tracker.step(make_frame(first, k, rng));
    for (size_t c = 0; c < f.curves.size(); ++c) {
      REQUIRE(f.curves[c].points.size() == frame0.curves[c].points.size());
      for (size_t i = 0; i < f.curves[c].points.size(); ++i)
        errors[size_t(k)].push_back(glm::length(f.curves[c].points[i] - truth(k, frame0.curves[c].points[i])));
    }
  }
  return errors;
}

struct ErrorStats {
  double mean = 0, p95 = 0, max = 0;
};

ErrorStats stats(const std::vector<std::vector<double>>& errors, int k0, int k1) {
  std::vector<double> all;
  for (int k = k0; k <= k1; ++k) all.insert(all.end(), errors[size_t(k)].begin(), errors[size_t(k)].end());
  std::sort(all.begin(), all.end());
  ErrorStats s;
  for (double e : all) s.mean += e;
  s.mean /= double(all.size());
  s.p95 = all[all.size() * 95 / 100];
  s.max = all.back();
  return s;
}

}  // namespace

// The tracker as it runs by default: anchors block-matched against the first frame, the rest
// carried by the flow from the first frame, over two periods of the motion, so that each frame
// of the second has a frame of the first with the same deformation: drift would show as the
// second's error above the first's. Measured on this sequence: 0.19 px mean, 0.55 px 95th
// percentile; frame to frame, as the thesis tracks, 0.48 and 1.53 px, the error building up;
// with the snake on every frame (TrackOptions::refine), 1.2–1.8 px mean.
TEST_CASE("tracker: curves follow a known deformation over 30 frames without drift", "[cpu][track][slow]") {
  const auto errors = track_errors(TrackOptions{}, 2 * kFrames);
  const ErrorStats one = stats(errors, 1, kFrames), two = stats(errors, kFrames + 1, 2 * kFrames);
  INFO("frames 1–30: mean " << one.mean << " px, 95th percentile " << one.p95 << " px, max " << one.max
                            << "; frames 31–60: mean " << two.mean << ", 95th percentile " << two.p95 << ", max "
                            << two.max);
  CHECK(one.mean <= 0.5);
  CHECK(one.p95 <= 1.5);
  CHECK(two.mean <= 0.5);
  CHECK(two.p95 <= 1.5);
  CHECK(two.mean <= one.mean * 1.1);
}
