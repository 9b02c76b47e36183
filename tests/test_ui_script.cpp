// The preview's --script format (edit/ui_script.h): a good script parsed into its actions, each
// kind of bad line refused with "FILE:LINE: what", and the drawing edits made by apply_edit.
#include <catch2/catch.hpp>

#include <cmath>
#include <stdexcept>
#include <string>

#include "drawing/drawing_io.h"
#include "edit/ui_script.h"
#include "snake_fixtures.h"
#include "temp_dir.h"
#include "user_error_check.h"

using namespace rw;

namespace {

std::vector<UiAction> parse(const std::string& text) { return parse_ui_script(text, "s.txt"); }

// The script's line 1 is `line`; it must be refused with a message holding `what`.
void require_bad_line(const std::string& line, const std::string& what) {
  INFO(line);
  test::require_user_error([&] { parse("# first\n\n" + line + "\nplay 1\n"); }, "s.txt:3", what);
}

Drawing face() {
  Drawing d;
  d.width = d.height = 128;
  d.curves.push_back(Curve{"mouth", false, false, {{40, 80}, {64, 90}, {88, 80}}, {}});
  d.curves.push_back(Curve{"left eye", true, false, {{40, 40}, {50, 35}, {60, 40}, {50, 45}}, {}});
  return d;
}

}  // namespace

TEST_CASE("ui script: a good script parses into its actions", "[cpu][edit]") {
  const std::vector<UiAction> a = parse(
      "# the preview's test\n"
      "load target_image assets/astronaut.png\n"
      "load target_drawing \"my drawings/a b.json\"   # quoted: a space\n"
      "\n"
      "  drag target mouth 1 64 95 64.5 96.25\t# two positions, one drag\n"
      "add_curve source \"lip \\\"seam\\\"\" tear closed\n"
      "set target mouth tear on\n"
      "insert_point target mouth 0 50 -1.5e1\n"
      "select target \"left eye\" 2\n"
      "play 10\n"
      "frame 0\n"
      "undo target\n"
      "snap source brow\n"
      "save motion out.motion.json\n"
      "screenshot out.png");
  REQUIRE(a.size() == 13);
  CHECK((a[0].kind == UiActionKind::load && a[0].what == UiFile::target_image && a[0].path == "assets/astronaut.png"));
  CHECK(a[0].line == 2);
  CHECK(a[0].where() == "s.txt:2");
  CHECK((a[1].what == UiFile::target_drawing && a[1].drawing == UiDrawing::target));
  CHECK(a[1].path == "my drawings/a b.json");
  CHECK((a[2].kind == UiActionKind::drag && a[2].drawing == UiDrawing::target && a[2].curve == "mouth"));
  CHECK(a[2].point == 1);
  CHECK(a[2].positions == std::vector<glm::dvec2>{{64, 95}, {64.5, 96.25}});
  CHECK(a[2].line == 5);
  CHECK((a[3].kind == UiActionKind::add_curve && a[3].drawing == UiDrawing::source));
  CHECK(a[3].curve == "lip \"seam\"");
  CHECK((a[3].closed && a[3].tear));
  CHECK((a[4].kind == UiActionKind::set_flag && a[4].flag == UiFlag::tear && a[4].on));
  CHECK((a[5].kind == UiActionKind::insert_point && a[5].point == 0));
  CHECK(a[5].positions == std::vector<glm::dvec2>{{50, -15}});
  CHECK((a[6].kind == UiActionKind::select && a[6].curve == "left eye" && a[6].point == 2));
  CHECK((a[7].kind == UiActionKind::play && a[7].count == 10));
  CHECK((a[8].kind == UiActionKind::frame && a[8].count == 0));
  CHECK((a[9].kind == UiActionKind::undo && a[9].drawing == UiDrawing::target));
  CHECK((a[10].kind == UiActionKind::snap && a[10].curve == "brow"));
  CHECK((a[11].kind == UiActionKind::save && a[11].what == UiFile::motion));
  CHECK((a[12].kind == UiActionKind::screenshot && a[12].path == "out.png" && a[12].line == 15));

  CHECK(parse("").empty());
  CHECK(parse("# nothing\n\n   \r\n").empty());
  CHECK(parse("select target mouth")[0].point == -1);
}

TEST_CASE("ui script: each kind of bad line is refused with its file and line", "[cpu][edit]") {
  require_bad_line("wiggle target mouth", "unknown action \"wiggle\"");
  require_bad_line("Play 3", "unknown action \"Play\"");
  require_bad_line("drag target mouth 1 64", "drag takes WHICH CURVE POINT X Y [X Y ...], not 4 words");
  require_bad_line("drag target mouth 1 64 95 70", "an X without its Y");
  require_bad_line("undo", "undo takes WHICH, not 0 words");
  require_bad_line("play 1 2", "play takes N, not 2 words");
  require_bad_line("screenshot", "screenshot takes FILE");
  require_bad_line("drag target mouth 1 sixty 95", "X \"sixty\" is not a number");
  require_bad_line("drag target mouth 1 64 95px", "Y \"95px\" is not a number");
  require_bad_line("add_point target mouth 1,5 2", "X \"1,5\" is not a number");
  require_bad_line("drag target mouth 1 nan 95", "X \"nan\" is not a finite number");
  require_bad_line("drag target mouth 1 64 -inf", "Y \"-inf\" is not a finite number");
  require_bad_line("drag target mouth 1 64 infinity", "not a finite number");
  require_bad_line("add_point target mouth 1e999 2", "X \"1e999\" is out of range");
  require_bad_line("drag target mouth -1 64 95", "POINT \"-1\" is not a whole number from 0");
  require_bad_line("delete_point target mouth 1.5", "POINT \"1.5\" is not a whole number from 0");
  require_bad_line("select target mouth 99999999999", "POINT \"99999999999\" is too large");
  require_bad_line("play 0", "N \"0\" is not a whole number from 1");
  require_bad_line("frame x", "N \"x\" is not a whole number from 0");
  require_bad_line("drag both mouth 1 64 95", "\"both\": WHICH must be source or target");
  require_bad_line("load picture a.png", "load what?");
  require_bad_line("save video a.mp4", "save what?");
  require_bad_line("set target mouth open on", "set takes closed or tear");
  require_bad_line("set target mouth tear yes", "expected on or off");
  require_bad_line("add_curve target lip open", "add_curve takes closed and tear");
  require_bad_line("add_curve target lip tear tear", "tear twice");
  require_bad_line("load motion \"a.json", "a quote is not closed");
  require_bad_line("load motion \"a\\n.json\"", "a backslash must come before");
  require_bad_line("load motion \"a\"b", "a closing quote must end its word");
  require_bad_line("load motion a\"b\"", "a quote may only start a word");
  // A name that breaks the line is shown escaped, so the message stays one line.
  require_bad_line("wig\x01gle", "unknown action \"wig\\u0001gle\"");
}

TEST_CASE("ui script: read from a file, or refused naming it", "[cpu][edit]") {
  const test::TempDir dir;
  const std::string path = dir.write("s.txt", "play 2\nscreenshot o.png\n");
  const std::vector<UiAction> a = read_ui_script(path);
  REQUIRE(a.size() == 2);
  CHECK(a[1].where() == path + ":2");
  test::require_user_error([&] { read_ui_script(dir.file("missing.txt")); }, dir.file("missing.txt"), "");
  const std::string bad = dir.write("bad.txt", "play 2\r\nplay two\r\n");
  test::require_user_error([&] { read_ui_script(bad); }, bad + ":2", "N \"two\"");
}

TEST_CASE("ui script: apply_edit makes the drawing edits on the drawing named", "[cpu][edit]") {
  DrawingEditor source(face()), target(face());
  const auto run = [&](const std::string& text) {
    for (const UiAction& a : parse(text))
      if (is_drawing_edit(a)) apply_edit(a, source, target);
  };
  run("drag target mouth 1 64 95 64 100 64.5 101\n"
      "add_curve target seam tear\n"
      "add_point target seam 45 85\n"
      "add_point target seam 83 85\n"
      "insert_point target seam 0 64 88\n"
      "set target \"left eye\" closed off\n"
      "rename target \"left eye\" eye_l\n"
      "select target mouth 2\n"
      "play 3\n");
  // Nothing on the source.
  CHECK_FALSE(source.can_undo());
  CHECK(source.drawing().curves[0].points == face().curves[0].points);
  const Drawing& t = target.drawing();
  REQUIRE(t.curves.size() == 3);
  CHECK(t.curves[0].points[1] == glm::dvec2(64.5, 101));
  CHECK((t.curves[1].name == "eye_l" && !t.curves[1].closed));
  CHECK((t.curves[2].name == "seam" && t.curves[2].tear && !t.curves[2].closed));
  CHECK(t.curves[2].points == std::vector<glm::dvec2>{{45, 85}, {64, 88}, {83, 85}});
  CHECK(target.selection() == Selection{0, 2});

  // The three-position drag is one step: seven undos (two rename/set, three points, the curve,
  // the drag) give back the drawing the script started from.
  run("undo target\nundo target\nundo target\nundo target\nundo target\nundo target\n");
  CHECK(target.drawing().curves[0].points[1] == glm::dvec2(64.5, 101));
  run("undo target");
  CHECK(target.drawing().curves[0].points[1] == glm::dvec2(64, 90));
  CHECK_FALSE(target.can_undo());
  run("redo target\ndelete_point source mouth 0\ndelete_curve source \"left eye\"");
  CHECK(target.drawing().curves[0].points[1] == glm::dvec2(64.5, 101));
  REQUIRE(source.drawing().curves.size() == 1);
  CHECK(source.drawing().curves[0].points.size() == 2);
}

TEST_CASE("ui script: apply_edit refuses unknown curves and points naming the line", "[cpu][edit]") {
  DrawingEditor source(face()), target(face());
  const auto refused = [&](const std::string& line, const std::string& what) {
    INFO(line);
    const UiAction a = parse("\n" + line).at(0);
    test::require_user_error([&] { apply_edit(a, source, target); }, "s.txt:2", what);
  };
  refused("drag target nose 0 1 1", "target has no curve named \"nose\"");
  refused("select source \"left\" 0", "source has no curve named \"left\"");
  refused("drag target mouth 3 1 1", "\"mouth\" has 3 points, no point 3");
  refused("select target mouth 3", "no point 3");
  refused("delete_point target \"left eye\" 4", "\"left eye\" has 4 points, no point 4");
  refused("insert_point target mouth 7 1 1", "no point 7");
  refused("add_curve target mouth", "there is already a curve named \"mouth\"");
  refused("rename target mouth \"left eye\"", "there is already a curve named \"left eye\"");
  refused("snap target mouth", "no image is loaded");
  refused("load source_drawing missing.drawing.json", "missing.drawing.json");
  CHECK_FALSE(source.can_undo());
  CHECK_FALSE(target.can_undo());

  for (const char* line : {"play 2", "frame 1", "screenshot a.png", "load motion a.json", "load video a.mp4",
                           "load target_image a.png", "save motion a.json"}) {
    const UiAction a = parse(line).at(0);
    CHECK_FALSE(is_drawing_edit(a));
    CHECK_THROWS_AS(apply_edit(a, source, target), std::invalid_argument);
  }
}

TEST_CASE("ui script: apply_edit loads, saves and snaps the drawing named", "[cpu][edit]") {
  const test::TempDir dir;
  write_drawing(dir.file("face.drawing.json"), face());
  DrawingEditor source, target;
  const auto run = [&](const std::string& text, const EdgeImage* target_edges = nullptr) {
    for (const UiAction& a : parse_ui_script(text, "s.txt")) apply_edit(a, source, target, nullptr, target_edges);
  };
  run("load target_drawing \"" + dir.file("face.drawing.json") + "\"\n"
      "drag target mouth 0 41 81\n"
      "save target_drawing \"" + dir.file("out.drawing.json") + "\"\n");
  CHECK(source.drawing().curves.empty());
  const Drawing saved = read_drawing(dir.file("out.drawing.json"));
  CHECK(saved.curves[0].points[0] == glm::dvec2(41, 81));
  CHECK(saved.curves[1].points == face().curves[1].points);

  // The eye, 5 px outside a disc of radius 20, snaps onto its edge.
  const Image image =
      test::shape_image(128, 128, [](double x, double y) { return std::hypot(x - 50, y - 40) < 20; }, 0, 1);
  const EdgeImage edges = edge_image(image, snap_sigma(image, SnapOptions{}));
  run("drag target \"left eye\" 0 25 40\ndrag target \"left eye\" 1 50 15\n"
      "drag target \"left eye\" 2 75 40\ndrag target \"left eye\" 3 50 65\n"
      "snap target \"left eye\"",
      &edges);
  const Curve& eye = target.drawing().curves[1];
  CHECK(eye.points.size() > 4);  // resampled, as `rotowarp snap` does
  for (const glm::dvec2& p : eye.points) CHECK(std::abs(glm::length(p - glm::dvec2(50, 40)) - 20) < 1.0);
}

TEST_CASE("ui script: resize takes a width and a height", "[cpu][edit]") {
  const std::vector<UiAction> a = parse_ui_script("resize 1100 640\n", "r.txt");
  REQUIRE(a.size() == 1);
  CHECK(a[0].kind == UiActionKind::resize);
  CHECK(a[0].count == 1100);
  CHECK(a[0].point == 640);
  CHECK_FALSE(is_drawing_edit(a[0]));
  CHECK_THROWS_AS(parse_ui_script("resize 0 640\n", "r.txt"), UserError);
  CHECK_THROWS_AS(parse_ui_script("resize 1100\n", "r.txt"), UserError);
}
