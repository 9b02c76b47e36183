// `rotowarp preview` under Xvfb (a real X server in memory; lavapipe presents to it), as CI runs
// it: a scripted drag of a target mouth point and 10 frames played, then the screenshot. The
// result pane must differ from the unedited run's around the mouth and be, within 1 LSB, the
// single-frame `rotowarp warp --pin-border` of the same drawings. Validation is on (the preview
// exits non-zero on any message), through window creation, presentation and shutdown.
#include <catch2/catch.hpp>

#include <algorithm>
#include <fstream>
#include <random>
#include <sstream>

#include <glm/geometric.hpp>

#include "animate/synthetic_drive.h"
#include "cli_sandbox.h"
#include "drawing/drawing_io.h"
#include "image/image_io.h"

using namespace rw;
using test::Run;
using test::Sandbox;

namespace {

const std::string kFace = ROTOWARP_ASSETS "/astronaut.png";
const std::string kFaceDrawing = ROTOWARP_ASSETS "/astronaut.drawing.json";

struct PreviewRun {
  int status;
  std::string out, err;
};

// Under xvfb-run, with its stdout kept.
// `env`: variables for this run alone, as the shell takes them.
PreviewRun run_preview(const Sandbox& box, const std::string& args, const std::string& env = "") {
  const std::string cmd = "xvfb-run -a -s '-screen 0 1920x1080x24' " + (env.empty() ? "" : "env " + env + " ") +
                          std::string(ROTOWARP_BINARY) + " preview " + args +
                          " > " + box.path("out.txt") + " 2> " + box.path("err.txt");
  const int raw = std::system(cmd.c_str());
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, box.bytes("out.txt"), box.bytes("err.txt")};
}

// Writes `drive`'s motion of the face over `frames` frames (m.motion.json); the preview's
// arguments that play it on the face.
std::string face_motion_args(const Sandbox& box, const SyntheticDrive& drive, int frames) {
  write_motion(box.path("m.motion.json"), drive.motion(read_drawing(kFaceDrawing), frames, 24));
  return "--motion " + box.path("m.motion.json") + " --target " + kFace + " --target-drawing " + kFaceDrawing;
}

// The preview with `args`, the script `lines` (written as NAME.txt) and its screenshot taken into
// NAME.png; it must succeed.
PreviewRun run_script(const Sandbox& box, const std::string& args, const std::string& name, const std::string& lines) {
  box.write(name + ".txt", lines);
  const PreviewRun r =
      run_preview(box, args + " --script " + box.path(name + ".txt") + " --screenshot " + box.path(name + ".png"));
  INFO(r.err);
  REQUIRE(r.status == 0);
  return r;
}

// "result pane at X Y size W H" and "screenshot of frame K" from --stats.
void parse_stats(const std::string& out, int& x, int& y, int& w, int& h, int& frame) {
  std::istringstream in(out);
  std::string line;
  x = y = w = h = frame = -1;
  while (std::getline(in, line)) {
    std::sscanf(line.c_str(), "result pane at %d %d size %d %d", &x, &y, &w, &h);
    std::sscanf(line.c_str(), "screenshot of frame %d", &frame);
  }
}

// `rotowarp warp --pin-border` (and `extra`) of frame k as the preview shows it: the target
// from the motion in m.motion.json retargeted onto it, from its frame 0 to frame k.
Image warp_of_frame(const Sandbox& box, int k, const std::string& extra = "") {
  const Drawing face = read_drawing(kFaceDrawing);
  const Motion m = read_motion(box.path("m.motion.json"));
  Drawing source{m.width, m.height, m.frames[0].curves};
  for (Curve& c : source.curves) c.closed = face.find(c.name)->closed;
  write_drawing(box.path("source.drawing.json"), source);
  const Run rt = test::run_rotowarp(box, "retarget --motion " + box.path("m.motion.json") + " --source " +
                                              box.path("source.drawing.json") + " --target " + kFaceDrawing + " -o " +
                                              box.path("t.motion.json"));
  REQUIRE(rt.status == 0);
  const Motion t = read_motion(box.path("t.motion.json"));
  for (const int f : {0, k}) {
    Drawing d{t.width, t.height, t.frames[size_t(f)].curves};
    for (Curve& c : d.curves) c.closed = face.find(c.name)->closed;
    write_drawing(box.path("a" + std::to_string(f) + ".drawing.json"), d);
  }
  const Run wr = test::run_rotowarp(box, "warp --pin-border --image " + kFace + " --from " + box.path("a0.drawing.json") +
                                              " --to " + box.path("a" + std::to_string(k) + ".drawing.json") + " -o " +
                                              box.path("warp.png") + extra);
  INFO(wr.err);
  REQUIRE(wr.status == 0);
  return load_image(box.path("warp.png"));
}

Image crop(const Image& im, int x0, int y0, int w, int h) {
  Image out = Image::blank(w, h);
  for (int y = 0; y < h; ++y)
    std::copy(im.pixel(x0, y0 + y), im.pixel(x0, y0 + y) + size_t(w) * 4, out.pixel(0, y));
  return out;
}

int max_difference(const Image& a, const Image& b, int x0 = 0, int y0 = 0, int x1 = -1, int y1 = -1) {
  REQUIRE(a.width == b.width);
  REQUIRE(a.height == b.height);
  if (x1 < 0) x1 = a.width;
  if (y1 < 0) y1 = a.height;
  int worst = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x)
      for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(int(a.pixel(x, y)[c]) - int(b.pixel(x, y)[c])));
  return worst;
}

}  // namespace

TEST_CASE("preview: a scripted drag and 10 frames, screenshot against rotowarp warp", "[gpu][cli][preview][slow]") {
  Sandbox box;
  SyntheticDrive drive;
  drive.period = 12;
  // The edit of the target's rest shows as far as the expression moves the lip (--pose still):
  // with the jaw at 6 px it changed the mouth by 15 levels at frame 9, at 10 px by 23.
  drive.jaw_px = 10;
  const Drawing face = read_drawing(kFaceDrawing);
  const std::string common = face_motion_args(box, drive, 12) + " --stats";
  run_script(box, common, "plain", "play 10\n");
  const PreviewRun edited =
      run_script(box, common, "edit", "drag target mouth_lower 3 224 161  # the lower lip's middle, 8.5 px down\nplay 10\n");
  int x, y, w, h, frame;
  parse_stats(edited.out, x, y, w, h, frame);
  INFO(edited.out);
  REQUIRE(w == 512);
  REQUIRE(frame == 9);
  CHECK(edited.out.find(" fps") != std::string::npos);
  // lavapipe's swapchain asked for the X11 request length and got the core protocol's, so its
  // frames went to Xvfb as PutImages of 256 KiB (x11_request_length.cpp): the executable's
  // definition was reached, not libxcb's.
  unsigned held = 0;
  unsigned long long server = 0, queries = 0;
  std::istringstream lines(edited.out);
  for (std::string line; std::getline(lines, line);)
    std::sscanf(line.c_str(), "X11 requests held to %u bytes (the server takes %llu): asked %llu times", &held, &server,
                &queries);
  CHECK(held == 262140);
  CHECK(server > held);  // Xvfb offers BIG-REQUESTS, which the hold is for
  CHECK(queries >= 10);  // at least once a presented frame
  // The window, left to its default, is fitted to the panes: 8 px right of the result pane, and
  // below the panes the panels' 216 px.
  const Image plain_shot = load_image(box.path("plain.png"));
  CHECK(plain_shot.width == x + w + 8);
  CHECK(plain_shot.height == y + h + 216);
  const Image a = crop(plain_shot, x, y, w, h);
  const Image b = crop(load_image(box.path("edit.png")), x, y, w, h);
  // The edit shows around the mouth (200–250 × 140–175).
  CHECK(max_difference(a, b, 195, 135, 255, 180) > 20);

  // The same frame by rotowarp warp: the edited target drawing, the motion retargeted onto it,
  // from its frame 0 to the frame shown.
  Drawing edited_face = face;
  for (Curve& c : edited_face.curves)
    if (c.name == "mouth_lower") c.points[3] = glm::dvec2(224, 161);
  write_drawing(box.path("edited.drawing.json"), edited_face);
  const Motion m = read_motion(box.path("m.motion.json"));
  Drawing source{m.width, m.height, m.frames[0].curves};
  for (Curve& c : source.curves) c.closed = face.find(c.name)->closed;
  write_drawing(box.path("source.drawing.json"), source);
  const Run rt = test::run_rotowarp(box, "retarget --motion " + box.path("m.motion.json") + " --source " +
                                              box.path("source.drawing.json") + " --target " +
                                              box.path("edited.drawing.json") + " -o " + box.path("t.motion.json"));
  INFO(rt.err);
  REQUIRE(rt.status == 0);
  const Motion t = read_motion(box.path("t.motion.json"));
  const auto drawing_of = [&](int k) {
    Drawing d{t.width, t.height, t.frames[size_t(k)].curves};
    for (Curve& c : d.curves) c.closed = face.find(c.name)->closed;
    return d;
  };
  write_drawing(box.path("a0.drawing.json"), drawing_of(0));
  write_drawing(box.path("ak.drawing.json"), drawing_of(frame));
  const Run wr = test::run_rotowarp(box, "warp --pin-border --image " + kFace + " --from " + box.path("a0.drawing.json") +
                                              " --to " + box.path("ak.drawing.json") + " -o " + box.path("warp.png"));
  INFO(wr.err);
  REQUIRE(wr.status == 0);
  CHECK(max_difference(b, load_image(box.path("warp.png"))) <= 1);
}

// Played frames are the frames `animate` renders: rendered once into the playback cache before
// they play, then played from it at the window's rate; an edit of the target drops them.
TEST_CASE("preview: played frames are animate's, at 30 fps or more once rendered", "[gpu][cli][preview]") {
  Sandbox box;
  SyntheticDrive drive;
  drive.period = 8;
  drive.jaw_px = 10;
  const std::string common = face_motion_args(box, drive, 8) + " --stats";
  // 16 frames: the 8 of the clip rendered first, then played twice round; the last shown is 7.
  const PreviewRun played = run_script(box, common, "played", "play 16\n");
  INFO(played.out);
  int x, y, w, h, frame;
  parse_stats(played.out, x, y, w, h, frame);
  REQUIRE(w == 512);
  CHECK(frame == 7);
  CHECK(played.out.find("8 frames rendered for playback") != std::string::npos);
  double fps = 0;
  std::istringstream lines(played.out);
  for (std::string line; std::getline(lines, line);)
    if (line.size() > 4 && line.compare(line.size() - 4, 4, " fps") == 0) fps = std::stod(line);
  CHECK(fps >= 30.0);
  const Run a = test::run_rotowarp(box, "animate --motion " + box.path("m.motion.json") + " --target " + kFace +
                                             " --target-drawing " + kFaceDrawing + " --frames 5:7 -o " +
                                             box.path("frames") + " -q");
  INFO(a.err);
  REQUIRE(a.status == 0);
  const Image shown = crop(load_image(box.path("played.png")), x, y, w, h);
  CHECK(max_difference(shown, load_image(box.path("frames/000007.png"))) <= 1);
  // ... and `rotowarp warp --pin-border` of the same drawings.
  CHECK(max_difference(shown, warp_of_frame(box, 7)) <= 1);

  // Frame 5 played after an edit: the edit's, not the frame kept before it.
  const std::string drag = "drag target mouth_lower 3 224 161\n";
  run_script(box, common, "after", "play 8\n" + drag + "frame 5\nplay 1\n");
  run_script(box, common, "rest", drag + "frame 5\n");
  const Image after = crop(load_image(box.path("after.png")), x, y, w, h);
  CHECK(max_difference(after, crop(load_image(box.path("rest.png")), x, y, w, h)) <= 1);
  CHECK(max_difference(after, load_image(box.path("frames/000005.png")), 195, 135, 255, 180) > 10);
}

// --composite: the frames played are solved on the composite grid, as `warp --composite` solves
// the same drawings.
TEST_CASE("preview: --composite plays warp --composite's frames", "[gpu][cli][preview][slow]") {
  Sandbox box;
  SyntheticDrive drive;
  drive.period = 4;
  drive.jaw_px = 10;
  const PreviewRun played = run_script(box, face_motion_args(box, drive, 4) + " --stats --composite 1", "played", "play 3\n");
  INFO(played.out);
  int x, y, w, h, frame;
  parse_stats(played.out, x, y, w, h, frame);
  REQUIRE(frame == 2);
  const Image shown = crop(load_image(box.path("played.png")), x, y, w, h);
  CHECK(max_difference(shown, warp_of_frame(box, 2, " --composite 1")) <= 1);
  CHECK(max_difference(shown, warp_of_frame(box, 2)) > 1);  // the device's multigrid gives another field
}

// A drag shows in the first frame presented after it: the script's edit, then the screenshot of
// the next frame shown, against the same frame without the edit.
TEST_CASE("preview: a dragged point moves the result in the next frame shown", "[gpu][cli][preview]") {
  Sandbox box;
  SyntheticDrive drive;
  // The target's drawing is its rest (--pose still, the default): an edit of it shows only as far
  // as the expression moves the point, so the jaw opens well. Measured: the edit changes the mouth
  // by 4 levels with the jaw at 4 px and by 9 at 10 px; with the head's motion taken along
  // (--pose absolute) by over 20. Unedited, the two renders are the same bytes.
  drive.jaw_px = 10;
  const std::string common = face_motion_args(box, drive, 8) + " --stats";
  run_script(box, common, "plain", "frame 4\n");
  const PreviewRun dragged = run_script(box, common, "drag", "frame 4\ndrag target mouth_lower 3 224 161\n");
  int x, y, w, h, frame;
  parse_stats(dragged.out, x, y, w, h, frame);
  CHECK(frame == 4);
  REQUIRE(w == 512);
  const Image a = crop(load_image(box.path("plain.png")), x, y, w, h);
  const Image b = crop(load_image(box.path("drag.png")), x, y, w, h);
  CHECK(max_difference(a, b, 195, 135, 255, 180) >= 6);
}

// --pose follow in the preview is animate's: the frame shown is the frame animate renders, the
// head moved by the driver's pose.
TEST_CASE("preview: --pose follow shows animate's frame", "[gpu][cli][preview][pose]") {
  Sandbox box;
  SyntheticDrive drive;
  drive.turn_degrees = 6;
  drive.scale = 0.05;
  drive.shift_x = 10;
  const std::string common = face_motion_args(box, drive, 8) + " --stats";
  const PreviewRun follow = run_script(box, common + " --pose follow", "follow", "frame 4\n");
  run_script(box, common, "still", "frame 4\n");
  int x, y, w, h, frame;
  parse_stats(follow.out, x, y, w, h, frame);
  CHECK(frame == 4);
  REQUIRE(w == 512);
  const Image shown = crop(load_image(box.path("follow.png")), x, y, w, h);
  const Run a = test::run_rotowarp(box, "animate --motion " + box.path("m.motion.json") + " --target " + kFace +
                                             " --target-drawing " + kFaceDrawing + " --pose follow --frames 4:4 -o " +
                                             box.path("frames") + " -q");
  INFO(a.err);
  REQUIRE(a.status == 0);
  CHECK(max_difference(shown, load_image(box.path("frames/000004.png"))) <= 1);
  CHECK(max_difference(shown, crop(load_image(box.path("still.png")), x, y, w, h)) > 20);  // the head has moved
}

TEST_CASE("preview: opens empty, and refuses a bad script with one line", "[gpu][cli][preview]") {
  Sandbox box;
  const PreviewRun empty = run_preview(box, "--screenshot " + box.path("empty.png"));
  INFO(empty.err);
  CHECK(empty.status == 0);
  CHECK(load_image(box.path("empty.png")).width == 1280);
  CHECK(load_image(box.path("empty.png")).height == 720);
  box.write("bad.txt", "play ten\n");
  const PreviewRun bad = run_preview(box, "--script " + box.path("bad.txt"));
  CHECK(bad.status == 2);
  CHECK(bad.err.find("bad.txt:1:") != std::string::npos);
}

// Validation stays clean through resizes, each of which makes the swapchain and canvas again;
// the screenshot is the window's last size.
TEST_CASE("preview: resized while it plays, validation clean", "[gpu][cli][preview]") {
  Sandbox box;
  SyntheticDrive drive;
  box.write("resize.txt", "play 2\nresize 1100 640\nplay 3\nresize 1500 700\nplay 3\n");
  const PreviewRun r = run_preview(box, face_motion_args(box, drive, 6) + " --script " + box.path("resize.txt") +
                                            " --screenshot " + box.path("shot.png"));
  INFO(r.err);
  REQUIRE(r.status == 0);
  const Image shot = load_image(box.path("shot.png"));
  CHECK(shot.width == 1500);
  CHECK(shot.height == 700);
}

// With a video, the preview tracks it; a driver point dragged on frame 3 makes frame 3 a keyframe
// (as `track --keyframe`): the frames on both sides are tracked again up to the neighbouring
// keyframes (frame 0 and the end), blended from both sides.
TEST_CASE("preview: an edited driver frame re-tracks the frames on both sides", "[gpu][cli][preview][track]") {
  Sandbox box;
  const Image face = load_image(kFace);
  SyntheticDrive drive;
  drive.period = 8;
  std::mt19937 rng(3);
  test::fs::create_directories(box.path("frames"));
  for (int k = 0; k < 6; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "frames/%04d.png", k);
    save_png(box.path(name), k == 0 ? face : drive.frame(face, k, rng));
  }
  const std::string common = "--video " + box.path("frames") + " --source-drawing " + kFaceDrawing + " --target " + kFace +
                             " --target-drawing " + kFaceDrawing;
  box.write("plain.txt", "save motion " + box.path("plain.motion.json") + "\n");
  box.write("edit.txt", "frame 3\ndrag source jaw 3 222 186\nsave motion " + box.path("edit.motion.json") + "\n");
  const PreviewRun plain = run_preview(box, common + " --script " + box.path("plain.txt"));
  INFO(plain.err);
  REQUIRE(plain.status == 0);
  const PreviewRun edited = run_preview(box, common + " --script " + box.path("edit.txt"));
  INFO(edited.err);
  REQUIRE(edited.status == 0);
  const Motion a = read_motion(box.path("plain.motion.json")), b = read_motion(box.path("edit.motion.json"));
  REQUIRE(a.frames.size() == 6);
  REQUIRE(b.frames.size() == 6);
  const auto jaw = [](const MotionFrame& f) -> const Curve& {
    for (const Curve& c : f.curves)
      if (c.name == "jaw") return c;
    FAIL("no jaw");
    return f.curves.front();
  };
  CHECK(jaw(b.frames[0]).points == jaw(a.frames[0]).points);
  CHECK(jaw(b.frames[3]).points[3] == glm::dvec2(222, 186));
  // The frames before move part of the way, more the nearer they are to the edit.
  const auto moved = [&](int k) { return glm::length(jaw(b.frames[size_t(k)]).points[3] - jaw(a.frames[size_t(k)]).points[3]); };
  CHECK(moved(1) > 0.3);
  CHECK(moved(2) > moved(1));
  // The frames after follow the corrected point (tracked from where it now is).
  for (int k = 4; k < 6; ++k) {
    INFO("frame " << k);
    CHECK(glm::length(jaw(b.frames[size_t(k)]).points[3] - jaw(a.frames[size_t(k)]).points[3]) > 3);
  }
  // Both motions keep the tracker's confidence, as `track` writes it: 1 on the keyframes (0, and
  // 3 once edited), the tracker's elsewhere, which is under 1 somewhere.
  for (const Motion* m : {&a, &b}) {
    double lowest = 1;
    for (const MotionFrame& f : m->frames) {
      REQUIRE(f.confidence.size() == f.curves.size());
      for (const auto& c : f.confidence)
        for (double v : c) {
          CHECK(v >= 0.0);
          CHECK(v <= 1.0);
          if (f.index != 0 && !(m == &b && f.index == 3)) lowest = std::min(lowest, v);
        }
    }
    for (const auto& c : m->frames[0].confidence) CHECK(std::count(c.begin(), c.end(), 1.0) == std::ptrdiff_t(c.size()));
    CHECK(lowest < 1.0);
  }
  for (const auto& c : b.frames[3].confidence) CHECK(std::count(c.begin(), c.end(), 1.0) == std::ptrdiff_t(c.size()));
}

// A motion with the tracker's confidence shows its driver points coloured by it: red where the
// tracker was unsure (0), green where it was sure (1).
TEST_CASE("preview: a motion's confidence colours its driver points", "[gpu][cli][preview][track]") {
  Sandbox box;
  SyntheticDrive drive;
  Motion m = drive.motion(read_drawing(kFaceDrawing), 4, 24);
  const auto red_pixels = [&](double confidence, const std::string& name) {
    for (MotionFrame& f : m.frames) {
      f.confidence.clear();
      for (const Curve& c : f.curves) f.confidence.emplace_back(c.points.size(), confidence);
    }
    write_motion(box.path(name + ".motion.json"), m);
    run_script(box, "--motion " + box.path(name + ".motion.json") + " --target " + kFace + " --target-drawing " + kFaceDrawing,
               name, "frame 1\n");
    const Image shot = load_image(box.path(name + ".png"));
    int count = 0;
    for (int y = 0; y < shot.height; ++y)
      for (int x = 0; x < shot.width; ++x) {
        const uint8_t* p = shot.pixel(x, y);
        count += p[0] == 255 && p[1] == 0 && p[2] == 0;
      }
    return count;
  };
  const int unsure = red_pixels(0.0, "unsure"), sure = red_pixels(1.0, "sure");
  INFO("pure red pixels: " << unsure << " unsure, " << sure << " sure");
  CHECK(unsure > 100);
  CHECK(sure == 0);
}

// A device lost while the preview plays (the Context's test hook) ends it with one line naming
// the error and no screenshot.
TEST_CASE("preview: a device lost while playing ends it with one line", "[gpu][cli][preview]") {
  Sandbox box;
  SyntheticDrive drive;
  box.write("play.txt", "play 8\n");
  const PreviewRun r = run_preview(box, face_motion_args(box, drive, 8) + " --script " + box.path("play.txt") +
                                            " --screenshot " + box.path("shot.png"),
                                   "ROTOWARP_TEST_DEVICE_LOST_AFTER=25");
  INFO(r.err);
  CHECK(r.status == 1);
  CHECK(r.err.find("VK_ERROR_DEVICE_LOST") != std::string::npos);
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  CHECK_FALSE(std::filesystem::exists(box.path("shot.png")));
}
