#pragma once
// The one Vulkan context of a process: instance, device, compute queue, command pool and
// pipeline cache. Headless; move-only; passed by reference to everything that records work.
#include <vulkan/vulkan.h>

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace rw::gpu {

struct ContextOptions {
  // Turn on VK_LAYER_KHRONOS_validation and count every warning and error it reports. Also
  // switched on by ROTOWARP_VALIDATION=1 in the environment (the test suite sets it).
  bool validation = false;
  // With validation, also the layer's synchronization validation and its GPU-assisted
  // validation; also switched on by ROTOWARP_VALIDATION_FEATURES=sync, gpu or sync,gpu.
  bool sync_validation = false;
  bool gpu_assisted_validation = false;
  // Choose the device whose name contains this; empty means ROTOWARP_DEVICE or the best one.
  std::string device_substring;
  // Print the chosen device as the first log line (stderr).
  bool log_device = false;
  // For a window (the preview; headless without): the instance extensions its surface needs
  // (glfwGetRequiredInstanceExtensions), and a function that makes the surface once the
  // instance exists. The device chosen must then have one queue family that both computes and
  // presents to it, and VK_KHR_swapchain is enabled on it. The Context owns the surface.
  std::vector<std::string> instance_extensions;
  std::function<VkSurfaceKHR(VkInstance)> make_surface;

  // Test hooks, for the tests of what a failing device does (tests/test_gpu_failures.cpp); off
  // (0, −1) they cost one comparison per allocation or submission. Also set by the environment,
  // so that a test can put them on a whole `rotowarp` run:
  //  - ROTOWARP_TEST_DEVICE_MEMORY_CAP=<bytes>: allocate_memory refuses, with
  //    VK_ERROR_OUT_OF_DEVICE_MEMORY as vkAllocateMemory does on a full device, an allocation
  //    that would take the device memory live at once (this Context's) over the cap.
  //  - ROTOWARP_TEST_DEVICE_LOST_AFTER=<n>: the first n submissions run; every one after reports
  //    VK_ERROR_DEVICE_LOST and runs nothing (a lost device stays lost).
  uint64_t test_device_memory_cap = 0;
  int64_t test_device_lost_after = -1;
};

class Context {
 public:
  explicit Context(const ContextOptions& options = {});
  ~Context();
  Context(Context&&) noexcept;
  Context& operator=(Context&&) noexcept;
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  VkInstance instance() const;
  VkPhysicalDevice physical_device() const;
  VkDevice device() const;
  VkQueue queue() const;
  uint32_t queue_family() const;
  VkCommandPool command_pool() const;
  VkPipelineCache pipeline_cache() const;
  const VkPhysicalDeviceProperties& properties() const;
  const VkPhysicalDeviceMemoryProperties& memory_properties() const;
  std::string device_name() const;
  std::string driver_info() const;
  bool validation_enabled() const;
  // The window's surface (ContextOptions::make_surface), or VK_NULL_HANDLE when headless.
  VkSurfaceKHR surface() const;

  // Validation warnings and errors seen so far (0 when validation is off).
  int validation_messages() const;

  // Index of a memory type allowed by type_bits with all of `required` and as many of
  // `preferred` as possible; throws when none has `required`.
  uint32_t find_memory_type(uint32_t type_bits, VkMemoryPropertyFlags required,
                            VkMemoryPropertyFlags preferred = 0) const;

  // vkAllocateMemory and vkFreeMemory, through which every Buffer and SampledImage allocates
  // (for the memory cap test hook); allocate_memory returns the VkResult as Vulkan does.
  VkResult allocate_memory(const VkMemoryAllocateInfo& info, VkDeviceMemory* memory) const;
  void free_memory(VkDeviceMemory memory) const;
  // vkQueueSubmit on the queue (for the device-lost test hook); the VkResult as Vulkan returns it.
  VkResult submit(const VkSubmitInfo& info, VkFence fence) const;

 private:
  struct State;
  std::unique_ptr<State> s_;
};

}  // namespace rw::gpu
