// The `rotowarp warp` command as a user meets it: bad input gets one clear line naming the
// file, a non-zero exit status and no output file.
#include <catch2/catch.hpp>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>

#include "drawing/drawing_io.h"
#include "image/flo.h"
#include "image/image_io.h"
#include "cli_sandbox.h"

using namespace rw;
namespace fs = std::filesystem;
using test::Run;
using test::Sandbox;
using test::run_rotowarp;

namespace {

Drawing face(double dy) {
  Drawing d;
  d.width = 64;
  d.height = 48;
  d.curves.push_back({"mouth", false, false, {{20, 30 + dy}, {32, 33 + dy}, {44, 30 + dy}}});
  d.curves.push_back({"eye", true, false, {{20, 15}, {26, 12}, {30, 16}, {24, 18}}});
  return d;
}

void make_inputs(const Sandbox& box) {
  Image im = Image::blank(64, 48);
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) {
      uint8_t* p = im.pixel(x, y);
      p[0] = uint8_t(x * 4);
      p[1] = uint8_t(y * 5);
      p[2] = uint8_t((x ^ y) * 8);
      p[3] = 255;
    }
  save_png(box.path("face.png"), im);
  write_drawing(box.path("a.drawing.json"), face(0));
  write_drawing(box.path("b.drawing.json"), face(4));
}

std::string warp_args(const Sandbox& box, const std::string& image, const std::string& from, const std::string& to,
                      const std::string& out = "out.png") {
  return "warp --image " + box.path(image) + " --from " + box.path(from) + " --to " + box.path(to) + " -o " +
         box.path(out);
}

void check_refused(const Sandbox& box, const Run& r, const std::string& file, const std::string& what) {
  test::check_refused(box, r, file, what, {"out.png"});
}

}  // namespace

TEST_CASE("warp command: warps, and writes the field as .flo", "[gpu][cli]") {
  Sandbox box;
  make_inputs(box);
  const Run r = run_rotowarp(box, warp_args(box, "face.png", "a.drawing.json", "b.drawing.json") + " --flow-out " +
                                      box.path("field.flo"));
  INFO(r.err);
  REQUIRE(r.status == 0);
  const Image in = load_image(box.path("face.png")), out = load_image(box.path("out.png"));
  CHECK(out.width == 64);
  CHECK(out.height == 48);
  CHECK(out.rgba != in.rgba);
  int w = 0, h = 0;
  const std::vector<float> flo = read_flo(box.path("field.flo"), w, h);
  CHECK(w == 64);
  CHECK(h == 48);
  // At the middle of the mouth the output samples the input 4 px higher.
  CHECK(flo[(size_t(37) * 64 + 32) * 2 + 1] == Approx(-4.0).margin(0.1));
}

// --tolerance: the summary says how many cycles the solve took and that it converged; the
// fixed schedule says it is one; a negative tolerance is refused naming the flag.
TEST_CASE("warp command: --tolerance solves to it and says so", "[gpu][cli]") {
  Sandbox box;
  make_inputs(box);
  const Run fixed = run_rotowarp(box, warp_args(box, "face.png", "a.drawing.json", "b.drawing.json", "f.png"));
  REQUIRE(fixed.status == 0);
  CHECK(fixed.err.find("1 cycle, ") != std::string::npos);
  CHECK(fixed.err.find("(the fixed schedule)") != std::string::npos);
  const Run tight =
      run_rotowarp(box, warp_args(box, "face.png", "a.drawing.json", "b.drawing.json", "t.png") + " --tolerance 0.001");
  INFO(tight.err);
  REQUIRE(tight.status == 0);
  CHECK(tight.err.find("(converged to 0.001 px)") != std::string::npos);
  CHECK(tight.err.find("1 cycle, ") == std::string::npos);
  check_refused(box, run_rotowarp(box, warp_args(box, "face.png", "a.drawing.json", "b.drawing.json") + " --tolerance -1"),
                "", "--tolerance");
}

// --composite: the field solved on the grid refined round the curves meets the mouth's 4 px
// move, and the summary says which solve it was; a negative spacing is refused naming the flag.
TEST_CASE("warp command: --composite solves on the refined grid and says so", "[gpu][cli]") {
  Sandbox box;
  make_inputs(box);
  const Run r = run_rotowarp(box, warp_args(box, "face.png", "a.drawing.json", "b.drawing.json", "c.png") +
                                      " --composite 0.5 --flow-out " + box.path("field.flo"));
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(r.err.find("composite grid of ") != std::string::npos);
  CHECK(r.err.find("solved directly") != std::string::npos);
  int w = 0, h = 0;
  const std::vector<float> flo = read_flo(box.path("field.flo"), w, h);
  REQUIRE(w == 64);
  CHECK(flo[(size_t(37) * 64 + 32) * 2 + 1] == Approx(-4.0).margin(0.05));
  check_refused(box, run_rotowarp(box, warp_args(box, "face.png", "a.drawing.json", "b.drawing.json") + " --composite -1"),
                "", "--composite");
}

TEST_CASE("warp command: the same inputs give the same bytes", "[gpu][cli]") {
  Sandbox box;
  make_inputs(box);
  REQUIRE(run_rotowarp(box, warp_args(box, "face.png", "a.drawing.json", "b.drawing.json", "one.png")).status == 0);
  REQUIRE(run_rotowarp(box, warp_args(box, "face.png", "a.drawing.json", "b.drawing.json", "two.png")).status == 0);
  CHECK(box.bytes("one.png") == box.bytes("two.png"));
}

TEST_CASE("warp command: bad input is refused with one line and no output", "[gpu][cli]") {
  Sandbox box;
  make_inputs(box);
  check_refused(box, run_rotowarp(box, warp_args(box, "missing.png", "a.drawing.json", "b.drawing.json")),
                "missing.png", "");
  box.write("text.png", "this is not an image at all");
  check_refused(box, run_rotowarp(box, warp_args(box, "text.png", "a.drawing.json", "b.drawing.json")), "text.png",
                "PNG or JPEG");
  box.write("broken.drawing.json", "{ \"format\": \"rotowarp.drawing/1\", \"width\": 64, ");
  check_refused(box, run_rotowarp(box, warp_args(box, "face.png", "broken.drawing.json", "b.drawing.json")),
                "broken.drawing.json", "");
  Drawing extra = face(4);
  extra.curves.push_back({"brow", false, false, {{10, 5}, {20, 4}}});
  write_drawing(box.path("extra.drawing.json"), extra);
  check_refused(box, run_rotowarp(box, warp_args(box, "face.png", "a.drawing.json", "extra.drawing.json")),
                "a.drawing.json", "brow");
  box.write("inf.drawing.json",
            "{\"format\":\"rotowarp.drawing/1\",\"width\":64,\"height\":48,\"curves\":[{\"name\":\"mouth\","
            "\"points\":[[20,30],[1e999,33],[44,30]]},{\"name\":\"eye\",\"closed\":true,\"points\":[[20,15],[26,12],"
            "[30,16],[24,18]]}]}");
  check_refused(box, run_rotowarp(box, warp_args(box, "face.png", "inf.drawing.json", "b.drawing.json")),
                "inf.drawing.json", "1e999");
  Drawing other = face(4);
  other.width = 128;
  write_drawing(box.path("big.drawing.json"), other);
  check_refused(box, run_rotowarp(box, warp_args(box, "face.png", "a.drawing.json", "big.drawing.json")),
                "big.drawing.json", "64x48");
  // A PNG header that declares 40000 × 40000 pixels (stb would try to allocate 6.4 GB).
  const unsigned char huge[] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 0, 0, 0, 13, 'I', 'H', 'D', 'R',
                                0, 0, 0x9c, 0x40, 0, 0, 0x9c, 0x40, 8, 6, 0, 0, 0, 0, 0, 0, 0};
  std::ofstream(box.path("huge.png"), std::ios::binary).write(reinterpret_cast<const char*>(huge), sizeof huge);
  check_refused(box, run_rotowarp(box, warp_args(box, "huge.png", "a.drawing.json", "b.drawing.json")), "huge.png",
                "40000");
  check_refused(box, run_rotowarp(box, warp_args(box, "face.png", "a.drawing.json", "b.drawing.json", "out.jpg")),
                "out.jpg", "png");
}

TEST_CASE("commands: --help works for each", "[cpu][cli]") {
  Sandbox box;
  for (const char* sub :
       {"", "info", "warp", "snap", "track", "retarget", "animate", "encode", "demo", "bench", "bench snap", "bench track",
        "bench retarget", "bench preview", "bench animate"}) {
    INFO(sub);
    const Run r = run_rotowarp(box, std::string(sub) + " --help");
    CHECK(r.status == 0);
  }
}

namespace {
// A bench run through, printing each of `lines` (its timings are for reading, not for checking).
void check_bench_prints(const std::string& args, std::initializer_list<const char*> lines) {
  Sandbox box;
  const Run r = run_rotowarp(box, args);
  INFO(r.out + r.err);
  REQUIRE(r.status == 0);
  for (const char* line : lines) CHECK(r.out.find(line) != std::string::npos);
}
}  // namespace

// The benchmark of the preview's interactive solve runs through, both solvers and both ways of
// making the coarsest level ready.
TEST_CASE("commands: bench preview solves a short drive", "[gpu][cli]") {
  check_bench_prints("bench preview --frames 2 --rounds 1", {"on the host (the prefetch, one thread):", "on the device (",
                                                             "factored (the host's)", "inverted (the device's)"});
}

// The real drawings of `rotowarp bench`: each case at two canvases, against the exact spline
// (untorn) and the converged solve, the larger held to the smaller.
TEST_CASE("commands: bench solves the real drawings at two sizes", "[gpu][cli]") {
  check_bench_prints("bench --no-solve --no-warp --drawing-sizes 64,128 --repeat 1",
                     {"expression ", "demo frame ", "expression, lips torn", "| default ", "| converged ", "exact spline: fit",
                      "default against 64 scaled, inside the curves' hull"});
}

// The benchmark of animate runs its three ways at a size and at 8K, printing every stage.
TEST_CASE("commands: bench animate renders a stored motion by stage", "[gpu][cli][animate]") {
  check_bench_prints("bench animate --sizes 64 --frames 2 --repeat 1 --frames-8k 1",
                     {"no pose, no fold guard", "--pose still (default)", "--pose follow", "fold guard", "encode",
                      "pose, expression and fold guard:", "7680x4320", "s a 7680x4320 frame"});
}

TEST_CASE("commands: bench track times both trackers and the keyframe alignment on both sides", "[gpu][cli][track]") {
  check_bench_prints("bench track --frames 3",
                     {"all on the CPU", "the region tracker (track's default)", "prepass (LK, RANSAC):",
                      "refine (keyframe):", "keyframe alignment of one frame (", "on the CPU, one thread:",
                      "on the device:"});
}
