#include "gpu/vk_error.h"

namespace rw::gpu {

const char* result_name(VkResult r) {
  switch (r) {
#define RW_CASE(x) \
  case x:          \
    return #x;
    RW_CASE(VK_SUCCESS)
    RW_CASE(VK_NOT_READY)
    RW_CASE(VK_TIMEOUT)
    RW_CASE(VK_INCOMPLETE)
    RW_CASE(VK_ERROR_OUT_OF_HOST_MEMORY)
    RW_CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY)
    RW_CASE(VK_ERROR_INITIALIZATION_FAILED)
    RW_CASE(VK_ERROR_DEVICE_LOST)
    RW_CASE(VK_ERROR_MEMORY_MAP_FAILED)
    RW_CASE(VK_ERROR_LAYER_NOT_PRESENT)
    RW_CASE(VK_ERROR_EXTENSION_NOT_PRESENT)
    RW_CASE(VK_ERROR_FEATURE_NOT_PRESENT)
    RW_CASE(VK_ERROR_INCOMPATIBLE_DRIVER)
    RW_CASE(VK_ERROR_TOO_MANY_OBJECTS)
    RW_CASE(VK_ERROR_FORMAT_NOT_SUPPORTED)
    RW_CASE(VK_ERROR_FRAGMENTED_POOL)
    RW_CASE(VK_ERROR_OUT_OF_POOL_MEMORY)
#undef RW_CASE
    default:
      return "VkResult(unknown)";
  }
}

namespace {

// What the results a user meets on a working setup mean, in words.
std::string meaning(VkResult r) {
  switch (r) {
    case VK_ERROR_OUT_OF_DEVICE_MEMORY: return " (out of device memory)";
    case VK_ERROR_OUT_OF_HOST_MEMORY: return " (out of host memory)";
    case VK_ERROR_DEVICE_LOST: return " (the device was lost: a driver reset, a GPU hang or a GPU removed)";
    default: return "";
  }
}

}  // namespace

VkError::VkError(VkResult result, const char* call, const char* file, int line)
    : std::runtime_error(std::string(call) + " failed with " + result_name(result) + meaning(result) + " at " + file +
                         ":" + std::to_string(line)),
      result_(result) {}

}  // namespace rw::gpu
