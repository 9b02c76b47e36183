// `rotowarp animate` from real footage nobody here made (issue 17): Megamind.avi's shot 2 (frames
// 98–153, three-quarter view, talking, the head turning 12°) and shot 4 (200–269, close, turning,
// strong brows), tracked from their first frames' drawings (tests/test_track_megamind.cpp), onto
// the astronaut and onto the cat. Every frame's field as written (--flow-out, the field the warp
// used) is checked here, pixel by pixel, for a fold: the determinant of the Jacobian of
// q ↦ q + Δ(q) by differences between neighbouring pixels must be positive everywhere. The guard's
// own report (frames limited, and how far) is printed for the closing note.
#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <regex>

#include "cli_sandbox.h"
#include "image/flo.h"

using namespace rw;
using test::Run;
using test::Sandbox;
using test::run_rotowarp;

namespace {

const std::string kClip = ROTOWARP_OPENCV_DATA "/Megamind.avi";

struct Shot {
  int number, first, last;
};

// The least determinant of every .flo in `dir`, and how many fields there are.
double least_determinant(const std::string& dir, int& fields) {
  double least = 1e9;
  fields = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    int w = 0, h = 0;
    const std::vector<float> f = read_flo(e.path().string(), w, h);
    ++fields;
    auto at = [&](int x, int y, int k) { return double(f[(size_t(y) * w + x) * 2 + k]); };
    for (int y = 0; y + 1 < h; ++y)
      for (int x = 0; x + 1 < w; ++x) {
        const double ux = at(x + 1, y, 0) - at(x, y, 0), uy = at(x, y + 1, 0) - at(x, y, 0);
        const double vx = at(x + 1, y, 1) - at(x, y, 1), vy = at(x, y + 1, 1) - at(x, y, 1);
        least = std::min(least, (1 + ux) * (1 + vy) - uy * vx);
      }
  }
  return least;
}

// "fold guard: N frames would have folded ... scaled back": N, or 0 where the guard scaled none
// back; "fold guard: N frames asked for a fold at their curves ... left out": N (relaxed).
int guard_frames(const std::string& err, const std::string& what) {
  std::smatch m;
  return std::regex_search(err, m, std::regex("fold guard: ([0-9]+) frames? " + what)) ? std::stoi(m[1]) : 0;
}
int limited_frames(const std::string& err) { return guard_frames(err, "would have folded"); }
int relaxed_frames(const std::string& err) { return guard_frames(err, "asked for a fold"); }

}  // namespace

TEST_CASE("animate on Megamind: shots 2 and 4 onto the astronaut and the cat, no frame folds",
          "[gpu][cli][animate][pose][slow][real]") {
  Sandbox box;
  for (const Shot s : {Shot{2, 98, 153}, Shot{4, 200, 269}}) {
    const std::string n = std::to_string(s.number), motion = box.path("shot" + n + ".motion.json");
    const Run t = run_rotowarp(box, "track --video " + kClip + " --drawing " ROTOWARP_TEST_DATA "/megamind_shot" + n +
                                        ".drawing.json --no-snap --first " + std::to_string(s.first) + " --last " +
                                        std::to_string(s.last) + " -o " + motion + " -q");
    INFO(t.err);
    REQUIRE(t.status == 0);
    struct Case {
      std::string target, pose;
    };
    std::vector<Case> cases = {{"astronaut", "still"}, {"cat", "still"}};
    if (s.number == 4) cases.push_back({"astronaut", "follow"});
    for (const Case& c : cases) {
      const std::string name = n + "_" + c.target + "_" + c.pose;
      INFO("shot " << n << " onto the " << c.target << ", --pose " << c.pose);
      const Run r = run_rotowarp(box, "animate --motion " + motion + " --target " ROTOWARP_ASSETS "/" + c.target +
                                          ".png --target-drawing " ROTOWARP_ASSETS "/" + c.target +
                                          ".drawing.json --ignore-unmatched --pose " + c.pose + " -o " + box.path(name) +
                                          " --flow-out " + box.path("flow_" + name));
      INFO(r.err);
      REQUIRE(r.status == 0);
      int fields = 0;
      const double least = least_determinant(box.path("flow_" + name), fields);
      CHECK(fields == s.last - s.first + 1);
      CHECK(least > 0);
      std::string guard;
      const std::regex line("fold guard: [^\n]*");
      for (std::sregex_iterator it(r.err.begin(), r.err.end(), line), end; it != end; ++it)
        guard += "; " + it->str();
      WARN("shot " << n << " onto the " << c.target << ", --pose " << c.pose << ": " << relaxed_frames(r.err) << " of "
                   << fields << " frames relaxed, " << limited_frames(r.err) << " scaled back; least determinant of the "
                   << "fields written " << least << (guard.empty() ? std::string("; the guard touched none") : guard));
    }
  }
}
