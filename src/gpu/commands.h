#pragma once
// One command buffer: record dispatches and barriers, then submit and wait. A recording can be
// submitted again unchanged (a multigrid cycle is recorded once and replayed).
#include <vulkan/vulkan.h>

#include <cstdint>

namespace rw::gpu {

class Buffer;
class Context;
class DescriptorSet;
class Pipeline;

class Commands {
 public:
  explicit Commands(const Context& ctx);
  ~Commands();
  Commands(const Commands&) = delete;
  Commands& operator=(const Commands&) = delete;

  // Dispatches enough workgroups to cover nx × ny × nz invocations; the kernel returns early
  // outside its real extent (no silently dropped partial tile).
  void dispatch(const Pipeline& p, const DescriptorSet& set, const void* push, uint32_t push_bytes, uint32_t nx,
                uint32_t ny = 1, uint32_t nz = 1);
  template <class Push>
  void dispatch(const Pipeline& p, const DescriptorSet& set, const Push& push, uint32_t nx, uint32_t ny = 1,
                uint32_t nz = 1) {
    dispatch(p, set, &push, sizeof(Push), nx, ny, nz);
  }

  // Makes every earlier shader or transfer write visible to every later shader or transfer.
  void barrier();
  void copy(const Buffer& src, Buffer& dst, VkDeviceSize bytes, VkDeviceSize src_offset = 0,
            VkDeviceSize dst_offset = 0);
  void fill(Buffer& dst, uint32_t value);

  // For commands this class does not wrap (image layouts and copies, gpu/image.cpp).
  VkCommandBuffer handle() const { return cmd_; }

  // Ends the recording on first use, submits, waits.
  void submit_and_wait();
  int dispatches() const { return dispatches_; }

 private:
  const Context& ctx_;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
  bool recording_ = true;
  int dispatches_ = 0;
  // What is bound now: a schedule dispatches one pipeline and set hundreds of times in a row.
  VkPipeline bound_pipeline_ = VK_NULL_HANDLE;
  VkDescriptorSet bound_set_ = VK_NULL_HANDLE;
};

}  // namespace rw::gpu
