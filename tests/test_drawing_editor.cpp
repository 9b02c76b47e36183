// The drawing editor of the preview (edit/drawing_editor.h): every edit and its undo and redo
// give back exactly the state before and after, a drag is one step, corners follow their points,
// names stay unique, and snapping moves a curve onto a known edge.
#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <stdexcept>

#include "drawing/drawing_io.h"
#include "edit/drawing_editor.h"
#include "io/user_error.h"
#include "snake_fixtures.h"
#include "temp_dir.h"

using namespace rw;
using Catch::Matchers::Contains;

namespace {

// "a": open, five points, corners at 1 and 3; "b": a closed square, a tear.
Drawing two_curves() {
  Drawing d;
  d.width = 100;
  d.height = 80;
  d.curves.push_back(Curve{"a", false, false, {{10, 10}, {20, 10}, {30, 15}, {40, 10}, {50, 10}}, {1, 3}});
  d.curves.push_back(Curve{"b", true, true, {{60, 40}, {80, 40}, {80, 60}, {60, 60}}, {}});
  return d;
}

bool same(const Drawing& x, const Drawing& y) {
  if (x.width != y.width || x.height != y.height || x.curves.size() != y.curves.size()) return false;
  for (size_t i = 0; i < x.curves.size(); ++i) {
    const Curve &a = x.curves[i], &b = y.curves[i];
    if (a.name != b.name || a.closed != b.closed || a.tear != b.tear || a.points != b.points || a.corners != b.corners)
      return false;
  }
  return true;
}

// The edit changes the drawing and the revision; undo gives back the state before, redo the
// state after, each exactly, selection included.
void check_undoable(DrawingEditor& e, const std::function<void()>& edit) {
  const Drawing before = e.drawing();
  const Selection selection_before = e.selection();
  const auto r0 = e.revision();
  edit();
  const Drawing after = e.drawing();
  const Selection selection_after = e.selection();
  CHECK_FALSE(same(before, after));
  CHECK(e.revision() != r0);
  REQUIRE(e.can_undo());
  CHECK_FALSE(e.can_redo());

  const auto r1 = e.revision();
  REQUIRE(e.undo());
  CHECK(same(e.drawing(), before));
  CHECK(e.selection() == selection_before);
  CHECK(e.revision() != r1);
  REQUIRE(e.can_redo());

  REQUIRE(e.redo());
  CHECK(same(e.drawing(), after));
  CHECK(e.selection() == selection_after);
  CHECK_FALSE(e.can_redo());
  REQUIRE(e.undo());
  CHECK(same(e.drawing(), before));
}

}  // namespace

TEST_CASE("drawing editor: every edit is undone and redone exactly", "[cpu][edit]") {
  DrawingEditor e(two_curves());
  e.select(1, 2);
  SECTION("add a curve") {
    check_undoable(e, [&] { CHECK(e.add_curve("lip_seam", false, true) == 2); });
    e.redo();
    const Curve& c = e.drawing().curves.back();
    CHECK((c.name == "lip_seam" && !c.closed && c.tear && c.points.empty()));
    CHECK(e.selection() == Selection{2, -1});
  }
  SECTION("rename") {
    check_undoable(e, [&] { e.rename_curve(0, "brow"); });
    e.redo();
    CHECK(e.drawing().curves[0].name == "brow");
  }
  SECTION("delete a curve") {
    check_undoable(e, [&] { e.delete_curve(0); });
    e.redo();
    REQUIRE(e.drawing().curves.size() == 1);
    CHECK(e.drawing().curves[0].name == "b");
    CHECK(e.selection() == Selection{0, 2});  // the selected curve moved down one
  }
  SECTION("set closed") { check_undoable(e, [&] { e.set_closed(0, true); }); }
  SECTION("set tear") { check_undoable(e, [&] { e.set_tear(1, false); }); }
  SECTION("append a point") {
    check_undoable(e, [&] { CHECK(e.add_point(0, {60, 12}) == 5); });
    e.redo();
    CHECK(e.drawing().curves[0].points.back() == glm::dvec2(60, 12));
    CHECK(e.selection() == Selection{0, 5});
  }
  SECTION("insert a point") {
    check_undoable(e, [&] { CHECK(e.insert_point(1, 0, {70, 40}) == 1); });
    e.redo();
    CHECK(e.drawing().curves[1].points[1] == glm::dvec2(70, 40));
    CHECK(e.drawing().curves[1].points.size() == 5);
  }
  SECTION("move a point") {
    check_undoable(e, [&] { e.move_point(0, 2, {30.25, 17.5}); });
    e.redo();
    CHECK(e.drawing().curves[0].points[2] == glm::dvec2(30.25, 17.5));
  }
  SECTION("delete a point") {
    check_undoable(e, [&] { e.delete_point(1, 2); });
    e.redo();
    CHECK(e.drawing().curves[1].points.size() == 3);
    CHECK(e.selection() == Selection{1, -1});  // the selected point is gone
  }
  SECTION("replace the drawing") {
    Drawing other;
    other.width = other.height = 32;
    other.curves.push_back(Curve{"dot", false, false, {{5, 5}}, {}});
    check_undoable(e, [&] { e.set_drawing(other); });
    e.redo();
    CHECK(same(e.drawing(), other));
    CHECK(e.selection() == Selection{});
  }
}

TEST_CASE("drawing editor: a drag of many moves is one undo step", "[cpu][edit]") {
  DrawingEditor e(two_curves());
  const Drawing before = e.drawing();
  auto revision = e.revision();
  e.begin_drag();
  CHECK(e.dragging());
  for (int k = 1; k <= 50; ++k) {
    e.move_point(0, 2, {30 + 0.5 * k, 15 + 0.25 * k});
    // The preview solves again on every move, so the effect follows the cursor.
    CHECK(e.revision() != revision);
    revision = e.revision();
  }
  e.end_drag();
  CHECK(e.drawing().curves[0].points[2] == glm::dvec2(55, 27.5));
  REQUIRE(e.undo());
  CHECK(same(e.drawing(), before));
  CHECK_FALSE(e.can_undo());
  REQUIRE(e.redo());
  CHECK(e.drawing().curves[0].points[2] == glm::dvec2(55, 27.5));

  SECTION("two drags are two steps") {
    e.begin_drag();
    e.move_point(0, 0, {1, 1});
    e.move_point(0, 0, {2, 2});
    e.end_drag();
    e.undo();
    CHECK(e.drawing().curves[0].points[0] == glm::dvec2(10, 10));
    CHECK(e.drawing().curves[0].points[2] == glm::dvec2(55, 27.5));
  }
  SECTION("a drag that moved nothing is no step") {
    e.begin_drag();
    e.end_drag();
    e.undo();
    CHECK(same(e.drawing(), before));
  }
  SECTION("another edit ends the drag") {
    e.begin_drag();
    e.move_point(0, 0, {1, 1});
    e.add_point(0, {70, 10});
    CHECK_FALSE(e.dragging());
    e.move_point(0, 0, {3, 3});  // not part of the drag any more: a step of its own
    e.undo();
    CHECK(e.drawing().curves[0].points[0] == glm::dvec2(1, 1));
    e.undo();
    CHECK(e.drawing().curves[0].points.size() == 5);
    CHECK(e.drawing().curves[0].points[0] == glm::dvec2(1, 1));
    e.undo();
    CHECK(e.drawing().curves[0].points[0] == glm::dvec2(10, 10));
  }
  SECTION("undo during a drag undoes the drag so far") {
    e.begin_drag();
    e.move_point(0, 0, {1, 1});
    e.move_point(0, 0, {2, 2});
    REQUIRE(e.undo());
    CHECK_FALSE(e.dragging());
    CHECK(e.drawing().curves[0].points[0] == glm::dvec2(10, 10));
    CHECK(e.drawing().curves[0].points[2] == glm::dvec2(55, 27.5));
  }
}

TEST_CASE("drawing editor: corners follow their points", "[cpu][edit]") {
  DrawingEditor e(two_curves());  // "a" has corners {1, 3}
  const auto corners = [&] { return e.drawing().curves[0].corners; };
  SECTION("inserting after a corner shifts the later ones") {
    e.insert_point(0, 1, {25, 12});
    CHECK(corners() == std::vector<int>{1, 4});
  }
  SECTION("inserting just before a corner shifts it") {
    e.insert_point(0, 0, {15, 10});
    CHECK(corners() == std::vector<int>{2, 4});
  }
  SECTION("inserting first shifts all") {
    e.insert_point(0, -1, {5, 10});
    CHECK(corners() == std::vector<int>{2, 4});
    CHECK(e.drawing().curves[0].points.front() == glm::dvec2(5, 10));
  }
  SECTION("appending shifts none") {
    e.add_point(0, {60, 10});
    CHECK(corners() == std::vector<int>{1, 3});
  }
  SECTION("deleting a corner drops it") {
    e.delete_point(0, 1);
    CHECK(corners() == std::vector<int>{2});
  }
  SECTION("deleting before the corners shifts them down") {
    e.delete_point(0, 0);
    CHECK(corners() == std::vector<int>{0, 2});
  }
  SECTION("deleting after the corners leaves them") {
    e.delete_point(0, 4);
    CHECK(corners() == std::vector<int>{1, 3});
  }
  SECTION("undo gives the corners back") {
    e.delete_point(0, 3);
    e.insert_point(0, 0, {15, 10});
    e.undo();
    e.undo();
    CHECK(corners() == std::vector<int>{1, 3});
  }
}

TEST_CASE("drawing editor: curve names stay unique and non-empty", "[cpu][edit]") {
  DrawingEditor e(two_curves());
  const auto revision = e.revision();
  try {
    e.add_curve("b");
    FAIL("a second curve named b was added");
  } catch (const UserError& err) {
    CHECK_THAT(err.what(), Contains("\"b\""));
  }
  CHECK_THROWS_AS(e.rename_curve(0, "b"), UserError);
  CHECK_THROWS_AS(e.add_curve(""), UserError);
  CHECK_THROWS_AS(e.rename_curve(1, ""), UserError);
  // A refused edit is no step and no revision.
  CHECK_FALSE(e.can_undo());
  CHECK(e.revision() == revision);
  CHECK(same(e.drawing(), two_curves()));

  // Renaming a curve to its own name, or setting a flag it has, changes nothing.
  e.rename_curve(0, "a");
  e.set_closed(1, true);
  e.set_tear(0, false);
  CHECK_FALSE(e.can_undo());
  CHECK(e.revision() == revision);

  // A name freed by a rename may be used again.
  e.rename_curve(0, "c");
  CHECK(e.add_curve("a") == 2);
}

TEST_CASE("drawing editor: selection follows deletions; bad indices are refused", "[cpu][edit]") {
  DrawingEditor e(two_curves());
  e.select(0, 3);
  e.delete_point(0, 1);
  CHECK(e.selection() == Selection{0, 2});
  e.delete_point(1, 0);  // another curve: no change
  CHECK(e.selection() == Selection{0, 2});
  e.delete_curve(0);
  CHECK(e.selection() == Selection{});

  DrawingEditor f(two_curves());
  CHECK_THROWS_AS(f.select(2), std::out_of_range);
  CHECK_THROWS_AS(f.select(0, 5), std::out_of_range);
  CHECK_THROWS_AS(f.move_point(0, 5, {0, 0}), std::out_of_range);
  CHECK_THROWS_AS(f.move_point(0, -1, {0, 0}), std::out_of_range);
  CHECK_THROWS_AS(f.delete_point(1, 4), std::out_of_range);
  CHECK_THROWS_AS(f.insert_point(0, 5, {0, 0}), std::out_of_range);
  CHECK_THROWS_AS(f.delete_curve(-1), std::out_of_range);
  CHECK_FALSE(f.can_undo());
  CHECK(f.find_curve("b") == 1);
  CHECK_FALSE(f.find_curve("z"));
}

TEST_CASE("drawing editor: undo and redo run out, a new edit forgets redo, old steps drop", "[cpu][edit]") {
  DrawingEditor e(two_curves());
  CHECK_FALSE(e.undo());
  CHECK_FALSE(e.redo());
  e.move_point(0, 0, {1, 1});
  e.move_point(0, 0, {2, 2});
  e.undo();
  REQUIRE(e.can_redo());
  e.move_point(0, 0, {3, 3});
  CHECK_FALSE(e.can_redo());

  DrawingEditor f(two_curves());
  for (size_t k = 0; k <= max_undo_steps; ++k) f.move_point(0, 0, {double(k), 0});
  size_t undone = 0;
  while (f.undo()) ++undone;
  CHECK(undone == max_undo_steps);
  CHECK(f.drawing().curves[0].points[0] == glm::dvec2(0, 0));  // the first move is forgotten
}

TEST_CASE("drawing editor: hit tests", "[cpu][edit]") {
  const DrawingEditor e(two_curves());
  SECTION("nearest point within the radius, inclusive") {
    const auto hit = e.nearest_point({21, 12}, 3);
    REQUIRE(hit);
    CHECK((hit->curve == 0 && hit->point == 1));
    CHECK(hit->distance == Approx(std::sqrt(5.0)));
    CHECK(e.nearest_point({20, 13}, 3));
    CHECK_FALSE(e.nearest_point({20, 13.01}, 3));
  }
  SECTION("the nearer of two curves' points wins") {
    const auto hit = e.nearest_point({57, 36}, 20);
    REQUIRE(hit);
    CHECK((hit->curve == 1 && hit->point == 0));
  }
  SECTION("nearest segment and its foot") {
    const auto hit = e.nearest_segment({15, 8}, 3);
    REQUIRE(hit);
    CHECK((hit->curve == 0 && hit->after == 0));
    CHECK(hit->foot == glm::dvec2(15, 10));
    CHECK(hit->distance == Approx(2));
    CHECK_FALSE(e.nearest_segment({15, 6.9}, 3));
  }
  SECTION("a closed curve's closing segment is after its last point") {
    const auto hit = e.nearest_segment({59, 50}, 3);
    REQUIRE(hit);
    CHECK((hit->curve == 1 && hit->after == 3));
    CHECK(hit->foot == glm::dvec2(60, 50));
  }
  SECTION("an open curve has no closing segment") {
    // 0.5 px from where a's closing segment would run, 4 px from its bump.
    CHECK_FALSE(e.nearest_segment({30, 10.5}, 3));
    DrawingEditor closed(two_curves());
    closed.set_closed(0, true);
    const auto hit = closed.nearest_segment({30, 10.5}, 3);
    REQUIRE(hit);
    CHECK((hit->curve == 0 && hit->after == 4));
  }
}

TEST_CASE("drawing editor: save and load through drawing_io", "[cpu][edit]") {
  const test::TempDir dir;
  DrawingEditor e(two_curves());
  e.move_point(1, 1, {81.5, 39.25});
  e.save(dir.file("x.drawing.json"));

  DrawingEditor f;
  f.load(dir.file("x.drawing.json"));
  CHECK(same(f.drawing(), e.drawing()));
  REQUIRE(f.undo());  // loading is a step
  CHECK(f.drawing().curves.empty());

  // What the reader would refuse is not written: an empty curve.
  e.add_curve("empty");
  CHECK_THROWS_AS(e.save(dir.file("y.drawing.json")), UserError);
  CHECK_THROWS_AS(f.load(dir.file("missing.drawing.json")), UserError);
  CHECK_FALSE(f.can_undo());
}

TEST_CASE("drawing editor: snap moves a curve onto the edge of the image", "[cpu][edit]") {
  const double cx = 64, cy = 64, r = 30;
  const Image image =
      test::shape_image(128, 128, [&](double x, double y) { return std::hypot(x - cx, y - cy) < r; }, 0, 1);
  const SnapOptions options;
  const EdgeImage edges = edge_image(image, snap_sigma(image, options));
  std::vector<glm::dvec2> edge, rough;
  for (int k = 0; k < 1000; ++k) edge.push_back({cx + r * std::cos(k * M_PI / 500), cy + r * std::sin(k * M_PI / 500)});
  for (int k = 0; k < 24; ++k) {
    const double t = k * M_PI / 12, rr = r + 4 + std::sin(3 * t);
    rough.push_back({cx + rr * std::cos(t), cy + rr * std::sin(t)});
  }
  Drawing d;
  d.width = d.height = 128;
  d.curves.push_back(Curve{"other", false, false, {{5, 5}, {20, 5}}, {}});
  d.curves.push_back(Curve{"disc", true, false, rough, {}});
  DrawingEditor e(d);
  e.select(1, 3);

  const auto far_from_edge = [&](const Curve& c) {
    double worst = 0;
    for (const glm::dvec2& p : c.points) worst = std::max(worst, test::distance_to_polyline(edge, p));
    return worst;
  };
  REQUIRE(far_from_edge(e.drawing().curves[1]) > 2.9);
  check_undoable(e, [&] {
    const SnapCurveReport rep = e.snap(1, edges, options);
    CHECK(rep.name == "disc");
    CHECK(rep.converged);
  });
  e.redo();
  CHECK(far_from_edge(e.drawing().curves[1]) < 1.0);
  CHECK(same(Drawing{128, 128, {e.drawing().curves[0]}}, Drawing{128, 128, {d.curves[0]}}));  // only that curve
  CHECK(e.selection() == Selection{1, -1});  // the point count changed

  Drawing smaller = d;
  smaller.width = 64;
  DrawingEditor f(smaller);
  CHECK_THROWS_AS(f.snap(1, edges, options), UserError);
  CHECK_FALSE(f.can_undo());
}
