// Reading and writing `*.motion.json` (drawing/drawing_io.h): exact round trips, and a clear
// one-line refusal of anything that is not a motion every frame of which has the same curves.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <random>

#include "drawing/drawing_io.h"
#include "temp_dir.h"
#include "user_error_check.h"
#include "io/user_error.h"

namespace fs = std::filesystem;
using rw::test::TempDir;

namespace {

rw::Motion sample_motion() {
  rw::Motion m;
  m.width = 320;
  m.height = 240;
  m.fps = 29.97;
  for (int k = 0; k < 3; ++k)
    m.frames.push_back({10 + k,
                        {{"mouth", false, false, {{100.25 + k, 120.5}, {110, 121.0 / 3}, {120, 120}}, {}},
                         {"dot", false, false, {{50, 60 + 0.1 * k}}, {}}}});
  return m;
}

void require_refused(const std::string& path, const std::string& text, const std::string& what) {
  rw::test::require_user_error([&] { rw::parse_motion(text, path); }, path, what);
}

const std::string head = R"({"format": "rotowarp.motion/1", "width": 64, "height": 48, "fps": 25, "frames": )";

}  // namespace

TEST_CASE("motion round trip is exact", "[cpu]") {
  TempDir dir;
  const rw::Motion m = sample_motion();
  rw::write_motion(dir.file("m.motion.json"), m);
  const rw::Motion back = rw::read_motion(dir.file("m.motion.json"));
  CHECK(back.width == m.width);
  CHECK(back.height == m.height);
  CHECK(back.fps == m.fps);
  REQUIRE(back.frames.size() == 3);
  for (size_t f = 0; f < 3; ++f) {
    CHECK(back.frames[f].index == m.frames[f].index);
    REQUIRE(back.frames[f].curves.size() == 2);
    for (size_t c = 0; c < 2; ++c) {
      CHECK(back.frames[f].curves[c].name == m.frames[f].curves[c].name);
      CHECK(back.frames[f].curves[c].points == m.frames[f].curves[c].points);
    }
  }
}

TEST_CASE("motion reader refuses what is not a consistent motion", "[cpu]") {
  const std::string p = "m.motion.json";
  const std::string frame = R"({"index": 0, "curves": [{"name": "a", "points": [[1, 2], [3, 4]]}]})";
  require_refused(p, R"({"format": "rotowarp.drawing/1", "width": 64, "height": 48, "curves": []})", "format:");
  require_refused(p, R"({"format": "rotowarp.motion/1", "width": 64, "height": 48, "frames": []})", "fps: missing");
  require_refused(p, R"({"format": "rotowarp.motion/1", "width": 64, "height": 48, "fps": 0, "frames": [)" + frame + "]}",
                  "fps: 0 is not in (0, 1000]");
  require_refused(p, head + "[]}", "frames: no frames");
  require_refused(p, head + "[" + frame + ", " + frame + "]}", "frames[1].index: 0 does not come after 0");
  require_refused(p, head + "[" + frame + R"(, {"index": 1, "curves": [{"name": "b", "points": [[1, 2], [3, 4]]}]}]})",
                  R"(frames[1].curves[0] ("b"): frames[0] has "a" here)");
  require_refused(p, head + "[" + frame + R"(, {"index": 1, "curves": [{"name": "a", "points": [[1, 2]]}]}]})",
                  R"(frames[1].curves[0] ("a").points: 1 points, but 2 in frames[0])");
  require_refused(p, head + "[" + frame + R"(, {"index": 1, "curves": []}]})", "frames[1].curves: 0 curves, but frames[0] has 1");
  require_refused(p, head + R"([{"index": 0, "curves": [{"name": "a", "points": [[1, 2], [1e999, 4]]}]}]})",
                  "number overflow parsing '1e999'");
  require_refused(p, head + R"([{"index": -1, "curves": []}]})", "frames[0].index: not a frame index");
  require_refused(p, head + R"([{"index": 0, "curves": [{"name": "a", "points": [[1, 2], [500, 4]]}]}]})",
                  R"(frames[0].curves[0] ("a").points[1][0]: 500 is far outside)");
}

TEST_CASE("motion writer refuses what the reader would and leaves no file", "[cpu]") {
  TempDir dir;
  rw::Motion m = sample_motion();
  m.frames[1].curves[0].points.pop_back();
  CHECK_THROWS_AS(rw::write_motion(dir.file("bad.motion.json"), m), rw::UserError);
  CHECK_FALSE(fs::exists(dir.file("bad.motion.json")));
}

// The tracker's optional fields: a confidence per point beside "points", and "lost".
TEST_CASE("motion round trip keeps the tracker's confidence and loss; bad ones are refused", "[cpu]") {
  TempDir dir;
  rw::Motion m = sample_motion();
  m.frames[1].confidence = {{0.25, 1.0, 0.0}, {0.5}};
  m.frames[2].lost = true;
  rw::write_motion(dir.file("c.motion.json"), m);
  const rw::Motion back = rw::read_motion(dir.file("c.motion.json"));
  CHECK(back.frames[0].confidence == std::vector<std::vector<double>>{{}, {}});
  CHECK(back.frames[1].confidence == m.frames[1].confidence);
  CHECK_FALSE(back.frames[1].lost);
  CHECK(back.frames[2].lost);
  const std::string p = "m.motion.json";
  require_refused(p, head + R"([{"index": 0, "curves": [{"name": "a", "points": [[1, 2]], "confidence": [1.5]}]}]})",
                  R"(frames[0].curves[0].confidence[0]: not a number in [0, 1])");
  require_refused(p, head + R"([{"index": 0, "curves": [{"name": "a", "points": [[1, 2]], "confidence": [1, 1]}]}]})",
                  R"(frames[0].curves[0].confidence: 2 values for 1 points)");
  require_refused(p, head + R"([{"index": 0, "lost": 1, "curves": [{"name": "a", "points": [[1, 2]]}]}]})",
                  "frames[0].lost: not true or false");
  m.frames[1].confidence = {{0.25, 1.0}, {0.5}};
  CHECK_THROWS_AS(rw::write_motion(dir.file("bad.motion.json"), m), rw::UserError);
}

// The head's pose beside the curves (retarget/head_pose.h): kept to the bit, and refused where it
// is not a similarity.
TEST_CASE("motion round trip keeps the head's pose; bad ones are refused", "[cpu]") {
  TempDir dir;
  rw::Motion m = sample_motion();
  m.frames[1].pose = rw::MotionPose{-12.345678901, 1.0625, {40.125, -3.3}};
  rw::write_motion(dir.file("p.motion.json"), m);
  const rw::Motion back = rw::read_motion(dir.file("p.motion.json"));
  CHECK_FALSE(back.frames[0].pose);
  REQUIRE(back.frames[1].pose);
  CHECK(back.frames[1].pose->rotation == m.frames[1].pose->rotation);
  CHECK(back.frames[1].pose->scale == m.frames[1].pose->scale);
  CHECK(back.frames[1].pose->translation == m.frames[1].pose->translation);
  const std::string p = "m.motion.json";
  const std::string curves = R"("curves": [{"name": "a", "points": [[1, 2]]}]}]})";
  require_refused(p, head + R"([{"index": 0, "pose": {"rotation": 1, "scale": 0, "translation": [0, 0]}, )" + curves,
                  "frames[0].pose.scale: 0 is not positive");
  require_refused(p, head + R"([{"index": 0, "pose": {"rotation": 1, "scale": 1}, )" + curves,
                  "frames[0].pose.translation: missing");
  require_refused(p, head + R"([{"index": 0, "pose": {"rotation": "a", "scale": 1, "translation": [0, 0]}, )" + curves,
                  "frames[0].pose.rotation: not a finite number");
  require_refused(p, head + R"([{"index": 0, "pose": {"rotation": 0, "scale": 1, "translation": [0]}, )" + curves,
                  "frames[0].pose.translation: not an [x, y] pair");
  m.frames[1].pose->scale = -1;
  CHECK_THROWS_AS(rw::write_motion(dir.file("bad.motion.json"), m), rw::UserError);
}
