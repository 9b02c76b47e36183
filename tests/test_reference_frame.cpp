// `--reference auto` (retarget/reference_frame.h): on a driver whose first frame talks, the frame
// whose expression is the target's is picked, whatever the head's pose and size there.
#include <catch2/catch.hpp>

#include <cmath>

#include "drawing/drawing_io.h"
#include "io/user_error.h"
#include "retarget/reference_frame.h"

using namespace rw;

TEST_CASE("reference auto: the frame most like the target, its pose and size aside", "[cpu][pose]") {
  const Drawing face = read_drawing(ROTOWARP_ASSETS "/astronaut.drawing.json");
  Motion m{face.width, face.height, 24, {}};
  // Frame k: the mouth open (k − 3)² px, the brows up |k − 3| px, the eyes closing by |k − 3| / 6;
  // frame 3 is the face as drawn, turned 12°, 20 % larger and moved.
  for (int k = 0; k < 7; ++k) {
    MotionFrame f{10 + k, face.curves};
    const double e = std::abs(k - 3), a = k == 3 ? 0.21 : 0.05 * k, s = k == 3 ? 1.2 : 1.0 - 0.02 * k;
    for (Curve& c : f.curves) {
      double middle = 0;
      for (const glm::dvec2& p : c.points) middle += p.y / double(c.points.size());
      for (glm::dvec2& p : c.points) {
        if (c.name == "mouth_lower") p.y += e * e;
        if (c.name.rfind("brow", 0) == 0) p.y -= e;
        if (c.name.rfind("eye", 0) == 0) p.y = middle + (1 - e / 6) * (p.y - middle);
        const glm::dvec2 q = p - glm::dvec2(225, 120);
        p = glm::dvec2(225 + 30 * (k == 3), 120 - 20 * (k == 3)) +
            s * glm::dvec2(std::cos(a) * q.x - std::sin(a) * q.y, std::sin(a) * q.x + std::cos(a) * q.y);
      }
    }
    m.frames.push_back(f);
  }
  const std::vector<double> score = likeness_to_target(m, face);
  REQUIRE(score.size() == 7);
  CHECK(score[3] < 1e-9);
  for (int k = 0; k < 7; ++k)
    if (k != 3) CHECK(score[size_t(k)] > 0.01);
  CHECK(reference_like_target(m, face) == 13);
  // The cat shares the eyes and the nose: the frame whose eyes are as open as drawn.
  const Drawing cat = read_drawing(ROTOWARP_ASSETS "/cat.drawing.json");
  CHECK(likeness_to_target(m, cat).size() == 7);
  Drawing none = face;
  for (Curve& c : none.curves) c.name += "_other";
  CHECK_THROWS_AS(reference_like_target(m, none), UserError);
}
