// Horn–Schunck optical flow (track/horn_schunck.h) held to motions known exactly: blurred noise,
// made as a function so that any point can be rendered, at the points a known transform takes
// each pixel back to, rounded to 8 bits as a camera would.
#include <catch2/catch.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>

#include "track/horn_schunck.h"

using namespace rw;

namespace {

// One Gaussian blob (σ = 3 px, height ±60 gray levels) at a random place in every 4 px cell of
// the plane from −64 to 352: blurred white noise, with detail from ~8 px up, the way a photograph
// has it, and no period for a large motion to alias with. Blobs further than 3 cells away are
// below 0.1 gray level and left out.
double texture(double x, double y) {
  constexpr int cell = 4, cells = 104, reach = 3;
  constexpr double origin = -64, sigma = 3;
  struct Blob {
    double x, y, height;
  };
  static const std::vector<Blob> blobs = [] {
    std::vector<Blob> b;
    uint32_t state = 12345;
    auto uniform = [&] {
      state = state * 1664525u + 1013904223u;
      return double(state >> 8) / double(1u << 24);
    };
    for (int j = 0; j < cells; ++j)
      for (int i = 0; i < cells; ++i) {
        const double bx = origin + (i + uniform()) * cell, by = origin + (j + uniform()) * cell;
        b.push_back({bx, by, 60.0 * (2.0 * uniform() - 1.0)});
      }
    return b;
  }();
  const int ci = int(std::floor((x - origin) / cell)), cj = int(std::floor((y - origin) / cell));
  double v = 128;
  for (int j = std::max(cj - reach, 0); j <= std::min(cj + reach, cells - 1); ++j)
    for (int i = std::max(ci - reach, 0); i <= std::min(ci + reach, cells - 1); ++i) {
      const Blob& b = blobs[size_t(j) * cells + size_t(i)];
      const double r2 = (x - b.x) * (x - b.x) + (y - b.y) * (y - b.y);
      v += b.height * std::exp(-r2 / (2 * sigma * sigma));
    }
  return v;
}

// Pixel q of the frame shows the texture at source(q).
GrayFrame render(int w, int h, const std::function<glm::dvec2(glm::dvec2)>& source) {
  GrayFrame f{w, h, std::vector<float>(size_t(w) * size_t(h))};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const glm::dvec2 s = source(glm::dvec2(x, y));
      f.v[size_t(y) * size_t(w) + size_t(x)] = float(std::clamp(std::round(texture(s.x, s.y)), 0.0, 255.0));
    }
  return f;
}

GrayFrame still(int w, int h) {
  return render(w, h, [](glm::dvec2 q) { return q; });
}

// Frame b of content moved by d: the flow from a to b is d everywhere.
GrayFrame moved(int w, int h, glm::dvec2 d) {
  return render(w, h, [d](glm::dvec2 q) { return q - d; });
}

struct FlowError {
  double mean = 0, p95 = 0, max = 0;  // end-point error, px
  glm::dvec2 mean_flow{0};
};

// Over the cubes at least `band` px from every border; truth(p) is the flow at point p.
FlowError flow_error(const FlowField& f, int band, const std::function<glm::dvec2(glm::dvec2)>& truth) {
  FlowError e;
  std::vector<double> errors;
  for (int y = band; y < f.height - band; ++y)
    for (int x = band; x < f.width - band; ++x) {
      const glm::dvec2 got(f.at(x, y));
      errors.push_back(glm::length(got - truth(glm::dvec2(x + 0.5, y + 0.5))));
      e.mean += errors.back();
      e.mean_flow += got;
    }
  e.mean /= double(errors.size());
  e.mean_flow /= double(errors.size());
  std::sort(errors.begin(), errors.end());
  e.p95 = errors[errors.size() * 95 / 100];
  e.max = errors.back();
  return e;
}

FlowError translation_error(const FlowField& f, int band, glm::dvec2 d) {
  return flow_error(f, band, [d](glm::dvec2) { return d; });
}

bool all_finite(const FlowField& f) {
  return std::all_of(f.uv.begin(), f.uv.end(), [](glm::vec2 p) { return std::isfinite(p.x) && std::isfinite(p.y); });
}

constexpr int side = 256;  // four pyramid levels by default: the coarsest is 32 px

}  // namespace

TEST_CASE("horn-schunck: the local average weighs edge neighbours 1/6 and corners 1/12", "[cpu][flow]") {
  // Powers of two, so every neighbour's share reads back exactly and none can stand in for
  // another.
  FlowField f{3, 3, {}};
  const float u[9] = {1, 2, 4, 8, 256, 16, 32, 64, 128};
  for (float x : u) f.uv.push_back(glm::vec2(x, -2 * x));
  const glm::vec2 m = local_average(f, 1, 1);
  const float corners = 1 + 4 + 32 + 128, edges = 2 + 8 + 16 + 64;
  CHECK(m.x == Approx(edges / 6 + corners / 12).epsilon(1e-6));
  CHECK(m.y == Approx(-2 * (edges / 6 + corners / 12)).epsilon(1e-6));
  CHECK(average_edge_weight * 4 + average_corner_weight * 4 == Approx(1.0f));
  // At a corner the missing neighbours are the corner pixel itself, repeated (borders replicated).
  const glm::vec2 c = local_average(f, 0, 0);
  CHECK(c.x == Approx((1 + 2 + 1 + 8) / 6.0f + (1 + 2 + 8 + 256) / 12.0f).epsilon(1e-6));
}

TEST_CASE("horn-schunck: the first sweeps follow Fig. 4.2 and average with the same weights", "[cpu][flow]") {
  // One bright pixel in frame a: only the four cubes holding it have derivatives. The first
  // sweep from zero moves just those; on the second every other cube, having E_x = E_y = E_t = 0,
  // takes exactly the weighted average of the first sweep's field around it.
  const int w = 9, h = 7;
  GrayFrame a{w, h, std::vector<float>(size_t(w) * size_t(h), 50.0f)}, b = a;
  a.v[size_t(3) * w + 4] = 90.0f;
  HornSchunckOptions o;
  o.pyramid = false;
  o.iterations = 1;
  const FlowField one = horn_schunck(a, b, o);
  o.iterations = 2;
  const FlowField two = horn_schunck(a, b, o);
  int moved = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const bool holds_pixel = (x == 3 || x == 4) && (y == 2 || y == 3);
      if (holds_pixel) {
        moved += one.at(x, y) != glm::vec2(0);
        continue;
      }
      CHECK(one.at(x, y) == glm::vec2(0));
      const glm::vec2 expected = local_average(one, x, y);
      CHECK(two.at(x, y).x == Approx(expected.x).margin(1e-7));
      CHECK(two.at(x, y).y == Approx(expected.y).margin(1e-7));
    }
  CHECK(moved == 4);
  // The first sweep from zero is −(E_x, E_y) E_t / (α² + E_x² + E_y²), Fig. 4.2's estimates with j
  // for x and i for y: the pixel of 90 among 50s is the top-right sample of cube (3, 3), giving
  // E_x = 10, E_y = −10, E_t = −10, and the top-left one of cube (4, 3), giving −10, −10, −10.
  CHECK(one.at(3, 3).x == Approx(1.0 / 3));
  CHECK(one.at(3, 3).y == Approx(-1.0 / 3));
  CHECK(one.at(4, 3).x == Approx(-1.0 / 3));
  CHECK(one.at(4, 3).y == Approx(-1.0 / 3));
  CHECK(two.at(5, 3).x == Approx(one.at(4, 3).x / 6 + one.at(4, 2).x / 12).margin(1e-7));
  CHECK(two.at(2, 1).x == Approx(one.at(3, 2).x / 12).margin(1e-7));
}

TEST_CASE("horn-schunck: a sub-pixel translation is recovered at one level, as in the thesis", "[cpu][flow]") {
  const glm::dvec2 d(0.4, -0.3);
  HornSchunckOptions o;
  o.pyramid = false;
  const FlowField f = horn_schunck(still(side, side), moved(side, side, d), o);
  const FlowError e = translation_error(f, 16, d);
  INFO("mean error " << e.mean << " px, 95th percentile " << e.p95 << " px, max " << e.max << " px, mean flow ("
                       << e.mean_flow.x << ", " << e.mean_flow.y << ")");
  CHECK(e.mean < 0.1 * glm::length(d));
  CHECK(e.p95 < 0.1 * glm::length(d));
  CHECK(glm::length(e.mean_flow - d) < 0.03 * glm::length(d));
}

TEST_CASE("horn-schunck: the pyramid recovers translations of several pixels; one level does not", "[cpu][flow]") {
  for (glm::dvec2 d : {glm::dvec2(5, 0), glm::dvec2(0, -5), glm::dvec2(3.5, -4)}) {
    const GrayFrame a = still(side, side), b = moved(side, side, d);
    const int band = 24;  // the content that enters or leaves through the border, and then some
    HornSchunckOptions o;
    const FlowError pyramid = translation_error(horn_schunck(a, b, o), band, d);
    o.pyramid = false;
    const FlowError single = translation_error(horn_schunck(a, b, o), band, d);
    INFO("d = (" << d.x << ", " << d.y << "): pyramid mean error " << pyramid.mean << " px, 95th percentile "
                 << pyramid.p95 << ", max " << pyramid.max << "; one level mean error " << single.mean
                 << " px, mean flow (" << single.mean_flow.x << ", " << single.mean_flow.y << ")");
    CHECK(pyramid.max < 0.1 * glm::length(d));
    CHECK(single.mean > 0.2 * glm::length(d));
  }
}

// What the tracker does frame after frame (TrackOptions::flow_from_first): a flow from the first
// frame to frame k, started from the flow to frame k − 1, a pixel or so off.
TEST_CASE("horn-schunck: started from a nearby flow, it refines it; from zero, one level cannot", "[cpu][flow]") {
  const glm::dvec2 d(7.3, -5.6), start(6.5, -4.9);
  const GrayFrame a = still(side, side), b = moved(side, side, d);
  const int band = 24;
  HornSchunckOptions o;
  o.pyramid = false;
  const FlowField initial{side, side, std::vector<glm::vec2>(size_t(side) * side, glm::vec2(start))};
  const FlowError from_start = translation_error(horn_schunck(a, b, o, nullptr, &initial), band, d);
  const FlowError from_zero = translation_error(horn_schunck(a, b, o), band, d);
  o.pyramid = true;
  const FlowError pyramid = translation_error(horn_schunck(a, b, o, nullptr, &initial), band, d);
  INFO("one level from the start: mean error " << from_start.mean << " px, max " << from_start.max
                                               << "; from zero: mean " << from_zero.mean << "; pyramid from the start: mean "
                                               << pyramid.mean << ", max " << pyramid.max);
  CHECK(from_start.max < 0.05 * glm::length(d));
  CHECK(pyramid.max < 0.05 * glm::length(d));
  CHECK(from_zero.mean > 0.5 * glm::length(d));
  const FlowField wrong{side - 1, side, std::vector<glm::vec2>(size_t(side - 1) * side)};
  CHECK_THROWS_AS(horn_schunck(a, b, o, nullptr, &wrong), std::invalid_argument);
}

TEST_CASE("horn-schunck: a small rotation with a zoom is recovered approximately", "[cpu][flow]") {
  // Frame b turns frame a by 1.5° and scales it by 1.02 about the centre: 0.033 px of motion per
  // pixel from the centre, 4.9 px at the corners of the measured area.
  const double angle = 1.5 * 3.141592653589793 / 180, scale = 1.02;
  const glm::dvec2 c(side / 2.0, side / 2.0);
  const double cs = std::cos(angle), sn = std::sin(angle);
  auto forward = [&](glm::dvec2 p) {
    const glm::dvec2 r = p - c;
    return c + scale * glm::dvec2(cs * r.x - sn * r.y, sn * r.x + cs * r.y);
  };
  auto back = [&](glm::dvec2 q) {
    const glm::dvec2 r = (q - c) / scale;
    return c + glm::dvec2(cs * r.x + sn * r.y, -sn * r.x + cs * r.y);
  };
  const GrayFrame a = still(side, side), b = render(side, side, back);
  const FlowField f = horn_schunck(a, b, HornSchunckOptions{});
  const FlowError e = flow_error(f, 24, [&](glm::dvec2 p) { return forward(p) - p; });
  // The rotation's curl and the zoom's divergence come out as made: 2 sin(angle) and
  // 2 (scale cos(angle) − 1) per pixel, from central differences over the middle of the field.
  const int m = side / 2, k = 40;
  const glm::vec2 dx = (f.at(m + k, m) - f.at(m - k, m)) / float(2 * k);
  const glm::vec2 dy = (f.at(m, m + k) - f.at(m, m - k)) / float(2 * k);
  const double curl = dx.y - dy.x, divergence = dx.x + dy.y;
  INFO("mean error " << e.mean << " px, 95th percentile " << e.p95 << " px, max " << e.max << " px; curl " << curl
                     << ", divergence " << divergence);
  CHECK(e.mean < 0.1);
  CHECK(e.max < 0.4);
  CHECK(curl == Approx(2 * scale * sn).epsilon(0.1));
  CHECK(divergence == Approx(2 * (scale * cs - 1)).epsilon(0.1));
}

TEST_CASE("horn-schunck: a region gives the full-frame flow inside it", "[cpu][flow]") {
  const int w = 320, h = 240;
  const glm::dvec2 d(2.5, -1.5);
  const GrayFrame a = still(w, h), b = moved(w, h, d);
  for (bool pyramid : {false, true}) {
    HornSchunckOptions o;
    o.pyramid = pyramid;
    const FlowField full = horn_schunck(a, b, o);
    const Region r{101, 67, 201, 147};
    const FlowField part = horn_schunck(a, b, o, &r);
    double worst = 0;
    for (int y = r.y0; y < r.y1; ++y)
      for (int x = r.x0; x < r.x1; ++x) worst = std::max(worst, double(glm::length(part.at(x, y) - full.at(x, y))));
    INFO((pyramid ? "pyramid" : "one level") << ": largest difference inside the region " << worst << " px");
    CHECK(worst < 0.01);
    // Outside the region and its margin nothing was solved.
    CHECK(part.at(10, 10) == glm::vec2(0));
    CHECK(part.at(w - 1, h - 1) == glm::vec2(0));
  }
}

TEST_CASE("horn-schunck: flat frames give zero flow and no NaN, even when the brightness changes", "[cpu][flow]") {
  for (bool pyramid : {false, true}) {
    HornSchunckOptions o;
    o.pyramid = pyramid;
    const GrayFrame a{64, 48, std::vector<float>(64 * 48, 100.0f)};
    GrayFrame b = a;
    CHECK(horn_schunck(a, b, o).uv == std::vector<glm::vec2>(64 * 48, glm::vec2(0)));
    std::fill(b.v.begin(), b.v.end(), 130.0f);
    const FlowField f = horn_schunck(a, b, o);
    CHECK(all_finite(f));
    CHECK(f.uv == std::vector<glm::vec2>(64 * 48, glm::vec2(0)));
  }
  // Frames of one pixel, one row and one column have no interior at all.
  for (auto [w, h] : {std::pair{1, 1}, std::pair{7, 1}, std::pair{1, 5}}) {
    const GrayFrame a = still(w, h), b = moved(w, h, {0.5, 0.5});
    CHECK(all_finite(horn_schunck(a, b, HornSchunckOptions{})));
  }
}

TEST_CASE("horn-schunck: gray is Rec. 601 luma; bad arguments are refused", "[cpu][flow]") {
  Image im = Image::blank(2, 1);
  const uint8_t px[8] = {255, 0, 0, 255, 10, 200, 30, 0};
  std::copy(px, px + 8, im.rgba.begin());
  const GrayFrame g = to_gray(im);
  CHECK(g.at(0, 0) == Approx(0.299 * 255));
  CHECK(g.at(1, 0) == Approx(0.299 * 10 + 0.587 * 200 + 0.114 * 30));

  const GrayFrame a = still(16, 16), b = still(16, 12);
  CHECK_THROWS_AS(horn_schunck(a, b, HornSchunckOptions{}), std::invalid_argument);
  HornSchunckOptions o;
  o.alpha = 0;
  CHECK_THROWS_AS(horn_schunck(a, a, o), std::invalid_argument);
}

TEST_CASE("horn-schunck: sample_flow reads the cube centres at half pixels", "[cpu][flow]") {
  FlowField f{2, 2, {glm::vec2(0, 0), glm::vec2(1, 0), glm::vec2(0, 2), glm::vec2(1, 2)}};
  CHECK(sample_flow(f, {0.5f, 0.5f}) == glm::vec2(0, 0));
  CHECK(sample_flow(f, {1.5f, 1.5f}) == glm::vec2(1, 2));
  CHECK(sample_flow(f, {1.0f, 1.0f}) == glm::vec2(0.5f, 1.0f));
  CHECK(sample_flow(f, {-3.0f, 9.0f}) == glm::vec2(0, 2));  // clamped
}
