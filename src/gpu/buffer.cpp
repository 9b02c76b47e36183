#include "gpu/buffer.h"

#include <utility>

#include "gpu/commands.h"
#include "gpu/context.h"
#include "gpu/vk_error.h"

namespace rw::gpu {

Buffer::Buffer(const Context& ctx, VkDeviceSize bytes, BufferRole role)
    : ctx_(&ctx), device_(ctx.device()), size_(bytes) {
  if (bytes == 0) bytes = 4;  // Vulkan forbids empty buffers; an empty list still binds
  VkBufferCreateInfo bci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  bci.size = bytes;
  bci.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  bci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  VK_CHECK(vkCreateBuffer(device_, &bci, nullptr, &buffer_));

  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(device_, buffer_, &req);
  VkMemoryPropertyFlags required = 0, preferred = 0;
  switch (role) {
    case BufferRole::DeviceLocal:
      required = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
      preferred = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
      break;
    case BufferRole::Upload:
      required = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
      break;
    case BufferRole::Readback:
      required = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT;
      preferred = VK_MEMORY_PROPERTY_HOST_CACHED_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
      break;
  }
  const uint32_t type = ctx.find_memory_type(req.memoryTypeBits, required, preferred);
  const VkMemoryPropertyFlags flags = ctx.memory_properties().memoryTypes[type].propertyFlags;

  VkMemoryAllocateInfo mai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  mai.allocationSize = req.size;
  mai.memoryTypeIndex = type;
  VkResult r = ctx.allocate_memory(mai, &memory_);
  if (r != VK_SUCCESS) {
    memory_ = VK_NULL_HANDLE;
    release();
    throw VkError(r, "vkAllocateMemory", __FILE__, __LINE__);
  }
  try {
    VK_CHECK(vkBindBufferMemory(device_, buffer_, memory_, 0));
    if (flags & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT) {
      VK_CHECK(vkMapMemory(device_, memory_, 0, VK_WHOLE_SIZE, 0, &mapped_));
      coherent_ = (flags & VK_MEMORY_PROPERTY_HOST_COHERENT_BIT) != 0;
    }
  } catch (...) {
    release();  // a constructor that throws runs no destructor
    throw;
  }
}

Buffer::~Buffer() { release(); }

void Buffer::release() {
  if (!device_) return;
  if (buffer_) vkDestroyBuffer(device_, buffer_, nullptr);
  if (memory_) ctx_->free_memory(memory_);
  buffer_ = VK_NULL_HANDLE;
  memory_ = VK_NULL_HANDLE;
  mapped_ = nullptr;
}

Buffer::Buffer(Buffer&& o) noexcept { *this = std::move(o); }

Buffer& Buffer::operator=(Buffer&& o) noexcept {
  if (this != &o) {
    release();
    ctx_ = std::exchange(o.ctx_, nullptr);
    device_ = std::exchange(o.device_, VK_NULL_HANDLE);
    buffer_ = std::exchange(o.buffer_, VK_NULL_HANDLE);
    memory_ = std::exchange(o.memory_, VK_NULL_HANDLE);
    size_ = std::exchange(o.size_, 0);
    mapped_ = std::exchange(o.mapped_, nullptr);
    coherent_ = o.coherent_;
  }
  return *this;
}

void Buffer::upload(const Context& ctx, const void* data, VkDeviceSize bytes, VkDeviceSize offset) {
  if (bytes == 0) return;
  if (mapped_) {
    std::memcpy(static_cast<char*>(mapped_) + offset, data, bytes);
    if (!coherent_) {
      VkMappedMemoryRange range{VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE, nullptr, memory_, 0, VK_WHOLE_SIZE};
      VK_CHECK(vkFlushMappedMemoryRanges(device_, 1, &range));
    }
    return;
  }
  Buffer staging(ctx, bytes, BufferRole::Upload);
  std::memcpy(staging.mapped(), data, bytes);
  Commands cmd(ctx);
  cmd.copy(staging, *this, bytes, 0, offset);
  cmd.submit_and_wait();
}

void Buffer::download(const Context& ctx, void* data, VkDeviceSize bytes, VkDeviceSize offset) const {
  if (bytes == 0) return;
  if (mapped_) {
    if (!coherent_) {
      VkMappedMemoryRange range{VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE, nullptr, memory_, 0, VK_WHOLE_SIZE};
      VK_CHECK(vkInvalidateMappedMemoryRanges(device_, 1, &range));
    }
    std::memcpy(data, static_cast<const char*>(mapped_) + offset, bytes);
    return;
  }
  Buffer staging(ctx, bytes, BufferRole::Readback);
  Commands cmd(ctx);
  cmd.copy(*this, staging, bytes, offset, 0);
  cmd.submit_and_wait();
  staging.download(ctx, data, bytes);
}

}  // namespace rw::gpu
