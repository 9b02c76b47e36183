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

}  // namespace

// The tracker as it runs by default: anchors block-matched against the first frame, the rest
// pushed by the flow. Measured on this sequence: 0.36 px mean, 0.99 px 95th percentile; with
// anchors matched against the previous frame (the thesis'), 0.48 and 1.53 px, their error
// building up; with the snake on every frame (TrackOptions::refine), 1.2–1.8 px mean.
TEST_CASE("tracker: curves follow a known deformation over 30 frames without drift", "[cpu][track][slow]") {
  const Image first = load_image(ROTOWARP_ASSETS "/astronaut.png");
  const SnapOptions snap;
  const double sigma = snap_sigma(first, snap);
  const Drawing frame0 = snap_drawing(edge_image(first, sigma), read_drawing(ROTOWARP_ASSETS "/astronaut.drawing.json"), snap);
  TrackOptions opt;
  opt.sigma = sigma;
  Tracker tracker(frame0, first, opt);
  std::mt19937 rng(21);
  std::vector<double> errors, early, late;
  for (int k = 1; k <= kFrames; ++k) {
    const TrackedFrame& f = tracker.step(make_frame(first, k, rng));
    for (size_t c = 0; c < f.curves.size(); ++c) {
      REQUIRE(f.curves[c].points.size() == frame0.curves[c].points.size());
      for (size_t i = 0; i < f.curves[c].points.size(); ++i) {
        const double e = glm::length(f.curves[c].points[i] - truth(k, frame0.curves[c].points[i]));
        errors.push_back(e);
        if (k <= 10) early.push_back(e); else if (k > kFrames - 10) late.push_back(e);
      }
    }
  }
  const auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return s / double(v.size());
  };
  std::vector<double> sorted = errors;
  std::sort(sorted.begin(), sorted.end());
  const double p95 = sorted[sorted.size() * 95 / 100];
  INFO("mean " << mean(errors) << " px, 95th percentile " << p95 << " px, max " << sorted.back()
               << "; frames 1–10 mean " << mean(early) << ", 21–30 mean " << mean(late));
  CHECK(mean(errors) <= 0.5);
  CHECK(p95 <= 1.5);
  CHECK(mean(late) <= mean(early) + 0.2);
}
