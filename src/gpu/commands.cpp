#include "gpu/commands.h"

#include <stdexcept>

#include "gpu/buffer.h"
#include "gpu/context.h"
#include "gpu/pipeline.h"
#include "gpu/vk_error.h"

namespace rw::gpu {

Commands::Commands(const Context& ctx) : ctx_(ctx) {
  VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  ai.commandPool = ctx.command_pool();
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 1;
  VK_CHECK(vkAllocateCommandBuffers(ctx.device(), &ai, &cmd_));
  VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  VK_CHECK(vkCreateFence(ctx.device(), &fi, nullptr, &fence_));
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  VK_CHECK(vkBeginCommandBuffer(cmd_, &bi));
}

Commands::~Commands() {
  vkDestroyFence(ctx_.device(), fence_, nullptr);
  vkFreeCommandBuffers(ctx_.device(), ctx_.command_pool(), 1, &cmd_);
}

void Commands::dispatch(const Pipeline& p, const DescriptorSet& set, const void* push, uint32_t push_bytes,
                        uint32_t nx, uint32_t ny, uint32_t nz) {
  if (!recording_) throw std::logic_error("Commands: dispatch after submit");
  if (push_bytes != p.push_size())
    throw std::logic_error(p.name() + ": push constants of " + std::to_string(push_bytes) + " bytes, kernel takes " +
                           std::to_string(p.push_size()));
  if (nx == 0 || ny == 0 || nz == 0) return;
  if (bound_pipeline_ != p.handle()) {
    vkCmdBindPipeline(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, p.handle());
    bound_pipeline_ = p.handle();
    bound_set_ = VK_NULL_HANDLE;  // layouts may differ between pipelines
  }
  VkDescriptorSet s = set.handle();
  if (bound_set_ != s) {
    vkCmdBindDescriptorSets(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, p.layout(), 0, 1, &s, 0, nullptr);
    bound_set_ = s;
  }
  if (push_bytes) vkCmdPushConstants(cmd_, p.layout(), VK_SHADER_STAGE_COMPUTE_BIT, 0, push_bytes, push);
  const auto groups = [](uint32_t n, uint32_t local) { return (n + local - 1) / local; };
  vkCmdDispatch(cmd_, groups(nx, p.local_x()), groups(ny, p.local_y()), groups(nz, p.local_z()));
  ++dispatches_;
}

void Commands::barrier() {
  VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  mb.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
  mb.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT |
                     VK_ACCESS_TRANSFER_WRITE_BIT;
  const VkPipelineStageFlags stages = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT;
  vkCmdPipelineBarrier(cmd_, stages, stages, 0, 1, &mb, 0, nullptr, 0, nullptr);
}

void Commands::copy(const Buffer& src, Buffer& dst, VkDeviceSize bytes, VkDeviceSize src_offset,
                    VkDeviceSize dst_offset) {
  VkBufferCopy c{src_offset, dst_offset, bytes};
  vkCmdCopyBuffer(cmd_, src.handle(), dst.handle(), 1, &c);
}

void Commands::fill(Buffer& dst, uint32_t value) { vkCmdFillBuffer(cmd_, dst.handle(), 0, VK_WHOLE_SIZE, value); }

void Commands::submit_and_wait() {
  if (recording_) {
    VK_CHECK(vkEndCommandBuffer(cmd_));
    recording_ = false;
  }
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd_;
  VK_CHECK(vkResetFences(ctx_.device(), 1, &fence_));
  const VkResult r = ctx_.submit(si, fence_);
  if (r != VK_SUCCESS) throw VkError(r, "vkQueueSubmit", __FILE__, __LINE__);
  VK_CHECK(vkWaitForFences(ctx_.device(), 1, &fence_, VK_TRUE, UINT64_MAX));
}

}  // namespace rw::gpu
