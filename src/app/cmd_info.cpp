#include <cstdio>

#include "app/commands.h"
#include "gpu/context.h"

namespace rw::app {

void add_info_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("info", "Print the Vulkan device rotowarp uses and the limits that matter to it");
  cmd->callback([] {
    gpu::Context ctx;
    const auto& l = ctx.properties().limits;
    std::printf("device:                     %s\n", ctx.device_name().c_str());
    std::printf("driver:                     %s\n", ctx.driver_info().c_str());
    std::printf("max storage buffer range:   %u bytes (%.1f MiB)\n", l.maxStorageBufferRange,
                l.maxStorageBufferRange / 1048576.0);
    std::printf("max workgroup invocations:  %u\n", l.maxComputeWorkGroupInvocations);
    std::printf("max workgroup size:         %u x %u x %u\n", l.maxComputeWorkGroupSize[0], l.maxComputeWorkGroupSize[1],
                l.maxComputeWorkGroupSize[2]);
    std::printf("max workgroup count:        %u x %u x %u\n", l.maxComputeWorkGroupCount[0],
                l.maxComputeWorkGroupCount[1], l.maxComputeWorkGroupCount[2]);
    std::printf("shared memory per group:    %u bytes\n", l.maxComputeSharedMemorySize);
    std::printf("max push constants:         %u bytes\n", l.maxPushConstantsSize);
    std::printf("max memory allocations:     %u\n", l.maxMemoryAllocationCount);
  });
}

}  // namespace rw::app
