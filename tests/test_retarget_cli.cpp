// The `rotowarp retarget` command as a user meets it: a human face's motion onto a cat drawing
// of her eyes and nose; bad input refused with one line and no motion file.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "cli_sandbox.h"
#include "drawing/drawing_io.h"
#include "retarget/head_follow.h"

using namespace rw;
using test::Run;
using test::Sandbox;
using test::run_rotowarp;

namespace {

constexpr int kFrames = 5;

// The astronaut's drawing through a known smooth motion, as a tracker would write it: the
// head drifts right and down, the eyes close toward their middle line (to 40 % of their height
// at the last frame), the lower lip drops.
Motion astronaut_motion() {
  const Drawing d = read_drawing(ROTOWARP_ASSETS "/astronaut.drawing.json");
  Motion m;
  m.width = d.width;
  m.height = d.height;
  m.fps = 24;
  for (int k = 0; k < kFrames; ++k) {
    MotionFrame f;
    f.index = k;
    const double t = double(k) / (kFrames - 1);
    for (const Curve& c : d.curves) {
      Curve moved;
      moved.name = c.name;
      double middle = 0;
      for (const glm::dvec2& p : c.points) middle += p.y / double(c.points.size());
      for (glm::dvec2 p : c.points) {
        if (c.name.rfind("eye_", 0) == 0) p.y = middle + (1.0 - 0.6 * t) * (p.y - middle);
        if (c.name == "mouth_lower") p.y += 4.0 * t * std::sin(3.14159 * (p.x - 202) / 43);
        moved.points.push_back(p + t * glm::dvec2(3.0, 2.0));
      }
      f.curves.push_back(moved);
    }
    m.frames.push_back(f);
  }
  return m;
}

std::string args(const Sandbox& box, const std::string& motion, const std::string& source, const std::string& target,
                 const std::string& out = "out.motion.json") {
  return "retarget --motion " + motion + " --source " + source + " --target " + target + " -o " + box.path(out);
}

// Distance from p to the polyline of a curve.
double to_curve(const Curve& c, glm::dvec2 p) {
  double best = 1e9;
  const std::size_t n = c.points.size();
  for (std::size_t i = 0; i + (c.closed ? 0 : 1) < n; ++i) {
    const glm::dvec2 a = c.points[i], b = c.points[(i + 1) % n];
    const double t = std::clamp(glm::dot(p - a, b - a) / glm::dot(b - a, b - a), 0.0, 1.0);
    best = std::min(best, glm::distance(p, a + t * (b - a)));
  }
  return best;
}

double height_of(const Curve& c) {
  double lo = 1e9, hi = -1e9;
  for (const glm::dvec2& p : c.points) {
    lo = std::min(lo, p.y);
    hi = std::max(hi, p.y);
  }
  return hi - lo;
}

}  // namespace

TEST_CASE("retarget command: a human face's motion drives a cat's eyes and nose", "[cpu][cli][retarget]") {
  Sandbox box;
  const Motion motion = astronaut_motion();
  write_motion(box.path("face.motion.json"), motion);
  const std::string cat = ROTOWARP_ASSETS "/cat.drawing.json";
  const Run r = run_rotowarp(box, args(box, box.path("face.motion.json"), ROTOWARP_ASSETS "/astronaut.drawing.json", cat) +
                                      " --ignore-unmatched");
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(r.err.find("left out of the map (in one drawing only): \"brow_left\"") != std::string::npos);
  // The astronaut's eyes are 7 px tall and the cat's 57: pairs 0.4 px apart on her side must
  // move 2 px apart on the cat's, which the 1 px finest lattice meets to 0.72 px, not 0.05
  // (see README); the command says so.
  CHECK(r.err.find("largest miss 0.72 px") != std::string::npos);
  CHECK(r.err.find("warning: the map misses a pair by 0.72 px") != std::string::npos);

  const Motion out = read_motion(box.path("out.motion.json"));
  const Drawing target = read_drawing(cat);
  CHECK(out.width == 451);
  CHECK(out.height == 300);
  CHECK(out.fps == 24);
  REQUIRE(out.frames.size() == std::size_t(kFrames));
  const std::vector<std::string> kept = {"eye_left", "eye_right", "nose"};  // the motion's order
  for (int k = 0; k < kFrames; ++k) {
    const MotionFrame& f = out.frames[std::size_t(k)];
    CHECK(f.index == k);
    REQUIRE(f.curves.size() == kept.size());
    for (std::size_t c = 0; c < kept.size(); ++c) {
      CHECK(f.curves[c].name == kept[c]);
      const Curve& tracked = *std::find_if(motion.frames[std::size_t(k)].curves.begin(),
                                           motion.frames[std::size_t(k)].curves.end(),
                                           [&](const Curve& m) { return m.name == kept[c]; });
      CHECK(f.curves[c].points.size() == tracked.points.size());
      for (const glm::dvec2& p : f.curves[c].points) {
        INFO("frame " << k << " " << kept[c] << " (" << p.x << ", " << p.y << ")");
        CHECK((p.x >= 0 && p.y >= 0 && p.x <= 450 && p.y <= 299));
      }
    }
  }
  // Frame 0 is the source drawing itself, so it lands on the cat's curves: within 1.2 px of
  // them, on curves drawn with 6-11 points (measured: at most 0.70 px).
  double off = 0;
  for (const Curve& c : out.frames[0].curves)
    for (const glm::dvec2& p : c.points) off = std::max(off, to_curve(*target.find(c.name), p));
  INFO("frame 0 is at most " << off << " px off the cat's curves");
  CHECK(off < 1.2);
  // The blink carries over: the human's eyes close to 40 % of their height and the cat's
  // follow, less evenly, as the map bends her eyes' shapes into the cat's (measured: 0.45 of
  // the left eye's height, 0.57 of the right's, which the cat holds aslant).
  for (const char* eye : {"eye_left", "eye_right"}) {
    const auto at = [&](int k) {
      for (const Curve& c : out.frames[std::size_t(k)].curves)
        if (c.name == eye) return height_of(c);
      return 0.0;
    };
    INFO(eye << ": " << at(kFrames - 1) / at(0) << " of its height at the last frame");
    CHECK(at(kFrames - 1) / at(0) < 0.65);
  }
}

TEST_CASE("retarget command: --help, and bad input refused with one line and no motion", "[cpu][cli][retarget]") {
  Sandbox box;
  CHECK(run_rotowarp(box, "retarget --help").status == 0);
  write_motion(box.path("face.motion.json"), astronaut_motion());
  const std::string face = box.path("face.motion.json");
  const std::string astronaut = ROTOWARP_ASSETS "/astronaut.drawing.json", cat = ROTOWARP_ASSETS "/cat.drawing.json";
  const auto refused = [&](const std::string& a, const std::string& file, const std::string& what) {
    test::check_refused(box, run_rotowarp(box, a), file, what, {"out.motion.json"});
  };
  refused(args(box, face, astronaut, cat), "cat.drawing.json", "no curves \"brow_left\", \"brow_right\"");
  refused(args(box, box.path("missing.motion.json"), astronaut, cat), "missing.motion.json", "");
  box.write("broken.motion.json", "{\"format\": \"rotowarp.motion/1\", \"width\": 512,");
  refused(args(box, box.path("broken.motion.json"), astronaut, cat), "broken.motion.json", "");
  refused(args(box, face, cat, cat) + " --ignore-unmatched", "cat.drawing.json", "451x300 but the motion");
  refused(args(box, face, astronaut, cat, "out.txt") + " --ignore-unmatched", "out.txt", ".json");
  refused(args(box, face, astronaut, cat) + " --ignore-unmatched --threshold -1", "--threshold", ">= 0");
  refused(args(box, face, astronaut, cat) + " --ignore-unmatched --coarsest 2 --finest 4", "--finest", "--coarsest");
  Drawing whiskers;
  whiskers.width = 451;
  whiskers.height = 300;
  whiskers.curves.push_back({"whisker", false, false, {{10, 10}, {60, 14}}, {}});
  write_drawing(box.path("whiskers.drawing.json"), whiskers);
  refused(args(box, face, astronaut, box.path("whiskers.drawing.json")) + " --ignore-unmatched", "face.motion.json",
          "no curve of it is in both");
}

// The driver's head turning up to 15°, growing or shrinking 15 % and moving 40 px: under --pose
// still (the default) none of it reaches the target; on top of an expression, the target's
// curves are the expression's alone; --pose absolute takes it all along.
TEST_CASE("retarget command: --pose still leaves the driver's head motion out", "[cpu][cli][retarget][pose]") {
  Sandbox box;
  const Drawing face = read_drawing(ROTOWARP_ASSETS "/astronaut.drawing.json");
  const std::string cat = ROTOWARP_ASSETS "/cat.drawing.json";
  const glm::dvec2 centre(225, 120);
  const double turns[] = {0, 15, -15, 8, -4}, scales[] = {1, 1.15, 0.85, 1.1, 0.9};
  const glm::dvec2 shifts[] = {{0, 0}, {40, -40}, {-40, 40}, {-25, 10}, {30, 35}};
  auto head = [&](int k, glm::dvec2 p) {
    const double a = turns[k] * 3.14159265358979 / 180, s = scales[k];
    const glm::dvec2 q = p - centre;
    return centre + shifts[k] + s * glm::dvec2(std::cos(a) * q.x - std::sin(a) * q.y, std::sin(a) * q.x + std::cos(a) * q.y);
  };
  // The expression: the eyes close to 40 % of their height, the lower lip drops 4 px.
  auto expression = [&](int k, const Curve& c, glm::dvec2 p) {
    const double t = k / 4.0;
    double middle = 0;
    for (const glm::dvec2& q : c.points) middle += q.y / double(c.points.size());
    if (c.name.rfind("eye_", 0) == 0) p.y = middle + (1.0 - 0.6 * t) * (p.y - middle);
    if (c.name == "mouth_lower") p.y += 4.0 * t;
    return p;
  };
  Motion rigid, both, alone;
  for (Motion* m : {&rigid, &both, &alone}) {
    m->width = face.width;
    m->height = face.height;
    m->fps = 24;
  }
  for (int k = 0; k < 5; ++k) {
    MotionFrame r{k, {}}, b{k, {}}, e{k, {}};
    for (const Curve& c : face.curves) {
      Curve cr{c.name}, cb{c.name}, ce{c.name};
      for (const glm::dvec2& p : c.points) {
        cr.points.push_back(head(k, p));
        ce.points.push_back(expression(k, c, p));
        cb.points.push_back(head(k, ce.points.back()));
      }
      r.curves.push_back(cr);
      b.curves.push_back(cb);
      e.curves.push_back(ce);
    }
    rigid.frames.push_back(r);
    both.frames.push_back(b);
    alone.frames.push_back(e);
  }
  write_motion(box.path("rigid.motion.json"), rigid);
  write_motion(box.path("both.motion.json"), both);
  write_motion(box.path("alone.motion.json"), alone);
  auto retarget = [&](const std::string& motion, const std::string& out, const std::string& extra = "") {
    const Run r = run_rotowarp(box, args(box, box.path(motion), ROTOWARP_ASSETS "/astronaut.drawing.json", cat, out) +
                                        " --ignore-unmatched" + extra);
    INFO(r.err);
    REQUIRE(r.status == 0);
    return read_motion(box.path(out));
  };
  auto farthest = [](const MotionFrame& a, const MotionFrame& b) {
    double e = 0;
    for (size_t c = 0; c < a.curves.size(); ++c)
      for (size_t i = 0; i < a.curves[c].points.size(); ++i)
        e = std::max(e, glm::distance(a.curves[c].points[i], b.curves[c].points[i]));
    return e;
  };
  const Motion still = retarget("rigid.motion.json", "still.motion.json");
  double rest = 0, off = 0;
  for (int k = 1; k < 5; ++k) {
    INFO("frame " << k);
    CHECK(farthest(still.frames[size_t(k)], still.frames[0]) < 0.1);
    rest = std::max(rest, farthest(still.frames[size_t(k)], still.frames[0]));
  }
  const Motion expressed = retarget("both.motion.json", "both_t.motion.json");
  const Motion wanted = retarget("alone.motion.json", "alone_t.motion.json");
  for (int k = 0; k < 5; ++k) {
    INFO("frame " << k);
    CHECK(farthest(expressed.frames[size_t(k)], wanted.frames[size_t(k)]) < 0.5);
    off = std::max(off, farthest(expressed.frames[size_t(k)], wanted.frames[size_t(k)]));
  }
  WARN("--pose still: the head alone moves the cat's curves by at most " << rest << " px; with the expression, "
       << off << " px from the expression's alone");
  // The expression is there to see: the cat's eyes close by several px.
  CHECK(farthest(wanted.frames[4], wanted.frames[0]) > 5);
  // --pose follow: the expression's curves moved by the head's pose carried onto the target: its
  // turn and scale as they are, the head centre's move times the ratio of the heads' sizes, about
  // the target's head centre (retarget/head_follow.h), where the head region holds them whole.
  // Onto the astronaut herself and onto the cat, whose features are 3.9 times the astronaut's (a
  // 40 px move of the driver's head is 155 px of the cat's), with the pose known.
  auto check_follow = [&](const std::string& target_path) {
    INFO(target_path);
    const Drawing target = read_drawing(target_path);
    auto retarget_to = [&](const std::string& motion, const std::string& out, const std::string& extra) {
      const Run r = run_rotowarp(box, args(box, box.path(motion), ROTOWARP_ASSETS "/astronaut.drawing.json", target_path, out) +
                                          " --ignore-unmatched" + extra);
      INFO(r.err);
      REQUIRE(r.status == 0);
      return read_motion(box.path(out));
    };
    const Motion followed = retarget_to("both.motion.json", "follow.motion.json", " --pose follow");
    const Motion alone_t = retarget_to("alone.motion.json", "alone_t2.motion.json", "");
    CrossMapOptions o;
    o.ignore_unmatched = true;
    const CrossMap map = fit_cross_map(face, target, "face", target_path, o);
    const HeadCarry carry = head_carry(face.curves, rigid_points(face.curves, {}), map);
    const HeadRegion region = head_region(alone_t.frames[0].curves, target.width, target.height);
    double follow_off = 0, moved = 0;
    int whole = 0;
    for (int k = 0; k < 5; ++k) {
      INFO("frame " << k);
      HeadMove move;
      move.angle = turns[k];
      move.scale = scales[k];
      move.shift = carry.size_ratio * (head(k, carry.driver_centre) - carry.driver_centre);
      move.centre = carry.target_centre;
      const Affine2 s = move.similarity();
      for (size_t c = 0; c < alone_t.frames[size_t(k)].curves.size(); ++c)
        for (size_t i = 0; i < alone_t.frames[size_t(k)].curves[c].points.size(); ++i) {
          const glm::dvec2 p = alone_t.frames[size_t(k)].curves[c].points[i];
          if (region.weight(p) < 1) continue;
          ++whole;
          const double e = glm::distance(followed.frames[size_t(k)].curves[c].points[i], s(p));
          CHECK(e < 0.5);
          follow_off = std::max(follow_off, e);
          moved = std::max(moved, glm::distance(s(p), p));
        }
    }
    CHECK(whole > 50);
    CHECK(moved > 20);  // the head's move reaches the target
    WARN("--pose follow onto " << target_path << ": the curves within " << follow_off << " px of the expression's moved by the "
         << "known pose carried (" << whole << " points inside the head region; the move up to "
         << moved << " px)");
  };
  check_follow(ROTOWARP_ASSETS "/astronaut.drawing.json");
  check_follow(cat);
  const Run strength = run_rotowarp(box, args(box, box.path("both.motion.json"), ROTOWARP_ASSETS "/astronaut.drawing.json",
                                              cat, "bad.motion.json") + " --ignore-unmatched --pose-strength 0.5");
  CHECK(strength.status != 0);
  CHECK(strength.err.find("--pose-strength is for --pose follow") != std::string::npos);
  // Absolute: the head's motion reaches the cat (its frame 1 moves by tens of px), and a
  // --reference is refused with it.
  const Motion absolute = retarget("rigid.motion.json", "abs.motion.json", " --pose absolute");
  CHECK(farthest(absolute.frames[1], absolute.frames[0]) > 20);
  const Run bad = run_rotowarp(box, args(box, box.path("rigid.motion.json"), ROTOWARP_ASSETS "/astronaut.drawing.json", cat,
                                         "bad.motion.json") + " --ignore-unmatched --pose absolute --reference 2");
  CHECK(bad.status != 0);
  CHECK(bad.err.find("--reference and --rigid are for --pose still") != std::string::npos);
}

namespace {

// A closed eye's lids: the curve split at its two points farthest apart (its corners), as
// (x, y) polylines sorted by x; the one above first.
std::pair<std::vector<glm::dvec2>, std::vector<glm::dvec2>> lids(const Curve& eye) {
  const size_t n = eye.points.size();
  size_t a = 0, b = 0;
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j)
      if (glm::distance(eye.points[i], eye.points[j]) > glm::distance(eye.points[a], eye.points[b])) a = i, b = j;
  std::vector<glm::dvec2> one, two;
  for (size_t i = a; i != b; i = (i + 1) % n) one.push_back(eye.points[i]);
  one.push_back(eye.points[b]);
  for (size_t i = b; i != a; i = (i + 1) % n) two.push_back(eye.points[i]);
  two.push_back(eye.points[a]);
  for (auto* lid : {&one, &two})
    std::sort(lid->begin(), lid->end(), [](glm::dvec2 p, glm::dvec2 q) { return p.x < q.x; });
  double y1 = 0, y2 = 0;
  for (const glm::dvec2& p : one) y1 += p.y / double(one.size());
  for (const glm::dvec2& p : two) y2 += p.y / double(two.size());
  return y1 < y2 ? std::pair{one, two} : std::pair{two, one};
}

// The least and the greatest gap from the upper lid's points down to the lower lid (interpolated
// at their x, within its span): negative where the lids have crossed.
std::pair<double, double> lid_gaps(const Curve& eye) {
  const auto [upper, lower] = lids(eye);
  double least = 1e9, most = -1e9;
  for (const glm::dvec2& p : upper) {
    for (size_t i = 0; i + 1 < lower.size(); ++i) {
      if (p.x < lower[i].x || p.x > lower[i + 1].x || lower[i + 1].x == lower[i].x) continue;
      const double t = (p.x - lower[i].x) / (lower[i + 1].x - lower[i].x);
      const double gap = lower[i].y + t * (lower[i + 1].y - lower[i].y) - p.y;
      least = std::min(least, gap);
      most = std::max(most, gap);
      break;
    }
  }
  return {least, most};
}

}  // namespace

// A wide-eyed driver onto a small-eyed cat: the astronaut with her eyes drawn 2.5 times as tall
// (17 px), the cat's drawn 0.4 times as tall (23 px). The map carries the driver's eye onto the
// cat's, contour onto contour, so its displacements inside are scaled by the eyes' own ratio, not
// the faces' (3.9): a full blink of the driver (both lids onto the eye's middle line) shuts the
// cat's eye and goes no further (the lids meet, they do not cross). Scaled by the faces' ratio
// instead, the blink's 8.5 px a lid would be 33 px of the cat's, and its lids would pass each
// other by 43 px. Eyes opened 30 % wider open the cat's 30 % wider (CrossMap::carry; through M
// alone, 1.9–2.1 times).
TEST_CASE("retarget command: a wide-eyed driver's blink shuts a small-eyed cat's eye without overshooting",
          "[cpu][cli][retarget][pose]") {
  Sandbox box;
  auto eyes_times = [](Drawing d, double f) {
    for (Curve& c : d.curves) {
      if (c.name.rfind("eye_", 0) != 0) continue;
      double middle = 0;
      for (const glm::dvec2& q : c.points) middle += q.y / double(c.points.size());
      for (glm::dvec2& p : c.points) p.y = middle + f * (p.y - middle);
    }
    return d;
  };
  const Drawing driver = eyes_times(read_drawing(ROTOWARP_ASSETS "/astronaut.drawing.json"), 2.5);
  const Drawing cat = eyes_times(read_drawing(ROTOWARP_ASSETS "/cat.drawing.json"), 0.4);
  write_drawing(box.path("driver.drawing.json"), driver);
  write_drawing(box.path("cat.drawing.json"), cat);
  Motion m{driver.width, driver.height, 24, {}};
  m.frames.push_back({0, driver.curves});
  m.frames.push_back({1, eyes_times(driver, 0.0).curves});  // shut: every lid point on the middle line
  m.frames.push_back({2, eyes_times(driver, 1.3).curves});  // wide open
  write_motion(box.path("m.motion.json"), m);
  const Run r = run_rotowarp(box, args(box, box.path("m.motion.json"), box.path("driver.drawing.json"),
                                       box.path("cat.drawing.json")) + " --ignore-unmatched");
  INFO(r.err);
  REQUIRE(r.status == 0);
  const Motion out = read_motion(box.path("out.motion.json"));
  for (const std::string eye : {"eye_left", "eye_right"}) {
    INFO(eye);
    auto curve = [&](int k) {
      for (const Curve& c : out.frames[size_t(k)].curves)
        if (c.name == eye) return c;
      FAIL("no " << eye);
      return Curve{};
    };
    const auto rest = lid_gaps(curve(0)), shut = lid_gaps(curve(1)), wide = lid_gaps(curve(2));
    CHECK(rest.second > 15);                                 // the small-eyed cat's eye, open
    CHECK(shut.first > -0.5);                                // shut, the lids not crossed
    CHECK(shut.second < 0.25 * rest.second);                 // and shut
    // In proportion to the driver's, within 5 % (the cat's eye is not an affine image of hers).
    CHECK(wide.second < 1.35 * rest.second);
    CHECK(wide.second > 1.25 * rest.second);
    WARN(eye << ": the cat's eye " << rest.second << " px open; shut by the blink to " << shut.first << " to "
             << shut.second << " px; opened to " << wide.second << " px (" << wide.second / rest.second << " times)");
  }
}
