#pragma once
// Storage buffers by role. On a unified-memory device (lavapipe, integrated GPUs) device-local
// memory is also host-visible, so upload() and download() map it directly; elsewhere they go
// through a staging buffer.
#include <vulkan/vulkan.h>

#include <cstddef>
#include <cstring>
#include <span>

namespace rw::gpu {

class Context;

enum class BufferRole {
  DeviceLocal,  // kernels read and write it; fastest for the device
  Upload,       // host writes, device reads
  Readback,     // device writes, host reads
};

class Buffer {
 public:
  Buffer() = default;
  Buffer(const Context& ctx, VkDeviceSize bytes, BufferRole role = BufferRole::DeviceLocal);
  ~Buffer();
  Buffer(Buffer&& o) noexcept;
  Buffer& operator=(Buffer&& o) noexcept;
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;

  VkBuffer handle() const { return buffer_; }
  VkDeviceSize size() const { return size_; }
  bool host_visible() const { return mapped_ != nullptr; }
  void* mapped() const { return mapped_; }
  explicit operator bool() const { return buffer_ != VK_NULL_HANDLE; }

  void upload(const Context& ctx, const void* data, VkDeviceSize bytes, VkDeviceSize offset = 0);
  void download(const Context& ctx, void* data, VkDeviceSize bytes, VkDeviceSize offset = 0) const;

  template <class T>
  void upload(const Context& ctx, std::span<const T> data) {
    upload(ctx, data.data(), data.size_bytes());
  }
  template <class T>
  void download(const Context& ctx, std::span<T> data) const {
    download(ctx, data.data(), data.size_bytes());
  }

 private:
  void release();
  const Context* ctx_ = nullptr;  // allocates and frees the memory (its test hook counts it)
  VkDevice device_ = VK_NULL_HANDLE;
  VkBuffer buffer_ = VK_NULL_HANDLE;
  VkDeviceMemory memory_ = VK_NULL_HANDLE;
  VkDeviceSize size_ = 0;
  void* mapped_ = nullptr;
  bool coherent_ = true;
};

}  // namespace rw::gpu
