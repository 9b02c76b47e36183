#pragma once
// One validated Context for the whole test process. main.cpp fails the process when the
// validation layer reported anything, so every GPU test case fails on a validation message
// (ctest runs each case in its own process).
#include "gpu/context.h"

namespace rw::test {
gpu::Context& gpu_context();
}
