// What a failing device does (the test hooks of gpu/context.h): an allocation past the memory
// cap fails as vkAllocateMemory does on a full device, and the warp cuts smaller bands instead
// of stopping; a device lost mid-render ends `rotowarp animate` with one line, the frames before
// it whole, and `--resume` finishes the render with the bytes of an uninterrupted one. A capped or
// lost device is a Context of its own (never the shared one of tests/main.cpp) or a process of
// its own (the commands, with the hooks' environment variables).
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "animate_fixtures.h"
#include "cli_sandbox.h"
#include "drawing/drawing_io.h"
#include "gpu/buffer.h"
#include "gpu/commands.h"
#include "gpu/context.h"
#include "gpu/image.h"
#include "gpu/kernels/warp.h"
#include "gpu/vk_error.h"
#include "gpu_context.h"
#include "image/image_io.h"
#include "io/user_error.h"
#include "random_image.h"

using namespace rw;
using test::random_image;
using test::Run;
using test::Sandbox;
using test::run_rotowarp;

namespace {

gpu::ContextOptions validated() {
  gpu::ContextOptions o;
  o.validation = true;
  return o;
}

// Runs `f` and returns the VkResult of the VkError it throws (VK_SUCCESS when none).
template <class F>
VkResult vk_result_of(F&& f) {
  try {
    f();
  } catch (const gpu::VkError& e) {
    return e.result();
  }
  return VK_SUCCESS;
}

// Displacements of up to 15 px, on a grid of 3 px.
Field wavy_field(int w, int h) {
  const double step = 3;
  const int nx = int(std::ceil((w - 1) / step)) + 1, ny = int(std::ceil((h - 1) / step)) + 1;
  Field f(nx, ny, 0, 0, step);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      f.at(i, j) = 15.0f * glm::vec2(std::sin(0.11f * float(i) + 0.05f * float(j)), std::cos(0.07f * float(j) - 0.1f * float(i)));
  return f;
}

// Hidden temporaries (".NAME.tmpPID", io/atomic_file.h) in a folder of the sandbox.
int temporaries(const std::string& folder) {
  int n = 0;
  for (const auto& e : test::fs::directory_iterator(folder)) {
    const std::string name = e.path().filename().string();
    n += name[0] == '.' && name.find(".tmp") != std::string::npos;
  }
  return n;
}

int frames_in(const Sandbox& box, const std::string& folder, int frames) {
  int n = 0;
  for (int k = 0; k < frames; ++k) n += test::fs::exists(box.path(folder + "/" + test::frame_name(k)));
  return n;
}

}  // namespace

TEST_CASE("gpu failures: past the memory cap an allocation fails as vkAllocateMemory does", "[gpu][failures]") {
  gpu::ContextOptions o = validated();
  o.test_device_memory_cap = 1 << 20;
  gpu::Context ctx(o);
  {
    gpu::Buffer a(ctx, 600 << 10);
    try {
      gpu::Buffer b(ctx, 600 << 10);
      FAIL("a second 600 KiB buffer under a 1 MiB cap");
    } catch (const gpu::VkError& e) {
      CHECK(e.result() == VK_ERROR_OUT_OF_DEVICE_MEMORY);
      CHECK(std::string(e.what()).find("vkAllocateMemory failed with VK_ERROR_OUT_OF_DEVICE_MEMORY (out of device memory)") !=
            std::string::npos);
    }
    CHECK(vk_result_of([&] { gpu::SampledImage image(ctx, 512, 256); }) == VK_ERROR_OUT_OF_DEVICE_MEMORY);
    CHECK(vk_result_of([&] { gpu::Buffer small(ctx, 100 << 10); }) == VK_SUCCESS);
  }
  // The cap counts what is live: once the first buffer is freed, the image fits.
  CHECK(vk_result_of([&] {
          gpu::Buffer b(ctx, 400 << 10);
          gpu::SampledImage image(ctx, 512, 256);
        }) == VK_SUCCESS);
  CHECK(ctx.validation_messages() == 0);
}

TEST_CASE("gpu failures: out of device memory, the warp cuts smaller bands and writes the same bytes", "[gpu][failures][warp]") {
  const Image in = random_image(200, 150, 5);
  const Field f = wavy_field(200, 150);
  gpu::WarpKernel plain(test::gpu_context());
  const Image whole = plain.run(in, f, 200, 150);
  REQUIRE(plain.last_tile_count() == 1);

  // 195 KiB: the source and the output of one band, 117 KiB each, do not fit together.
  gpu::ContextOptions o = validated();
  o.test_device_memory_cap = 200000;
  gpu::Context ctx(o);
  {
    gpu::WarpKernel kernel(ctx);
    const Image banded = kernel.run(in, f, 200, 150);
    CHECK(kernel.last_tile_count() > 1);
    CHECK(banded.rgba == whole.rgba);
    // The next run starts from the bands that fit.
    CHECK(kernel.run(in, f, 200, 150).rgba == whole.rgba);
    CHECK(kernel.last_tile_count() > 1);
    // On the device the output is one band, and it does not fit.
    gpu::WarpKernel on_device(ctx);
    try {
      on_device.run_on_device(in, f, 200, 150);
      FAIL("the output left on the device under the cap");
    } catch (const UserError& e) {
      CHECK(std::string(e.what()).find("out of device memory") != std::string::npos);
    }
  }
  CHECK(ctx.validation_messages() == 0);

  // 4 KiB: a row of output reaches 34 source rows (27 KiB), so not even one row fits.
  o.test_device_memory_cap = 4096;
  gpu::Context tiny(o);
  {
    gpu::WarpKernel kernel(tiny);
    try {
      kernel.run(in, f, 200, 150);
      FAIL("a warp under a 4 KiB cap");
    } catch (const UserError& e) {
      INFO(e.what());
      CHECK(std::string(e.what()).find("warp: out of device memory") != std::string::npos);
      CHECK(std::string(e.what()).find("even in bands of one output row") != std::string::npos);
    }
  }
  CHECK(tiny.validation_messages() == 0);
}

TEST_CASE("gpu failures: after n submissions the device reports itself lost, and stays lost", "[gpu][failures]") {
  gpu::ContextOptions o = validated();
  o.test_device_lost_after = 2;
  gpu::Context ctx(o);
  {
    gpu::Buffer b(ctx, 64);
    const auto submit = [&](uint32_t value) {
      gpu::Commands cmd(ctx);
      cmd.fill(b, value);
      cmd.submit_and_wait();
    };
    CHECK(vk_result_of([&] { submit(1); }) == VK_SUCCESS);
    CHECK(vk_result_of([&] { submit(2); }) == VK_SUCCESS);
    uint32_t v = 0;
    b.download(ctx, &v, 4);
    CHECK(v == 2);
    try {
      submit(3);
      FAIL("a third submission");
    } catch (const gpu::VkError& e) {
      CHECK(e.result() == VK_ERROR_DEVICE_LOST);
      CHECK(std::string(e.what()).find("(the device was lost") != std::string::npos);
    }
    CHECK(vk_result_of([&] { submit(4); }) == VK_ERROR_DEVICE_LOST);
    b.download(ctx, &v, 4);
    CHECK(v == 2);  // nothing of the lost submissions ran
  }
  CHECK(ctx.validation_messages() == 0);
}

// A 1024x768 picture solved on a 17-node grid: the warp's buffers (3 MiB each for the source and
// the output) dwarf the solve's (under 200 KB), so that a 4 MiB cap leaves room for the solve and
// for bands of the warp, not for the whole output at once.
TEST_CASE("gpu failures: `warp` out of device memory falls back to bands, or stops with one line and no file",
          "[gpu][cli][failures]") {
  Sandbox box;
  Image im = Image::blank(1024, 768);
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      uint8_t* p = im.pixel(x, y);
      p[0] = uint8_t(x / 4);
      p[1] = uint8_t(y / 3);
      p[2] = uint8_t(((x / 8) ^ (y / 8)) * 8);
      p[3] = 255;
    }
  save_png(box.path("face.png"), im);
  const auto face = [](double dy) {
    Drawing d{1024, 768, {}};
    d.curves.push_back({"mouth", false, false, {{320, 480 + dy}, {512, 528 + dy}, {704, 480 + dy}}, {}});
    d.curves.push_back({"eye", true, false, {{320, 240}, {416, 192}, {480, 256}, {384, 288}}, {}});
    return d;
  };
  write_drawing(box.path("a.drawing.json"), face(0));
  write_drawing(box.path("b.drawing.json"), face(40));
  const auto args = [&](const std::string& out) {
    return "warp --grid 17 --image " + box.path("face.png") + " --from " + box.path("a.drawing.json") + " --to " +
           box.path("b.drawing.json") + " -o " + box.path(out) + " --flow-out " + box.path(out + ".flo");
  };
  const Run plain = run_rotowarp(box, args("plain.png"));
  INFO(plain.err);
  REQUIRE(plain.status == 0);

  const Run capped = run_rotowarp(box, args("capped.png"), "ROTOWARP_TEST_DEVICE_MEMORY_CAP=4194304");
  INFO(capped.err);
  REQUIRE(capped.status == 0);
  CHECK(box.bytes("capped.png") == box.bytes("plain.png"));
  CHECK(box.bytes("capped.png.flo") == box.bytes("plain.png.flo"));

  // Too little for anything: one line naming device memory, no file, no temporary.
  for (const char* cap : {"4096", "65536"}) {
    INFO("cap " << cap);
    const Run r = run_rotowarp(box, args("none.png"), std::string("ROTOWARP_TEST_DEVICE_MEMORY_CAP=") + cap);
    INFO(r.err);
    CHECK((r.status == 1 || r.status == 2));
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK(r.err.find("out of device memory") != std::string::npos);
    CHECK_FALSE(test::fs::exists(box.path("none.png")));
    CHECK_FALSE(test::fs::exists(box.path("none.png.flo")));
    CHECK(temporaries(box.dir.path.string()) == 0);
  }
}

TEST_CASE("gpu failures: `animate` under a memory cap renders the same frames, or none", "[gpu][cli][animate][failures]") {
  Sandbox box;
  test::write_test_motion(box, 3);
  // 1024² frames solved on a 17-node grid: 4 MiB for the warp's source and output each, against
  // a cap of 2 MiB that holds the solve and bands of the warp (1 MB did, measured).
  const std::string extra = " --size 1024x1024 --grid 17 -q";
  const Run plain = run_rotowarp(box, test::animate_args(box, "plain", extra));
  INFO(plain.err);
  REQUIRE(plain.status == 0);
  const Run capped = run_rotowarp(box, test::animate_args(box, "capped", extra), "ROTOWARP_TEST_DEVICE_MEMORY_CAP=2097152");
  INFO(capped.err);
  REQUIRE(capped.status == 0);
  for (int k = 0; k < 3; ++k) CHECK(box.bytes("capped/" + test::frame_name(k)) == box.bytes("plain/" + test::frame_name(k)));

  for (const std::string out : {"none", "none.mp4"}) {
    INFO(out);
    const Run r = run_rotowarp(box, test::animate_args(box, out, extra), "ROTOWARP_TEST_DEVICE_MEMORY_CAP=4096");
    INFO(r.err);
    CHECK((r.status == 1 || r.status == 2));
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK(r.err.find("out of device memory") != std::string::npos);
    if (out == "none") CHECK(frames_in(box, "none", 3) == 0);
    CHECK_FALSE(test::fs::exists(box.path("none.mp4")));
    CHECK(temporaries(box.dir.path.string()) == 0);
  }
}

TEST_CASE("gpu failures: a device lost mid-render ends `animate` with one line, and --resume finishes it byte for byte",
          "[gpu][cli][animate][failures]") {
  Sandbox box;
  constexpr int frames = 6;
  test::write_test_motion(box, frames);
  const std::string extra = " --scale 0.5 --grid 33 -q";
  const Run whole = run_rotowarp(box, test::animate_args(box, "whole", extra));
  INFO(whole.err);
  REQUIRE(whole.status == 0);

  // The submissions a frame takes depend on the solve; lose the device after more and more of
  // them until some frames, not all, were finished first.
  int lost_after = 0, done = 0;
  Run cut{0, ""};
  for (int n = 8; n < 100000 && (done == 0 || done == frames); n *= 2) {
    test::fs::remove_all(box.path("cut"));
    lost_after = n;
    cut = run_rotowarp(box, test::animate_args(box, "cut", extra),
                       "ROTOWARP_TEST_DEVICE_LOST_AFTER=" + std::to_string(n));
    done = frames_in(box, "cut", frames);
    if (done == frames) FAIL("the device was never lost before the end: " << n << " submissions");
  }
  INFO("lost after " << lost_after << " submissions, " << done << " frames done");
  INFO(cut.err);
  REQUIRE(done > 0);
  CHECK(cut.status == 1);
  CHECK(std::count(cut.err.begin(), cut.err.end(), '\n') == 1);
  CHECK(cut.err.find("VK_ERROR_DEVICE_LOST (the device was lost") != std::string::npos);
  CHECK(cut.err.find("the frames finished before it (" + std::to_string(done) + ") are kept in " + box.path("cut") +
                     ": --resume renders the rest") != std::string::npos);
  // The frames written are the first ones, whole, and nothing else is there.
  for (int k = 0; k < frames; ++k) {
    INFO("frame " << k);
    CHECK(test::fs::exists(box.path("cut/" + test::frame_name(k))) == (k < done));
    if (k < done) CHECK(box.bytes("cut/" + test::frame_name(k)) == box.bytes("whole/" + test::frame_name(k)));
  }
  CHECK(temporaries(box.path("cut")) == 0);
  CHECK(temporaries(box.path("cut/.rotowarp")) == 0);

  const Run resumed = run_rotowarp(box, test::animate_args(box, "cut", " --scale 0.5 --grid 33 --resume"));
  INFO(resumed.err);
  REQUIRE(resumed.status == 0);
  CHECK(resumed.err.find("(" + std::to_string(frames - done) + " rendered, " + std::to_string(done) + " already done)") !=
        std::string::npos);
  for (int k = 0; k < frames; ++k) {
    INFO("frame " << k);
    CHECK(box.bytes("cut/" + test::frame_name(k)) == box.bytes("whole/" + test::frame_name(k)));
  }

  // Into a video: no file under its name, no temporary beside it.
  const Run video = run_rotowarp(box, test::animate_args(box, "cut.mp4", extra),
                                 "ROTOWARP_TEST_DEVICE_LOST_AFTER=" + std::to_string(lost_after));
  INFO(video.err);
  CHECK(video.status == 1);
  CHECK(std::count(video.err.begin(), video.err.end(), '\n') == 1);
  CHECK(video.err.find("VK_ERROR_DEVICE_LOST") != std::string::npos);
  CHECK_FALSE(test::fs::exists(box.path("cut.mp4")));
  CHECK(temporaries(box.dir.path.string()) == 0);
}
