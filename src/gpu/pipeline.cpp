#include "gpu/pipeline.h"

#include <stdexcept>
#include <utility>

#include "gpu/buffer.h"
#include "gpu/context.h"
#include "gpu/image.h"
#include "gpu/vk_error.h"

namespace rw::gpu {

namespace {
constexpr uint32_t kSetsPerPool = 64;
}

void DescriptorSet::release() {
  if (set_) vkFreeDescriptorSets(device_, pool_, 1, &set_);
  set_ = VK_NULL_HANDLE;
}
DescriptorSet::~DescriptorSet() { release(); }
DescriptorSet::DescriptorSet(DescriptorSet&& o) noexcept { *this = std::move(o); }
DescriptorSet& DescriptorSet::operator=(DescriptorSet&& o) noexcept {
  if (this != &o) {
    release();
    device_ = std::exchange(o.device_, VK_NULL_HANDLE);
    pool_ = std::exchange(o.pool_, VK_NULL_HANDLE);
    set_ = std::exchange(o.set_, VK_NULL_HANDLE);
  }
  return *this;
}

Pipeline::Pipeline(const Context& ctx, const PipelineDesc& desc)
    : name_(desc.name), device_(ctx.device()), buffers_(desc.buffers), images_(desc.images), push_size_(desc.push_size) {
  local_[0] = desc.local_x;
  local_[1] = desc.local_y;
  local_[2] = desc.local_z;
  const auto& limits = ctx.properties().limits;
  if (desc.local_x * desc.local_y * desc.local_z > limits.maxComputeWorkGroupInvocations)
    throw std::runtime_error(name_ + ": workgroup larger than the device allows");
  if (desc.push_size > limits.maxPushConstantsSize)
    throw std::runtime_error(name_ + ": push constants larger than the device allows");

  std::vector<VkDescriptorSetLayoutBinding> bindings(images_ + buffers_);
  for (uint32_t i = 0; i < bindings.size(); ++i)
    bindings[i] = {i, i < images_ ? VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER : VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1,
                   VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
  VkDescriptorSetLayoutCreateInfo dl{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  dl.bindingCount = uint32_t(bindings.size());
  dl.pBindings = bindings.data();
  VK_CHECK(vkCreateDescriptorSetLayout(device_, &dl, nullptr, &set_layout_));

  VkPushConstantRange range{VK_SHADER_STAGE_COMPUTE_BIT, 0, push_size_};
  VkPipelineLayoutCreateInfo pl{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  pl.setLayoutCount = 1;
  pl.pSetLayouts = &set_layout_;
  pl.pushConstantRangeCount = push_size_ ? 1 : 0;
  pl.pPushConstantRanges = &range;
  VK_CHECK(vkCreatePipelineLayout(device_, &pl, nullptr, &layout_));

  VkShaderModuleCreateInfo smi{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  smi.codeSize = desc.spirv.size_bytes();
  smi.pCode = desc.spirv.data();
  VkShaderModule module;
  VK_CHECK(vkCreateShaderModule(device_, &smi, nullptr, &module));

  std::vector<uint32_t> values = {desc.local_x, desc.local_y, desc.local_z};
  values.insert(values.end(), desc.constants.begin(), desc.constants.end());
  std::vector<VkSpecializationMapEntry> entries(values.size());
  for (uint32_t i = 0; i < values.size(); ++i) entries[i] = {i, i * 4u, 4};
  VkSpecializationInfo spec{static_cast<uint32_t>(entries.size()), entries.data(), values.size() * 4, values.data()};

  VkComputePipelineCreateInfo cpi{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
  cpi.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
  cpi.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  cpi.stage.module = module;
  cpi.stage.pName = "main";
  cpi.stage.pSpecializationInfo = &spec;
  cpi.layout = layout_;
  VkResult r = vkCreateComputePipelines(device_, ctx.pipeline_cache(), 1, &cpi, nullptr, &pipeline_);
  vkDestroyShaderModule(device_, module, nullptr);
  if (r != VK_SUCCESS) throw VkError(r, "vkCreateComputePipelines", __FILE__, __LINE__);
}

void Pipeline::release() {
  if (!device_) return;
  if (pipeline_) vkDestroyPipeline(device_, pipeline_, nullptr);
  if (layout_) vkDestroyPipelineLayout(device_, layout_, nullptr);
  if (set_layout_) vkDestroyDescriptorSetLayout(device_, set_layout_, nullptr);
  for (VkDescriptorPool p : pools_) vkDestroyDescriptorPool(device_, p, nullptr);
  pools_.clear();
  pipeline_ = VK_NULL_HANDLE;
  layout_ = VK_NULL_HANDLE;
  set_layout_ = VK_NULL_HANDLE;
}

Pipeline::~Pipeline() { release(); }
Pipeline::Pipeline(Pipeline&& o) noexcept { *this = std::move(o); }
Pipeline& Pipeline::operator=(Pipeline&& o) noexcept {
  if (this != &o) {
    release();
    name_ = std::move(o.name_);
    device_ = std::exchange(o.device_, VK_NULL_HANDLE);
    set_layout_ = std::exchange(o.set_layout_, VK_NULL_HANDLE);
    layout_ = std::exchange(o.layout_, VK_NULL_HANDLE);
    pipeline_ = std::exchange(o.pipeline_, VK_NULL_HANDLE);
    pools_ = std::move(o.pools_);
    buffers_ = o.buffers_;
    images_ = o.images_;
    push_size_ = o.push_size_;
    for (int i = 0; i < 3; ++i) local_[i] = o.local_[i];
  }
  return *this;
}

DescriptorSet Pipeline::bind(std::initializer_list<Resource> resources) {
  if (resources.size() != images_ + buffers_)
    throw std::logic_error(name_ + ": bound " + std::to_string(resources.size()) + " resources, kernel takes " +
                           std::to_string(images_ + buffers_));
  DescriptorSet out;
  out.device_ = device_;
  VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  ai.descriptorSetCount = 1;
  ai.pSetLayouts = &set_layout_;
  VkResult r = VK_ERROR_OUT_OF_POOL_MEMORY;
  if (!pools_.empty()) {
    ai.descriptorPool = pools_.back();
    r = vkAllocateDescriptorSets(device_, &ai, &out.set_);
  }
  if (r == VK_ERROR_OUT_OF_POOL_MEMORY || r == VK_ERROR_FRAGMENTED_POOL) {
    const VkDescriptorPoolSize sizes[2] = {
        {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, kSetsPerPool * (buffers_ ? buffers_ : 1)},
        {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, kSetsPerPool * (images_ ? images_ : 1)}};
    VkDescriptorPoolCreateInfo pci{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pci.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
    pci.maxSets = kSetsPerPool;
    pci.poolSizeCount = 2;
    pci.pPoolSizes = sizes;
    VkDescriptorPool pool;
    VK_CHECK(vkCreateDescriptorPool(device_, &pci, nullptr, &pool));
    pools_.push_back(pool);
    ai.descriptorPool = pool;
    r = vkAllocateDescriptorSets(device_, &ai, &out.set_);
  }
  if (r != VK_SUCCESS) throw VkError(r, "vkAllocateDescriptorSets", __FILE__, __LINE__);
  out.pool_ = ai.descriptorPool;

  std::vector<VkDescriptorBufferInfo> infos(resources.size());
  std::vector<VkDescriptorImageInfo> image_infos(resources.size());
  std::vector<VkWriteDescriptorSet> writes(resources.size());
  uint32_t i = 0;
  for (const Resource& res : resources) {
    writes[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    writes[i].dstSet = out.set_;
    writes[i].dstBinding = i;
    writes[i].descriptorCount = 1;
    if (i < images_) {
      if (!res.image) throw std::logic_error(name_ + ": binding " + std::to_string(i) + " takes an image");
      image_infos[i] = {res.image->sampler(), res.image->view(), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
      writes[i].descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
      writes[i].pImageInfo = &image_infos[i];
    } else {
      if (!res.buffer) throw std::logic_error(name_ + ": binding " + std::to_string(i) + " takes a buffer");
      infos[i] = {res.buffer->handle(), 0, VK_WHOLE_SIZE};
      writes[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
      writes[i].pBufferInfo = &infos[i];
    }
    ++i;
  }
  vkUpdateDescriptorSets(device_, static_cast<uint32_t>(writes.size()), writes.data(), 0, nullptr);
  return out;
}

}  // namespace rw::gpu
