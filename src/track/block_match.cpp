#include "track/block_match.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rw {

glm::ivec2 block_centre(glm::dvec2 p) { return glm::ivec2(int(std::lround(p.x)), int(std::lround(p.y))); }

// Two passes so that a low-contrast block keeps its variance (one-pass sums of squares of 0–255
// values lose it in the rounding).
void block_stats(const GrayFrame& f, glm::ivec2 c, int r, double& mean, double& ss) {
  double s = 0;
  for (int y = -r; y <= r; ++y)
    for (int x = -r; x <= r; ++x) s += f.clamped(c.x + x, c.y + y);
  const double n = double((2 * r + 1) * (2 * r + 1));
  mean = s / n;
  ss = 0;
  for (int y = -r; y <= r; ++y)
    for (int x = -r; x <= r; ++x) {
      const double d = f.clamped(c.x + x, c.y + y) - mean;
      ss += d * d;
    }
}

double block_score(const GrayFrame& ref, glm::ivec2 cr, const GrayFrame& next, glm::ivec2 d, int r, double tmean,
                   double tss, double flat) {
  double hmean, hss;
  block_stats(next, d, r, hmean, hss);
  double cross = 0;
  for (int y = -r; y <= r; ++y)
    for (int x = -r; x <= r; ++x)
      cross += (ref.clamped(cr.x + x, cr.y + y) - tmean) * (next.clamped(d.x + x, d.y + y) - hmean);
  return tss >= flat && hss >= flat ? cross / std::sqrt(tss * hss) : 0.0;
}

void check_block_match_options(const BlockMatchOptions& o) {
  if (o.block < 1 || o.block % 2 == 0) throw std::invalid_argument("block matching: the block side must be odd");
  if (o.search < 1 || o.search % 2 == 0) throw std::invalid_argument("block matching: the search side must be odd");
}

double parabola_peak(double l, double c, double r) {
  const double den = l - 2 * c + r;
  if (!(den < 0)) return 0.0;  // not a maximum
  return std::clamp(0.5 * (l - r) / den, -0.5, 0.5);
}

namespace {

// C(δ) of the block of `ref` centred at cr against the blocks of `next` centred at cs + δ.
std::vector<double> correlation_at(const GrayFrame& ref, glm::ivec2 cr, const GrayFrame& next, glm::ivec2 cs,
                                   const BlockMatchOptions& o) {
  const int r = o.block / 2, s = o.search / 2;
  double tmean, tss;
  block_stats(ref, cr, r, tmean, tss);
  const double flat = o.min_std * o.min_std * double(o.block) * o.block;
  std::vector<double> out;
  out.reserve(size_t(o.search) * size_t(o.search));
  for (int dy = -s; dy <= s; ++dy)
    for (int dx = -s; dx <= s; ++dx) out.push_back(block_score(ref, cr, next, cs + glm::ivec2(dx, dy), r, tmean, tss, flat));
  return out;
}

}  // namespace

std::vector<double> correlation_window(const GrayFrame& prev, const GrayFrame& next, glm::dvec2 point,
                                       const BlockMatchOptions& o) {
  check_block_match_options(o);
  return correlation_at(prev, block_centre(point), next, block_centre(point), o);
}

std::vector<BlockMatch> block_match_ref(const GrayFrame& prev, const GrayFrame& next,
                                        const std::vector<glm::dvec2>& points, const BlockMatchOptions& o) {
  return block_match_ref(prev, points, next, points, o);
}

std::vector<BlockMatch> block_match_ref(const GrayFrame& ref, const std::vector<glm::dvec2>& ref_points,
                                        const GrayFrame& next, const std::vector<glm::dvec2>& guesses,
                                        const BlockMatchOptions& o) {
  check_block_match_options(o);
  if (ref_points.size() != guesses.size()) throw std::invalid_argument("block matching: one guess per point");
  const int r = o.block / 2, s = o.search / 2, side = o.search;
  const double n = double(o.block) * o.block;
  std::vector<BlockMatch> out;
  out.reserve(ref_points.size());
  for (size_t i = 0; i < ref_points.size(); ++i) {
    BlockMatch m;
    const glm::ivec2 cr = block_centre(ref_points[i]), cs = block_centre(guesses[i]);
    double tmean, tss;
    block_stats(ref, cr, r, tmean, tss);
    const double flat = o.min_std * o.min_std * n;
    m.trackable = tss >= flat;
    if (m.trackable) {
      const std::vector<double> c = correlation_at(ref, cr, next, cs, o);
      int best = 0;
      for (int k = 1; k < int(c.size()); ++k)
        if (c[size_t(k)] > c[size_t(best)]) best = k;  // ties: the first in scan order
      const int bx = best % side, by = best / side;
      m.peak = glm::ivec2(bx - s, by - s);
      m.confidence = c[size_t(best)];
      // From the guess: its own rounding undone, the point's offset from its block's centre kept.
      m.offset = glm::dvec2(cs) + glm::dvec2(m.peak) + (ref_points[i] - glm::dvec2(cr)) - guesses[i];
      if (bx > 0 && bx + 1 < side) m.offset.x += parabola_peak(c[size_t(best - 1)], c[size_t(best)], c[size_t(best + 1)]);
      if (by > 0 && by + 1 < side)
        m.offset.y += parabola_peak(c[size_t(best - side)], c[size_t(best)], c[size_t(best + side)]);
    }
    out.push_back(m);
  }
  return out;
}

}  // namespace rw
