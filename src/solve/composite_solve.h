#pragma once
// Two drawings' field solved on the composite grid (plate_composite.h) rather than by the
// device's multigrid: `warp --composite PX`. A direct solve on the host (512²: about 0.6 s on two
// cores, 7680×4320 15–18 s), for stills where the field must honour the drawing to issue
// 18's bounds before the multigrid solve of the same grid exists.
#include <string>

#include "drawing/drawing.h"
#include "solve/field.h"
#include "solve/thin_plate.h"

namespace rw {

struct CompositeReport {
  int levels = 0;
  double finest_step = 0;  // px between the finest level's nodes
  size_t unknowns = 0, constraints = 0;
};

class CompositePlate;
// A composite grid's field over a width × height canvas, at its finest level's spacing.
Field composite_field(const CompositePlate& plate, int width, int height);

// The field over a width × height canvas at the finest level's spacing, from the curves paired
// and resampled as solve_drawings pairs them (settings' spacing, polylines, pin_border), the
// composite grid refined round them to at most `finest` px a node (composite_grid, its springs
// CompositeOptions' default: settings.beta is the multigrid's, in other units).
Field solve_drawings_composite(const Drawing& from, const Drawing& to, const std::string& from_path,
                               const std::string& to_path, int width, int height, const DrawingSolve& settings,
                               double finest, CompositeReport* report = nullptr);

}  // namespace rw
