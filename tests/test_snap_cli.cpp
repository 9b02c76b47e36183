// The `rotowarp snap` command as a user meets it: the snapped drawing keeps the rough one's
// curves (names, order, closed, tear), the overlay is written beside it, and bad input gets one
// line naming the file, exit status 2 and no output file.
#include <catch2/catch.hpp>

#include <cmath>

#include "cli_sandbox.h"
#include "drawing/drawing_io.h"
#include "image/image_io.h"
#include "snake_fixtures.h"

using namespace rw;
using test::Run;
using test::Sandbox;
using test::run_rotowarp;

namespace {

// A dark disc of radius 20 at (48, 32) on a 96 × 64 image, and a rough drawing of it.
void make_inputs(const Sandbox& box) {
  save_png(box.path("disc.png"),
           test::shape_image(96, 64, [](double x, double y) { return std::hypot(x - 48, y - 32) < 20; }, 0.0, 1));
  Drawing d;
  d.width = 96;
  d.height = 64;
  Curve outline{"outline", true, false, {}, {}};
  for (int k = 0; k < 12; ++k) outline.points.push_back({48 + 24 * std::cos(k * M_PI / 6), 32 + 24 * std::sin(k * M_PI / 6)});
  d.curves.push_back(outline);
  d.curves.push_back({"seam", false, true, {{30.5, 28.25}, {36, 34}, {31, 40.75}}, {}});
  d.curves.push_back({"dot", false, false, {{80, 10}}, {}});
  write_drawing(box.path("rough.drawing.json"), d);
}

std::string snap_args(const Sandbox& box, const std::string& image, const std::string& drawing,
                      const std::string& out = "out.drawing.json") {
  return "snap --image " + box.path(image) + " --drawing " + box.path(drawing) + " -o " + box.path(out);
}

void check_refused(const Sandbox& box, const Run& r, const std::string& file, const std::string& what) {
  test::check_refused(box, r, file, what, {"out.drawing.json", "overlay.png"});
}

}  // namespace

TEST_CASE("snap command: snaps every curve and keeps the drawing's shape", "[cpu][cli][snap]") {
  Sandbox box;
  make_inputs(box);
  const Run r = run_rotowarp(box, snap_args(box, "disc.png", "rough.drawing.json") + " --overlay " +
                                      box.path("overlay.png") + " --overlay-scale 3");
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  const Drawing rough = read_drawing(box.path("rough.drawing.json")), out = read_drawing(box.path("out.drawing.json"));
  REQUIRE(out.curves.size() == 3);
  for (size_t i = 0; i < 3; ++i) {
    CHECK(out.curves[i].name == rough.curves[i].name);
    CHECK(out.curves[i].closed == rough.curves[i].closed);
    CHECK(out.curves[i].tear == rough.curves[i].tear);
  }
  for (const glm::dvec2& p : out.curves[0].points) CHECK(std::abs(glm::length(p - glm::dvec2(48, 32)) - 20) <= 1.0);
  CHECK(out.curves[2].points == rough.curves[2].points);
  const Image overlay = load_image(box.path("overlay.png"));
  CHECK(overlay.width == 3 * 96);
  CHECK(overlay.height == 3 * 64);
}

TEST_CASE("snap command: --fixed-ends holds the ends of open curves; runs repeat byte for byte", "[cpu][cli][snap]") {
  Sandbox box;
  make_inputs(box);
  REQUIRE(run_rotowarp(box, snap_args(box, "disc.png", "rough.drawing.json", "a.drawing.json") + " --fixed-ends").status == 0);
  REQUIRE(run_rotowarp(box, snap_args(box, "disc.png", "rough.drawing.json", "b.drawing.json") + " --fixed-ends").status == 0);
  const Drawing rough = read_drawing(box.path("rough.drawing.json")), a = read_drawing(box.path("a.drawing.json"));
  CHECK(a.curves[1].points.front() == rough.curves[1].points.front());
  CHECK(a.curves[1].points.back() == rough.curves[1].points.back());
  CHECK(box.bytes("a.drawing.json") == box.bytes("b.drawing.json"));
}

TEST_CASE("snap command: bad input is refused with one line and no output", "[cpu][cli][snap]") {
  Sandbox box;
  make_inputs(box);
  const std::string overlay = " --overlay " + box.path("overlay.png");
  check_refused(box, run_rotowarp(box, snap_args(box, "missing.png", "rough.drawing.json") + overlay), "missing.png", "");
  box.write("broken.drawing.json", "{ \"format\": \"rotowarp.drawing/1\", \"width\": 96, ");
  check_refused(box, run_rotowarp(box, snap_args(box, "disc.png", "broken.drawing.json") + overlay),
                "broken.drawing.json", "");
  Drawing big = read_drawing(box.path("rough.drawing.json"));
  big.width = 128;
  write_drawing(box.path("big.drawing.json"), big);
  check_refused(box, run_rotowarp(box, snap_args(box, "disc.png", "big.drawing.json") + overlay), "big.drawing.json",
                "96x64");
  box.write("corners.drawing.json",
            "{\"format\":\"rotowarp.drawing/1\",\"width\":96,\"height\":64,\"curves\":[{\"name\":\"c\","
            "\"corners\":[5],\"points\":[[20,30],[30,33],[44,30]]}]}");
  check_refused(box, run_rotowarp(box, snap_args(box, "disc.png", "corners.drawing.json") + overlay),
                "corners.drawing.json", "corners[0]");
  check_refused(box, run_rotowarp(box, snap_args(box, "disc.png", "rough.drawing.json", "out.png")), "out.png", ".json");
  check_refused(box, run_rotowarp(box, snap_args(box, "disc.png", "rough.drawing.json") + " --overlay " +
                                           box.path("overlay.jpg")),
                "overlay.jpg", ".png");
  const Run even = run_rotowarp(box, snap_args(box, "disc.png", "rough.drawing.json") + " --neighbourhood 4");
  CHECK(even.status == 2);
  CHECK(even.err.find("--neighbourhood") != std::string::npos);
  CHECK_FALSE(test::fs::exists(box.path("out.drawing.json")));
}
