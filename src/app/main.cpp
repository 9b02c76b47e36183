// rotowarp: the command line. Each subcommand lives in its own file (cmd_*.cpp) and registers
// itself here; errors the user can fix become one line on stderr and exit status 2, anything
// else (a driver failure, a bug) exit status 1.
#include <CLI/CLI.hpp>

#include <malloc.h>

#include <iostream>

#include "app/commands.h"
#include "gpu/vk_error.h"
#include "image/image_io.h"
#include "io/user_error.h"

int main(int argc, char** argv) {
  // Keep freed memory in the heap instead of handing big blocks back to the kernel: every solve
  // and frame allocates the same large arrays again, and each fresh page is a page fault
  // (measured at 1024², grid 129: packing one solve's arrays took 7.4 ms with glibc's default
  // thresholds and 0.3 ms with these).
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  CLI::App app{"rotowarp: animate a still image with the expressions of a driving video, controlled by line drawings"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "rotowarp 0.1.0");
  // Before or after the subcommand (fallthrough, which the subcommands inherit).
  app.fallthrough();
  rw::ImageLimits& limits = rw::ImageLimits::process_default();
  app.add_option("--max-image-side", limits.max_side,
                 "refuse an image or video frame wider or taller than this, before decoding it")
      ->capture_default_str()
      ->check(CLI::Range(1, rw::max_image_side_ceiling));
  app.add_option("--max-image-pixels", limits.max_pixels,
                 "refuse an image or video frame of more pixels than this, before decoding it")
      ->capture_default_str()
      ->check(CLI::Range(int64_t(1), rw::max_image_pixels_ceiling));
  rw::app::add_info_command(app);
  rw::app::add_warp_command(app);
  rw::app::add_snap_command(app);
  rw::app::add_track_command(app);
  rw::app::add_retarget_command(app);
  rw::app::add_animate_command(app);
  rw::app::add_demo_command(app);
  rw::app::add_encode_command(app);
#ifdef ROTOWARP_HAVE_PREVIEW
  rw::app::add_preview_command(app);
#endif
  rw::app::add_bench_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version are "errors" of status 0; a bad command line is the user's to fix,
    // status 2 like every other (CLI11's own codes, 105 for a value out of range and so on,
    // would mean nothing to a script).
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const rw::UserError& e) {
    std::cerr << "rotowarp: " << e.what() << "\n";
    return 2;
  } catch (const rw::gpu::VkError& e) {
    std::cerr << "rotowarp: GPU error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "rotowarp: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
