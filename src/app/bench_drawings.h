#pragma once
// Real drawings for the solve's benchmark and the tests that hold it to its bounds (issue 18):
// the bundled astronaut's drawing under an expression (astronaut_surprised) and under the peak
// frame of `rotowarp demo`'s motion, and the expression with the lips as tears, at any canvas
// size. A canvas other than the drawings' own 512² takes them scaled uniformly to its height (or
// width, whichever is smaller) and centred, so that a 7680×4320 frame holds the same face 8.4×.
#include <algorithm>
#include <string>
#include <vector>

#include "animate/synthetic_drive.h"
#include "drawing/drawing.h"
#include "drawing/drawing_io.h"

namespace rw::app {

struct DrawingCase {
  std::string name;
  Drawing from, to;  // the warp's input drawing and its output drawing (`warp --from --to`)
  bool tears = false;
};

// The demo's drive (cmd_demo.cpp) at the peak of its expression: jaw down 9 px, brows up 4,
// eyes 40 % shut.
inline Drawing demo_peak_drawing(const Drawing& face) {
  SyntheticDrive drive;
  drive.period = 36;
  drive.jaw_px = 9;
  drive.brow_px = 4;
  drive.blink = 0.4;
  const MotionFrame f = drive.motion(face, drive.period / 2 + 1, 24).frames.back();
  Drawing d = face;
  for (size_t k = 0; k < d.curves.size(); ++k) d.curves[k].points = f.curves[k].points;
  return d;
}

inline std::vector<DrawingCase> real_drawing_cases(const std::string& assets) {
  const Drawing face = read_drawing(assets + "/astronaut.drawing.json");
  const Drawing surprised = read_drawing(assets + "/astronaut_surprised.drawing.json");
  DrawingCase torn{"expression, lips torn", face, surprised, true};
  for (Drawing* d : {&torn.from, &torn.to})
    for (Curve& c : d->curves)
      if (c.name == "mouth_upper" || c.name == "mouth_lower") c.tear = true;
  return {{"expression", face, surprised, false}, {"demo frame", face, demo_peak_drawing(face), false}, torn};
}

// The drawing on a width × height canvas: scaled about its canvas' origin by the ratio of the
// smaller sides, centred along the other.
inline Drawing drawing_on_canvas(const Drawing& d, int width, int height) {
  const double s = std::min(double(width) / d.width, double(height) / d.height);
  const glm::dvec2 offset((width - s * d.width) / 2, (height - s * d.height) / 2);
  Drawing out = d;
  out.width = width;
  out.height = height;
  for (Curve& c : out.curves)
    for (glm::dvec2& p : c.points) p = offset + s * p;
  return out;
}

inline double canvas_scale(const Drawing& d, int width, int height) {
  return std::min(double(width) / d.width, double(height) / d.height);
}

}  // namespace rw::app
