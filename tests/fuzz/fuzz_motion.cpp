// libFuzzer target: parse_motion on arbitrary bytes, and for every motion it accepts, the
// writer's output must read back to the same frames, names and points (a motion's curves carry
// names and points only; motion.h). Expected rejections: rw::UserError. Anything else is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "drawing/drawing_io.h"
#include "fuzz_input_file.h"
#include "io/user_error.h"

namespace {

bool same_motion(const rw::Motion& a, const rw::Motion& b) {
  if (a.width != b.width || a.height != b.height || a.fps != b.fps || a.frames.size() != b.frames.size()) return false;
  for (std::size_t f = 0; f < a.frames.size(); ++f) {
    const rw::MotionFrame& fa = a.frames[f];
    const rw::MotionFrame& fb = b.frames[f];
    if (fa.index != fb.index || fa.curves.size() != fb.curves.size()) return false;
    for (std::size_t c = 0; c < fa.curves.size(); ++c) {
      if (fa.curves[c].name != fb.curves[c].name || fa.curves[c].points != fb.curves[c].points) return false;
    }
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  rw::Motion motion;
  try {
    motion = rw::parse_motion(text, "fuzz.motion.json");
  } catch (const rw::UserError&) {
    return 0;
  }
  static const std::string path = rw::fuzz::scratch_path("motion") + ".motion.json";
  rw::write_motion(path, motion);
  const rw::Motion again = rw::read_motion(path);
  std::remove(path.c_str());
  rw::fuzz::require(same_motion(motion, again));
  return 0;
}
