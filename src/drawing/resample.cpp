#include "drawing/resample.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <glm/geometric.hpp>

#include "drawing/drawing_io.h"
#include "drawing/smooth_curve.h"
#include "io/user_error.h"

namespace rw {

double curve_length(const std::vector<glm::dvec2>& pts, bool closed) {
  double length = 0.0;
  for (std::size_t i = 1; i < pts.size(); ++i) length += glm::distance(pts[i - 1], pts[i]);
  if (closed && pts.size() > 1) length += glm::distance(pts.back(), pts.front());
  return length;
}

std::vector<glm::dvec2> resample_by_arc_length(const std::vector<glm::dvec2>& pts, bool closed, int count) {
  if (pts.empty()) throw std::invalid_argument("resample_by_arc_length: no points");
  if (pts.size() == 1) {
    if (count != 1) throw std::invalid_argument("resample_by_arc_length: a one-point curve resamples to 1 point");
    return pts;
  }
  if (count < (closed ? 1 : 2)) {
    throw std::invalid_argument("resample_by_arc_length: count " + std::to_string(count) + " is too small");
  }

  // Vertices in walking order; a closed curve walks back to its first point.
  std::vector<glm::dvec2> path(pts);
  if (closed) path.push_back(pts.front());
  std::vector<double> at(path.size(), 0.0);  // arc length at each vertex
  for (std::size_t i = 1; i < path.size(); ++i) at[i] = at[i - 1] + glm::distance(path[i - 1], path[i]);
  const double length = at.back();
  if (!(length > 0.0)) return std::vector<glm::dvec2>(static_cast<std::size_t>(count), pts.front());

  std::vector<glm::dvec2> out;
  out.reserve(static_cast<std::size_t>(count));
  const double step = closed ? length / count : length / (count - 1);
  const std::size_t last_segment = path.size() - 2;
  std::size_t seg = 0;
  for (int k = 0; k < count; ++k) {
    const double t = k * step;
    // Moving on while the segment ends at or before t also steps over zero-length segments
    // (repeated points), which would otherwise divide by zero below.
    while (seg < last_segment && at[seg + 1] <= t) ++seg;
    const double seg_length = at[seg + 1] - at[seg];
    const double f = seg_length > 0.0 ? std::clamp((t - at[seg]) / seg_length, 0.0, 1.0) : 0.0;
    out.push_back(path[seg] + f * (path[seg + 1] - path[seg]));
  }
  // k * step can land a rounding error short of or past the end; the last point is kept exactly.
  if (!closed) out.back() = pts.back();
  return out;
}

int point_count_for_length(double length, bool closed, double spacing) {
  if (!(spacing > 0.0) || !std::isfinite(spacing)) {
    throw std::invalid_argument("point_count_for_length: spacing must be positive");
  }
  if (!(length >= 0.0) || !std::isfinite(length)) {
    throw std::invalid_argument("point_count_for_length: length must be finite and not negative");
  }
  const double segments = std::ceil(length / spacing);
  if (segments > double(std::numeric_limits<int>::max() - 1)) {
    throw std::invalid_argument("point_count_for_length: too many points");
  }
  const int n = static_cast<int>(segments);
  return closed ? std::max(3, n) : std::max(2, n + 1);
}

namespace {

// "b.json: no curve "x" (it is in a.json)", or the plural for several.
void check_all_present(const Drawing& have, const Drawing& lack, const std::string& have_path,
                       const std::string& lack_path) {
  std::vector<std::string> missing;
  for (const Curve& c : have.curves) {
    if (lack.find(c.name) == nullptr) missing.push_back(c.name);
  }
  if (missing.empty()) return;
  if (missing.size() == 1) {
    throw file_error(lack_path, "no curve " + quote_names(missing) + " (it is in " + have_path + ")");
  }
  throw file_error(lack_path, "no curves " + quote_names(missing) + " (they are in " + have_path + ")");
}

}  // namespace

std::vector<CurvePair> pair_curves(const Drawing& from, const Drawing& to, const std::string& from_path,
                                   const std::string& to_path, double spacing, bool smooth) {
  if (!(spacing > 0.0) || !std::isfinite(spacing)) throw std::invalid_argument("pair_curves: spacing must be positive");
  check_all_present(from, to, from_path, to_path);
  check_all_present(to, from, to_path, from_path);

  std::vector<CurvePair> pairs;
  pairs.reserve(from.curves.size());
  long long total = 0;
  for (const Curve& a : from.curves) {
    const Curve& b = *to.find(a.name);
    const std::string name = quote_name(a.name);
    if (a.closed != b.closed) {
      throw file_error(to_path, "curve " + name + " is " + (b.closed ? "closed" : "open") + " but in " + from_path +
                                    " it is " + (a.closed ? "closed" : "open"));
    }
    if ((a.points.size() == 1) != (b.points.size() == 1)) {
      throw file_error(to_path, "curve " + name + " has " + std::to_string(b.points.size()) + " point" +
                                    (b.points.size() == 1 ? "" : "s") + " but in " + from_path + " it has " +
                                    std::to_string(a.points.size()) +
                                    " (a point feature must be one point in both drawings)");
    }

    CurvePair pair;
    pair.name = a.name;
    pair.closed = a.closed;
    // The tear flag belongs to the result: the warp opens a seam where the output drawing asks
    // for one, so a mouth drawn shut in `from` and open in `to` tears.
    pair.tear = b.tear;
    if (a.points.size() == 1) {
      pair.from = a.points;
      pair.to = b.points;
      total += 1;
    } else {
      const double la = curve_length(a.points, a.closed);
      const double lb = curve_length(b.points, b.closed);
      const double longer = std::max(la, lb);
      const std::string& longer_path = la >= lb ? from_path : to_path;
      // Checked as a length before counting, so an absurd curve cannot overflow the count.
      if (longer / spacing >= double(max_paired_points)) {
        std::ostringstream what;
        what << "curve " << name << " is " << longer << " px long, too long to pair at " << spacing
             << " px spacing (at most " << max_paired_points << " points)";
        throw file_error(longer_path, what.str());
      }
      const int n = point_count_for_length(longer, a.closed, spacing);
      total += n;
      if (total > max_paired_points) {
        std::ostringstream what;
        what << "curve " << name << " brings the paired curves to " << total << " points at " << spacing
             << " px spacing, over the limit of " << max_paired_points;
        throw file_error(longer_path, what.str());
      }
      // Smooth curves written out in chords of a quarter of the spacing, so that the resampled
      // points lie on them to well within a hundredth of a pixel (the sagitta of a 0.5 px chord
      // on a 2 px radius is 0.016 px; drawn curves bend far less). The count stays the
      // polyline's: the smooth curve is a few per cent longer at most.
      const auto along = [&](const Curve& k) { return smooth ? smooth_curve_points(k, 16, spacing / 4) : k.points; };
      pair.from = resample_by_arc_length(along(a), a.closed, n);
      pair.to = resample_by_arc_length(along(b), b.closed, n);
    }
    pairs.push_back(std::move(pair));
  }
  return pairs;
}

}  // namespace rw
