// The `rotowarp track` command as a user meets it: a folder of frames and a drawing of the
// first in, a motion out; bad input refused with one line and no motion file.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "cli_sandbox.h"
#include "shifted_frames.h"
#include "drawing/drawing_io.h"
#include "image/image_io.h"
#include "video/frame_source.h"

using namespace rw;
using test::Run;
using test::Sandbox;
using test::run_rotowarp;

namespace {

std::string track_args(const Sandbox& box, const std::string& video, const std::string& drawing,
                       const std::string& out = "out.motion.json") {
  return "track --video " + box.path(video) + " --drawing " + drawing + " -o " + box.path(out);
}

}  // namespace

TEST_CASE("track command: a folder of frames becomes a motion that follows them", "[cpu][cli][track]") {
  Sandbox box;
  test::write_shifted_frames(box, 5, 1);
  const Run r = run_rotowarp(box, track_args(box, "frames", ROTOWARP_ASSETS "/astronaut.drawing.json") + " --overlay " +
                                      box.path("overlay"));
  INFO(r.err);
  REQUIRE(r.status == 0);
  for (int k = 0; k < 5; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "overlay/%06d.png", k);
    const Image o = load_image(box.path(name));
    CHECK(o.width == 512);
  }
  const Motion m = read_motion(box.path("out.motion.json"));
  const Drawing d = read_drawing(ROTOWARP_ASSETS "/astronaut.drawing.json");
  REQUIRE(m.frames.size() == 5);
  CHECK(m.fps == 25.0);
  for (const MotionFrame& f : m.frames) {
    REQUIRE(f.curves.size() == d.curves.size());
    for (size_t c = 0; c < d.curves.size(); ++c) {
      CHECK(f.curves[c].name == d.curves[c].name);
      CHECK(f.curves[c].points.size() == m.frames[0].curves[c].points.size());
    }
  }
  // The nose (snapped, 6 points) moves about 1 px right per frame.
  double moved = 0;
  const Curve& nose0 = m.frames[0].curves[4], &nose4 = m.frames[4].curves[4];
  for (size_t i = 0; i < nose0.points.size(); ++i) moved += (nose4.points[i].x - nose0.points[i].x) / nose0.points.size();
  CHECK(moved == Approx(4.0).margin(1.0));
  // The head's pose goes with every frame: the frames shift by 1 px a frame, and nothing turns.
  for (int k = 0; k < 5; ++k) {
    const auto& pose = m.frames[size_t(k)].pose;
    REQUIRE(pose);
    CHECK(pose->translation.x == Approx(k).margin(1.0));
    CHECK(std::abs(pose->rotation) < 1.0);
    CHECK(pose->scale == Approx(1.0).margin(0.02));
  }
}

// The default matches on the Vulkan device, and with --refine computes the snake's edge image
// there; --cpu does both on the host. The kernels are held to the CPU's (test_block_match_gpu.cpp,
// test_edge_gpu.cpp): the same whole-pixel peaks, sub-pixel offsets within 1e-3 px, edges within
// one gray level.
TEST_CASE("track command: the device's motion is the CPU's", "[gpu][cli][track]") {
  Sandbox box;
  test::write_shifted_frames(box, 5, 2);
  // The thesis' scheme: the region tracker (the default) runs on the CPU alone.
  for (const std::string extra : {" --method thesis", " --method thesis --refine"}) {
    INFO("track" << extra);
    const Run device = run_rotowarp(box, track_args(box, "frames", ROTOWARP_ASSETS "/astronaut.drawing.json") + extra);
    INFO(device.err);
    REQUIRE(device.status == 0);
    const Motion a = read_motion(box.path("out.motion.json"));
    const Run cpu = run_rotowarp(
        box, track_args(box, "frames", ROTOWARP_ASSETS "/astronaut.drawing.json", "cpu.motion.json") + extra + " --cpu");
    INFO(cpu.err);
    REQUIRE(cpu.status == 0);
    const Motion b = read_motion(box.path("cpu.motion.json"));
    REQUIRE(a.frames.size() == b.frames.size());
    double worst = 0;
    size_t points = 0;
    for (size_t k = 0; k < a.frames.size(); ++k)
      for (size_t c = 0; c < a.frames[k].curves.size(); ++c)
        for (size_t i = 0; i < a.frames[k].curves[c].points.size(); ++i) {
          worst = std::max(worst, glm::length(a.frames[k].curves[c].points[i] - b.frames[k].curves[c].points[i]));
          ++points;
        }
    INFO("largest difference " << worst << " px over " << points << " points");
    CHECK(points > 500);
    CHECK(worst <= 1.5e-3);
  }
}

// The region tracker's alignments on the device (--align-on-device) against the CPU's (the
// default): align_patch within 5e-5 px (test_patch_align_gpu.cpp), so the same motion within
// rounding; and the flag refused with --cpu or the thesis' scheme, in one line.
TEST_CASE("track command: --align-on-device gives the CPU's motion", "[gpu][cli][track]") {
  Sandbox box;
  test::write_shifted_frames(box, 5, 2);
  const std::string args = track_args(box, "frames", ROTOWARP_ASSETS "/astronaut.drawing.json");
  const Run device = run_rotowarp(box, args + " --align-on-device");
  INFO(device.err);
  REQUIRE(device.status == 0);
  const Motion a = read_motion(box.path("out.motion.json"));
  const Run cpu = run_rotowarp(box, track_args(box, "frames", ROTOWARP_ASSETS "/astronaut.drawing.json", "cpu.motion.json"));
  INFO(cpu.err);
  REQUIRE(cpu.status == 0);
  const Motion b = read_motion(box.path("cpu.motion.json"));
  REQUIRE(a.frames.size() == b.frames.size());
  double worst = 0;
  for (size_t k = 0; k < a.frames.size(); ++k)
    for (size_t c = 0; c < a.frames[k].curves.size(); ++c)
      for (size_t i = 0; i < a.frames[k].curves[c].points.size(); ++i)
        worst = std::max(worst, glm::length(a.frames[k].curves[c].points[i] - b.frames[k].curves[c].points[i]));
  // Not 0 either: the device's float sums differ from the CPU's doubles (1.6e-5 px measured),
  // which says the device did align them.
  INFO("largest difference " << worst << " px");
  CHECK(worst > 0);
  CHECK(worst <= 1e-3);
  for (const std::string bad : {" --align-on-device --cpu", " --align-on-device --method thesis"}) {
    const Run r = run_rotowarp(box, args + bad);
    INFO(bad << ": " << r.err);
    CHECK(r.status == 2);
    CHECK(r.err.find("--align-on-device") != std::string::npos);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  }
}

TEST_CASE("track command: the overlay can be a video", "[cpu][cli][track][video]") {
  Sandbox box;
  test::write_shifted_frames(box, 4, 1);
  const Run r = run_rotowarp(box, track_args(box, "frames", ROTOWARP_ASSETS "/astronaut.drawing.json") + " --overlay " +
                                      box.path("overlay.mp4"));
  INFO(r.err);
  REQUIRE(r.status == 0);
  FrameSource video = FrameSource::open(box.path("overlay.mp4"));
  Frame f;
  int n = 0;
  while (video.next(f)) ++n;
  CHECK(n == 4);
  CHECK(video.width() == 512);
  CHECK(video.fps() == Approx(25.0));
}

TEST_CASE("track command: bad input is refused with one line and no motion", "[cpu][cli][track]") {
  Sandbox box;
  test::write_shifted_frames(box, 3, 1);
  const auto refused = [&](const Run& r, const std::string& file, const std::string& what) {
    test::check_refused(box, r, file, what, {"out.motion.json"});
  };
  refused(run_rotowarp(box, track_args(box, "missing.mp4", ROTOWARP_ASSETS "/astronaut.drawing.json")), "missing.mp4", "");
  Drawing small;
  small.width = 64;
  small.height = 48;
  small.curves.push_back({"line", false, false, {{10, 10}, {20, 10}}, {}});
  write_drawing(box.path("small.drawing.json"), small);
  refused(run_rotowarp(box, track_args(box, "frames", box.path("small.drawing.json"))), "small.drawing.json", "64x48");
  refused(run_rotowarp(box, track_args(box, "frames", ROTOWARP_ASSETS "/astronaut.drawing.json", "out.txt")), "out.txt",
          ".json");
  save_png(box.path("frames/0003.png"), Image::blank(100, 80));
  refused(run_rotowarp(box, track_args(box, "frames", ROTOWARP_ASSETS "/astronaut.drawing.json")), "0003.png", "100x80");
}

// Keyframes: the motion passes through each exactly; a bad one is refused before anything is
// tracked, with one line naming it.
TEST_CASE("track command: --keyframe is met exactly, and a bad one is refused", "[cpu][cli][track]") {
  Sandbox box;
  test::write_shifted_frames(box, 6, 2);
  Drawing key = read_drawing(ROTOWARP_ASSETS "/astronaut.drawing.json");
  for (Curve& c : key.curves)
    for (glm::dvec2& p : c.points) p += glm::dvec2(8.5, 0.25);  // frame 4: moved 8 px, and a little more
  write_drawing(box.path("key.drawing.json"), key);
  const std::string args = track_args(box, "frames", ROTOWARP_ASSETS "/astronaut.drawing.json") + " --no-snap";
  const Run r = run_rotowarp(box, args + " --keyframe 4=" + box.path("key.drawing.json"));
  INFO(r.err);
  REQUIRE(r.status == 0);
  const Motion m = read_motion(box.path("out.motion.json"));
  REQUIRE(m.frames.size() == 6);
  for (size_t c = 0; c < key.curves.size(); ++c) CHECK(m.frames[4].curves[c].points == key.curves[c].points);
  REQUIRE(!m.frames[2].confidence.empty());
  const auto refused = [&](const std::string& extra, const std::string& file, const std::string& what) {
    test::check_refused(box, run_rotowarp(box, args + extra), file, what, {"out.motion.json"});
  };
  test::fs::remove(box.path("out.motion.json"));
  refused(" --keyframe four=" + box.path("key.drawing.json"), "", "expected N=FILE.drawing.json");
  refused(" --keyframe 0=" + box.path("key.drawing.json"), "", "after the first frame");
  refused(" --keyframe 9=" + box.path("key.drawing.json"), "", "no such frame");
  Drawing fewer = key;
  fewer.curves.pop_back();
  write_drawing(box.path("fewer.drawing.json"), fewer);
  refused(" --keyframe 4=" + box.path("fewer.drawing.json"), "fewer.drawing.json", "curves, but");
  const Run bad = run_rotowarp(box, args + " --method snake");
  CHECK(bad.status == 2);
  CHECK(bad.err.find("--method: snake not in {region,thesis}") != std::string::npos);
}

// A clip of two shots: the loss is said in one line at the cut; --stop-at-loss ends the motion
// there.
TEST_CASE("track command: the loss at a shot cut is said, --stop-at-loss ends there", "[cpu][cli][track][real]") {
  Sandbox box;
  const std::string args = "track --video " ROTOWARP_OPENCV_DATA "/Megamind.avi --drawing " ROTOWARP_TEST_DATA
                           "/megamind_shot2.drawing.json --no-snap --first 148 --last 160 -o " +
                           box.path("out.motion.json");
  const Run r = run_rotowarp(box, args + " -q");
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(r.err.find("lost at frame 154") != std::string::npos);
  CHECK(read_motion(box.path("out.motion.json")).frames.size() == 13);
  const Run stop = run_rotowarp(box, args + " -q --stop-at-loss");
  REQUIRE(stop.status == 0);
  CHECK(stop.err.find("lost at frame 154; the motion ends at frame 153") != std::string::npos);
  CHECK(read_motion(box.path("out.motion.json")).frames.back().index == 153);
}
