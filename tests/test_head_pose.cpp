// The driver's head pose (retarget/head_pose.h): which points are taken as rigid, and the
// similarity found from them against known motions, with the expression (and a raised brow)
// moving other points on top.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include "drawing/drawing_io.h"
#include "similarity_fixture.h"
#include "io/user_error.h"
#include "retarget/head_pose.h"

using namespace rw;
using test::similarity;

namespace {

std::vector<Curve> moved(const std::vector<Curve>& curves, const Affine2& m) {
  std::vector<Curve> out = curves;
  for (Curve& c : out)
    for (glm::dvec2& p : c.points) p = m(p);
  return out;
}

Curve* find(std::vector<Curve>& curves, const std::string& name) {
  for (Curve& c : curves)
    if (c.name == name) return &c;
  return nullptr;
}

double max_error(const Affine2& a, const Affine2& b, const std::vector<Curve>& over) {
  double e = 0;
  for (const Curve& c : over)
    for (const glm::dvec2& p : c.points) e = std::max(e, glm::distance(a(p), b(p)));
  return e;
}

}  // namespace

TEST_CASE("head pose: the rigid points are the eyes' corners and the nose, or the brows' ends", "[cpu][pose]") {
  const Drawing d = read_drawing(ROTOWARP_ASSETS "/astronaut.drawing.json");
  const std::vector<RigidPoint> r = rigid_points(d.curves, {});
  // eye_left, eye_right (closed, 8 points): 2 corners each; nose: its middle point. The brows,
  // the mouth, the jaw and the head are not rigid.
  CHECK(r.size() == 2 + 2 + 1);
  for (const RigidPoint& p : r) {
    const Curve& c = d.curves[p.curve];
    CHECK((c.name.rfind("eye", 0) == 0 || c.name == "nose"));
    if (c.name == "nose") CHECK(p.point == c.points.size() / 2);
  }
  // With one eye and no nose, the brows' ends come in.
  std::vector<Curve> few;
  for (const Curve& c : d.curves)
    if (c.name != "nose" && c.name != "eye_right") few.push_back(c);
  const std::vector<RigidPoint> with_brows = rigid_points(few, {});
  CHECK(with_brows.size() == 2 + 2 + 2);
  for (const RigidPoint& p : with_brows)
    if (few[p.curve].name.rfind("brow", 0) == 0) CHECK((p.point == 0 || p.point + 1 == few[p.curve].points.size()));
  // An eye's corners are its two points farthest apart, drawn closed or read from a motion (open).
  for (const bool closed : {true, false}) {
    std::vector<Curve> curves = d.curves;
    for (Curve& c : curves) c.closed = c.closed && closed;
    std::vector<glm::dvec2> corners;
    for (const RigidPoint& p : rigid_points(curves, {}))
      if (curves[p.curve].name == "eye_left") corners.push_back(curves[p.curve].points[p.point]);
    REQUIRE(corners.size() == 2);
    const Curve& eye = *d.find("eye_left");
    for (const glm::dvec2& a : eye.points)
      for (const glm::dvec2& b : eye.points) CHECK(glm::distance(a, b) <= glm::distance(corners[0], corners[1]) + 1e-12);
  }
  // Named curves: all their points.
  CHECK(rigid_points(d.curves, {"jaw", "nose"}).size() == 7 + 5);
  CHECK_THROWS_WITH(rigid_points(d.curves, {"ears"}), Catch::Contains("--rigid: no curve \"ears\""));
  const Drawing cat = read_drawing(ROTOWARP_ASSETS "/astronaut_rough.drawing.json");  // an eye and a mouth only
  CHECK_THROWS_WITH(rigid_points(cat.curves, {}), Catch::Contains("--rigid NAME"));
}

TEST_CASE("head pose: a known similarity is found under an expression and a raised brow", "[cpu][pose]") {
  const Drawing d = read_drawing(ROTOWARP_ASSETS "/astronaut.drawing.json");
  const std::vector<RigidPoint> rigid = rigid_points(d.curves, {});
  const glm::dvec2 centre(256, 256);
  for (const auto& [deg, s, dx, dy] : {std::tuple{15.0, 1.15, 40.0, -40.0}, std::tuple{-15.0, 0.85, -40.0, 25.0},
                                       std::tuple{0.0, 1.0, 0.0, 0.0}, std::tuple{7.5, 1.05, 12.5, 3.0}}) {
    INFO(deg << "° × " << s << " + (" << dx << ", " << dy << ")");
    const Affine2 truth = similarity(deg, s, centre, {dx, dy});
    // The expression: the mouth opens, one brow rises 8 px, one eye blinks (its lids, not its
    // corners, come together), all before the head moves.
    std::vector<Curve> expr = d.curves;
    for (glm::dvec2& p : find(expr, "mouth_lower")->points) p.y += 10;
    for (glm::dvec2& p : find(expr, "brow_left")->points) p.y -= 8;
    Curve& eye = *find(expr, "eye_right");
    const double mid = (eye.points[0].y + eye.points[4].y) / 2;
    for (size_t i = 1; i < eye.points.size(); ++i)
      if (i != 4) eye.points[i].y = mid + 0.2 * (eye.points[i].y - mid);
    const HeadPoseFit fit = fit_head_pose(d.curves, moved(expr, truth), rigid, {});
    // The raised brow is no rigid point; the blink leaves the eye's corners: every one is exact.
    CHECK(fit.points == 5);
    CHECK(fit.inliers == 5);
    CHECK(max_error(fit.pose, truth, d.curves) < 1e-6);
    // What the file holds reads back as the same map.
    CHECK(max_error(from_motion_pose(to_motion_pose(fit.pose)), truth, d.curves) < 1e-6);
    const MotionPose mp = to_motion_pose(truth);
    CHECK(mp.rotation == Approx(deg).margin(1e-9));
    CHECK(mp.scale == Approx(s));
  }
}

TEST_CASE("head pose: every frame of a motion, from its first", "[cpu][pose]") {
  const Drawing d = read_drawing(ROTOWARP_ASSETS "/astronaut.drawing.json");
  Motion m;
  m.width = d.width;
  m.height = d.height;
  std::vector<Affine2> truth;
  for (int k = 0; k < 10; ++k) {
    // Noise-free points, so that what is found is exact; a head that turns, grows and drifts.
    truth.push_back(similarity(1.5 * k, 1.0 + 0.015 * k, {256, 256}, {4.0 * k, -2.0 * k}));
    m.frames.push_back({k, moved(d.curves, truth.back())});
  }
  REQUIRE(add_head_poses(m, {}));
  for (int k = 0; k < 10; ++k) {
    REQUIRE(m.frames[size_t(k)].pose);
    // Poses are from the first frame, which is already moved by truth[0] (the identity here).
    CHECK(max_error(from_motion_pose(*m.frames[size_t(k)].pose), truth[size_t(k)], d.curves) < 1e-6);
  }
  // A drawing with no face's features: no pose, and no error unless curves were named.
  Motion other = m;
  for (MotionFrame& f : other.frames)
    for (Curve& c : f.curves) c.name = "part_" + c.name;
  for (MotionFrame& f : other.frames) f.pose.reset();
  CHECK_FALSE(add_head_poses(other, {}));
  CHECK_FALSE(other.frames[3].pose);
  HeadPoseOptions named;
  named.rigid = {"part_nose", "part_jaw"};
  CHECK(add_head_poses(other, named));
  CHECK(max_error(from_motion_pose(*other.frames[9].pose), truth[9], d.curves) < 1e-6);
  named.rigid = {"nose"};
  CHECK_THROWS_AS(add_head_poses(other, named), UserError);
}

TEST_CASE("head pose: the expression alone, from the first frame or another reference", "[cpu][pose]") {
  const Drawing d = read_drawing(ROTOWARP_ASSETS "/astronaut.drawing.json");
  const glm::dvec2 centre(256, 256);
  // Frame k: the head moved by similarity k (up to 15°, ±15 %, ±40 px) on top of expression k
  // (the mouth opening k px, the left brow rising); the expression alone is what must be left.
  const std::vector<Affine2> head = {similarity(0, 1, centre, {0, 0}), similarity(15, 1.15, centre, {40, -40}),
                                     similarity(-15, 0.85, centre, {-40, 40}), similarity(8, 1.1, centre, {-25, 10}),
                                     similarity(-4, 0.9, centre, {30, 35})};
  // The brow rises 3 px a frame: well beyond the pose's threshold (5 % of the rigid points'
  // spread, 1.3 px here), so that its ends are left out whole and the pose is exact. A rise near
  // the threshold is taken in part (below).
  double brow = 3.0;
  auto expression = [&](int k) {
    std::vector<Curve> e = d.curves;
    for (glm::dvec2& p : find(e, "mouth_lower")->points) p.y += 2.0 * k;
    for (glm::dvec2& p : find(e, "brow_left")->points) p.y -= brow * k;
    return e;
  };
  Motion rigid, both;
  rigid.width = both.width = d.width;
  rigid.height = both.height = d.height;
  for (int k = 0; k < 5; ++k) {
    rigid.frames.push_back({10 + k, moved(d.curves, head[size_t(k)])});
    both.frames.push_back({10 + k, moved(expression(k), head[size_t(k)])});
  }
  auto farthest = [](const std::vector<Curve>& a, const std::vector<Curve>& b) {
    double e = 0;
    for (size_t c = 0; c < a.size(); ++c)
      for (size_t i = 0; i < a[c].points.size(); ++i) e = std::max(e, glm::distance(a[c].points[i], b[c].points[i]));
    return e;
  };
  // The head alone: every frame is the first.
  const Motion still = expression_motion(rigid, 10, {});
  for (const MotionFrame& f : still.frames) CHECK(farthest(f.curves, d.curves) < 1e-6);
  // Both: every frame is its expression alone; with poses fitted, and with the poses stored.
  for (bool stored : {false, true}) {
    Motion m = both;
    if (stored) REQUIRE(add_head_poses(m, {}));
    const Motion e = expression_motion(m, 10, {});
    for (int k = 0; k < 5; ++k) {
      INFO("frame " << k << (stored ? ", stored poses" : ""));
      CHECK(farthest(e.frames[size_t(k)].curves, expression(k)) < 1e-6);
      CHECK_FALSE(e.frames[size_t(k)].pose);
    }
  }
  // Another reference: frame 12's expression is the rest, and the others are counted from it.
  const Motion from12 = expression_motion(both, 12, {});
  CHECK(farthest(from12.frames[2].curves, d.curves) < 1e-6);
  std::vector<Curve> want = expression(4);
  for (Curve& c : want)
    for (size_t i = 0; i < c.points.size(); ++i) c.points[i] += d.curves[size_t(&c - &want[0])].points[i] - expression(2)[size_t(&c - &want[0])].points[i];
  CHECK(farthest(from12.frames[4].curves, want) < 1e-6);
  // The preview's frame-by-frame form gives the same.
  CHECK(farthest(expression_curves(both.frames[0].curves, both.frames[4].curves, both.frames[2].curves, {}), want) < 1e-6);
  CHECK_THROWS_WITH(expression_motion(both, 3, {}), Catch::Contains("--reference 3: the driver has no such frame"));
  // A brow rising about as far as RANSAC's threshold: it was taken in part (0.12 px off) while
  // its ends were rigid points; now they are not, and it is exactly the expression.
  brow = 1.5;
  Motion slight = both;
  for (int k = 0; k < 5; ++k) slight.frames[size_t(k)].curves = moved(expression(k), head[size_t(k)]);
  const Motion es = expression_motion(slight, 10, {});
  for (int k = 0; k < 5; ++k) CHECK(farthest(es.frames[size_t(k)].curves, expression(k)) < 1e-6);
  // --pose absolute leaves the motion as it is.
  PoseTransfer absolute;
  absolute.mode = PoseMode::Absolute;
  CHECK(farthest(transferred_motion(both, absolute).motion.frames[3].curves, both.frames[3].curves) == 0);
}
