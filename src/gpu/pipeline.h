#pragma once
// A compute pipeline built from embedded SPIR-V. Descriptor set 0 holds the kernel's storage
// buffers in parameter order (inputs first, outputs last); specialisation constants 0..2 are
// the workgroup size, which the pipeline records so dispatch can divide by it in one place.
#include <vulkan/vulkan.h>

#include <cstdint>
#include <initializer_list>
#include <span>
#include <string>
#include <vector>

namespace rw::gpu {

class Buffer;
class Context;
class SampledImage;

struct PipelineDesc {
  std::string name;                 // for messages
  std::span<const uint32_t> spirv;  // from the generated <stem>.spv.h
  uint32_t buffers = 0;             // storage buffers, at the bindings after the images
  uint32_t push_size = 0;           // bytes of the kernel's push-constant struct
  uint32_t local_x = 64, local_y = 1, local_z = 1;
  std::vector<uint32_t> constants;  // extra specialisation constants, ids 3, 4, ...
  uint32_t images = 0;              // combined image samplers at bindings 0..images-1
};

class DescriptorSet {
 public:
  DescriptorSet() = default;
  ~DescriptorSet();
  DescriptorSet(DescriptorSet&& o) noexcept;
  DescriptorSet& operator=(DescriptorSet&& o) noexcept;
  DescriptorSet(const DescriptorSet&) = delete;
  DescriptorSet& operator=(const DescriptorSet&) = delete;
  VkDescriptorSet handle() const { return set_; }

 private:
  friend class Pipeline;
  void release();
  VkDevice device_ = VK_NULL_HANDLE;
  VkDescriptorPool pool_ = VK_NULL_HANDLE;
  VkDescriptorSet set_ = VK_NULL_HANDLE;
};

class Pipeline {
 public:
  Pipeline(const Context& ctx, const PipelineDesc& desc);
  ~Pipeline();
  Pipeline(Pipeline&& o) noexcept;
  Pipeline& operator=(Pipeline&& o) noexcept;
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  // One resource of a descriptor set: a storage buffer (whole range) or a sampled image.
  struct Resource {
    Resource(const Buffer* b) : buffer(b) {}
    Resource(const SampledImage* i) : image(i) {}
    const Buffer* buffer = nullptr;
    const SampledImage* image = nullptr;
  };
  // A descriptor set with the resources bound at 0, 1, ... in order.
  DescriptorSet bind(std::initializer_list<Resource> resources);

  VkPipeline handle() const { return pipeline_; }
  VkPipelineLayout layout() const { return layout_; }
  uint32_t push_size() const { return push_size_; }
  uint32_t local_x() const { return local_[0]; }
  uint32_t local_y() const { return local_[1]; }
  uint32_t local_z() const { return local_[2]; }
  const std::string& name() const { return name_; }

 private:
  void release();
  std::string name_;
  VkDevice device_ = VK_NULL_HANDLE;
  VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
  std::vector<VkDescriptorPool> pools_;
  uint32_t buffers_ = 0, images_ = 0;
  uint32_t push_size_ = 0;
  uint32_t local_[3] = {1, 1, 1};
};

}  // namespace rw::gpu
