#include "solve/composite_solve.h"

#include <cmath>

#include "solve/plate_composite.h"

namespace rw {

Field solve_drawings_composite(const Drawing& from, const Drawing& to, const std::string& from_path,
                               const std::string& to_path, int width, int height, const DrawingSolve& settings,
                               double finest, CompositeReport* report) {
  const DrawingProblem p = drawing_problem(from, to, from_path, to_path, width, height, settings);
  const CompositeGrid g = composite_grid(width, height, finest);
  const CompositePlate cp = CompositePlate::solve(g.grid, p.curve_constraints(), p.pin_constraints(), p.tears, g.options);
  if (report) *report = {cp.levels(), cp.step(cp.levels() - 1), cp.unknowns(), p.constraints.size()};
  return composite_field(cp, width, height);
}

Field composite_field(const CompositePlate& cp, int width, int height) {
  const double step = cp.step(cp.levels() - 1);
  const int nx = int(std::ceil((width - 1) / step - 1e-9)) + 1, ny = int(std::ceil((height - 1) / step - 1e-9)) + 1;
  Field field(nx, ny, 0, 0, step);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) field.at(i, j) = glm::vec2(cp.at(glm::dvec2(i * step, j * step)));
  return field;
}

}  // namespace rw
