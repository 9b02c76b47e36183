#pragma once
// An RGBA8 image the kernels sample through a linear sampler (unnormalised coordinates, clamped
// to the edge): llvmpipe filters such images with a fixed-point fast path, which the
// storage-buffer warp with its float weights cannot use.
#include <vulkan/vulkan.h>

#include <cstdint>
#include <memory>

namespace rw::gpu {

class Buffer;

class Context;

class SampledImage {
 public:
  SampledImage() = default;
  SampledImage(const Context& ctx, uint32_t width, uint32_t height);
  ~SampledImage();
  SampledImage(SampledImage&& o) noexcept;
  SampledImage& operator=(SampledImage&& o) noexcept;
  SampledImage(const SampledImage&) = delete;
  SampledImage& operator=(const SampledImage&) = delete;

  // Rows [0, rows) of the image from tightly packed RGBA8 pixels; leaves it ready to sample.
  void upload(const Context& ctx, const uint8_t* rgba, uint32_t rows);

  uint32_t width() const { return width_; }
  uint32_t height() const { return height_; }
  VkImageView view() const { return view_; }
  VkSampler sampler() const { return sampler_; }

 private:
  void release();
  const Context* ctx_ = nullptr;  // allocates and frees the memory (its test hook counts it)
  VkDevice device_ = VK_NULL_HANDLE;
  VkImage image_ = VK_NULL_HANDLE;
  VkDeviceMemory memory_ = VK_NULL_HANDLE;
  VkImageView view_ = VK_NULL_HANDLE;
  VkSampler sampler_ = VK_NULL_HANDLE;
  uint32_t width_ = 0, height_ = 0;
  bool sampled_layout_ = false;
  // Kept between uploads: fresh host memory is page-faulted in on first touch, which costs more
  // than the copy (190 ms for 4096² RGBA8 measured on this machine).
  std::unique_ptr<Buffer> staging_;
};

}  // namespace rw::gpu
