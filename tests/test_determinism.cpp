// The same inputs and settings give the same bytes on every run on the same device: every
// command that writes something is run twice, each time in a process of its own, and every
// file it wrote is compared byte for byte. The second run has lavapipe's rasteriser threads
// set to one (LP_NUM_THREADS=1; other devices ignore it), so that a result which depended on
// how the device schedules its invocations (a race, a float sum in the order threads finish)
// would show as a difference.
#include <catch2/catch.hpp>

#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <string>

#include "animate_fixtures.h"
#include "cli_sandbox.h"
#include "drawing/drawing_io.h"
#include "image/image_io.h"
#include "square_clip.h"

using namespace rw;
using test::Run;
using test::Sandbox;
using test::run_rotowarp;

namespace {

// Every file under `dir` (hidden ones too), by its path below it, with its bytes.
std::map<std::string, std::string> files_under(const test::fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : test::fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    std::ifstream in(e.path(), std::ios::binary);
    files[test::fs::relative(e.path(), dir).string()] = std::string(std::istreambuf_iterator<char>(in), {});
  }
  return files;
}

// Runs `args(folder)` into the folders one/ and two/ of the sandbox and checks that they hold the
// same files with the same bytes, `expected` files at least.
void check_twice_the_same(const Sandbox& box, const std::function<std::string(const std::string&)>& args, size_t expected) {
  for (const char* folder : {"one", "two"}) {
    test::fs::remove_all(box.path(folder));
    test::fs::create_directories(box.path(folder));
  }
  const Run first = run_rotowarp(box, args(box.path("one")));
  INFO(first.err);
  REQUIRE(first.status == 0);
  const Run second = run_rotowarp(box, args(box.path("two")), "LP_NUM_THREADS=1");
  INFO(second.err);
  REQUIRE(second.status == 0);
  const auto one = files_under(box.path("one")), two = files_under(box.path("two"));
  CHECK(one.size() >= expected);
  REQUIRE(one.size() == two.size());
  for (const auto& [name, bytes] : one) {
    INFO(name);
    REQUIRE(two.count(name) == 1);
    CHECK(bytes.size() == two.at(name).size());
    CHECK(bytes == two.at(name));
  }
}

const std::string kAssets = ROTOWARP_ASSETS;

}  // namespace

TEST_CASE("determinism: `snap` writes the same drawing and overlay every run", "[gpu][cli][determinism]") {
  Sandbox box;
  check_twice_the_same(
      box,
      [&](const std::string& dir) {
        return "snap --image " + kAssets + "/astronaut.png --drawing " + kAssets + "/astronaut_rough.drawing.json -o " +
               dir + "/snapped.drawing.json --overlay " + dir + "/overlay.png";
      },
      2);
}

// A small clip: an 8 px square moving right 2 px a frame over a background changing colour
// (tests/square_clip.h), tracked from a drawing of the square's outline and its top edge.
TEST_CASE("determinism: `track` writes the same motion and overlay every run", "[gpu][cli][determinism]") {
  Sandbox box;
  const test::SquareClip clip{40, 2, {40, 60, 80}, {6, 3, -4}};
  test::fs::create_directories(box.path("clip"));
  for (int k = 0; k < 5; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "clip/%04d.png", k);
    save_png(box.path(name), clip.frame(96, 64, k));
  }
  const double x0 = clip.square_x(0) - 0.5, y0 = test::SquareClip::y - 0.5;
  Drawing d{96, 64, {}};
  d.curves.push_back({"outline", true, false, {{x0, y0}, {x0 + 4, y0}, {x0 + 8, y0}, {x0 + 8, y0 + 4}, {x0 + 8, y0 + 8},
                                                {x0 + 4, y0 + 8}, {x0, y0 + 8}, {x0, y0 + 4}}, {}});
  d.curves.push_back({"top", false, false, {{x0 - 3, y0 - 2}, {x0 + 4, y0 - 2}, {x0 + 11, y0 - 2}}, {}});
  write_drawing(box.path("square.drawing.json"), d);
  for (const std::string extra : {"", " --method thesis", " --method thesis --refine"}) {
    INFO("track" << extra);
    check_twice_the_same(
        box,
        [&](const std::string& dir) {
          return "track --video " + box.path("clip") + " --drawing " + box.path("square.drawing.json") + " -o " + dir +
                 "/out.motion.json --overlay " + dir + "/overlay" + extra;
        },
        6);
  }
}

TEST_CASE("determinism: `retarget` writes the same motion every run", "[cpu][cli][determinism]") {
  Sandbox box;
  test::write_test_motion(box, 4);
  check_twice_the_same(
      box,
      [&](const std::string& dir) {
        return "retarget --motion " + box.path("m.motion.json") + " --source " + test::kFaceDrawing + " --target " +
               kAssets + "/cat.drawing.json --ignore-unmatched -o " + dir + "/cat.motion.json";
      },
      1);
}

TEST_CASE("determinism: `warp` writes the same image and flow every run", "[gpu][cli][determinism]") {
  Sandbox box;
  check_twice_the_same(
      box,
      [&](const std::string& dir) {
        return "warp --image " + test::kFace + " --from " + test::kFaceDrawing + " --to " + kAssets +
               "/astronaut_surprised.drawing.json -o " + dir + "/out.png --flow-out " + dir + "/out.flo";
      },
      2);
}

TEST_CASE("determinism: `animate` writes the same frames, records and contact sheet every run", "[gpu][cli][determinism]") {
  Sandbox box;
  test::write_test_motion(box, 4);
  check_twice_the_same(
      box,
      [&](const std::string& dir) {
        // An absolute path in the sandbox's path() is that path.
        return test::animate_args(box, dir + "/frames", " --scale 0.5 --contact-sheet " + dir + "/sheet.png -q");
      },
      4 + 4 + 1);
}
