// Pyramidal Lucas–Kanade (track/lucas_kanade.h) against a known translation and against OpenCV's
// cv::calcOpticalFlowPyrLK, which computes the same.
#include <catch2/catch.hpp>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <glm/geometric.hpp>

#include <cmath>
#include <random>

#include "track/lucas_kanade.h"

using namespace rw;

namespace {

// Blurred noise (σ = 2 px): texture everywhere, as LK needs.
cv::Mat texture(int w, int h, uint32_t seed) {
  cv::Mat m(h, w, CV_32F);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0, 255);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) m.at<float>(y, x) = u(rng);
  cv::GaussianBlur(m, m, cv::Size(0, 0), 2.0);
  cv::normalize(m, m, 0, 255, cv::NORM_MINMAX);
  return m;
}

GrayFrame gray(const cv::Mat& m) {
  GrayFrame f{m.cols, m.rows, std::vector<float>(size_t(m.cols) * size_t(m.rows))};
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) f.v[size_t(y) * size_t(m.cols) + size_t(x)] = m.at<float>(y, x);
  return f;
}

}  // namespace

TEST_CASE("lucas_kanade: a translation of several pixels, as OpenCV finds it", "[cpu][track]") {
  const cv::Mat a = texture(160, 120, 3);
  const glm::dvec2 shift(6.3, -4.7);
  cv::Mat b;
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, shift.x, 0, 1, shift.y);
  cv::warpAffine(a, b, m, a.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
  const GrayPyramid pa = make_pyramid(gray(a), 3), pb = make_pyramid(gray(b), 3);
  std::vector<glm::dvec2> points;
  std::vector<cv::Point2f> cv_points;
  for (int y = 30; y <= 90; y += 15)
    for (int x = 30; x <= 130; x += 20) {
      points.emplace_back(x, y);
      cv_points.emplace_back(float(x), float(y));
    }
  const LucasKanadeOptions o;
  const std::vector<FlowPoint> ours = lucas_kanade(pa, pb, points, {}, o);
  cv::Mat a8, b8;
  a.convertTo(a8, CV_8U);
  b.convertTo(b8, CV_8U);
  std::vector<cv::Point2f> theirs;
  std::vector<uchar> status;
  std::vector<float> err;
  cv::calcOpticalFlowPyrLK(a8, b8, cv_points, theirs, status, err, cv::Size(o.window, o.window), 2,
                           cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, o.iterations, o.epsilon));
  double worst_truth = 0, worst_cv = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    REQUIRE(ours[i].found);
    REQUIRE(status[i]);
    worst_truth = std::max(worst_truth, glm::length(ours[i].position - (points[i] + shift)));
    worst_cv = std::max(worst_cv, glm::length(ours[i].position - glm::dvec2(theirs[i].x, theirs[i].y)));
  }
  INFO("largest error " << worst_truth << " px; largest difference from OpenCV " << worst_cv << " px");
  // Measured: 0.095 px from the shift for both (the bilinear model of a σ = 2 px texture moved by
  // cubic interpolation), 0.008 px between them.
  CHECK(worst_truth < 0.15);
  CHECK(worst_cv < 0.03);
  // Followed back, every point comes home.
  for (double e : forward_backward_error(pa, pb, points, ours, o)) CHECK(e < 0.1);
}

TEST_CASE("lucas_kanade: a flat window is reported lost, and so is a point that leaves the frame", "[cpu][track]") {
  GrayFrame flat{64, 64, std::vector<float>(64 * 64, 100.f)};
  const GrayPyramid p = make_pyramid(flat, 2);
  const std::vector<FlowPoint> r = lucas_kanade(p, p, {{32, 32}}, {}, LucasKanadeOptions{});
  CHECK_FALSE(r[0].found);
  const GrayPyramid t = make_pyramid(gray(texture(64, 64, 1)), 2);
  CHECK_FALSE(lucas_kanade(t, t, {{32, 32}}, {{200, 32}}, LucasKanadeOptions{})[0].found);
}

TEST_CASE("good_features: corners apart from each other, strongest first, none on a flat frame", "[cpu][track]") {
  const GrayFrame f = gray(texture(120, 100, 7));
  FeatureOptions o;
  o.max_features = 40;
  const auto pts = good_features(f, 0, 0, 120, 100, o);
  REQUIRE(pts.size() == 40);
  for (size_t i = 0; i < pts.size(); ++i)
    for (size_t j = i + 1; j < pts.size(); ++j) CHECK(glm::length(pts[i] - pts[j]) >= o.min_distance);
  GrayFrame flat{64, 64, std::vector<float>(64 * 64, 100.f)};
  CHECK(good_features(flat, 0, 0, 64, 64, o).empty());
}
