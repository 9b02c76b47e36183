// Snapping on a real photograph: a rough outline of the astronaut's left eye and of her teeth
// (assets/astronaut_rough.drawing.json, drawn 2–5 px outside them) lands on the visible edges,
// measured against edge points placed by hand from the image's gray levels (where they change
// fastest across each lid and across the top and bottom of the teeth).
#include <catch2/catch.hpp>

#include "drawing/drawing_io.h"
#include "drawing/resample.h"
#include "image/image_io.h"
#include "snake_fixtures.h"
#include "snap/edge_image.h"
#include "snap/snap_job.h"

using namespace rw;

namespace {

const std::vector<glm::dvec2> eye_edge = {
    {193, 97.5},  {194, 97},  {196, 96.5}, {198, 95.5}, {200, 95.5},  {202, 95.5}, {204, 95.5}, {206, 96.5}, {208, 96},
    {210, 96.5},  {212, 97.5}, {213, 98.5}, {200, 102.8}, {202, 103.5}, {204, 104}, {206, 103.7}, {208, 103.5}};
const std::vector<glm::dvec2> teeth_edge = {{212, 142.5}, {215, 142.5}, {218, 143.5}, {221, 143.5},
                                            {225, 143.5}, {230, 143.7}, {233, 144.5}, {214, 148.5},
                                            {216, 148.5}, {228, 148.5}, {230, 148.5}, {232, 148.5}};

double mean_distance(const std::vector<glm::dvec2>& marks, const Curve& c) {
  double sum = 0;
  for (const glm::dvec2& p : marks) sum += test::distance_to_polyline(c.points, p, c.closed);
  return sum / double(marks.size());
}

}  // namespace

TEST_CASE("snap: a rough eye and mouth on the astronaut land on their edges", "[cpu][snap]") {
  const Image image = load_image(ROTOWARP_ASSETS "/astronaut.png");
  const Drawing rough = read_drawing(ROTOWARP_ASSETS "/astronaut_rough.drawing.json");
  const SnapOptions opt;
  const EdgeImage edges = edge_image(image, snap_sigma(image, opt));
  const Drawing snapped = snap_drawing(edges, rough, opt);
  for (const auto& [name, marks] : {std::pair{"eye_left", &eye_edge}, std::pair{"mouth_inner", &teeth_edge}}) {
    const double before = mean_distance(*marks, *rough.find(name)), after = mean_distance(*marks, *snapped.find(name));
    INFO(name << ": hand-placed edge points " << before << " px from the rough curve on average, " << after
              << " from the snapped one");
    CHECK(after <= 1.5);
    CHECK(after < 0.75 * before);
  }
}

TEST_CASE("snap: a contour that comes back to an earlier state stops there", "[cpu][snap]") {
  // The head outline on hair: from pass 13 on, three of its 96 points moved every pass, back
  // and forth, so the moved-points rule alone would run it to the cap.
  const Image image = load_image(ROTOWARP_ASSETS "/astronaut.png");
  const Drawing d = read_drawing(ROTOWARP_ASSETS "/astronaut.drawing.json");
  const SnapOptions opt;
  const EdgeImage edges = edge_image(image, snap_sigma(image, opt));
  const Curve& head = *d.find("head");
  const int count = point_count_for_length(curve_length(head.points, true), true, opt.spacing);
  const SnakeResult r = snap_curve(edges, resample_by_arc_length(head.points, true, count), true, opt.snake);
  INFO(r.iterations << " passes");
  CHECK(r.cycled);
  CHECK(r.converged);
  CHECK(r.iterations < 50);
  CHECK(r.moved.back() >= opt.snake.min_moved);
  // Started again from where it stopped, it is back in its cycle within 8 passes.
  SnakeOptions pixels = opt.snake;
  pixels.subpixel = false;
  const SnakeResult once = snap_curve(edges, resample_by_arc_length(head.points, true, count), true, pixels);
  const SnakeResult twice = snap_curve(edges, once.points, true, pixels);
  CHECK(twice.converged);
  CHECK(twice.iterations <= 9);
}
