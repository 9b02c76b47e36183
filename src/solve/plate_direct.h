#pragma once
// The finest level's system A u = f assembled as a sparse matrix in double and solved by a
// sparse Cholesky factorisation (Eigen's SimplicialLDLT): the plain CPU solve of the same
// discretisation that the multigrid solvers are held to. Memory grows faster than linearly;
// use it on test-sized grids (up to a few hundred nodes a side).
#include <glm/vec2.hpp>

#include <vector>

#include "solve/plate_system.h"

namespace rw {

std::vector<glm::dvec2> solve_plate_direct(const PlateSystem& sys);

// The energy E(u) of the finest level (plate_system.h), for tests.
double plate_energy(const PlateSystem& sys, const std::vector<glm::dvec2>& u);

}  // namespace rw
