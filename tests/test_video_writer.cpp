#include <catch2/catch.hpp>

#include <array>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "square_clip.h"
#include "temp_dir.h"
#include "user_error_check.h"
#include "io/user_error.h"
#include "video/frame_source.h"
#include "video/video_writer.h"

namespace fs = std::filesystem;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

using rw::test::TempDir;
using rw::test::require_user_error;

namespace {

// Frame i: a flat colour coded by the index with an 8x8 white square moving right 2 px a frame.
const rw::test::SquareClip clip{4, 2, {20, 220, 60}, {10, -9, 7}};

void check_colour(const rw::Image& image, int x, int y, const std::array<int, 3>& expected, int tolerance) {
  INFO("pixel " << x << "," << y);
  const uint8_t* p = image.pixel(x, y);
  for (int k = 0; k < 3; ++k) CHECK(std::abs(int(p[k]) - expected[std::size_t(k)]) <= tolerance);
}

}  // namespace

TEST_CASE("VideoWriter writes an MP4 that FrameSource reads back", "[cpu][video]") {
  constexpr int frames = 20;
  struct Case {
    int w, h;
    bool h264;
  };
  // 79x49 is padded to 80x50, 65x49 to 66x50. 66 wide is the width at which FFmpeg 5.1's
  // swscale left FrameSource's last columns black before it asked for accurate rounding at
  // widths that are not multiples of 16 (video_decoder.cpp).
  for (const Case c : {Case{64, 48, true}, Case{64, 48, false}, Case{79, 49, true}, Case{79, 49, false}, Case{65, 49, true}, Case{66, 50, false}}) {
    TempDir dir;
    const std::string path = dir.file("out.MP4");
    INFO(c.w << "x" << c.h << (c.h264 ? " preferring H.264" : " mpeg4"));
    std::string codec;
    {
      rw::VideoWriter writer = rw::VideoWriter::open(path, c.w, c.h, 25.0, {.prefer_h264 = c.h264});
      codec = writer.codec_name();
      if (!c.h264) CHECK(codec == "mpeg4");
      CHECK((codec == "libx264" || codec == "mpeg4"));
      CHECK(writer.encoded_width() == c.w + c.w % 2);
      CHECK(writer.encoded_height() == c.h + c.h % 2);
      for (int i = 0; i < frames; ++i) writer.write(clip.frame(c.w, c.h, i));
      CHECK(writer.frames_written() == frames);
      CHECK_FALSE(fs::exists(path));  // only the temporary file until close()
      writer.close();
      writer.close();  // a second close does nothing
    }
    INFO("codec " << codec);
    // Nothing beside the video: the temporary file was renamed, not copied.
    CHECK(dir.names() == std::vector<std::string>{"out.MP4"});

    rw::FrameSource source = rw::FrameSource::open(path);
    const int ew = c.w + c.w % 2, eh = c.h + c.h % 2;  // odd sizes are padded to even
    CHECK(source.width() == ew);
    CHECK(source.height() == eh);
    CHECK(source.fps() == Approx(25.0));
    CHECK(source.frame_count_hint() == frames);
    std::vector<rw::Frame> read;
    rw::Frame f;
    while (source.next(f)) read.push_back(f);
    REQUIRE(read.size() == std::size_t(frames));
    for (int i = 0; i < frames; ++i) {
      INFO("frame " << i);
      const rw::Image& image = read[std::size_t(i)].image;
      REQUIRE(image.width == ew);
      REQUIRE(image.height == eh);
      check_colour(image, c.w - 6, 4, clip.colour(i), 10);
      check_colour(image, 3, c.h - 4, clip.colour(i), 10);
      // The small moving square is no flat area: x264 at crf 18 leaves it up to ~13 levels off.
      check_colour(image, clip.square_x(i) + 4, clip.y + 4, {255, 255, 255}, 20);
      // Where the square was 3 frames ago is background again: the square moved.
      if (i >= 3) check_colour(image, clip.square_x(i) - 6, clip.y + 4, clip.colour(i), 10);
      if (ew != c.w || eh != c.h) {
        // The padding repeats the edge.
        check_colour(image, ew - 1, eh - 1, clip.colour(i), 10);
      }
    }
  }
}

TEST_CASE("VideoWriter keeps fractional frame rates", "[cpu][video]") {
  TempDir dir;
  const std::string path = dir.file("ntsc.mp4");
  {
    rw::VideoWriter writer = rw::VideoWriter::open(path, 32, 16, 30000.0 / 1001.0);
    for (int i = 0; i < 5; ++i) writer.write(clip.frame(32, 16, i));
    writer.close();
  }
  rw::FrameSource source = rw::FrameSource::open(path);
  CHECK(source.fps() == Approx(29.97).epsilon(1e-4));
  CHECK(source.frame_count_hint() == 5);
}

TEST_CASE("a VideoWriter destroyed without close() leaves nothing", "[cpu][video]") {
  TempDir dir;
  const std::string path = dir.file("partial.mp4");
  {
    rw::VideoWriter writer = rw::VideoWriter::open(path, 64, 48, 30.0);
    for (int i = 0; i < 5; ++i) writer.write(clip.frame(64, 48, i));
    CHECK(dir.names().size() == 1);  // the temporary file
    CHECK_FALSE(fs::exists(path));
    rw::VideoWriter moved = std::move(writer);  // moving hands the file over; still not closed
    moved.write(clip.frame(64, 48, 5));
  }
  CHECK_FALSE(fs::exists(path));
  CHECK(dir.names().empty());
}

TEST_CASE("VideoWriter errors name the file", "[cpu][video]") {
  TempDir dir;
  for (const std::string name : {"out.mov", "out.avi", "out", "out.mp4.txt"}) {
    const std::string path = dir.file(name);
    require_user_error([&] { rw::VideoWriter::open(path, 64, 48, 25.0); }, path, ".mp4");
  }
  const std::string missing = dir.file("no/such/folder/out.mp4");
  require_user_error([&] { rw::VideoWriter::open(missing, 64, 48, 25.0); }, missing, "does not exist");
  const std::string path = dir.file("out.mp4");
  require_user_error([&] { rw::VideoWriter::open(path, 0, 48, 25.0); }, path, "0x48");
  require_user_error([&] { rw::VideoWriter::open(path, 64, 48, 0.0); }, path, "frames/s");
  fs::create_directory(dir.file("folder.mp4"));
  require_user_error([&] { rw::VideoWriter::open(dir.file("folder.mp4"), 64, 48, 25.0); }, dir.file("folder.mp4"),
                     "folder");
  fs::remove(dir.file("folder.mp4"));
  CHECK(dir.names().empty());

  // A frame of the wrong size is refused and nothing is written under the final name.
  {
    rw::VideoWriter writer = rw::VideoWriter::open(path, 64, 48, 25.0);
    writer.write(clip.frame(64, 48, 0));
    require_user_error([&] { writer.write(clip.frame(48, 64, 1)); }, path, "frame 1 is 48x64, the video is 64x48");
  }
  CHECK(dir.names().empty());

  // Encoder failure: a size the encoders cannot code (over H.264 / MPEG-4 limits).
  {
    bool threw = false;
    try {
      rw::VideoWriter::open(path, 40000, 16, 25.0);
    } catch (const rw::UserError& e) {
      threw = true;
      CHECK_THAT(std::string(e.what()), StartsWith(path + ": ") && Contains("encoder"));
    }
    CHECK(threw);
  }
  CHECK(dir.names().empty());
}
