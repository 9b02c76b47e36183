// rotowarp: the command line. Each subcommand lives in its own file (cmd_*.cpp) and registers
// itself here; errors the user can fix become one line on stderr and exit status 2, anything
// else (a driver failure, a bug) exit status 1.
#include <CLI/CLI.hpp>

#include <iostream>

#include "app/commands.h"
#include "gpu/vk_error.h"
#include "io/user_error.h"

int main(int argc, char** argv) {
  CLI::App app{"rotowarp: animate a still image with the expressions of a driving video, controlled by line drawings"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "rotowarp 0.1.0");
  rw::app::add_info_command(app);
  rw::app::add_warp_command(app);
  rw::app::add_bench_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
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
