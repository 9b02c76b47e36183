// The fold check (solve/field_folds.h) on fields whose backward map is known: the identity, a
// uniform shrink, a shear, and a fold.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "solve/field_folds.h"

using namespace rw;

namespace {

// A field over a 20 × 20 node grid, 4 px a node, Δ(q) = f(q).
template <class F>
Field field_of(F f) {
  Field out(20, 20, 0, 0, 4);
  for (int j = 0; j < 20; ++j)
    for (int i = 0; i < 20; ++i) out.at(i, j) = f(glm::vec2(4.0f * i, 4.0f * j));
  return out;
}

}  // namespace

TEST_CASE("fold check: the Jacobian determinant of q + Δ(q) over the field's cells", "[cpu][folds]") {
  CHECK(check_folds(field_of([](glm::vec2) { return glm::vec2(3, -2); }), 0.1).min_det == Approx(1));
  // B(q) = 0.6 q: det 0.36 everywhere.
  const FoldCheck shrink = check_folds(field_of([](glm::vec2 q) { return -0.4f * q; }), 0.1);
  CHECK(shrink.min_det == Approx(0.36).epsilon(1e-5));
  CHECK(shrink.below == 0);
  CHECK(check_folds(field_of([](glm::vec2 q) { return -0.4f * q; }), 0.5).below == 19u * 19u);
  // A shear keeps the area: det 1.
  CHECK(check_folds(field_of([](glm::vec2 q) { return glm::vec2(0.7f * q.y, 0); }), 0.1).min_det == Approx(1).epsilon(1e-5));
  // Folded where x > 40: B(x) = x − 2 (x − 40) runs backwards there (det −1); the cells on the
  // left are untouched.
  const FoldCheck fold = check_folds(field_of([](glm::vec2 q) { return glm::vec2(q.x > 40 ? -2 * (q.x - 40) : 0, 0); }), 0.1);
  CHECK(fold.min_det == Approx(-1).epsilon(1e-5));
  CHECK(fold.below == 19u * 9u);  // the 9 columns of cells from x = 40 to 76
  // Where: the centres of those cells, and no other.
  std::vector<glm::dvec2> where;
  check_folds(field_of([](glm::vec2 q) { return glm::vec2(q.x > 40 ? -2 * (q.x - 40) : 0, 0); }), 0.1, &where);
  REQUIRE(where.size() == 19u * 9u);
  for (const glm::dvec2 p : where) {
    CHECK(p.x > 40);
    CHECK(p.x < 76);
    CHECK(std::fmod(p.x - 2, 4.0) == Approx(0).margin(1e-9));  // a cell's centre
    CHECK(std::fmod(p.y - 2, 4.0) == Approx(0).margin(1e-9));
  }
}
