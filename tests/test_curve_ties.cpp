// What ties the tracked curves to each other (track/curve_ties.h): the ends they share, and the
// loop points that follow the confirmed points beyond them.
#include <catch2/catch.hpp>

#include <glm/geometric.hpp>

#include "track/curve_ties.h"
#include "track/region_tracker.h"

using namespace rw;

namespace {

Curve open_curve(const std::string& name, std::vector<glm::dvec2> points) {
  Curve c;
  c.name = name;
  c.points = std::move(points);
  return c;
}

// A mouth 60 px wide as a face drawing has it: outer lips (0, 1) and inner lips (2, 3), each an
// upper and a lower curve that share both corners; the inner lips 8 px inside the outer ones.
std::vector<Curve> mouth() {
  return {open_curve("mouth_upper", {{100, 100}, {115, 92}, {130, 90}, {145, 92}, {160, 100}}),
          open_curve("mouth_lower", {{160, 100}, {145, 114}, {130, 118}, {115, 114}, {100, 100}}),
          open_curve("lips_inner_upper", {{106, 101}, {118, 99}, {130, 98}, {142, 99}, {154, 101}}),
          open_curve("lips_inner_lower", {{154, 101}, {142, 104}, {130, 106}, {118, 104}, {106, 101}})};
}

std::vector<std::vector<char>> all(const std::vector<Curve>& curves, char v) {
  std::vector<std::vector<char>> out;
  for (const Curve& c : curves) out.emplace_back(c.points.size(), v);
  return out;
}

}  // namespace

TEST_CASE("shared_ends: each corner where curves meet, once; a closed curve and a lone end none", "[cpu][track]") {
  std::vector<Curve> curves = mouth();
  curves.push_back(open_curve("brow", {{90, 50}, {130, 40}, {170, 50}}));
  Curve eye = open_curve("eye", {{110, 70}, {120, 66}, {130, 70}, {120, 74}});
  eye.closed = true;
  curves.push_back(eye);
  curves.push_back(open_curve("crease", {{160.5, 100.5}, {170, 110}}));  // a third curve at one corner
  const auto groups = shared_ends(curves);
  REQUIRE(groups.size() == 4);
  size_t three = 0;
  for (const auto& g : groups) {
    const glm::dvec2 at = curves[g[0].curve].points[g[0].point];
    for (const CurvePoint& e : g) CHECK(glm::length(curves[e.curve].points[e.point] - at) <= 1.5);
    for (const CurvePoint& e : g) CHECK(e.curve != 4);  // the brow shares no end
    three += g.size() == 3;
  }
  CHECK(three == 1);
}

TEST_CASE("shared_ends: ends in a chain, each within 1.5 px of the next, are one group", "[cpu][track]") {
  // 0 and 2.8 px apart do not meet; each meets the end 1.4 px between them.
  const std::vector<Curve> curves = {open_curve("a", {{0, 0}, {-20, 0}}), open_curve("b", {{2.8, 0}, {20, 5}}),
                                     open_curve("c", {{1.4, 0}, {0, 20}})};
  const auto groups = shared_ends(curves);
  REQUIRE(groups.size() == 1);
  CHECK(groups[0].size() == 3);
  // A curve whose two ends meet (a closed curve drawn open) makes no group alone.
  CHECK(shared_ends({open_curve("loop", {{0, 0}, {10, 10}, {1, 0}})}).empty());
}

TEST_CASE("follow_points_beyond: an inner lip follows its own lip's outer edge, not the other lip",
          "[cpu][track]") {
  const std::vector<Curve> key = mouth();
  const auto offsets = window_offsets(key, 7);
  // The jaw drops 6 px: the lower lip's outer edge is confirmed there; the upper lip's is
  // confirmed where it was; the inner lips' windows confirmed nothing (the teeth came into them).
  std::vector<Curve> now = key;
  for (size_t i = 1; i + 1 < now[1].points.size(); ++i) now[1].points[i].y += 6;
  std::vector<std::vector<char>> confirmed = all(key, 1);
  confirmed[2] = std::vector<char>(5, 0);
  confirmed[3] = std::vector<char>(5, 0);
  CurveMeasurements m;
  for (const Curve& c : key) {
    m.at.push_back(c.points);  // the inner lips' windows stuck where the mouth was closed
    m.weight.emplace_back(c.points.size(), 0.0);
  }
  const std::vector<Affine2> motion(key.size());  // the head still
  const auto changed = follow_points_beyond(key, offsets, now, confirmed, motion, 10.0, 1.0, m);
  CHECK(changed == std::vector<char>{0, 0, 1, 1});
  // The lower inner lip's middle follows the lower lip down, all the way (its window gave nothing).
  for (size_t i = 1; i <= 3; ++i) {
    INFO("lower inner lip point " << i);
    CHECK(m.at[3][i].y - key[3].points[i].y == Approx(6).margin(0.3));
    CHECK(m.weight[3][i] > 0.5);
  }
  // The upper inner lip looks up, at the upper lip that stayed: the jaw does not pull it down.
  for (size_t i = 1; i <= 3; ++i) {
    INFO("upper inner lip point " << i);
    CHECK(std::abs(m.at[2][i].y - key[2].points[i].y) < 0.3);
  }
  // The confirmed outer lips are left as measured.
  CHECK(m.at[1] == key[1].points);
  CHECK(m.weight[1] == std::vector<double>(5, 0.0));
  // Off, nothing changes.
  CurveMeasurements same = m;
  CHECK(follow_points_beyond(key, offsets, now, confirmed, motion, 0.0, 1.0, same) == std::vector<char>(4, 0));
  CHECK(same.at == m.at);
}

TEST_CASE("follow_points_beyond: a measured point is pulled part way, by its weight", "[cpu][track]") {
  const std::vector<Curve> key = mouth();
  const auto offsets = window_offsets(key, 7);
  std::vector<Curve> now = key;
  for (glm::dvec2& p : now[1].points) p.y += 6;
  std::vector<std::vector<char>> confirmed = all(key, 1);
  confirmed[3] = std::vector<char>(5, 0);
  CurveMeasurements m;
  for (const Curve& c : key) {
    m.at.push_back(c.points);
    m.weight.emplace_back(c.points.size(), 0.5);  // followed frame to frame
  }
  follow_points_beyond(key, offsets, now, confirmed, std::vector<Affine2>(key.size()), 10.0, 1.0, m);
  // Its own measurement (0 px, weight 0.5) and the lip's (6 px, weight at most 1): 2–4 px.
  CHECK(m.at[3][2].y - key[3].points[2].y > 2.0);
  CHECK(m.at[3][2].y - key[3].points[2].y <= 4.0 + 1e-9);
}

TEST_CASE("joined_ends: a corner moves as one point, from the ends' measurements by their weights",
          "[cpu][track]") {
  std::vector<Curve> key = mouth();
  key[0].points[0] = {100, 101};  // drawn 1 px from the lower lip's end: within ends_meet
  const auto groups = shared_ends(key);
  REQUIRE(groups.size() == 4);
  size_t corner = groups.size();
  for (size_t g = 0; g < groups.size(); ++g)
    for (const CurvePoint& e : groups[g]) corner = e.curve == 0 && e.point == 0 ? g : corner;
  REQUIRE(corner < groups.size());
  const Affine2 moved{glm::dmat2(2.0), {10, 0}};  // the face twice the size, 10 px on
  const std::vector<Affine2> motion(key.size(), moved);
  std::vector<Curve> now = key;
  CurveMeasurements m;
  for (Curve& c : now) {
    for (glm::dvec2& p : c.points) p = moved(p);
    m.at.push_back(c.points);
    m.weight.emplace_back(c.points.size(), 1.0);
  }
  // The upper lip's end measured 4 px lower than where the motion puts it; the lower lip's, only
  // followed (weight 0.5), where the motion puts it.
  m.at[0][0].y += 4;
  m.weight[1].back() = 0.5;
  const auto joined = joined_ends(groups, key, now, m, motion);
  REQUIRE(joined[corner].size() == 2);
  const double shift = 4 * 1.0 / 1.5;
  for (size_t j = 0; j < 2; ++j) {
    const CurvePoint& e = groups[corner][j];
    INFO("curve " << e.curve);
    // Both ends moved by the same shift, 2 px apart still (the 1 px drawn, doubled).
    CHECK(glm::length(joined[corner][j] - (moved(key[e.curve].points[e.point]) + glm::dvec2(0, shift))) < 1e-9);
  }
  CHECK(glm::length(joined[corner][0] - joined[corner][1]) == Approx(2.0));
  // None measured: from the fitted ends, a plain mean; here the motion's positions exactly.
  m.weight = std::vector<std::vector<double>>(4, std::vector<double>(5, 0.0));
  const auto fitted = joined_ends(groups, key, now, m, motion);
  for (size_t j = 0; j < 2; ++j) {
    const CurvePoint& e = groups[corner][j];
    CHECK(glm::length(fitted[corner][j] - now[e.curve].points[e.point]) < 1e-9);
  }
}
