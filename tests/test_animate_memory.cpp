// What a long or a large render costs in memory (animate/animate_job.h): frames stream, so the
// peak stays flat however many frames there are, and an 8K target renders on lavapipe within
// its 128 MiB storage-buffer limit (the warp's bands) in well under 2 GiB.
#include <catch2/catch.hpp>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "animate/synthetic_drive.h"
#include "cli_sandbox.h"
#include "drawing/drawing_io.h"
#include "measured_memory.h"
#include "image/image_io.h"

using namespace rw;
using test::Sandbox;

namespace {

// The astronaut's drawing moved by the synthetic drive, `frames` frames.
void write_motion_of(const Sandbox& box, int frames, const std::string& name) {
  SyntheticDrive drive;
  drive.period = 12;
  write_motion(box.path(name), drive.motion(read_drawing(ROTOWARP_ASSETS "/astronaut.drawing.json"), frames, 24));
}

// Runs rotowarp with `args`; its exit status and peak resident memory in MiB (under ASan without
// its quarantine, measured_memory.h).
std::pair<int, double> run_measured(const std::string& args) {
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    const std::string line = test::measured_command_env() + "exec " + ROTOWARP_BINARY + " " + args + " 2>/dev/null";
    execl("/bin/sh", "sh", "-c", line.c_str(), nullptr);
    _exit(127);
  }
  int status = 0;
  rusage use{};
  wait4(pid, &status, 0, &use);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, use.ru_maxrss / 1024.0};  // ru_maxrss: KiB on Linux
}

std::string animate_args(const Sandbox& box, const std::string& motion, const std::string& out, const std::string& extra) {
  return "animate -q --motion " + box.path(motion) + " --target " ROTOWARP_ASSETS "/astronaut.png --target-drawing " ROTOWARP_ASSETS
         "/astronaut.drawing.json -o " + box.path(out) + extra;
}

}  // namespace

TEST_CASE("animate: memory stays flat over the frames", "[gpu][cli][animate][slow]") {
  Sandbox box;
  write_motion_of(box, 30, "short.motion.json");
  write_motion_of(box, 150, "long.motion.json");
  // Small frames on a small solve grid, into a video, so that the frames' count is what differs.
  const auto [s1, short_mib] = run_measured(animate_args(box, "short.motion.json", "short.mp4", " --scale 0.25 --grid 33"));
  const auto [s2, long_mib] = run_measured(animate_args(box, "long.motion.json", "long.mp4", " --scale 0.25 --grid 33"));
  REQUIRE(s1 == 0);
  REQUIRE(s2 == 0);
  INFO("peak resident memory: 30 frames " << short_mib << " MiB, 150 frames " << long_mib << " MiB");
  CHECK(long_mib < short_mib * 1.1 + 8);
}

TEST_CASE("animate: an 8K target renders in under 2 GiB", "[gpu][cli][animate][slow]") {
  Sandbox box;
  write_motion_of(box, 2, "m.motion.json");
  const auto [status, mib] = run_measured(animate_args(box, "m.motion.json", "big", " --size 7680x4320 --frames 1"));
  INFO("peak resident memory " << mib << " MiB");
  REQUIRE(status == 0);
  const Image frame = load_image(box.path("big/000001.png"));
  CHECK(frame.width == 7680);
  CHECK(frame.height == 4320);
  CHECK(mib < 2048);
  WARN("8K render: peak resident memory " << mib << " MiB");
}
