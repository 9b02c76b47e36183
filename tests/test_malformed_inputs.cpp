// Every class of malformed input, through the shipped commands that read it, as a user meets it:
// one line naming the file and the problem, exit status 2, and the folder left as it was (no
// output under its name, no temporary beside it). Over-limit files are also timed in-process:
// refused in under 10 ms of reading, with a message that names the limit.
#include <catch2/catch.hpp>

#include <stb_image_write.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "cli_sandbox.h"
#include "drawing/drawing_io.h"
#include "image/image_io.h"
#include "io/user_error.h"
#include "snake_fixtures.h"
#include "user_error_check.h"
#include "png_crc.h"

using namespace rw;
using test::Run;
using test::Sandbox;
using test::run_rotowarp;
namespace fs = std::filesystem;

namespace {

// The disc of the snap tests, 96 x 64, as PNG and JPEG; its rough drawing (a closed outline of
// 12 points, an open seam of 3, a point feature); and a motion of that drawing over 3 frames.
void make_inputs(const Sandbox& box) {
  const Image disc =
      test::shape_image(96, 64, [](double x, double y) { return std::hypot(x - 48, y - 32) < 20; }, 4.0, 1);
  save_png(box.path("disc.png"), disc);
  std::vector<uint8_t> jpeg;
  const auto append = [](void* context, void* data, int size) {
    auto* out = static_cast<std::vector<uint8_t>*>(context);
    out->insert(out->end(), static_cast<uint8_t*>(data), static_cast<uint8_t*>(data) + size);
  };
  REQUIRE(stbi_write_jpg_to_func(append, &jpeg, disc.width, disc.height, 4, disc.rgba.data(), 90));
  box.dir.write("disc.jpg", jpeg);

  Drawing d;
  d.width = 96;
  d.height = 64;
  Curve outline{"outline", true, false, {}, {}};
  for (int k = 0; k < 12; ++k)
    outline.points.push_back({48 + 24 * std::cos(k * M_PI / 6), 32 + 24 * std::sin(k * M_PI / 6)});
  d.curves.push_back(outline);
  d.curves.push_back({"seam", false, true, {{30.5, 28.25}, {36, 34}, {31, 40.75}}, {}});
  d.curves.push_back({"dot", false, false, {{80, 10}}, {}});
  write_drawing(box.path("rough.drawing.json"), d);

  Motion m;
  m.width = d.width;
  m.height = d.height;
  for (int k = 0; k < 3; ++k) {
    MotionFrame f{k, {}};
    for (const Curve& c : d.curves) {
      Curve moved{c.name, false, false, c.points, {}};
      for (glm::dvec2& p : moved.points) p.x += 0.5 * k;
      f.curves.push_back(moved);
    }
    m.frames.push_back(f);
  }
  write_motion(box.path("m.motion.json"), m);
}

std::string cut(const std::string& bytes, std::size_t n) { return bytes.substr(0, n); }

// A whole 1 x 1 PNG (its pixel data and IEND) whose IHDR, CRC included, declares w x h instead.
std::string png_declaring(const Sandbox& box, uint32_t w, uint32_t h) {
  save_png(box.path("one.png"), Image::blank(1, 1));
  std::string png = box.bytes("one.png");
  fs::remove(box.path("one.png"));
  for (int i = 0; i < 4; ++i) {
    png[std::size_t(16 + i)] = char(w >> (24 - 8 * i));
    png[std::size_t(20 + i)] = char(h >> (24 - 8 * i));
  }
  const uint32_t crc = rw::test::png_crc32(reinterpret_cast<const uint8_t*>(png.data()) + 12, 17);
  for (int i = 0; i < 4; ++i) png[std::size_t(29 + i)] = char(crc >> (24 - 8 * i));
  return png;
}

// A drawing and a motion of the disc's canvas with the given curves / frames (JSON text).
std::string drawing_text(const std::string& curves) {
  return R"({"format": "rotowarp.drawing/1", "width": 96, "height": 64, "curves": [)" + curves + "]}";
}
std::string motion_text(const std::string& frames) {
  return R"({"format": "rotowarp.motion/1", "width": 96, "height": 64, "fps": 25, "frames": [)" + frames + "]}";
}
// The rough drawing's seam and dot, with `x` as the seam's second x.
std::string curves_with(const std::string& x) {
  return R"({"name": "seam", "points": [[30.5, 28.25], [)" + x + R"(, 34], [31, 40.75]]}, )"
         R"({"name": "dot", "points": [[80, 10]]})";
}

// `text` and then spaces, to `bytes` in all: valid JSON of any size.
void write_padded(const Sandbox& box, const std::string& name, const std::string& text, std::uintmax_t bytes) {
  std::ofstream out(box.path(name), std::ios::binary);
  out << text;
  const std::string spaces(1 << 20, ' ');
  for (std::uintmax_t left = bytes - text.size(); left > 0;) {
    const std::size_t n = std::size_t(std::min<std::uintmax_t>(left, spaces.size()));
    out.write(spaces.data(), std::streamsize(n));
    left -= n;
  }
}

// `text` and then a sparse tail to `bytes` in all (a hole costs no disk and no time to make):
// for files too big to write in a test, which the readers refuse by their size alone.
void write_sparse(const Sandbox& box, const std::string& name, const std::string& text, std::uintmax_t bytes) {
  box.write(name, text);
  fs::resize_file(box.path(name), bytes);
}

std::vector<std::string> entries(const Sandbox& box) {
  std::vector<std::string> names = box.dir.names();
  // Less the harness' own capture of the command's output (run_rotowarp).
  for (const char* own : {"stderr.txt", "stdout.txt"}) names.erase(std::remove(names.begin(), names.end(), own), names.end());
  std::sort(names.begin(), names.end());
  return names;
}

// Runs the command and checks it is refused (test::check_refused: one line naming `file` and
// saying `what`, exit status 2, none of `outputs`), and that the folder holds the same names
// afterwards: nothing written under another name either, no temporary left beside an output.
void refused(const Sandbox& box, const std::string& args, const std::string& file, const std::string& what,
             std::initializer_list<const char*> outputs) {
  INFO("rotowarp " << args);
  const std::vector<std::string> before = entries(box);
  const Run r = run_rotowarp(box, args);
  test::check_refused(box, r, file, what, outputs);
  CHECK(entries(box) == before);
}

// The image classes, each with the message that must name it.
struct BadImage {
  std::string name, what;
};

std::vector<BadImage> write_bad_images(const Sandbox& box) {
  const std::string png = box.bytes("disc.png"), jpeg = box.bytes("disc.jpg");
  box.write("half.png", cut(png, png.size() / 2));
  box.write("half.jpg", cut(jpeg, jpeg.size() / 2));
  box.write("huge.png", png_declaring(box, 100000, 100000));
  box.write("many.png", png_declaring(box, 30000, 30000));
  box.write("zero.png", png_declaring(box, 0, 64));
  box.write("empty.png", "");
  box.write("text.png", "these bytes are not an image, whatever the name says\n");
  return {{"half.png", "cannot decode PNG: the file is truncated"},
          {"half.jpg", "cannot decode JPEG: the file is truncated"},
          {"huge.png", "image is 100000x100000, over the limit of 32768 pixels a side"},
          {"many.png", "image is 30000x30000 (900000000 pixels), over the limit of 268435456 pixels"},
          {"zero.png", "image is 0x64, it has no pixels"},
          {"empty.png", "file is empty"},
          {"text.png", "not a PNG or JPEG image"}};
}

// The drawing classes that the reader refuses, whatever command reads them.
std::vector<BadImage> write_bad_drawings(const Sandbox& box) {
  box.write("broken.drawing.json", drawing_text(R"({"name": "seam", "points": [[30.5, 28.25], )"));
  box.write("deep.drawing.json", std::string(100000, '[') + std::string(100000, ']'));
  write_padded(box, "big.drawing.json", drawing_text(curves_with("36")), max_drawing_file_bytes + 1);
  box.write("inf.drawing.json", drawing_text(curves_with("1e999")));
  box.write("low.drawing.json", drawing_text(curves_with("-1e308")));
  box.write("high.drawing.json", drawing_text(curves_with("1e308")));
  box.write("nan.drawing.json", drawing_text(curves_with("NaN")));
  box.write("twice.drawing.json", drawing_text(curves_with("36") + R"(, {"name": "seam", "points": [[1, 2]]})"));
  return {{"broken.drawing.json", "not valid JSON at byte"},
          {"deep.drawing.json", "JSON nested more than 64 deep"},
          {"big.drawing.json", "over the limit of 67108864 for a drawing"},
          // JSON has no infinity: 1e999 overflows a double, which the parser refuses by its text.
          {"inf.drawing.json", "number overflow parsing '1e999'"},
          {"low.drawing.json", "curves[0] (\"seam\").points[1][0]: -1e+308 is far outside the 96x64 image"},
          {"high.drawing.json", "curves[0] (\"seam\").points[1][0]: 1e+308 is far outside the 96x64 image"},
          // Nor NaN: the literal is a syntax error.
          {"nan.drawing.json", "not valid JSON at byte 116 (line 1, column 116): syntax error while parsing value - "
                               "invalid literal; last read: '28.25], [N'"},
          {"twice.drawing.json", "curves[2] (\"seam\"): duplicate name, also the name of curves[0]"}};
}

std::vector<BadImage> write_bad_motions(const Sandbox& box) {
  const auto frame = [](int index, const std::string& curves) {
    return R"({"index": )" + std::to_string(index) + R"(, "curves": [)" + curves + "]}";
  };
  const std::string good = frame(0, curves_with("36"));
  box.write("broken.motion.json", motion_text(good + ", " + R"({"index": 1, "curves": [)"));
  box.write("deep.motion.json", std::string(100000, '[') + std::string(100000, ']'));
  write_sparse(box, "big.motion.json", motion_text(good), max_motion_file_bytes + 1);
  box.write("inf.motion.json", motion_text(good + ", " + frame(1, curves_with("1e999"))));
  box.write("low.motion.json", motion_text(good + ", " + frame(1, curves_with("-1e308"))));
  box.write("high.motion.json", motion_text(good + ", " + frame(1, curves_with("1e308"))));
  box.write("nan.motion.json", motion_text(good + ", " + frame(1, curves_with("NaN"))));
  box.write("twice.motion.json",
            motion_text(frame(0, curves_with("36") + R"(, {"name": "dot", "points": [[1, 2]]})")));
  box.write("counts.motion.json",
            motion_text(good + ", " + frame(1, R"({"name": "seam", "points": [[30.5, 28.25], [31, 40.75]]}, )"
                                                R"({"name": "dot", "points": [[80, 10]]})")));
  box.write("still.motion.json", motion_text(""));
  return {{"broken.motion.json", "not valid JSON at byte"},
          {"deep.motion.json", "JSON nested more than 64 deep"},
          {"big.motion.json", "over the limit of 2147483648 for a motion"},
          {"inf.motion.json", "number overflow parsing '1e999'"},
          {"low.motion.json", "frames[1].curves[0] (\"seam\").points[1][0]: -1e+308 is far outside the 96x64 image"},
          {"high.motion.json", "frames[1].curves[0] (\"seam\").points[1][0]: 1e+308 is far outside the 96x64 image"},
          {"nan.motion.json", "syntax error while parsing value - invalid literal"},
          {"twice.motion.json", "frames[0].curves[2] (\"dot\"): duplicate name, also the name of curves[1]"},
          {"counts.motion.json", "frames[1].curves[0] (\"seam\").points: 2 points, but 3 in frames[0]"},
          {"still.motion.json", "frames: no frames"}};
}

// The driving-video classes: a folder with no frames, a 0-byte video, frames of changing size.
void write_bad_videos(const Sandbox& box) {
  fs::create_directories(box.path("no_frames"));
  box.write("empty.mp4", "");
  fs::create_directories(box.path("sizes"));
  for (const char* name : {"0000.png", "0001.png"})
    fs::copy_file(box.path("disc.png"), box.path(std::string("sizes/") + name));
  save_png(box.path("sizes/0002.png"), Image::blank(50, 40));
}

// The median over 9 calls of the time `read` takes to be refused, having checked once that the
// refusal is the one about `path` that names `limit`.
double median_refusal_ms(const std::function<void()>& read, const std::string& path, const std::string& limit) {
  test::require_user_error(read, path, limit);
  std::vector<double> ms;
  for (int i = 0; i < 9; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    try {
      read();
    } catch (const UserError&) {
    }
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::nth_element(ms.begin(), ms.begin() + 4, ms.end());
  return ms[4];
}

}  // namespace

TEST_CASE("malformed inputs: snap refuses each bad image and drawing", "[cpu][cli][malformed]") {
  Sandbox box;
  make_inputs(box);
  const auto snap = [&](const std::string& image, const std::string& drawing) {
    return "snap --image " + box.path(image) + " --drawing " + box.path(drawing) + " -o " +
           box.path("out.drawing.json") + " --overlay " + box.path("overlay.png");
  };
  for (const BadImage& b : write_bad_images(box))
    refused(box, snap(b.name, "rough.drawing.json"), b.name, b.what, {"out.drawing.json", "overlay.png"});
  for (const BadImage& b : write_bad_drawings(box))
    refused(box, snap("disc.png", b.name), b.name, b.what, {"out.drawing.json", "overlay.png"});
  // The inputs themselves are good.
  REQUIRE(run_rotowarp(box, snap("disc.png", "rough.drawing.json")).status == 0);
  REQUIRE(run_rotowarp(box, snap("disc.jpg", "rough.drawing.json")).status == 0);
}

TEST_CASE("malformed inputs: warp refuses each bad image and drawing, and unpairable drawings",
          "[gpu][cli][malformed]") {
  Sandbox box;
  make_inputs(box);
  const auto warp = [&](const std::string& image, const std::string& from, const std::string& to) {
    return "warp --image " + box.path(image) + " --from " + box.path(from) + " --to " + box.path(to) + " -o " +
           box.path("out.png") + " --flow-out " + box.path("field.flo");
  };
  for (const BadImage& b : write_bad_images(box))
    refused(box, warp(b.name, "rough.drawing.json", "rough.drawing.json"), b.name, b.what, {"out.png", "field.flo"});
  for (const BadImage& b : write_bad_drawings(box)) {
    refused(box, warp("disc.png", b.name, "rough.drawing.json"), b.name, b.what, {"out.png", "field.flo"});
    refused(box, warp("disc.png", "rough.drawing.json", b.name), b.name, b.what, {"out.png", "field.flo"});
  }
  // Curves pair up by name and are resampled to one count (DESIGN.md, cross map), so only a point
  // feature against a curve cannot be paired.
  Drawing to = read_drawing(box.path("rough.drawing.json"));
  to.curves[2].points = {{78, 10}, {80, 12}, {82, 10}};
  write_drawing(box.path("dot3.drawing.json"), to);
  refused(box, warp("disc.png", "rough.drawing.json", "dot3.drawing.json"), "dot3.drawing.json",
          "curve \"dot\" has 3 points but in " + box.path("rough.drawing.json") +
              " it has 1 (a point feature must be one point in both drawings)",
          {"out.png", "field.flo"});
  to.curves[2].points = {{82, 10}};
  to.curves[1].points.pop_back();
  write_drawing(box.path("seam2.drawing.json"), to);
  const Run r = run_rotowarp(box, warp("disc.png", "rough.drawing.json", "seam2.drawing.json"));
  INFO(r.err);
  CHECK(r.status == 0);
}

TEST_CASE("malformed inputs: track refuses bad frames, empty videos and frames of changing size",
          "[cpu][cli][malformed]") {
  Sandbox box;
  make_inputs(box);
  write_bad_videos(box);
  const auto track = [&](const std::string& video, const std::string& drawing = "rough.drawing.json") {
    return "track --cpu --video " + box.path(video) + " --drawing " + box.path(drawing) + " -o " +
           box.path("out.motion.json");
  };
  refused(box, track("no_frames"), "no_frames", "no PNG or JPEG images in this folder", {"out.motion.json"});
  refused(box, track("empty.mp4"), "empty.mp4", "file is empty", {"out.motion.json"});
  refused(box, track("sizes"), "sizes/0002.png",
          "frame 2 is 50x40, the first frame of the sequence (" + box.path("sizes/0000.png") + ") is 96x64",
          {"out.motion.json"});
  // Each bad image as the second frame of a folder.
  for (const BadImage& b : write_bad_images(box)) {
    std::string folder = "with_" + b.name;
    std::replace(folder.begin(), folder.end(), '.', '_');
    fs::create_directories(box.path(folder));
    fs::copy_file(box.path("disc.png"), box.path(folder + "/0000.png"));
    fs::copy_file(box.path(b.name), box.path(folder + "/0001" + b.name.substr(b.name.find('.'))));
    refused(box, track(folder), folder + "/0001", b.what, {"out.motion.json"});
  }
  for (const BadImage& b : write_bad_drawings(box))
    refused(box, track("sizes", b.name), b.name, b.what, {"out.motion.json"});
}

TEST_CASE("malformed inputs: retarget refuses each bad motion and unpairable drawings", "[cpu][cli][malformed]") {
  Sandbox box;
  make_inputs(box);
  const auto retarget = [&](const std::string& motion, const std::string& source = "rough.drawing.json",
                            const std::string& target = "rough.drawing.json") {
    return "retarget --motion " + box.path(motion) + " --source " + box.path(source) + " --target " +
           box.path(target) + " -o " + box.path("out.motion.json");
  };
  for (const BadImage& b : write_bad_motions(box))
    refused(box, retarget(b.name), b.name, b.what, {"out.motion.json"});
  for (const BadImage& b : write_bad_drawings(box)) {
    refused(box, retarget("m.motion.json", b.name), b.name, b.what, {"out.motion.json"});
    refused(box, retarget("m.motion.json", "rough.drawing.json", b.name), b.name, b.what, {"out.motion.json"});
  }
  Drawing target = read_drawing(box.path("rough.drawing.json"));
  target.curves[2].points = {{78, 10}, {80, 12}, {82, 10}};
  write_drawing(box.path("dot3.drawing.json"), target);
  refused(box, retarget("m.motion.json", "rough.drawing.json", "dot3.drawing.json"), "dot3.drawing.json",
          "(a point feature must be one point in both drawings)", {"out.motion.json"});
  REQUIRE(run_rotowarp(box, retarget("m.motion.json")).status == 0);
}

TEST_CASE("malformed inputs: animate refuses bad targets, motions and driving videos", "[gpu][cli][malformed]") {
  Sandbox box;
  make_inputs(box);
  write_bad_videos(box);
  const std::string rough = box.path("rough.drawing.json"), out = " -o " + box.path("out.mp4");
  const auto from_motion = [&](const std::string& motion, const std::string& target = "disc.png",
                               const std::string& target_drawing = "rough.drawing.json") {
    return "animate --motion " + box.path(motion) + " --target " + box.path(target) + " --target-drawing " +
           box.path(target_drawing) + out;
  };
  const auto from_video = [&](const std::string& video) {
    return "animate --video " + box.path(video) + " --source-drawing " + rough + " --target " + box.path("disc.png") +
           " --target-drawing " + rough + out;
  };
  for (const BadImage& b : write_bad_images(box))
    refused(box, from_motion("m.motion.json", b.name), b.name, b.what, {"out.mp4"});
  for (const BadImage& b : write_bad_motions(box)) refused(box, from_motion(b.name), b.name, b.what, {"out.mp4"});
  for (const BadImage& b : write_bad_drawings(box))
    refused(box, from_motion("m.motion.json", "disc.png", b.name), b.name, b.what, {"out.mp4"});
  Drawing target = read_drawing(rough);
  target.curves[2].points = {{78, 10}, {80, 12}, {82, 10}};
  write_drawing(box.path("dot3.drawing.json"), target);
  refused(box, from_motion("m.motion.json", "disc.png", "dot3.drawing.json"), "dot3.drawing.json",
          "(a point feature must be one point in both drawings)", {"out.mp4"});
  refused(box, from_video("no_frames"), "no_frames", "no PNG or JPEG images in this folder", {"out.mp4"});
  refused(box, from_video("empty.mp4"), "empty.mp4", "file is empty", {"out.mp4"});
  // Frames 0 and 1 are rendered into the video's temporary file before frame 2 is read; it goes.
  refused(box, from_video("sizes"), "sizes/0002.png", "frame 2 is 50x40", {"out.mp4"});
}

TEST_CASE("malformed inputs: over-limit files are refused in under 10 ms of reading, naming the limit",
          "[cpu][malformed]") {
  Sandbox box;
  make_inputs(box);
  write_bad_images(box);
  write_bad_drawings(box);
  write_bad_motions(box);
  // A huge image's data as well as its header: refused by the header, not after reading 512 MiB.
  write_sparse(box, "huge_data.png", png_declaring(box, 100000, 100000), std::uintmax_t(512) << 20);
  write_sparse(box, "many_data.png", png_declaring(box, 30000, 30000), std::uintmax_t(512) << 20);
  struct Case {
    std::string name, limit;
    std::function<void(const std::string&)> read;
  };
  const auto image = [](const std::string& p) { (void)load_image(p); };
  const auto drawing = [](const std::string& p) { (void)read_drawing(p); };
  const auto motion = [](const std::string& p) { (void)read_motion(p); };
  const std::vector<Case> cases = {
      {"huge.png", "over the limit of 32768 pixels a side", image},
      {"huge_data.png", "over the limit of 32768 pixels a side", image},
      {"many.png", "over the limit of 268435456 pixels", image},
      {"many_data.png", "over the limit of 268435456 pixels", image},
      {"big.drawing.json", "file is 67108865 bytes, over the limit of 67108864 for a drawing", drawing},
      {"deep.drawing.json", "JSON nested more than 64 deep", drawing},
      {"big.motion.json", "file is 2147483649 bytes, over the limit of 2147483648 for a motion", motion},
      {"deep.motion.json", "JSON nested more than 64 deep", motion},
  };
  for (const Case& c : cases) {
    const std::string path = box.path(c.name);
    const double ms = median_refusal_ms([&] { c.read(path); }, path, c.limit);
    INFO(c.name << ": refused in " << ms << " ms (median of 9)");
    CHECK(ms < 10.0);
  }
}

// load_image reads the first 64 KiB and checks the declared size before reading the rest; a
// JPEG whose metadata pushes its frame header further is read whole to find it, and loads.
TEST_CASE("malformed inputs: a JPEG whose frame header lies past the first 64 KiB still loads", "[cpu][malformed]") {
  Sandbox box;
  make_inputs(box);
  const std::string jpeg = box.bytes("disc.jpg");
  std::string padded = jpeg.substr(0, 2);  // SOI
  for (int k = 0; k < 3; ++k) {
    // An APP1 segment of 30000 bytes (its length counts its own two bytes).
    padded += std::string("\xFF\xE1") + char(30000 >> 8) + char(30000 & 0xFF) + std::string(29998, 'x');
  }
  padded += jpeg.substr(2);
  REQUIRE(padded.find("\xFF\xC0", 2) > std::size_t(64 << 10));  // SOF0
  box.write("padded.jpg", padded);
  const Image a = load_image(box.path("disc.jpg")), b = load_image(box.path("padded.jpg"));
  CHECK(b.width == 96);
  CHECK(b.height == 64);
  CHECK(b.rgba == a.rgba);
}

// The image limits are the user's to set, before or after the subcommand: lower for files from
// anywhere, higher up to what the decoder can hold.
TEST_CASE("malformed inputs: --max-image-side and --max-image-pixels set the image limits", "[cpu][cli][malformed]") {
  Sandbox box;
  make_inputs(box);  // disc.png is 96 x 64, 6144 pixels
  const std::string snap = "snap --image " + box.path("disc.png") + " --drawing " + box.path("rough.drawing.json") +
                           " -o " + box.path("out.drawing.json");
  refused(box, "--max-image-side 95 " + snap, "disc.png", "image is 96x64, over the limit of 95 pixels a side",
          {"out.drawing.json"});
  refused(box, snap + " --max-image-pixels 6143", "disc.png",
          "image is 96x64 (6144 pixels), over the limit of 6143 pixels", {"out.drawing.json"});
  // At the limit is within it.
  REQUIRE(run_rotowarp(box, "--max-image-side 96 --max-image-pixels 6144 " + snap).status == 0);
  fs::remove(box.path("out.drawing.json"));
  // Beyond the ceilings (image/image_io.h) the parser refuses, naming the range.
  const Run side = run_rotowarp(box, "--max-image-side 32769 " + snap);
  CHECK(side.status == 2);
  CHECK(side.err.find("not in range 1 to 32768") != std::string::npos);
  const Run pixels = run_rotowarp(box, "--max-image-pixels 536870912 " + snap);
  CHECK(pixels.status == 2);
  CHECK(pixels.err.find("not in range 1 to 536870911") != std::string::npos);
  CHECK_FALSE(fs::exists(box.path("out.drawing.json")));
}
