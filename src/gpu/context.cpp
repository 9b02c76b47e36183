#include "gpu/context.h"

#include <cstdlib>
#include <cstring>
#include <iostream>
#include <mutex>
#include <unordered_map>

#include "gpu/vk_error.h"

namespace rw::gpu {

struct Context::State {
  VkInstance instance = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
  VkSurfaceKHR surface = VK_NULL_HANDLE;
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  VkQueue queue = VK_NULL_HANDLE;
  uint32_t family = 0;
  VkCommandPool pool = VK_NULL_HANDLE;
  VkPipelineCache cache = VK_NULL_HANDLE;
  VkPhysicalDeviceProperties props{};
  VkPhysicalDeviceDriverProperties driver{};
  VkPhysicalDeviceMemoryProperties mem{};
  bool validation = false;
  std::atomic<int> messages{0};
  // The test hooks (ContextOptions): the memory cap and what is live under it, by allocation;
  // the submissions that run before the device reports itself lost.
  uint64_t memory_cap = 0;
  std::mutex memory_mutex;
  uint64_t memory_live = 0;
  std::unordered_map<VkDeviceMemory, uint64_t> memory_sizes;
  int64_t lost_after = -1;
  std::atomic<int64_t> submissions{0};

  ~State() {
    if (device) {
      vkDeviceWaitIdle(device);
      if (cache) vkDestroyPipelineCache(device, cache, nullptr);
      if (pool) vkDestroyCommandPool(device, pool, nullptr);
      vkDestroyDevice(device, nullptr);
    }
    if (surface) vkDestroySurfaceKHR(instance, surface, nullptr);
    if (messenger) {
      auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
          vkGetInstanceProcAddr(instance, "vkDestroyDebugUtilsMessengerEXT"));
      if (destroy) destroy(instance, messenger, nullptr);
    }
    if (instance) vkDestroyInstance(instance, nullptr);
  }
};

namespace {

VKAPI_ATTR VkBool32 VKAPI_CALL on_validation_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                     VkDebugUtilsMessageTypeFlagsEXT,
                                                     const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                     void* user) {
  auto* count = static_cast<std::atomic<int>*>(user);
  ++*count;
  const char* level = (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) ? "error" : "warning";
  std::cerr << "vulkan validation " << level << ": " << (data->pMessage ? data->pMessage : "") << "\n";
  return VK_FALSE;
}

bool env_flag(const char* name) {
  const char* v = std::getenv(name);
  return v && *v && std::strcmp(v, "0") != 0;
}

// A test hook's whole number from the environment, or `fallback` when it is unset.
int64_t env_count(const char* name, int64_t fallback) {
  const char* v = std::getenv(name);
  if (!v || !*v) return fallback;
  char* end = nullptr;
  const long long n = std::strtoll(v, &end, 10);
  if (*end || n < 0) throw std::runtime_error(std::string(name) + "=" + v + ": expected a whole number, 0 or more");
  return n;
}

bool has_layer(const char* name) {
  uint32_t n = 0;
  vkEnumerateInstanceLayerProperties(&n, nullptr);
  std::vector<VkLayerProperties> layers(n);
  vkEnumerateInstanceLayerProperties(&n, layers.data());
  for (const auto& l : layers)
    if (std::strcmp(l.layerName, name) == 0) return true;
  return false;
}

const char* type_name(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete GPU";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated GPU";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual GPU";
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return "CPU";
    default: return "other";
  }
}

// A real GPU beats a CPU rasteriser such as lavapipe.
int type_rank(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 4;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 3;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return 1;
    default: return 0;
  }
}

}  // namespace

Context::Context(const ContextOptions& options) : s_(std::make_unique<State>()) {
  s_->validation = options.validation || env_flag("ROTOWARP_VALIDATION");
  s_->memory_cap = options.test_device_memory_cap
                       ? options.test_device_memory_cap
                       : uint64_t(env_count("ROTOWARP_TEST_DEVICE_MEMORY_CAP", 0));
  s_->lost_after = options.test_device_lost_after >= 0 ? options.test_device_lost_after
                                                       : env_count("ROTOWARP_TEST_DEVICE_LOST_AFTER", -1);
  const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";
  if (s_->validation && !has_layer(kValidationLayer))
    throw std::runtime_error(
        "validation was asked for but VK_LAYER_KHRONOS_validation is not installed "
        "(Debian package vulkan-validationlayers)");

  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "rotowarp";
  app.apiVersion = VK_API_VERSION_1_1;

  std::vector<const char*> layers, extensions;
  VkDebugUtilsMessengerCreateInfoEXT dbg{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  dbg.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  dbg.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                    VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  dbg.pfnUserCallback = on_validation_message;
  dbg.pUserData = &s_->messages;

  // The layer's synchronization validation (hazards between commands that the barriers fail
  // to order) and GPU-assisted validation (out-of-bounds accesses in the shaders), by option
  // or by ROTOWARP_VALIDATION_FEATURES=sync, gpu or sync,gpu.
  const char* features_env = std::getenv("ROTOWARP_VALIDATION_FEATURES");
  const std::string wanted = features_env ? features_env : "";
  std::vector<VkValidationFeatureEnableEXT> enables;
  if (options.sync_validation || wanted.find("sync") != std::string::npos)
    enables.push_back(VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT);
  if (options.gpu_assisted_validation || wanted.find("gpu") != std::string::npos)
    enables.push_back(VK_VALIDATION_FEATURE_ENABLE_GPU_ASSISTED_EXT);
  VkValidationFeaturesEXT features{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
  features.enabledValidationFeatureCount = uint32_t(enables.size());
  features.pEnabledValidationFeatures = enables.data();

  VkInstanceCreateInfo ici{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  ici.pApplicationInfo = &app;
  if (s_->validation) {
    layers.push_back(kValidationLayer);
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    ici.pNext = &dbg;  // also catches messages from instance creation itself
    if (!enables.empty()) {
      extensions.push_back(VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME);  // the layer's own
      features.pNext = ici.pNext;
      ici.pNext = &features;
    }
  }
  for (const std::string& e : options.instance_extensions) extensions.push_back(e.c_str());
  ici.enabledLayerCount = static_cast<uint32_t>(layers.size());
  ici.ppEnabledLayerNames = layers.data();
  ici.enabledExtensionCount = static_cast<uint32_t>(extensions.size());
  ici.ppEnabledExtensionNames = extensions.data();
  VK_CHECK(vkCreateInstance(&ici, nullptr, &s_->instance));

  if (s_->validation) {
    auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(s_->instance, "vkCreateDebugUtilsMessengerEXT"));
    if (!create) throw std::runtime_error("vkCreateDebugUtilsMessengerEXT is missing");
    VK_CHECK(create(s_->instance, &dbg, nullptr, &s_->messenger));
  }

  if (options.make_surface) {
    s_->surface = options.make_surface(s_->instance);
    if (!s_->surface) throw std::runtime_error("the window's Vulkan surface could not be made");
  }

  std::string want = options.device_substring;
  if (want.empty() && std::getenv("ROTOWARP_DEVICE")) want = std::getenv("ROTOWARP_DEVICE");

  uint32_t count = 0;
  VK_CHECK(vkEnumeratePhysicalDevices(s_->instance, &count, nullptr));
  std::vector<VkPhysicalDevice> devices(count);
  VK_CHECK(vkEnumeratePhysicalDevices(s_->instance, &count, devices.data()));

  std::string rejected;
  int best_rank = -1;
  for (VkPhysicalDevice pd : devices) {
    VkPhysicalDeviceProperties p;
    vkGetPhysicalDeviceProperties(pd, &p);
    std::string why;
    if (VK_API_VERSION_MAJOR(p.apiVersion) == 1 && VK_API_VERSION_MINOR(p.apiVersion) < 1)
      why = "Vulkan 1.0 only; rotowarp needs 1.1";
    else if (!want.empty() && std::string(p.deviceName).find(want) == std::string::npos)
      why = "name does not contain \"" + want + "\" (ROTOWARP_DEVICE)";
    uint32_t family = UINT32_MAX;
    if (why.empty()) {
      uint32_t nq = 0;
      vkGetPhysicalDeviceQueueFamilyProperties(pd, &nq, nullptr);
      std::vector<VkQueueFamilyProperties> q(nq);
      vkGetPhysicalDeviceQueueFamilyProperties(pd, &nq, q.data());
      for (uint32_t i = 0; i < nq; ++i) {
        if (!(q[i].queueFlags & VK_QUEUE_COMPUTE_BIT)) continue;
        VkBool32 present = VK_TRUE;
        if (s_->surface) vkGetPhysicalDeviceSurfaceSupportKHR(pd, i, s_->surface, &present);
        if (!present) continue;
        family = i;
        break;
      }
      if (family == UINT32_MAX)
        why = s_->surface ? "no queue family that computes and presents to the window" : "no queue family with compute";
    }
    if (!why.empty()) {
      rejected += std::string("\n  ") + p.deviceName + " (" + type_name(p.deviceType) + "): " + why;
      continue;
    }
    if (type_rank(p.deviceType) > best_rank) {
      best_rank = type_rank(p.deviceType);
      s_->physical = pd;
      s_->family = family;
    }
  }
  if (!s_->physical) {
    std::string msg = "no Vulkan device fits";
    if (devices.empty()) msg += ": none found (is mesa-vulkan-drivers installed for lavapipe?)";
    throw std::runtime_error(msg + rejected);
  }

  vkGetPhysicalDeviceProperties(s_->physical, &s_->props);
  vkGetPhysicalDeviceMemoryProperties(s_->physical, &s_->mem);
  s_->driver.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES;
  if (s_->props.apiVersion >= VK_API_VERSION_1_2) {
    VkPhysicalDeviceProperties2 p2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
    p2.pNext = &s_->driver;
    vkGetPhysicalDeviceProperties2(s_->physical, &p2);
  }

  float priority = 1.0f;
  VkDeviceQueueCreateInfo qci{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  qci.queueFamilyIndex = s_->family;
  qci.queueCount = 1;
  qci.pQueuePriorities = &priority;
  VkDeviceCreateInfo dci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
  dci.queueCreateInfoCount = 1;
  dci.pQueueCreateInfos = &qci;
  const char* swapchain = VK_KHR_SWAPCHAIN_EXTENSION_NAME;
  if (s_->surface) {
    dci.enabledExtensionCount = 1;
    dci.ppEnabledExtensionNames = &swapchain;
  }
  VK_CHECK(vkCreateDevice(s_->physical, &dci, nullptr, &s_->device));
  vkGetDeviceQueue(s_->device, s_->family, 0, &s_->queue);

  VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pci.queueFamilyIndex = s_->family;
  VK_CHECK(vkCreateCommandPool(s_->device, &pci, nullptr, &s_->pool));

  VkPipelineCacheCreateInfo cci{VK_STRUCTURE_TYPE_PIPELINE_CACHE_CREATE_INFO};
  VK_CHECK(vkCreatePipelineCache(s_->device, &cci, nullptr, &s_->cache));

  if (options.log_device) std::cerr << "rotowarp: device " << device_name() << " (" << driver_info() << ")\n";
}

Context::~Context() = default;
Context::Context(Context&&) noexcept = default;
Context& Context::operator=(Context&&) noexcept = default;

VkInstance Context::instance() const { return s_->instance; }
VkPhysicalDevice Context::physical_device() const { return s_->physical; }
VkDevice Context::device() const { return s_->device; }
VkQueue Context::queue() const { return s_->queue; }
uint32_t Context::queue_family() const { return s_->family; }
VkCommandPool Context::command_pool() const { return s_->pool; }
VkPipelineCache Context::pipeline_cache() const { return s_->cache; }
const VkPhysicalDeviceProperties& Context::properties() const { return s_->props; }
const VkPhysicalDeviceMemoryProperties& Context::memory_properties() const { return s_->mem; }
std::string Context::device_name() const { return s_->props.deviceName; }
bool Context::validation_enabled() const { return s_->validation; }
VkSurfaceKHR Context::surface() const { return s_->surface; }
int Context::validation_messages() const { return s_->messages.load(); }

std::string Context::driver_info() const {
  std::string s = type_name(s_->props.deviceType);
  if (s_->driver.driverName[0]) s += std::string(", ") + s_->driver.driverName + " " + s_->driver.driverInfo;
  const uint32_t v = s_->props.apiVersion;
  s += ", Vulkan " + std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v)) + "." +
       std::to_string(VK_API_VERSION_PATCH(v));
  return s;
}

uint32_t Context::find_memory_type(uint32_t type_bits, VkMemoryPropertyFlags required,
                                   VkMemoryPropertyFlags preferred) const {
  int best = -1, best_score = -1;
  for (uint32_t i = 0; i < s_->mem.memoryTypeCount; ++i) {
    if (!(type_bits & (1u << i))) continue;
    const VkMemoryPropertyFlags f = s_->mem.memoryTypes[i].propertyFlags;
    if ((f & required) != required) continue;
    const int score = __builtin_popcount(f & preferred);
    if (score > best_score) {
      best = static_cast<int>(i);
      best_score = score;
    }
  }
  if (best < 0) throw std::runtime_error("no Vulkan memory type with the required properties");
  return static_cast<uint32_t>(best);
}

VkResult Context::allocate_memory(const VkMemoryAllocateInfo& info, VkDeviceMemory* memory) const {
  if (!s_->memory_cap) return vkAllocateMemory(s_->device, &info, nullptr, memory);
  std::lock_guard<std::mutex> lock(s_->memory_mutex);
  if (s_->memory_live + info.allocationSize > s_->memory_cap) return VK_ERROR_OUT_OF_DEVICE_MEMORY;
  const VkResult r = vkAllocateMemory(s_->device, &info, nullptr, memory);
  if (r == VK_SUCCESS) {
    s_->memory_live += info.allocationSize;
    s_->memory_sizes[*memory] = info.allocationSize;
  }
  return r;
}

void Context::free_memory(VkDeviceMemory memory) const {
  if (!memory) return;
  if (s_->memory_cap) {
    std::lock_guard<std::mutex> lock(s_->memory_mutex);
    const auto it = s_->memory_sizes.find(memory);
    if (it != s_->memory_sizes.end()) {
      s_->memory_live -= it->second;
      s_->memory_sizes.erase(it);
    }
  }
  vkFreeMemory(s_->device, memory, nullptr);
}

VkResult Context::submit(const VkSubmitInfo& info, VkFence fence) const {
  if (s_->lost_after >= 0 && s_->submissions.fetch_add(1) >= s_->lost_after) return VK_ERROR_DEVICE_LOST;
  return vkQueueSubmit(s_->queue, 1, &info, fence);
}

}  // namespace rw::gpu
