#pragma once
#include <CLI/CLI.hpp>

namespace rw::app {
// Each adds one subcommand whose callback does the work.
void add_info_command(CLI::App& app);
void add_warp_command(CLI::App& app);
void add_snap_command(CLI::App& app);
void add_bench_command(CLI::App& app);
}  // namespace rw::app
