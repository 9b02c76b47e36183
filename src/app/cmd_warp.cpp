#include "app/commands.h"
namespace rw::app {
void add_warp_command(CLI::App&) {}
}
