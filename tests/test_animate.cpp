// `rotowarp animate` end to end (animate/animate_job.h): each frame is the single-frame warp of
// the target with that frame's retargeted drawing; a render killed and resumed is the bytes of
// an uninterrupted one; gains and locks do what they say; bad input renders nothing.
#include <catch2/catch.hpp>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <random>
#include <thread>

#include <glm/geometric.hpp>

#include "animate/curve_controls.h"
#include "animate/frame_record.h"
#include "animate/synthetic_drive.h"
#include "animate_fixtures.h"
#include "cli_sandbox.h"
#include "shifted_frames.h"
#include "similarity_fixture.h"
#include "drawing/drawing_io.h"
#include "image/flo.h"
#include "image/image_io.h"
#include "video/frame_source.h"
#include "io/user_error.h"
#include "retarget/head_follow.h"
#include "warp/warp_ref.h"

using namespace rw;
using test::Run;
using test::Sandbox;
using test::run_rotowarp;
using test::animate_args;
using test::frame_name;
using test::kFace;
using test::kFaceDrawing;
using test::write_test_motion;

namespace {

int max_difference(const Image& a, const Image& b) {
  REQUIRE(a.width == b.width);
  REQUIRE(a.height == b.height);
  int worst = 0;
  for (size_t i = 0; i < a.rgba.size(); ++i) worst = std::max(worst, std::abs(int(a.rgba[i]) - int(b.rgba[i])));
  return worst;
}

// m.motion.json retargeted onto the astronaut by hand (t.motion.json), as animate carries it: the
// motion's frame 0, with the target's flags, is the source drawing animate fits the map on.
Motion retargeted_by_hand(const Sandbox& box) {
  const Motion m = read_motion(box.path("m.motion.json"));
  const Drawing target = read_drawing(kFaceDrawing);
  Drawing source{m.width, m.height, m.frames[0].curves};
  for (Curve& c : source.curves) c.closed = target.find(c.name)->closed;
  write_drawing(box.path("source.drawing.json"), source);
  const Run rt = run_rotowarp(box, "retarget --motion " + box.path("m.motion.json") + " --source " +
                                       box.path("source.drawing.json") + " --target " + kFaceDrawing + " -o " +
                                       box.path("t.motion.json"));
  INFO(rt.err);
  REQUIRE(rt.status == 0);
  return read_motion(box.path("t.motion.json"));
}

// Frame k of a motion on the astronaut as a drawing, with her drawing's flags.
Drawing target_frame(const Motion& t, size_t k) {
  const Drawing target = read_drawing(kFaceDrawing);
  Drawing d{t.width, t.height, t.frames[k].curves};
  for (Curve& c : d.curves) {
    c.closed = target.find(c.name)->closed;
    c.tear = target.find(c.name)->tear;
  }
  return d;
}

}  // namespace

TEST_CASE("animate: every frame is the single-frame warp of its retargeted drawing", "[gpu][cli][animate][slow]") {
  Sandbox box;
  write_test_motion(box, 4);
  const Run r = run_rotowarp(box, animate_args(box, "frames"));
  INFO(r.err);
  REQUIRE(r.status == 0);
  // The same frames by hand: the motion retargeted onto the target, then `rotowarp warp` of the
  // target from its frame 0 to frame k.
  const Motion t = retargeted_by_hand(box);
  const auto drawing_of = [&](int k) { return target_frame(t, size_t(k)); };
  write_drawing(box.path("a0.drawing.json"), drawing_of(0));
  int moved = 0;
  for (int k = 0; k < 4; ++k) {
    INFO("frame " << k);
    write_drawing(box.path("ak.drawing.json"), drawing_of(k));
    const Run w = run_rotowarp(box, "warp --pin-border --image " + kFace + " --from " + box.path("a0.drawing.json") +
                                        " --to " + box.path("ak.drawing.json") + " -o " + box.path("warp.png"));
    INFO(w.err);
    REQUIRE(w.status == 0);
    const Image animated = load_image(box.path("frames/" + frame_name(k)));
    CHECK(max_difference(animated, load_image(box.path("warp.png"))) <= 1);
    moved += max_difference(animated, load_image(kFace)) > 40;
  }
  CHECK(moved >= 2);  // the motion is there to see: frames 1–3 part from the target
}

// --sheet-frames naming a frame the render does not reach is refused before anything is
// rendered (it used to write no sheet and still print its path).
TEST_CASE("animate: --sheet-frames outside the frames rendered is refused", "[gpu][cli][animate]") {
  Sandbox box;
  write_test_motion(box, 4);
  const Run r = run_rotowarp(box, animate_args(box, "frames", " --contact-sheet " + box.path("sheet.png") +
                                                                 " --sheet-frames 0,20"));
  test::check_refused(box, r, "", "--sheet-frames: frame 20 is not among the frames rendered (0-3)", {"sheet.png"});
  CHECK_FALSE(std::filesystem::exists(box.path("frames/" + frame_name(0))));
}

// `--composite`: animate solves each frame on the composite grid as `warp --composite` solves
// the same drawings, and its summary says so.
TEST_CASE("animate: --composite renders each frame as warp --composite does", "[gpu][cli][animate][slow]") {
  Sandbox box;
  write_test_motion(box, 2);
  const Run r = run_rotowarp(box, animate_args(box, "frames", " --composite 1"));
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(r.err.find("2 solves on the composite grid to 1.00 px a node") != std::string::npos);
  const Motion t = retargeted_by_hand(box);
  write_drawing(box.path("a0.drawing.json"), target_frame(t, 0));
  write_drawing(box.path("a1.drawing.json"), target_frame(t, 1));
  const Run w = run_rotowarp(box, "warp --pin-border --composite 1 --image " + kFace + " --from " +
                                      box.path("a0.drawing.json") + " --to " + box.path("a1.drawing.json") + " -o " +
                                      box.path("warp.png"));
  INFO(w.err);
  REQUIRE(w.status == 0);
  const Image animated = load_image(box.path("frames/" + frame_name(1)));
  CHECK(max_difference(animated, load_image(box.path("warp.png"))) <= 1);
  CHECK(max_difference(animated, load_image(kFace)) > 10);
}

// `animate --video --keyframe`: the driver's motion is the one `track --keyframe` makes of the
// same video, drawings and keyframe, so that its frames are those of `animate --motion` of it.
TEST_CASE("animate: --keyframe renders the motion track --keyframe makes", "[gpu][cli][animate][track][slow]") {
  Sandbox box;
  test::write_shifted_frames(box, 6, 2);
  Drawing key = read_drawing(kFaceDrawing);
  for (Curve& c : key.curves)
    for (glm::dvec2& p : c.points) p += glm::dvec2(8.5, c.name == "jaw" ? 6.0 : 0.25);  // frame 4, the jaw dropped
  write_drawing(box.path("key.drawing.json"), key);
  const std::string keyframe = " --keyframe 4=" + box.path("key.drawing.json") + " --no-snap";
  const Run t = run_rotowarp(box, "track --video " + box.path("frames") + " --drawing " + kFaceDrawing + " -o " +
                                      box.path("m.motion.json") + keyframe);
  INFO(t.err);
  REQUIRE(t.status == 0);
  const Motion m = read_motion(box.path("m.motion.json"));
  REQUIRE(m.frames.size() == 6);
  for (size_t c = 0; c < key.curves.size(); ++c) REQUIRE(m.frames[4].curves[c].points == key.curves[c].points);
  const Run by_motion = run_rotowarp(box, animate_args(box, "by_motion"));
  INFO(by_motion.err);
  REQUIRE(by_motion.status == 0);
  const std::string video_args = "animate --video " + box.path("frames") + " --source-drawing " + kFaceDrawing +
                                 " --target " + kFace + " --target-drawing " + kFaceDrawing + " -o ";
  const Run by_video = run_rotowarp(box, video_args + box.path("by_video") + keyframe);
  INFO(by_video.err);
  REQUIRE(by_video.status == 0);
  const Run plain = run_rotowarp(box, video_args + box.path("plain") + " --no-snap");
  REQUIRE(plain.status == 0);
  for (int k = 0; k < 6; ++k) {
    INFO("frame " << k);
    const Image a = load_image(box.path("by_video/" + frame_name(k)));
    CHECK(max_difference(a, load_image(box.path("by_motion/" + frame_name(k)))) == 0);
    // Without the keyframe the jaw does not drop at frame 4: the keyframe is what moved it.
    if (k == 4) CHECK(max_difference(a, load_image(box.path("plain/" + frame_name(k)))) > 40);
  }
  test::check_refused(box, run_rotowarp(box, animate_args(box, "refused", keyframe)), "--keyframe", "--motion",
                      {"refused"});
}

TEST_CASE("animate: a render killed and resumed is the bytes of an uninterrupted one", "[gpu][cli][animate][slow]") {
  Sandbox box;
  constexpr int frames = 8;
  write_test_motion(box, frames);
  const std::string extra = " --scale 0.5 -q";
  const Run whole = run_rotowarp(box, animate_args(box, "whole", extra));
  INFO(whole.err);
  REQUIRE(whole.status == 0);

  // Killed (SIGKILL, no chance to tidy up) once a random number of frames is on disk.
  std::mt19937 rng(uint32_t(std::random_device{}()));
  const int kill_after = std::uniform_int_distribution<int>(1, frames - 2)(rng);
  INFO("killed after " << kill_after << " frames");
  test::fs::create_directories(box.path("cut"));
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    const std::string args = animate_args(box, "cut", extra);
    execl("/bin/sh", "sh", "-c", (std::string("exec ") + ROTOWARP_BINARY + " " + args + " 2>/dev/null").c_str(), nullptr);
    _exit(127);
  }
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!test::fs::exists(box.path("cut/" + frame_name(kill_after - 1))) && std::chrono::steady_clock::now() < give_up)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  // Nothing under a final name is partial: every frame there is a whole PNG.
  for (int k = 0; k < frames; ++k)
    if (test::fs::exists(box.path("cut/" + frame_name(k)))) CHECK_NOTHROW(load_image(box.path("cut/" + frame_name(k))));

  const Run resumed = run_rotowarp(box, animate_args(box, "cut", " --scale 0.5 --resume"));
  INFO(resumed.err);
  REQUIRE(resumed.status == 0);
  CHECK(resumed.err.find("already done") != std::string::npos);
  for (int k = 0; k < frames; ++k) {
    INFO("frame " << k);
    CHECK(box.bytes("cut/" + frame_name(k)) == box.bytes("whole/" + frame_name(k)));
  }
  // Resumed again, everything is done; a changed setting renders everything again.
  const Run again = run_rotowarp(box, animate_args(box, "cut", " --scale 0.5 --resume"));
  CHECK(again.err.find("(0 rendered, 8 already done)") != std::string::npos);
  const Run changed = run_rotowarp(box, animate_args(box, "cut", " --scale 0.5 --resume --beta 20"));
  CHECK(changed.err.find("(8 rendered, 0 already done)") != std::string::npos);
}

TEST_CASE("animate: shards render the frames of one render, and encode makes them one video", "[gpu][cli][animate][slow]") {
  Sandbox box;
  write_test_motion(box, 6);
  const std::string half = " --scale 0.5 -q";
  REQUIRE(run_rotowarp(box, animate_args(box, "whole", half)).status == 0);
  // Two processes at once into one folder, as GNU parallel or a Slurm array would run them.
  const std::string shard = std::string(ROTOWARP_BINARY) + " " + animate_args(box, "shards", half);
  const std::string both = "(" + shard + " --frames 0:2 & " + shard + " --frames 3:5 & wait) 2> " + box.path("err.txt");
  REQUIRE(std::system(both.c_str()) == 0);
  for (int k = 0; k < 6; ++k) CHECK(box.bytes("shards/" + frame_name(k)) == box.bytes("whole/" + frame_name(k)));
  const Run e = run_rotowarp(box, "encode --frames " + box.path("shards") + " -o " + box.path("all.mp4") + " --fps 24");
  INFO(e.err);
  REQUIRE(e.status == 0);
  FrameSource video = FrameSource::open(box.path("all.mp4"));
  Frame f;
  int n = 0;
  while (video.next(f)) ++n;
  CHECK(n == 6);
  CHECK(video.fps() == Approx(24));
  test::fs::remove(box.path("shards/" + frame_name(3)));
  test::check_refused(box, run_rotowarp(box, "encode --frames " + box.path("shards") + " -o " + box.path("gap.mp4")),
                      "shards", "frame 3 is missing", {"gap.mp4"});
}

TEST_CASE("animate: a gain of 0 on every curve, or a lock on every curve, gives the target", "[gpu][cli][animate]") {
  Sandbox box;
  write_test_motion(box, 3);
  const Drawing d = read_drawing(kFaceDrawing);
  std::string gains, locks;
  for (const Curve& c : d.curves) {
    gains += " --gain " + c.name + "=0";
    locks += " --lock " + c.name;
  }
  // At half size, so that the target is what the render resized, as frame 0 shows it (its curves
  // are the map's image of the motion's frame 0, which the warp leaves where it is).
  const std::string half = " --scale 0.5 -q";
  REQUIRE(run_rotowarp(box, animate_args(box, "plain", half)).status == 0);
  const Image target = load_image(box.path("plain/" + frame_name(0)));
  CHECK(max_difference(load_image(box.path("plain/" + frame_name(2))), target) > 40);
  for (const std::string& extra : {gains, locks}) {
    const Run r = run_rotowarp(box, animate_args(box, "held", extra + half));
    INFO(r.err);
    REQUIRE(r.status == 0);
    for (int k = 0; k < 3; ++k) CHECK(max_difference(load_image(box.path("held/" + frame_name(k))), target) == 0);
  }
  // At full size, the target image itself, byte for byte.
  const Run full = run_rotowarp(box, animate_args(box, "full", gains + " --frames 2 -q"));
  INFO(full.err);
  REQUIRE(full.status == 0);
  CHECK(load_image(box.path("full/" + frame_name(2))).rgba == load_image(kFace).rgba);
  // A gain on one curve changes the frames; 1 is no gain at all.
  REQUIRE(run_rotowarp(box, animate_args(box, "one", " --gain mouth_lower=2" + half)).status == 0);
  REQUIRE(run_rotowarp(box, animate_args(box, "ones", " --gain jaw=1 --gain nose=1" + half)).status == 0);
  CHECK(max_difference(load_image(box.path("one/" + frame_name(2))), load_image(box.path("plain/" + frame_name(2)))) > 10);
  CHECK(box.bytes("ones/" + frame_name(2)) == box.bytes("plain/" + frame_name(2)));
}

// --motion-out holds the drawing each frame's solve was given, and --flow-out its field: the same
// as `retarget` of the motion and `warp --flow-out` of those drawings.
TEST_CASE("animate: --motion-out and --flow-out are the frames' drawings and fields", "[gpu][cli][animate]") {
  Sandbox box;
  write_test_motion(box, 3);
  const Run r = run_rotowarp(box, animate_args(box, "frames", " --motion-out " + box.path("out.motion.json") +
                                                        " --flow-out " + box.path("flow") + " -q"));
  INFO(r.err);
  REQUIRE(r.status == 0);
  const Drawing target = read_drawing(kFaceDrawing);
  const Motion t = retargeted_by_hand(box), out = read_motion(box.path("out.motion.json"));
  REQUIRE(out.frames.size() == 3);
  CHECK(out.width == target.width);
  for (size_t k = 0; k < 3; ++k)
    for (size_t c = 0; c < t.frames[k].curves.size(); ++c)
      for (size_t i = 0; i < t.frames[k].curves[c].points.size(); ++i)
        CHECK(glm::distance(out.frames[k].curves[c].points[i], t.frames[k].curves[c].points[i]) < 1e-9);
  // Frame 2's field, by warp from frame 0's drawing to frame 2's.
  auto drawing_of = [&](size_t k) { return target_frame(out, k); };
  write_drawing(box.path("a0.drawing.json"), drawing_of(0));
  write_drawing(box.path("a2.drawing.json"), drawing_of(2));
  const Run w = run_rotowarp(box, "warp --pin-border --image " + kFace + " --from " + box.path("a0.drawing.json") + " --to " +
                                      box.path("a2.drawing.json") + " -o " + box.path("w.png") + " --flow-out " +
                                      box.path("w.flo") + " -q");
  REQUIRE(w.status == 0);
  int w1 = 0, h1 = 0, w2 = 0, h2 = 0;
  const std::vector<float> a = read_flo(box.path("flow/" + std::string("000002.flo")), w1, h1);
  const std::vector<float> b = read_flo(box.path("w.flo"), w2, h2);
  CHECK(w1 == 512);
  CHECK(h1 == 512);
  REQUIRE(a.size() == b.size());
  float worst = 0, largest = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    worst = std::max(worst, std::abs(a[i] - b[i]));
    largest = std::max(largest, std::abs(a[i]));
  }
  CHECK(worst < 1e-3f);
  CHECK(largest > 1.0f);  // the field moves something
}

// --smooth runs the driver's curves through the One-Euro filter (tests/test_one_euro.cpp): the
// first frame is the driver's own, the later ones lag behind it.
TEST_CASE("animate: --smooth keeps the first frame and smooths the later ones", "[gpu][cli][animate][smooth]") {
  Sandbox box;
  write_test_motion(box, 3);
  REQUIRE(run_rotowarp(box, animate_args(box, "plain", " --scale 0.5 -q")).status == 0);
  const Run r = run_rotowarp(box, animate_args(box, "smooth", " --scale 0.5 --smooth -q"));
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(box.bytes("smooth/" + frame_name(0)) == box.bytes("plain/" + frame_name(0)));
  CHECK(max_difference(load_image(box.path("smooth/" + frame_name(2))), load_image(box.path("plain/" + frame_name(2)))) > 10);
  CHECK(run_rotowarp(box, animate_args(box, "bad", " --smooth --smooth-cutoff 0 -q")).status != 0);
}

// A driver who only moves her head (up to 15°, ±15 %, ±40 px): under --pose still, the default,
// every frame is the target; under --pose absolute the head's motion melts the face.
TEST_CASE("animate: a head that only turns, scales and moves leaves the target as it is", "[gpu][cli][animate][pose]") {
  Sandbox box;
  const Drawing d = read_drawing(kFaceDrawing);
  const glm::dvec2 centre(225, 120);
  const double turns[] = {0, 15, -15}, scales[] = {1, 1.15, 0.85};
  const glm::dvec2 shifts[] = {{0, 0}, {40, -40}, {-40, 40}};
  Motion m{d.width, d.height, 24, {}};
  for (int k = 0; k < 3; ++k) {
    MotionFrame f{k, d.curves};
    const double a = turns[k] * 3.14159265358979 / 180;
    for (Curve& c : f.curves)
      for (glm::dvec2& p : c.points) {
        const glm::dvec2 q = p - centre;
        p = centre + shifts[k] + scales[k] * glm::dvec2(std::cos(a) * q.x - std::sin(a) * q.y, std::sin(a) * q.x + std::cos(a) * q.y);
      }
    m.frames.push_back(f);
  }
  write_motion(box.path("m.motion.json"), m);
  const Run still = run_rotowarp(box, animate_args(box, "still", " -q"));
  INFO(still.err);
  REQUIRE(still.status == 0);
  const Image target = load_image(kFace);
  for (int k = 0; k < 3; ++k) {
    INFO("frame " << k);
    CHECK(max_difference(load_image(box.path("still/" + frame_name(k))), target) <= 1);
  }
  const Run absolute = run_rotowarp(box, animate_args(box, "absolute", " --pose absolute -q"));
  INFO(absolute.err);
  REQUIRE(absolute.status == 0);
  CHECK(max_difference(load_image(box.path("absolute/" + frame_name(1))), target) > 100);
}

// The same head's motion under --pose follow, onto the astronaut herself (the map the identity,
// so the carried pose is the driver's own, S): inside the head region each frame is the target
// moved by S (its pixels the target's at S⁻¹(q), bilinear, within 2 LSB, away from the band by
// more than the solve grid's step of 4 px, where the field is bilinear between nodes that move
// by S and nodes that fade), and the curves it is solved towards are S of the rest.
TEST_CASE("animate: --pose follow moves the head region by the driver's pose", "[gpu][cli][animate][pose]") {
  Sandbox box;
  const Drawing d = read_drawing(kFaceDrawing);
  const glm::dvec2 centre(225, 120);
  const double turns[] = {0, 6, -6}, scales[] = {1, 1.05, 0.95};
  const glm::dvec2 shifts[] = {{0, 0}, {15, 10}, {-15, 5}};
  std::vector<Affine2> poses;
  Motion m{d.width, d.height, 24, {}};
  for (int k = 0; k < 3; ++k) {
    const Affine2 s = test::similarity(turns[k], scales[k], centre, shifts[k]);
    poses.push_back(s);
    MotionFrame f{k, d.curves};
    for (Curve& c : f.curves)
      for (glm::dvec2& p : c.points) p = s(p);
    m.frames.push_back(f);
  }
  write_motion(box.path("m.motion.json"), m);
  const Run r = run_rotowarp(box, animate_args(box, "follow", " --pose follow --motion-out " + box.path("f.motion.json")));
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(r.err.find("fold guard:") == std::string::npos);  // these moves fold nothing
  const Image target = load_image(kFace);
  const HeadRegion region = head_region(d.curves, d.width, d.height);
  const Motion shown = read_motion(box.path("f.motion.json"));
  for (int k = 1; k < 3; ++k) {
    INFO("frame " << k);
    const Affine2 back = poses[size_t(k)].inverse();
    Field moved(d.width, d.height, 0, 0, 1);
    for (int y = 0; y < d.height; ++y)
      for (int x = 0; x < d.width; ++x) moved.at(x, y) = glm::vec2(back(glm::dvec2(x, y)) - glm::dvec2(x, y));
    const Image wanted = warp_ref(target, moved, d.width, d.height);
    const Image got = load_image(box.path("follow/" + frame_name(k)));
    int worst = 0, inside = 0;
    for (int y = 0; y < d.height; ++y)
      for (int x = 0; x < d.width; ++x) {
        bool whole = true;
        for (const glm::dvec2 o : {glm::dvec2(-6, -6), glm::dvec2(6, -6), glm::dvec2(-6, 6), glm::dvec2(6, 6)})
          whole = whole && region.weight(back(glm::dvec2(x, y) + o)) == 1;
        if (!whole) continue;
        ++inside;
        for (int ch = 0; ch < 3; ++ch) {
          const size_t i = (size_t(y) * d.width + x) * 4 + ch;
          worst = std::max(worst, std::abs(int(got.rgba[i]) - int(wanted.rgba[i])));
        }
      }
    CHECK(inside > 15000);
    CHECK(worst <= 2);
    double off = 0;
    for (size_t c = 0; c < d.curves.size(); ++c)
      for (size_t i = 0; i < d.curves[c].points.size(); ++i)
        off = std::max(off, glm::distance(shown.frames[size_t(k)].curves[c].points[i], poses[size_t(k)](d.curves[c].points[i])));
    CHECK(off < 0.1);
  }
}

TEST_CASE("curve controls: gains scale the motion from frame 0; locks hold it exactly", "[cpu][animate]") {
  const std::vector<Curve> frame0 = {{"a", false, false, {{1, 2}, {3, 4}}, {}}, {"b", false, false, {{5, 6}}, {}}};
  std::vector<Curve> frame = {{"a", false, false, {{2, 2.5}, {3, 6}}, {}}, {"b", false, false, {{7, 9}}, {}}};
  CurveControls controls;
  controls.gain["a"] = 1.5;
  controls.lock.insert("b");
  apply_controls(controls, frame0, frame);
  CHECK(frame[0].points[0] == glm::dvec2(2.5, 2.75));
  CHECK(frame[0].points[1] == glm::dvec2(3, 7));
  CHECK(frame[1].points[0] == frame0[1].points[0]);
  check_controls(controls, frame0);
  CurveControls typo;
  typo.lock.insert("c");
  using Catch::Matchers::Contains;
  CHECK_THROWS_WITH(check_controls(typo, frame0), Contains("--lock") && Contains("\"c\""));
  CurveControls both = controls;
  both.gain["b"] = 2;
  CHECK_THROWS_WITH(check_controls(both, frame0), Contains("both"));
  CHECK(parse_gain("mouth_outer=1.5") == std::pair<std::string, double>("mouth_outer", 1.5));
  CHECK_THROWS_AS(parse_gain("mouth"), UserError);
  CHECK_THROWS_WITH(parse_gain("mouth"), Contains("NAME=FACTOR"));
  CHECK_THROWS_WITH(parse_gain("mouth=fast"), Contains("not a finite number"));
  CHECK_THROWS_WITH(parse_gain("mouth=nan"), Contains("not a finite number"));
}

TEST_CASE("animate: bad input is refused before any frame, with one line", "[gpu][cli][animate]") {
  Sandbox box;
  write_test_motion(box, 3);
  // A target drawing without a curve the motion has.
  Drawing less = read_drawing(kFaceDrawing);
  less.curves.pop_back();
  write_drawing(box.path("less.drawing.json"), less);
  test::check_refused(box,
                      run_rotowarp(box, "animate --motion " + box.path("m.motion.json") + " --target " + kFace +
                                            " --target-drawing " + box.path("less.drawing.json") + " -o " +
                                            box.path("out.mp4")),
                      "head", "", {"out.mp4"});
  test::check_refused(box, run_rotowarp(box, animate_args(box, "out.mp4", " --frames 2:7")), "m.motion.json",
                      "holds frames 0 to 2", {"out.mp4"});
  test::check_refused(box, run_rotowarp(box, animate_args(box, "dir", " --frames 5:")), "m.motion.json", "outside",
                      {"dir"});
  test::check_refused(box,
                      run_rotowarp(box, "animate --video " + box.path("missing.mp4") + " --source-drawing " + kFaceDrawing +
                                            " --target " + kFace + " --target-drawing " + kFaceDrawing + " -o " +
                                            box.path("out.mp4")),
                      "missing.mp4", "", {"out.mp4"});
  test::check_refused(box, run_rotowarp(box, animate_args(box, "out.mp4", " --gain jaw=x")), "--gain", "finite",
                      {"out.mp4"});
  test::check_refused(box, run_rotowarp(box, animate_args(box, "out.mp4", " --lock chin")), "chin", "no curve",
                      {"out.mp4"});
  test::check_refused(box, run_rotowarp(box, animate_args(box, "out.mp4", " --resume")), "out.mp4", "folder",
                      {"out.mp4"});
}
