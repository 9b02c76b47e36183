#pragma once
// A composite grid (issue 18): the solve grid over the canvas and its margin (level 0) and
// `refine` finer levels, each halving the node spacing, that exist only near the drawing's
// curves, so that the field's resolution follows the drawing: constraints 2 px apart along a
// curve, and two lips 3 px apart pulling apart, are honoured where a 4 px (512²) or 60 px (8K)
// node spacing cannot honour them.
//
// The field is one function across the levels: on level l its value at a node is the node's
// own unknown where the node is active, and the cubic prolongation of level l - 1 elsewhere
// (plate_system.h's transfer), so that a finer level adds detail only where it exists and
// joins the coarser one without a seam. Each level's nodes own the area around them (a node
// between two coarser ones half of each's), and the plate energy sums every level's molecules
// (plate_molecules.h) weighted by the share of their area that level is the finest over, at the
// level's own scale (4^l: the plate energy of a spacing h weighs 1/h²). A constraint's spring
// acts on the finest level whose nodes round it all lie inside that level's area.
//
// This is the plain solve of it: the energy assembled over the composite grid's own unknowns as
// a sparse matrix and solved by sparse Cholesky (CHOLMOD), to measure what the discretisation can
// reach against the exact spline, and the reference that a multigrid solve of it is held to.
// Without `refine` it is the level-0 energy of build_plate_system (a test holds the two equal).
// Tears cut every level as they cut the multigrid's (tear_geometry.h): a molecule that crosses
// one is left out, and a node's prolongation drops the coarser nodes across one; the bands run
// round the whole of every tear, so that no prolonged node lies near one.
#include <glm/vec2.hpp>

#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

#include "solve/plate_system.h"

namespace rw {

struct CompositeOptions {
  int refine = 2;     // levels finer than the global grid
  double band = 6.0;  // px: how far from every curve constraint the finest level reaches; each coarser refined level twice as far
  double beta = 100;  // spring stiffness in node units of the finest level (PlateOptions::beta there)
  // Outer levels: level l < boxes.size() covers, besides its bands, the canvas plus boxes[l] of it
  // on every side (decreasing), so that the first levels are a wide coarse plate round the
  // canvas. The field far from the curves needs a wide plate, not a fine one: the plate's free
  // border parts it from the plane's spline (thin_plate.h), at 7680×4320 by up to 0.27–0.50 px
  // 256 px and more from any curve with 3/4 of the canvas a side as margin, 0.16–0.19 with 3/2,
  // and the same at half the node spacing (bench --drawing-composite).
  std::vector<double> boxes;
  // A curve constraint whose nearest other lies d px away refines only to the first level at most
  // d / density px a node (0: every one to the finest): scattered points far apart need no band
  // of fine nodes, a curve's points 2 px apart keep them all (the drawings' grids are the same).
  // 300 scattered points at 1024² (bench --composite 1): 0 gave 153 000 unknowns and 4.0 s,
  // 4 76 000 and 1.2 s, 2 54 000 and 0.43 s (the exact spline 0.49 s), within 0.0082 px of the
  // exact spline inside the hull (0: 0.0059); 1 was slower again (0.68 s) and missed them by 0.0025.
  double density = 2;
};

// The composite grid for a width × height canvas, its finest level at most `finest` px a node:
// an outer plate of 3 canvases a side, a level of 1 canvas a side at half its spacing, the
// canvas and the default grid's margin (thin_plate.h) at a quarter, 1/64 of the short side a node
// (8 px at 512²), then levels round the curves down to `finest`. (At 512² the canvas at 4 px gave
// the same field to 0.001 px mean for 3.2 times the unknowns and 6–9 times the direct solve's
// time; at 16 px, 0.011–0.013 px mean, 0.030–0.043 at 2048² against 0.013–0.020; at 7680×4320
// 120 px, 0.074 on the demo frame against 0.039 at 60 px.) The finest level reaches `band` px from the curves
// (0: 6 of its nodes at 512², growing with the square root of the canvas' long side: the field's
// error at a given spacing grows with the size of its displacements, which a scaled drawing
// scales), each coarser level twice as far. Measured (bench --drawing-composite; the README).
struct CompositeGrid {
  PlateGrid grid;  // level 0
  CompositeOptions options;
};
CompositeGrid composite_grid(int width, int height, double finest, double band = 0, double beta = 100);

class CompositePlate {
 public:
  // The field over `grid` (its level 0; grid.levels is ignored) with springs at `curves` and
  // `pins`: the finer levels are laid round the curves' constraints only, not the pins.
  static CompositePlate solve(const PlateGrid& grid, const std::vector<PlateConstraint>& curves,
                              const std::vector<PlateConstraint>& pins, const std::vector<Polyline>& tears,
                              const CompositeOptions& options);

  // The field at pixel p: bilinear on the finest level whose four nodes round p lie inside it.
  glm::dvec2 at(glm::dvec2 p) const;
  std::vector<glm::dvec2> at(const std::vector<glm::dvec2>& points) const;

  int levels() const { return int(levels_.size()); }
  double step(int level) const { return levels_[size_t(level)].step; }
  size_t unknowns() const { return unknowns_; }           // referenced unknowns, all levels
  size_t active_nodes(int level) const;                   // nodes with their own unknown

 private:
  struct Level {
    int nx = 0, ny = 0;
    double step = 1;
    std::vector<bool> refined;            // nodes whose area the next level covers (empty on the finest): a bit
                                          // each, 190 MB at 8K where a byte took 1.5 GB
    std::vector<size_t> refined_nodes;    // the same, listed
    std::unordered_map<int, int> column;  // active node → unknown (levels ≥ 1; level 0's node n is unknown n)
  };
  double frac(int l, int i, int j) const;  // share of node (i, j)'s area that level l covers
  bool inside(int l, int i, int j) const;  // node (i, j)'s area lies wholly in level l's
  bool active(int l, int i, int j) const;  // has its own unknown
  int finest_level_at(glm::dvec2 p, int& i, int& j, double& fx, double& fy) const;
  glm::dvec2 value(int l, int i, int j) const;
  struct Tap {
    int i, j;
    double w;
  };
  // The coarser nodes (on level l - 1) that node (i, j) of level l is prolonged from.
  int taps(int l, int i, int j, Tap out[16]) const;
  // Tear segments (px) near a box of pixels, from a bucket grid of kTearBucket px.
  static constexpr double kTearBucket = 16;
  template <class Fn>
  bool any_tear_near(glm::dvec2 lo, glm::dvec2 hi, Fn&& fn) const;
  bool cut_edge(int l, int i, int j, int di, int dj) const;
  bool cut_cell(int l, int i, int j) const;

  PlateGrid grid_;
  std::vector<Level> levels_;
  std::vector<std::pair<glm::dvec2, glm::dvec2>> tear_segments_;
  std::unordered_map<long long, std::vector<int>> tear_buckets_;
  std::vector<glm::dvec2> x_;   // per unknown
  std::vector<uint8_t> used_;   // per unknown: referenced by the energy
  size_t unknowns_ = 0;
  mutable std::vector<std::unordered_map<int, glm::dvec2>> memo_;
};

}  // namespace rw
