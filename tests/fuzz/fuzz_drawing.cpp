// libFuzzer target: parse_drawing on arbitrary bytes, and for every drawing it accepts, the
// writer's output must read back to the same drawing (drawing_io.h: "whatever it writes can be
// read back"). Expected rejections: rw::UserError. Anything else is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "drawing/drawing_io.h"
#include "fuzz_input_file.h"
#include "io/user_error.h"

namespace {

bool same_curve(const rw::Curve& a, const rw::Curve& b) {
  return a.name == b.name && a.closed == b.closed && a.tear == b.tear && a.points == b.points &&
         a.corners == b.corners;
}

bool same_drawing(const rw::Drawing& a, const rw::Drawing& b) {
  if (a.width != b.width || a.height != b.height || a.curves.size() != b.curves.size()) return false;
  for (std::size_t i = 0; i < a.curves.size(); ++i) {
    if (!same_curve(a.curves[i], b.curves[i])) return false;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  rw::Drawing drawing;
  try {
    drawing = rw::parse_drawing(text, "fuzz.drawing.json");
  } catch (const rw::UserError&) {
    return 0;
  }
  static const std::string path = rw::fuzz::scratch_path("drawing") + ".drawing.json";
  // A drawing the reader accepted must be one the writer accepts: no UserError is caught here.
  rw::write_drawing(path, drawing);
  const rw::Drawing again = rw::read_drawing(path);
  std::remove(path.c_str());
  rw::fuzz::require(same_drawing(drawing, again));
  return 0;
}
