#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include <cstdlib>
#include <iostream>
#include <memory>

#include "gpu_context.h"

namespace rw::test {
namespace {
std::unique_ptr<gpu::Context> g_context;
}
gpu::Context& gpu_context() {
  if (!g_context) {
    gpu::ContextOptions o;
    o.validation = true;  // GPU tests always run under the validation layer, never without
    g_context = std::make_unique<gpu::Context>(o);
  }
  return *g_context;
}
}  // namespace rw::test

int main(int argc, char** argv) {
  int failed = Catch::Session().run(argc, argv);
  if (rw::test::g_context) {
    const int messages = rw::test::g_context->validation_messages();
    if (messages > 0) {
      std::cerr << "FAILED: the Vulkan validation layer reported " << messages << " message(s)\n";
      failed = failed ? failed : 1;
    }
    rw::test::g_context.reset();
  }
  return failed;
}
