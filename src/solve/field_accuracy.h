#pragma once
// How far a solved field is from the exact thin-plate spline of the same constraints, in the
// regions the accuracy targets name (the issue's bounds: RMS over the central 80 %, max inside
// the constraints' convex hull, the field at every constraint).
#include <vector>

#include "solve/field.h"
#include "solve/plate_system.h"
#include "solve/tps_exact.h"

namespace rw {

struct FieldAccuracy {
  double rms_central = 0;     // px, over the central 80 % of the canvas (both components)
  double max_hull = 0;        // px, max |Δ − TPS| over pixels inside the constraints' hull
  double max_outside = 0;     // px, the same outside the hull
  double max_constraint = 0;  // px, max |Δ(p_k) − d_k| (how well the field meets its constraints)
};

// `tps_pixels` holds the exact spline at every pixel, interleaved (x, y), row-major, as
// ThinPlateSpline::eval_grid writes it.
FieldAccuracy field_accuracy(const Field& field, const std::vector<float>& tps_pixels, int width, int height,
                             const std::vector<PlateConstraint>& constraints);

// Where a field is compared with another on a canvas too big to compare at every pixel: the
// pixels of a lattice `stride` apart (first, `lattice` of them), then every pixel within
// `radius` of a constraint that is not on the canvas' border, where the field bends most.
struct AccuracySamples {
  std::vector<glm::dvec2> points;
  size_t lattice = 0;
};
AccuracySamples accuracy_samples(int width, int height, const std::vector<PlateConstraint>& constraints, int stride,
                                 int radius);

// |Δ − truth| at the samples inside the constraints' hull: the mean over the lattice, the
// largest over all of them. Euclidean lengths.
struct SampledError {
  double mean_hull = 0, max_hull = 0;
};
SampledError sampled_error(const Field& field, const AccuracySamples& samples, const std::vector<glm::dvec2>& truth,
                           const std::vector<glm::dvec2>& hull);
// The same for a field's values at the samples (a field that is not one grid).
SampledError sampled_error(const std::vector<glm::dvec2>& values, const AccuracySamples& samples,
                           const std::vector<glm::dvec2>& truth, const std::vector<glm::dvec2>& hull);
// max |Δ(p_k) − d_k| over the constraints, px.
double constraint_miss(const Field& field, const std::vector<PlateConstraint>& constraints);

// The constraints' positions each once, for the exact spline's fit (which refuses a position
// twice): curves that share an end (the lips' corners) give it twice, with one value (averaged
// where the two disagree).
void unique_positions(const std::vector<PlateConstraint>& constraints, std::vector<glm::dvec2>& points,
                      std::vector<glm::dvec2>& values);

// Convex hull of the constraint positions, counter-clockwise (Andrew's monotone chain).
std::vector<glm::dvec2> convex_hull(std::vector<glm::dvec2> points);
bool inside_convex(const std::vector<glm::dvec2>& hull, glm::dvec2 p);

}  // namespace rw
