// The tracker (track/tracker.h) on a synthetic driving sequence whose motion is known exactly
// (animate/synthetic_drive.h): the astronaut deformed frame by frame by a smooth backward field
// (a translation, a small rotation, the jaw opening, a blink), with a brightness change of ±8 %
// and gray noise of σ = 2 on top. The truth of each drawn point is where the field carries it.
#include <catch2/catch.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>

#include "animate/synthetic_drive.h"
#include "drawing/drawing_io.h"
#include "gpu_context.h"
#include "image/image_io.h"
#include "snap/edge_image.h"
#include "snap/snap_job.h"
#include "track/tracker.h"

using namespace rw;

namespace {

constexpr int kFrames = 30;  // one period of the motion

// Per frame 1..frames, the distance of every tracked point from its truth.
std::vector<std::vector<double>> track_errors(const TrackOptions& base, int frames, const SyntheticDrive& drive = {}) {
  const Image first = load_image(ROTOWARP_ASSETS "/astronaut.png");
  const SnapOptions snap;
  const double sigma = snap_sigma(first, snap);
  const Drawing frame0 = snap_drawing(edge_image(first, sigma), read_drawing(ROTOWARP_ASSETS "/astronaut.drawing.json"), snap);
  TrackOptions opt = base;
  opt.sigma = sigma;
  const std::unique_ptr<CurveTracker> tracker = make_tracker(frame0, first, opt);
  std::mt19937 rng(21);
  std::vector<std::vector<double>> errors(size_t(frames) + 1);
  for (int k = 1; k <= frames; ++k) {
    const TrackedFrame& f = tracker->step(drive.frame(first, k, rng));
    for (size_t c = 0; c < f.curves.size(); ++c) {
      REQUIRE(f.curves[c].points.size() == frame0.curves[c].points.size());
      for (size_t i = 0; i < f.curves[c].points.size(); ++i)
        errors[size_t(k)].push_back(glm::length(f.curves[c].points[i] - drive.forward(k, frame0.curves[c].points[i])));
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
TEST_CASE("tracker: the thesis' scheme follows a known deformation over 30 frames without drift", "[cpu][track][slow]") {
  TrackOptions thesis;
  thesis.method = TrackMethod::Thesis;
  const auto errors = track_errors(thesis, 2 * kFrames);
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

// On a device the tracker matches blocks there (and with flow_on_device computes the flow there
// too): the kernels are held to the CPU's results, so the curves are the CPU tracker's within
// the block-match kernel's 1e-3 px (the flow is the CPU's bit for bit on lavapipe).
TEST_CASE("tracker: on the device, the CPU's curves", "[gpu][track]") {
  const Image first = load_image(ROTOWARP_ASSETS "/astronaut.png");
  const Drawing frame0 = read_drawing(ROTOWARP_ASSETS "/astronaut.drawing.json");
  TrackOptions on_device;
  on_device.flow_on_device = true;
  TrackOptions on_cpu;
  on_cpu.method = on_device.method = TrackMethod::Thesis;
  Tracker cpu(frame0, first, on_cpu), gpu(frame0, first, on_device, &test::gpu_context());
  const SyntheticDrive drive;
  std::mt19937 rng(5);
  double worst = 0;
  for (int k = 1; k <= 4; ++k) {
    const Image frame = drive.frame(first, k, rng);
    const TrackedFrame& a = cpu.step(frame);
    const TrackedFrame& b = gpu.step(frame);
    for (size_t c = 0; c < a.curves.size(); ++c)
      for (size_t i = 0; i < a.curves[c].points.size(); ++i) {
        worst = std::max(worst, glm::length(a.curves[c].points[i] - b.curves[c].points[i]));
        CHECK(a.source[c][i] == b.source[c][i]);
      }
  }
  INFO("largest difference " << worst << " px");
  CHECK(worst <= 1e-3);
}

// The region tracker (track/region_tracker.h, the default) on the same sequence: issue 16 asks
// that it keep the thesis scheme's figures (mean ≤ 0.25 px).
TEST_CASE("tracker: the region tracker follows the known deformation", "[cpu][track][slow]") {
  const auto errors = track_errors(TrackOptions{}, 2 * kFrames);
  const ErrorStats one = stats(errors, 1, kFrames), two = stats(errors, kFrames + 1, 2 * kFrames);
  WARN("known deformation, frames 1–30: mean " << one.mean << " px, 95th percentile " << one.p95 << " px, max "
                                               << one.max << "; frames 31–60: mean " << two.mean << ", 95th percentile "
                                               << two.p95);
  CHECK(one.mean <= 0.25);
  CHECK(two.mean <= 0.25);
  CHECK(two.mean <= one.mean * 1.1);
}

// Large head motion on top of the expression: the head turns ±15°, scales ±15 % and moves
// ±40 px (issue 16: mean ≤ 0.5 px, 95th percentile ≤ 1.5 px from the truth).
TEST_CASE("tracker: the region tracker follows a large head motion", "[cpu][track][slow]") {
  SyntheticDrive drive;
  drive.turn_degrees = 15;
  drive.scale = 0.15;
  drive.shift_x = 40;
  drive.shift_y = 20;  // (1 − cos): 0 to 40 px
  const auto errors = track_errors(TrackOptions{}, kFrames, drive);
  const ErrorStats s = stats(errors, 1, kFrames);
  WARN("large head motion: mean " << s.mean << " px, 95th percentile " << s.p95 << " px, max " << s.max);
  CHECK(s.mean <= 0.5);
  CHECK(s.p95 <= 1.5);
}

// With align_on_device the region tracker's keyframe alignments run on the device
// (gpu/kernels/patch_align.h, align_patch within 5e-5 px): every point is measured the same way
// (the same sources) and the curves are the CPU's within what that rounding moves them, over a
// large head motion whose windows all turn and scale.
TEST_CASE("tracker: the region tracker with its alignments on the device, the CPU's curves", "[gpu][track]") {
  const Image first = load_image(ROTOWARP_ASSETS "/astronaut.png");
  const Drawing frame0 = read_drawing(ROTOWARP_ASSETS "/astronaut.drawing.json");
  RegionTrackOptions on_cpu, on_device;
  on_device.align_on_device = true;
  RegionTracker cpu(frame0, first, on_cpu), gpu(frame0, first, on_device, &test::gpu_context());
  SyntheticDrive drive;
  drive.turn_degrees = 15;
  drive.scale = 0.15;
  drive.shift_x = 40;
  std::mt19937 rng(5);
  double worst = 0;
  int sources_differ = 0, points = 0;
  for (int k = 1; k <= 8; ++k) {
    const Image frame = drive.frame(first, k, rng);
    const TrackedFrame& a = cpu.step(frame);
    const TrackedFrame& b = gpu.step(frame);
    for (size_t c = 0; c < a.curves.size(); ++c)
      for (size_t i = 0; i < a.curves[c].points.size(); ++i, ++points) {
        worst = std::max(worst, glm::length(a.curves[c].points[i] - b.curves[c].points[i]));
        sources_differ += a.source[c][i] != b.source[c][i];
      }
  }
  // Measured: 8.3e-6 px at most.
  INFO("largest difference " << worst << " px; sources differ at " << sources_differ << " of " << points);
  CHECK(gpu.device_windows() > 0);
  CHECK(cpu.device_windows() == 0);
  CHECK(sources_differ == 0);
  CHECK(worst <= 1e-4);
}

// The region tracker's windows shared among threads: the same motion to the bit on one thread
// and on four (whatever the machine has), every point's measurement its own.
TEST_CASE("tracker: the region tracker gives the same bits on one thread and on four", "[cpu][track]") {
  const Image first = load_image(ROTOWARP_ASSETS "/astronaut.png");
  const Drawing frame0 = read_drawing(ROTOWARP_ASSETS "/astronaut.drawing.json");
  RegionTrackOptions one, four;
  one.threads = 1;
  four.threads = 4;
  RegionTracker a(frame0, first, one), b(frame0, first, four);
  SyntheticDrive drive;
  drive.turn_degrees = 15;
  drive.scale = 0.15;
  drive.shift_x = 40;
  std::mt19937 rng(9);
  for (int k = 1; k <= 6; ++k) {
    const Image frame = drive.frame(first, k, rng);
    const TrackedFrame &fa = a.step(frame), &fb = b.step(frame);
    INFO("frame " << k);
    for (size_t c = 0; c < fa.curves.size(); ++c) {
      CHECK(fa.curves[c].points == fb.curves[c].points);
      CHECK(fa.confidence[c] == fb.confidence[c]);
    }
  }
}
