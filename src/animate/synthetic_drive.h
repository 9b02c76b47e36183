#pragma once
// A driving sequence whose motion is known exactly: a face image deformed frame by frame by a
// smooth backward field (a translation, a small rotation, the jaw opening, a blink, the brows
// raised), with a brightness swing and gray noise on top. The tracker's tests measure against
// its truth, and `rotowarp demo` drives its targets with it, so that the demo needs nothing but
// the bundled astronaut.
#include <cstdint>
#include <random>

#include <glm/vec2.hpp>

#include "drawing/drawing.h"
#include "drawing/motion.h"
#include "image/image.h"

namespace rw {

struct SyntheticDrive {
  int period = 30;                // frames of one cycle of the expression; frame 0 is the face as it is
  glm::dvec2 centre{225, 120};    // of the turn (the astronaut's face)
  glm::dvec2 jaw{224, 168};       // where the jaw opening is strongest
  glm::dvec2 eyes[2] = {{203, 100}, {248, 102}};
  glm::dvec2 brows[2] = {{202, 88}, {250, 90}};
  double shift_x = 2.5, shift_y = 1.5;  // px
  double turn_degrees = 2.0;
  double scale = 0.0;      // ± fraction, about the centre, with the turn (0: none)
  double jaw_px = 4.0;     // downward, at the jaw's centre
  double blink = 0.35;     // fraction of the eye's height closed
  double brow_px = 0.0;    // upward
  double gain = 0.08;      // brightness swing, ± fraction
  double noise = 2.0;      // σ, gray levels

  // Frame k samples the face at q + backward(k, q).
  glm::dvec2 backward(int k, glm::dvec2 q) const;
  // Where point p0 of the face is in frame k: the p with p + backward(k, p) = p0.
  glm::dvec2 forward(int k, glm::dvec2 p0) const;
  // Frame k, bilinear, with the gain and noise; `rng` gives the noise (seed it for repeatable
  // frames).
  Image frame(const Image& face, int k, std::mt19937& rng) const;
  // The drawing of the face carried through frames 0..frames−1 exactly (forward): the motion a
  // perfect tracker would write, on the face's canvas.
  Motion motion(const Drawing& face, int frames, double fps) const;
};

}  // namespace rw
