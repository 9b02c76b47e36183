#pragma once
// Driver and programming errors from Vulkan calls: they carry the call, the VkResult and the
// place. User errors (bad files, bad arguments) are rw::UserError instead (io/user_error.h).
#include <vulkan/vulkan.h>

#include <stdexcept>
#include <string>

namespace rw::gpu {

const char* result_name(VkResult r);

class VkError : public std::runtime_error {
 public:
  VkError(VkResult result, const char* call, const char* file, int line);
  VkResult result() const { return result_; }

 private:
  VkResult result_;
};

}  // namespace rw::gpu

#define VK_CHECK(call)                                                      \
  do {                                                                      \
    VkResult vk_check_result_ = (call);                                     \
    if (vk_check_result_ != VK_SUCCESS)                                     \
      throw ::rw::gpu::VkError(vk_check_result_, #call, __FILE__, __LINE__); \
  } while (0)
