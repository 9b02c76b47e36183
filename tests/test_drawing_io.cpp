#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>

#include "temp_dir.h"
#include "drawing/drawing_io.h"
#include "io/user_error.h"

namespace fs = std::filesystem;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

using rw::test::TempDir;

namespace {

// A fresh directory per test, removed with everything in it afterwards.
std::string header(int w = 512, int h = 512) {
  return R"({"format": "rotowarp.drawing/1", "width": )" + std::to_string(w) + R"(, "height": )" + std::to_string(h) +
         ", ";
}

// A drawing whose curves are `curves` (the JSON text of the array's contents).
std::string with_curves(const std::string& curves) { return header() + R"("curves": [)" + curves + "]}"; }

std::string points_text(std::size_t n) {
  std::string s = "[";
  for (std::size_t i = 0; i < n; ++i) s += (i == 0 ? "[1,1]" : ",[1,1]");
  return s + "]";
}

// The message must be one line that starts with the file and holds `place`.
void require_rejected(const std::string& path, const std::string& place) {
  try {
    rw::read_drawing(path);
    FAIL("accepted a drawing that should be rejected for: " << place);
  } catch (const rw::UserError& e) {
    const std::string what = e.what();
    INFO(what);
    CHECK_THAT(what, StartsWith(path + ": ") && Contains(place));
    CHECK(what.find('\n') == std::string::npos);
  }
}

rw::Drawing sample_drawing() {
  rw::Drawing d;
  d.width = 640;
  d.height = 480;
  d.curves.push_back({"mouth", true, false, {{231.5, 300.0}, {250.0, 290.5}, {1.0 / 3.0, 0.1}, {-0.5, 2e-9}}});
  d.curves.push_back({"lip_seam", false, true, {{10, 20}, {639.999999999, 479.0000000001}, {-640, 960}}});
  d.curves.push_back({"nose tip \"quoted\"\n", false, false, {{320.25, 240.125}}});
  return d;
}

}  // namespace

TEST_CASE("drawing round trip is exact", "[cpu]") {
  TempDir dir;
  const std::string path = dir.file("face.drawing.json");
  const rw::Drawing d = sample_drawing();
  rw::write_drawing(path, d);
  const rw::Drawing back = rw::read_drawing(path);
  REQUIRE(back.width == d.width);
  REQUIRE(back.height == d.height);
  REQUIRE(back.curves.size() == d.curves.size());
  for (std::size_t i = 0; i < d.curves.size(); ++i) {
    CHECK(back.curves[i].name == d.curves[i].name);
    CHECK(back.curves[i].closed == d.curves[i].closed);
    CHECK(back.curves[i].tear == d.curves[i].tear);
    CHECK(back.curves[i].points == d.curves[i].points);
  }
  CHECK(dir.entries() == 1);
}

TEST_CASE("drawing writer writes closed always and tear only when set", "[cpu]") {
  TempDir dir;
  const std::string path = dir.file("face.drawing.json");
  rw::write_drawing(path, sample_drawing());
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  const std::string s = text.str();
  CHECK(s.find(R"("format": "rotowarp.drawing/1")") != std::string::npos);
  std::size_t closed = 0, tear = 0;
  for (std::size_t at = s.find("\"closed\""); at != std::string::npos; at = s.find("\"closed\"", at + 1)) ++closed;
  for (std::size_t at = s.find("\"tear\""); at != std::string::npos; at = s.find("\"tear\"", at + 1)) ++tear;
  CHECK(closed == 3);
  CHECK(tear == 1);
}

TEST_CASE("drawing flags default to false and find looks curves up by name", "[cpu]") {
  const rw::Drawing d = rw::parse_drawing(with_curves(R"({"name": "a", "points": [[1, 2], [3, 4.5]]},
                                                         {"name": "b", "closed": true, "points": [[0,0],[1,0],[0,1]]})"),
                                          "x.drawing.json");
  REQUIRE(d.curves.size() == 2);
  CHECK_FALSE(d.curves[0].closed);
  CHECK_FALSE(d.curves[0].tear);
  CHECK(d.curves[0].points[1] == glm::dvec2(3, 4.5));
  REQUIRE(d.find("b") != nullptr);
  CHECK(d.find("b")->closed);
  CHECK(d.find("c") == nullptr);
}

TEST_CASE("drawing points slightly outside the image are legal", "[cpu]") {
  const rw::Drawing d =
      rw::parse_drawing(with_curves(R"({"name": "a", "points": [[-10, 600], [-512, -512], [1024, 1024]]})"), "x");
  CHECK(d.curves[0].points[0] == glm::dvec2(-10, 600));
}

TEST_CASE("drawing reader rejects unreadable and oversized files", "[cpu]") {
  TempDir dir;
  require_rejected(dir.file("missing.drawing.json"), "cannot read");
  const std::string big = dir.file("big.drawing.json");
  { std::ofstream(big) << " "; }
  fs::resize_file(big, rw::max_drawing_file_bytes + 1);  // sparse: costs no disk or time
  require_rejected(big, "over the limit of 67108864");
}

TEST_CASE("drawing reader rejects malformed JSON with its byte position", "[cpu]") {
  TempDir dir;
  require_rejected(dir.write("a.json", R"({"format": "rotowarp.drawing/1", "width": })"), "not valid JSON at byte 43");
  require_rejected(dir.write("b.json", ""), "not valid JSON at byte");
  require_rejected(dir.write("c.json", with_curves(R"({"name": "a", "points": [[NaN, 1]]})")), "not valid JSON");
  require_rejected(dir.write("d.json", with_curves(R"({"name": "a", "points": [[1e999, 1]]})")), "1e999");
}

TEST_CASE("drawing reader limits nesting depth to 64", "[cpu]") {
  TempDir dir;
  // The top-level object is depth 1, so 63 arrays inside it reach 64 exactly.
  const std::string ok = header() + R"("extra": )" + std::string(63, '[') + std::string(63, ']') + R"(, "curves": []})";
  CHECK(rw::parse_drawing(ok, "ok.json").curves.empty());
  const std::string deep =
      header() + R"("extra": )" + std::string(64, '[') + std::string(64, ']') + R"(, "curves": []})";
  require_rejected(dir.write("deep.json", deep), "nested more than 64 deep");
  require_rejected(dir.write("deeper.json", std::string(100000, '[') + std::string(100000, ']')),
                   "nested more than 64");
}

TEST_CASE("drawing reader rejects a wrong header", "[cpu]") {
  TempDir dir;
  const std::string tail = R"(, "curves": []})";
  require_rejected(dir.write("0.json", "[1, 2]"), "the top level is an array, not an object");
  require_rejected(dir.write("1.json", R"({"width": 512, "height": 512, "curves": []})"), "format: missing");
  require_rejected(
      dir.write("2.json", R"({"format": "rotowarp.drawing/2", "width": 512, "height": 512, "curves": []})"),
      R"(format: "rotowarp.drawing/2" is not "rotowarp.drawing/1")");
  require_rejected(dir.write("3.json", R"({"format": 1, "width": 512, "height": 512, "curves": []})"),
                   "format: 1 is not");
  require_rejected(dir.write("4.json", R"({"format": "rotowarp.drawing/1", "height": 512, "curves": []})"),
                   "width: missing");
  require_rejected(dir.write("5.json", R"({"format": "rotowarp.drawing/1", "width": 512})"), "height: missing");
  const std::string fmt = R"({"format": "rotowarp.drawing/1", )";
  require_rejected(dir.write("6.json", fmt + R"("width": 512.5, "height": 512)" + tail), "width: not an integer");
  require_rejected(dir.write("7.json", fmt + R"("width": "512", "height": 512)" + tail), "width: not an integer");
  require_rejected(dir.write("8.json", fmt + R"("width": 0, "height": 512)" + tail), "width: 0 is not in [1, 32768]");
  require_rejected(dir.write("9.json", fmt + R"("width": 32769, "height": 512)" + tail), "width: 32769 is not in");
  require_rejected(dir.write("10.json", fmt + R"("width": 512, "height": -3)" + tail), "height: -3 is not in");
  require_rejected(dir.write("11.json", fmt + R"("width": 18446744073709551615, "height": 512)" + tail), "width: ");
  require_rejected(dir.write("12.json", header()), "not valid JSON");
  require_rejected(dir.write("13.json", header() + R"("x": 1})"), "curves: missing");
  require_rejected(dir.write("14.json", header() + R"("curves": {}})"), "curves: not an array");
  CHECK(rw::parse_drawing(fmt + R"("width": 32768, "height": 1)" + tail, "x").width == 32768);
}

TEST_CASE("drawing reader rejects bad curves and names the place", "[cpu]") {
  TempDir dir;
  int n = 0;
  const auto reject = [&](const std::string& curves, const std::string& place) {
    require_rejected(dir.write(std::to_string(n++) + ".json", with_curves(curves)), place);
  };
  const std::string ok = R"({"name": "ok", "points": [[1, 2]]}, )";
  reject(ok + "3", "curves[1]: not an object");
  reject(ok + R"({"points": [[1, 2]]})", "curves[1].name: missing");
  reject(ok + R"({"name": "", "points": [[1, 2]]})", "curves[1].name: empty");
  reject(ok + R"({"name": 7, "points": [[1, 2]]})", "curves[1].name: not a string");
  reject(ok + R"({"name": "a", "points": [[1, 2]]}, {"name": "ok", "points": [[1, 2]]})",
         R"(curves[2] ("ok"): duplicate name, also the name of curves[0])");
  reject(ok + R"({"name": "a", "closed": "yes", "points": [[1, 2]]})", R"(curves[1] ("a").closed: not true or false)");
  reject(ok + R"({"name": "a", "tear": 1, "points": [[1, 2]]})", R"(curves[1] ("a").tear: not true or false)");
  reject(ok + R"({"name": "a"})", R"(curves[1] ("a").points: missing)");
  reject(ok + R"({"name": "a", "points": {}})", R"(curves[1] ("a").points: not an array)");
  reject(ok + R"({"name": "a", "points": []})", R"(curves[1] ("a").points: no points)");
  reject(ok + R"({"name": "a", "points": [[1, 2], [1, 2, 3]]})", R"(curves[1] ("a").points[1]: not an [x, y] pair)");
  reject(ok + R"({"name": "a", "points": [[1, 2], 5]})", R"(curves[1] ("a").points[1]: not an [x, y] pair)");
  reject(ok + R"({"name": "a", "points": [[1, 2], [1, "2"]]})", R"(curves[1] ("a").points[1][1]: not a number)");
  reject(ok + R"({"name": "a", "points": [[1, 2], [1, null]]})", R"(curves[1] ("a").points[1][1]: not a number)");
  reject(ok + R"({"name": "a", "points": [[1, 2], [1025, 2]]})",
         R"(curves[1] ("a").points[1][0]: 1025 is far outside)");
  reject(ok + R"({"name": "a", "points": [[1, 2], [-513, 2]]})",
         R"(curves[1] ("a").points[1][0]: -513 is far outside)");
  reject(ok + R"({"name": "a", "points": [[1, 2], [3, 1024.5]]})",
         R"(curves[1] ("a").points[1][1]: 1024.5 is far outside)");
  reject(ok + R"({"name": "a", "closed": true, "points": [[1, 2], [3, 4]]})",
         R"(curves[1] ("a"): a closed curve needs at least 3 points, it has 2)");
  reject(ok + R"({"name": "a", "points": )" + points_text(100001) + "}",
         R"(curves[1] ("a").points: 100001 points, over the limit of 100000 in one curve)");
}

TEST_CASE("drawing names stay one line in messages", "[cpu]") {
  TempDir dir;
  require_rejected(
      dir.write("n.json", with_curves(R"({"name": "a\nb", "points": [[1, 2]]}, {"name": "a\nb", "points": [[1, 2]]})")),
      R"(curves[1] ("a\nb"): duplicate name)");
}

TEST_CASE("drawing writer refuses what the reader would reject and leaves no file", "[cpu]") {
  TempDir dir;
  const std::string path = dir.file("out.drawing.json");
  rw::Drawing d = sample_drawing();
  d.curves[1].points[1].y = std::numeric_limits<double>::quiet_NaN();
  REQUIRE_THROWS_WITH(
      rw::write_drawing(path, d),
      StartsWith(path + ": ") && Contains(R"(curves[1] ("lip_seam").points[1][1]: not a finite number)"));
  CHECK_FALSE(fs::exists(path));
  CHECK(dir.entries() == 0);

  d = sample_drawing();
  d.curves[1].name = "mouth";
  REQUIRE_THROWS_WITH(rw::write_drawing(path, d), StartsWith(path + ": ") && Contains("duplicate name"));
  d = sample_drawing();
  d.width = 0;
  REQUIRE_THROWS_WITH(rw::write_drawing(path, d), StartsWith(path + ": ") && Contains("width: 0"));
  d = sample_drawing();
  d.curves[0].name = "\xff";
  REQUIRE_THROWS_WITH(rw::write_drawing(path, d),
                      StartsWith(path + ": ") && Contains("curves[0].name: not valid UTF-8"));
  CHECK(dir.entries() == 0);

  // A failed write leaves the file already there as it was.
  rw::write_drawing(path, sample_drawing());
  d = sample_drawing();
  d.curves[0].points.clear();
  REQUIRE_THROWS_AS(rw::write_drawing(path, d), rw::UserError);
  CHECK(rw::read_drawing(path).curves[0].points.size() == 4);
  CHECK(dir.entries() == 1);

  const std::string nowhere = (dir.path / "no_such_dir" / "x.drawing.json").string();
  REQUIRE_THROWS_WITH(rw::write_drawing(nowhere, sample_drawing()), StartsWith(nowhere + ": "));
  CHECK_FALSE(fs::exists(nowhere));
}

// The reader shares this check; a test through the reader would parse 6 MB of JSON, too slow here.
TEST_CASE("drawing writer limits points per drawing without writing", "[cpu]") {
  TempDir dir;
  const std::string path = dir.file("many.drawing.json");
  rw::Drawing d;
  d.width = d.height = 100;
  for (int i = 0; i < 11; ++i)  // append: gcc 12 at -O3 warns falsely on "c" + std::string
    d.curves.push_back({std::string("c").append(std::to_string(i)), false, false, std::vector<glm::dvec2>(100000)});
  REQUIRE_THROWS_WITH(rw::write_drawing(path, d), StartsWith(path + ": ") && Contains("over the limit of 1000000"));
  CHECK(dir.entries() == 0);
}

TEST_CASE("check_same_canvas names both sizes", "[cpu]") {
  rw::Drawing d;
  d.width = 512;
  d.height = 256;
  CHECK_NOTHROW(rw::check_same_canvas(d, 512, 256, "face.drawing.json"));
  REQUIRE_THROWS_WITH(rw::check_same_canvas(d, 640, 480, "face.drawing.json"),
                      "face.drawing.json: drawing is 512x256 but the image is 640x480");
  REQUIRE_THROWS_AS(rw::check_same_canvas(d, 512, 257, "x"), rw::UserError);
}

TEST_CASE("drawing corners round-trip and are checked", "[cpu]") {
  TempDir dir;
  rw::Drawing d;
  d.width = d.height = 64;
  d.curves.push_back({"square", true, false, {{10, 10}, {20, 10}, {20, 20}, {10, 20}}, {0, 2}});
  d.curves.push_back({"line", false, false, {{1, 1}, {5, 5}}, {}});
  rw::write_drawing(dir.file("c.json"), d);
  const rw::Drawing back = rw::read_drawing(dir.file("c.json"));
  CHECK(back.curves[0].corners == std::vector<int>{0, 2});
  CHECK(back.curves[1].corners.empty());
  int n = 0;
  const auto reject = [&](const std::string& curves, const std::string& place) {
    require_rejected(dir.write(std::to_string(n++) + ".json", with_curves(curves)), place);
  };
  const std::string pts = R"("points": [[1, 2], [3, 4], [5, 6]])";
  reject(R"({"name": "a", "corners": 1, )" + pts + "}", R"(curves[0] ("a").corners: not an array)");
  reject(R"({"name": "a", "corners": [1.5], )" + pts + "}", R"(curves[0] ("a").corners[0]: not an integer)");
  reject(R"({"name": "a", "corners": [3], )" + pts + "}", R"(curves[0] ("a").corners[0]: 3 is not a point index)");
  reject(R"({"name": "a", "corners": [2, 1], )" + pts + "}", R"(curves[0] ("a").corners[1]: corner indices must be ascending)");
  reject(R"({"name": "a", "corners": [0, 1, 2, 2], )" + pts + "}", R"(curves[0] ("a").corners: more corners than points)");
}
