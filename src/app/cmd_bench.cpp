#include "app/commands.h"
namespace rw::app {
void add_bench_command(CLI::App&) {}
}
