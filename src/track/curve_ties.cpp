#include "track/curve_ties.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

namespace rw {

bool ends_meet(glm::dvec2 a, glm::dvec2 b) { return glm::length(a - b) <= 1.5; }

std::vector<std::vector<CurvePoint>> shared_ends(const std::vector<Curve>& curves) {
  // Every open curve's two ends, grouped by ends_meet, transitively (ends in a chain each within
  // 1.5 px of the next are one group): each end in one group at most.
  std::vector<CurvePoint> ends;
  for (size_t c = 0; c < curves.size(); ++c)
    if (!curves[c].closed && curves[c].points.size() >= 2) {
      ends.push_back({c, 0});
      ends.push_back({c, curves[c].points.size() - 1});
    }
  std::vector<size_t> root(ends.size());
  for (size_t i = 0; i < ends.size(); ++i) root[i] = i;
  auto find = [&](size_t i) {
    while (root[i] != i) i = root[i] = root[root[i]];
    return i;
  };
  auto at = [&](const CurvePoint& e) { return curves[e.curve].points[e.point]; };
  for (size_t i = 0; i < ends.size(); ++i)
    for (size_t j = i + 1; j < ends.size(); ++j)
      if (ends[i].curve != ends[j].curve && ends_meet(at(ends[i]), at(ends[j]))) root[find(j)] = find(i);
  std::vector<std::vector<CurvePoint>> groups;
  std::vector<size_t> group_of(ends.size(), size_t(-1));
  for (size_t i = 0; i < ends.size(); ++i) {
    const size_t r = find(i);
    if (group_of[r] == size_t(-1)) {
      group_of[r] = groups.size();
      groups.emplace_back();
    }
    groups[group_of[r]].push_back(ends[i]);
  }
  groups.erase(std::remove_if(groups.begin(), groups.end(), [](const auto& g) { return g.size() < 2; }), groups.end());
  return groups;
}

std::vector<char> follow_points_beyond(const std::vector<Curve>& key, const std::vector<std::vector<glm::dvec2>>& offsets,
                                       const std::vector<Curve>& now, const std::vector<std::vector<char>>& confirmed,
                                       const std::vector<Affine2>& motion, double sigma, double weight,
                                       CurveMeasurements& m) {
  std::vector<char> changed(key.size(), 0);
  if (sigma <= 0 || weight <= 0) return changed;
  auto on_loop = [&](size_t c, size_t i) { return glm::length(offsets[c][i]) > 1e-9; };
  for (size_t c = 0; c < key.size(); ++c)
    for (size_t i = 0; i < key[c].points.size(); ++i) {
      if (!on_loop(c, i) || confirmed[c][i]) continue;
      const glm::dvec2 out = glm::normalize(offsets[c][i]), p = key[c].points[i];
      double sum = 0;
      glm::dvec2 moved(0.0);
      for (size_t c2 = 0; c2 < key.size(); ++c2) {
        if (c2 == c) continue;
        for (size_t j = 0; j < key[c2].points.size(); ++j) {
          if (!confirmed[c2][j] || !on_loop(c2, j)) continue;
          const glm::dvec2 d = key[c2].points[j] - p;
          if (glm::dot(d, out) <= 0.5) continue;  // not beyond it: beside it, or the same corner
          const double g = std::exp(-glm::dot(d, d) / (2 * sigma * sigma));
          moved += g * (now[c2].points[j] - motion[c](key[c2].points[j]));
          sum += g;
        }
      }
      if (sum < 1e-3) continue;
      const glm::dvec2 target = motion[c](p) + moved / sum;
      const double w = m.weight[c][i], wt = weight * std::min(1.0, sum);
      m.at[c][i] = (w * m.at[c][i] + wt * target) / (w + wt);
      m.weight[c][i] = w + wt;
      changed[c] = 1;
    }
  return changed;
}

std::vector<std::vector<glm::dvec2>> joined_ends(const std::vector<std::vector<CurvePoint>>& groups,
                                                 const std::vector<Curve>& key, const std::vector<Curve>& now,
                                                 const CurveMeasurements& m, const std::vector<Affine2>& motion) {
  std::vector<std::vector<glm::dvec2>> out;
  for (const auto& group : groups) {
    glm::dvec2 key_centre(0.0);
    for (const CurvePoint& e : group) key_centre += key[e.curve].points[e.point];
    key_centre /= double(group.size());
    // Each end's offset from the group's centre in the keyframe (up to ends_meet's 1.5 px, as
    // drawn or snapped), moved with its curve.
    auto offset = [&](const CurvePoint& e) { return motion[e.curve].linear * (key[e.curve].points[e.point] - key_centre); };
    glm::dvec2 measured(0.0), fitted(0.0);
    double sw = 0;
    for (const CurvePoint& e : group) {
      const double w = m.weight[e.curve][e.point];
      measured += w * (m.at[e.curve][e.point] - offset(e));
      sw += w;
      fitted += now[e.curve].points[e.point] - offset(e);
    }
    const glm::dvec2 centre = sw > 1e-9 ? measured / sw : fitted / double(group.size());
    std::vector<glm::dvec2> ends;
    for (const CurvePoint& e : group) ends.push_back(centre + offset(e));
    out.push_back(std::move(ends));
  }
  return out;
}

}  // namespace rw
