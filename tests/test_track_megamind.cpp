// `rotowarp track` on real footage nobody here made: Megamind.avi of Debian's opencv-doc, shot 2
// (frames 98–153, a man with glasses in three-quarter view, talking) and shot 4 (200–269, the same
// man close, turning, blinking, with strong expressions), from drawings of their first frames
// made from the landmarks there (tests/data/megamind_shot*.drawing.json). The outside truth is
// dlib's 68 landmarks (tools/landmarks), with what is visibly wrong left out: whole frames
// ("untrusted": dlib put the face elsewhere) and, per frame, the landmarks that are off their
// feature ("untrusted_landmarks": on this cartoon dlib puts the brows at a human height above the
// eyes, on the glasses' rim, and the eyes' corners at the edges of the irises, far inside the
// large eyes), each listed with what it looks like. They were marked from sheets of dlib's points
// alone, without the tracker's (tools/landmarks/review_sheets.py). A landmark is compared on a
// frame only where it is trusted there and on the first frame (drift is measured from the first
// frame's offset); the mouth opening only on frames where 62 and 66 are trusted.
//
// Issue 16's targets: drift from dlib median ≤ 0.05 and 95th percentile ≤ 0.12 inter-ocular
// distances; the mouth opening correlating with dlib's at r ≥ 0.85; no new self-crossing; every
// gap within 0.4–2.5× its frame-0 length. Not all are reached yet; where a check below is looser
// than the target, it says so and holds what was reached, so that it fails on a regression.
#include <catch2/catch.hpp>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>

#include "drawing/drawing_io.h"
#include "retarget/reference_frame.h"
#include "temp_dir.h"
#include "track/curve_shape.h"
#include "track/curve_ties.h"
#include "track/track_job.h"

using namespace rw;

namespace {

const std::string kClip = ROTOWARP_OPENCV_DATA "/Megamind.avi";

struct Landmarks {
  int first = 0, last = 0;
  std::map<std::string, std::vector<int>> drawing;  // curve → the landmark of each point
  std::set<int> untrusted;
  std::set<std::pair<int, int>> untrusted_landmarks;  // (frame, landmark)
  std::map<int, std::vector<glm::dvec2>> frames;
  bool trusted(int frame, int landmark) const {
    return !untrusted_landmarks.count({frame, landmark}) && !untrusted_landmarks.count({first, landmark});
  }
};

Landmarks read_landmarks(const std::string& path) {
  std::ifstream in(path);
  const nlohmann::json j = nlohmann::json::parse(in);
  Landmarks l;
  l.first = j["first"];
  l.last = j["last"];
  for (const auto& [name, ids] : j["drawing"].items()) l.drawing[name] = ids.get<std::vector<int>>();
  for (int k : j["untrusted"]) l.untrusted.insert(k);
  if (j.contains("untrusted_landmarks"))
    for (const auto& u : j["untrusted_landmarks"])
      for (int k : u["frames"])
        for (int i : u["landmarks"]) l.untrusted_landmarks.insert({k, i});
  for (const auto& f : j["frames"]) {
    std::vector<glm::dvec2> p;
    for (const auto& q : f["points"]) p.emplace_back(q[0].get<double>(), q[1].get<double>());
    l.frames[f["index"].get<int>()] = p;
  }
  return l;
}

// The points compared with dlib: eye corners, mouth corners, mid lips, brow ends, nose bottom.
const std::vector<int> kCompared = {36, 39, 42, 45, 48, 54, 51, 57, 62, 66, 17, 21, 22, 26, 33};

struct Figures {
  double drift_median = 0, drift_p95 = 0, mouth_r = 0;
  int new_crossings = 0, gaps_outside = 0, frames = 0;
  int ends_apart = 0;  // frames × shared ends (a mouth's corners) over 3 px from where they were drawn to each other
  double ends_max = 0;  // px, the farthest
  std::map<int, double> frame_median;  // per trusted frame, the median drift of its points
};

glm::dvec2 where(const MotionFrame& f, const Landmarks& l, int landmark) {
  for (const Curve& c : f.curves) {
    const auto& ids = l.drawing.at(c.name);
    const auto it = std::find(ids.begin(), ids.end(), landmark);
    if (it != ids.end()) return c.points[size_t(it - ids.begin())];
  }
  FAIL("landmark " << landmark << " is on no curve");
  return {};
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// `reviewed`: without the landmarks marked untrusted on a frame (all of them otherwise).
Figures measure(const Motion& m, const Landmarks& l, const Drawing& frame0, bool reviewed = true) {
  Figures out;
  std::map<int, glm::dvec2> offset0;
  for (int i : kCompared) offset0[i] = where(m.frames.front(), l, i) - l.frames.at(l.first)[size_t(i)];
  std::vector<double> drift, ours, theirs;
  const auto ends = shared_ends(frame0.curves);
  for (const MotionFrame& f : m.frames) {
    ++out.frames;
    for (const auto& group : ends)
      for (const CurvePoint& e : group) {
        const auto at = [&](const std::vector<Curve>& curves, const CurvePoint& p) { return curves[p.curve].points[p.point]; };
        const double d = glm::length(at(f.curves, e) - at(f.curves, group[0]) - (at(frame0.curves, e) - at(frame0.curves, group[0])));
        out.ends_apart += d > 3.0;
        out.ends_max = std::max(out.ends_max, d);
      }
    for (size_t c = 0; c < f.curves.size(); ++c) {
      const Curve& key = frame0.curves[c];
      out.new_crossings += self_crossings(f.curves[c].points, key.closed) > self_crossings(key.points, key.closed);
      const size_t n = key.points.size();
      for (size_t i = 0; i + (key.closed ? 0 : 1) < n; ++i) {
        const double g = glm::length(f.curves[c].points[(i + 1) % n] - f.curves[c].points[i]) /
                         glm::length(key.points[(i + 1) % n] - key.points[i]);
        out.gaps_outside += g < 0.4 || g > 2.5;
      }
    }
    if (l.untrusted.count(f.index) || !l.frames.count(f.index)) continue;
    const auto& lm = l.frames.at(f.index);
    const double iod = glm::length(lm[36] - lm[45]);
    std::vector<double> here;
    for (int i : kCompared)
      if (!reviewed || l.trusted(f.index, i)) here.push_back(glm::length(where(f, l, i) - lm[size_t(i)] - offset0[i]) / iod);
    drift.insert(drift.end(), here.begin(), here.end());
    if (!here.empty()) out.frame_median[f.index] = median(here);
    if (reviewed && !(l.trusted(f.index, 62) && l.trusted(f.index, 66))) continue;
    ours.push_back(glm::length(where(f, l, 62) - where(f, l, 66)) / iod);
    theirs.push_back(glm::length(lm[62] - lm[66]) / iod);
  }
  std::sort(drift.begin(), drift.end());
  out.drift_median = drift[drift.size() / 2];
  out.drift_p95 = drift[drift.size() * 95 / 100];
  double ma = 0, mb = 0;
  for (size_t i = 0; i < ours.size(); ++i) ma += ours[i], mb += theirs[i];
  ma /= double(ours.size());
  mb /= double(ours.size());
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < ours.size(); ++i) {
    sab += (ours[i] - ma) * (theirs[i] - mb);
    saa += (ours[i] - ma) * (ours[i] - ma);
    sbb += (theirs[i] - mb) * (theirs[i] - mb);
  }
  out.mouth_r = sab / std::sqrt(saa * sbb);
  return out;
}

TrackJob shot_job(const std::string& shot, const Landmarks& l, const std::string& out) {
  TrackJob job;
  job.video = kClip;
  job.drawing = ROTOWARP_TEST_DATA "/megamind_" + shot + ".drawing.json";
  job.output = out;
  job.range = {l.first, l.last};
  job.snap_first = false;  // the drawing is the landmarks themselves
  job.on_device = false;
  return job;
}

// A keyframe's drawing from dlib's landmarks of that frame.
std::string keyframe_from_landmarks(const Landmarks& l, const Drawing& frame0, int k, const std::string& path) {
  Drawing d = frame0;
  for (Curve& c : d.curves)
    for (size_t i = 0; i < c.points.size(); ++i) c.points[i] = l.frames.at(k)[size_t(l.drawing.at(c.name)[i])];
  write_drawing(path, d);
  return path;
}

}  // namespace

TEST_CASE("track on Megamind: shots 2 and 4 followed from their first frames", "[cpu][track][slow][real]") {
  test::TempDir dir;
  for (const std::string shot : {"shot2", "shot4"}) {
    const Landmarks l = read_landmarks(ROTOWARP_TEST_DATA "/megamind_" + shot + ".landmarks.json");
    const Drawing frame0 = read_drawing(ROTOWARP_TEST_DATA "/megamind_" + shot + ".drawing.json");
    const std::string out = dir.file("motion.json");
    const TrackReport r = run_track_job(shot_job(shot, l, out), {});
    const Motion m = read_motion(out);
    const Figures f = measure(m, l, frame0), all = measure(m, l, frame0, false);
    // Printed on every run (the closing notes quote them): ./build/rotowarp_tests "[real]"
    WARN(shot << ": " << f.frames << " frames; drift median " << f.drift_median << ", 95th percentile " << f.drift_p95
              << " inter-ocular distances; mouth opening r = " << f.mouth_r << "; new crossings " << f.new_crossings
              << ", gaps outside 0.4–2.5× " << f.gaps_outside << ", shared ends at most " << f.ends_max
              << " px apart. Against every landmark: " << all.drift_median
              << ", " << all.drift_p95 << ", r = " << all.mouth_r);
    CHECK(f.frames == l.last - l.first + 1);
    CHECK(r.lost_at == -1);
    CHECK(f.new_crossings == 0);
    CHECK(f.gaps_outside == 0);
    // The curves drawn to meet (the mouth's corners) meet: fitted apart, they parted by up to
    // 25 px, in 109 frame-corners of shot 2's 224 and 101 of shot 4's 280.
    CHECK(f.ends_apart == 0);
    // The targets are median ≤ 0.05, 95th percentile ≤ 0.12 and r ≥ 0.85. Measured over
    // RANSAC seeds 1–8 (each run repeats; against the trusted landmarks): shot 2 the same on
    // every seed, median 0.035, 95th percentile 0.086, r 0.90; shot 4 median 0.022–0.023, 95th
    // percentile 0.088–0.094, r 0.76–0.79 (its mouth closing fast at 238 and 256 is tracked
    // 0.07–0.09 inter-ocular distances open). The checks hold the targets where every seed
    // reached them, and otherwise what every seed reached, so that they fail on a regression and
    // not on a seed.
    CHECK(f.drift_median <= 0.05);
    CHECK(f.drift_p95 <= 0.12);
    CHECK(f.mouth_r >= (shot == "shot2" ? 0.85 : 0.74));
  }
}

TEST_CASE("track on Megamind: a keyframe in the middle is met exactly", "[cpu][track][slow][real]") {
  test::TempDir dir;
  const Landmarks l = read_landmarks(ROTOWARP_TEST_DATA "/megamind_shot2.landmarks.json");
  const Drawing frame0 = read_drawing(ROTOWARP_TEST_DATA "/megamind_shot2.drawing.json");
  const int k = 126;
  TrackJob plain = shot_job("shot2", l, dir.file("plain.motion.json"));
  run_track_job(plain, {});
  TrackJob keyed = shot_job("shot2", l, dir.file("keyed.motion.json"));
  keyed.keyframes.push_back({k, keyframe_from_landmarks(l, frame0, k, dir.file("key.drawing.json"))});
  run_track_job(keyed, {});
  const Motion m = read_motion(keyed.output);
  const auto at = std::find_if(m.frames.begin(), m.frames.end(), [&](const MotionFrame& f) { return f.index == k; });
  REQUIRE(at != m.frames.end());
  for (const Curve& c : at->curves)
    for (size_t i = 0; i < c.points.size(); ++i) CHECK(c.points[i] == l.frames.at(k)[size_t(l.drawing.at(c.name)[i])]);
  const Figures a = measure(read_motion(plain.output), l, frame0), b = measure(m, l, frame0);
  WARN("keyframe at " << k << ": drift median " << a.drift_median << " → " << b.drift_median << ", 95th percentile "
                       << a.drift_p95 << " → " << b.drift_p95);
  CHECK(b.drift_median <= a.drift_median);
  CHECK(b.drift_p95 <= a.drift_p95);
  CHECK(b.new_crossings == 0);
  CHECK(b.ends_apart == 0);  // the two passes blended alike at the mouth's corners
}

TEST_CASE("track on Megamind: the cut after shot 2 is found, and --stop-at-loss ends there", "[cpu][track][slow][real]") {
  test::TempDir dir;
  const Landmarks l = read_landmarks(ROTOWARP_TEST_DATA "/megamind_shot2.landmarks.json");
  TrackJob job = shot_job("shot2", l, dir.file("cut.motion.json"));
  job.range = {140, 165};  // shot 3 starts at frame 154
  job.drawing = dir.file("140.drawing.json");
  keyframe_from_landmarks(l, read_drawing(ROTOWARP_TEST_DATA "/megamind_shot2.drawing.json"), 140, job.drawing);
  TrackReport r = run_track_job(job, {});
  INFO("lost at " << r.lost_at);
  CHECK(r.lost_at >= 154);
  CHECK(r.lost_at <= 156);
  CHECK(read_motion(job.output).frames.back().lost);
  job.stop_at_loss = true;
  r = run_track_job(job, {});
  CHECK(read_motion(job.output).frames.back().index == r.lost_at - 1);
}

TEST_CASE("track on Megamind_bugy.avi: through its damaged frames, which are named", "[cpu][track][slow][real]") {
  test::TempDir dir;
  const Landmarks l = read_landmarks(ROTOWARP_TEST_DATA "/megamind_shot2.landmarks.json");
  TrackJob job = shot_job("shot2", l, dir.file("bugy.motion.json"));
  job.video = ROTOWARP_OPENCV_DATA "/Megamind_bugy.avi";
  const TrackReport r = run_track_job(job, {});
  // Frames 100 and 115 of the damaged copy show another shot's picture and a green band.
  CHECK(r.outliers == std::vector<int>{100, 115});
  CHECK(r.lost_at == -1);
  const Figures f = measure(read_motion(job.output), l, read_drawing(job.drawing));
  INFO("drift median " << f.drift_median << ", 95th percentile " << f.drift_p95);
  CHECK(f.drift_median <= 0.055);
  CHECK(f.drift_p95 <= 0.15);
}

TEST_CASE("track on Megamind_bugy.avi with a keyframe: the damaged frames are named and mended too",
          "[cpu][track][slow][real]") {
  test::TempDir dir;
  const Landmarks l = read_landmarks(ROTOWARP_TEST_DATA "/megamind_shot2.landmarks.json");
  const Drawing frame0 = read_drawing(ROTOWARP_TEST_DATA "/megamind_shot2.drawing.json");
  TrackJob job = shot_job("shot2", l, dir.file("bugy.motion.json"));
  job.video = ROTOWARP_OPENCV_DATA "/Megamind_bugy.avi";
  job.keyframes.push_back({126, keyframe_from_landmarks(l, frame0, 126, dir.file("key.drawing.json"))});
  const TrackReport r = run_track_job(job, {});
  // Both passes run over frame 115 (the forward from 98 and the backward from 126); 100 only the
  // forward one. Each is the mean of its neighbours, with no confidence.
  CHECK(r.outliers == std::vector<int>{100, 115});
  const Motion m = read_motion(job.output);
  for (int bad : {100, 115}) {
    const MotionFrame &f = m.frames[size_t(bad - l.first)], &a = m.frames[size_t(bad - l.first - 1)],
                      &b = m.frames[size_t(bad - l.first + 1)];
    REQUIRE(f.index == bad);
    for (size_t c = 0; c < f.curves.size(); ++c)
      for (size_t i = 0; i < f.curves[c].points.size(); ++i) {
        CHECK(glm::length(f.curves[c].points[i] - 0.5 * (a.curves[c].points[i] + b.curves[c].points[i])) < 1e-9);
        CHECK(f.confidence[c][i] == 0.0);
      }
  }
  const Figures f = measure(m, l, frame0);
  INFO("drift median " << f.drift_median << ", 95th percentile " << f.drift_p95);
  CHECK(f.drift_median <= 0.055);
  CHECK(f.drift_p95 <= 0.15);
}

// --reference auto on a clip whose first frame is not neutral: shot 2 from frame 116 (a smile,
// teeth showing), onto a target drawn neutral (the shot's frame 98, mouth closed:
// megamind_shot2.drawing.json). The outside truth of "neutral" here is dlib's inner lips: the
// frame picked must have its mouth among the quarter most closed of the clip's trusted frames,
// where the clip's first frame is above the median. (Looked at: it picks frame 126, lips
// together, brows at rest.) On shot 4 it is as good as the tracking, which does not follow
// blinks: from frame 230 onto frame 200's drawing it picks 256, where the man's eyes are shut.
TEST_CASE("reference auto on Megamind: from a smile, a frame with the mouth closed", "[cpu][track][pose][slow][real]") {
  const Landmarks l = read_landmarks(ROTOWARP_TEST_DATA "/megamind_shot2.landmarks.json");
  test::TempDir dir;
  TrackedMotion t = track_motion(shot_job("shot2", l, dir.file("m.motion.json")));
  Motion cut = t.motion;
  const int first = 116;
  cut.frames.erase(cut.frames.begin(), std::find_if(cut.frames.begin(), cut.frames.end(),
                                                    [&](const MotionFrame& f) { return f.index == first; }));
  REQUIRE(cut.frames.front().index == first);
  const int picked = reference_like_target(cut, read_drawing(ROTOWARP_TEST_DATA "/megamind_shot2.drawing.json"));
  // dlib's mouth opening over the inter-ocular distance, on the trusted frames of the cut.
  std::map<int, double> opening;
  for (const auto& [k, p] : l.frames)
    if (k >= first && !l.untrusted.count(k) && l.trusted(k, 62) && l.trusted(k, 66))
      opening[k] = glm::distance(p[62], p[66]) / glm::distance(p[36], p[45]);
  std::vector<double> sorted;
  for (const auto& [k, v] : opening) sorted.push_back(v);
  std::sort(sorted.begin(), sorted.end());
  REQUIRE(sorted.size() > 15);
  REQUIRE(opening.count(picked));
  REQUIRE(opening.count(first));
  const double quarter = sorted[sorted.size() / 4], median = sorted[sorted.size() / 2];
  CHECK(opening[picked] <= quarter);
  CHECK(opening[first] >= median);
  WARN("--reference auto from frame " << first << ": frame " << picked << ", dlib's mouth opening " << opening[picked]
                                      << " (the clip's quarter most closed under " << quarter << "; frame " << first << ": "
                                      << opening[first] << ", median " << median << ")");
}
