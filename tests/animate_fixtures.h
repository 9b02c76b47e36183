#pragma once
// What the `rotowarp animate` command tests share: the astronaut as the target, driven by the
// synthetic drive's known motion (test_animate.cpp, test_gpu_failures.cpp, test_determinism.cpp).
#include <cstdio>
#include <string>

#include "animate/synthetic_drive.h"
#include "cli_sandbox.h"
#include "drawing/drawing_io.h"

namespace rw::test {

inline const std::string kFace = ROTOWARP_ASSETS "/astronaut.png";
inline const std::string kFaceDrawing = ROTOWARP_ASSETS "/astronaut.drawing.json";

// The astronaut's drawing moved by the synthetic drive's known motion (a turn, the jaw, a blink,
// the brows), frames 0..frames−1, as m.motion.json.
inline void write_test_motion(const Sandbox& box, int frames, const std::string& name = "m.motion.json") {
  SyntheticDrive drive;
  drive.period = 8;
  drive.jaw_px = 8;
  drive.brow_px = 4;
  write_motion(box.path(name), drive.motion(read_drawing(kFaceDrawing), frames, 24));
}

// A folder render's frame k.
inline std::string frame_name(int k) {
  char name[32];
  std::snprintf(name, sizeof name, "%06d.png", k);
  return name;
}

// `animate` of the astronaut by m.motion.json into `out` (a folder or a .mp4 in the sandbox).
inline std::string animate_args(const Sandbox& box, const std::string& out, const std::string& extra = "") {
  return "animate --motion " + box.path("m.motion.json") + " --target " + kFace + " --target-drawing " + kFaceDrawing +
         " -o " + box.path(out) + extra;
}

}  // namespace rw::test
