#pragma once
// The preview's window: GLFW, a Vulkan swapchain on the compute Context's device and queue, and
// Dear ImGui's GLFW and Vulkan backends (Debian's libimgui-dev). Each frame is composed on the
// swapchain image itself: pictures are copied into it from device buffers (the warp's output
// straight from the kernel's buffer, no trip through host memory), ImGui draws over them, and a
// screenshot reads that image back before it is presented, so it is exactly what was shown.
#include <vulkan/vulkan.h>

#include <memory>
#include <string>
#include <vector>

#include "gpu/buffer.h"
#include "gpu/context.h"
#include "image/image.h"

struct GLFWwindow;

namespace rw::app {

// The native window (GLFW, no client API). It must outlive the Context that holds its surface,
// and the Context the PreviewWindow: made first, destroyed last.
class GlfwWindow {
 public:
  // UserError when there is no display.
  GlfwWindow(int width, int height, const std::string& title);
  ~GlfwWindow();
  GlfwWindow(const GlfwWindow&) = delete;
  GlfwWindow& operator=(const GlfwWindow&) = delete;
  GLFWwindow* handle() const { return window_; }
  // What the Context needs to present to this window (its surface).
  gpu::ContextOptions context_options() const;

 private:
  GLFWwindow* window_ = nullptr;
};

class PreviewWindow {
 public:
  // The swapchain, the canvas and ImGui on `ctx`, which must have been made with
  // window.context_options().
  PreviewWindow(const GlfwWindow& window, const gpu::Context& ctx);
  ~PreviewWindow();
  PreviewWindow(const PreviewWindow&) = delete;
  PreviewWindow& operator=(const PreviewWindow&) = delete;

  bool should_close() const;
  void poll();
  GLFWwindow* handle() const { return window_; }
  int width() const { return width_; }  // of the canvas, in pixels
  int height() const { return height_; }
  // Whether the swapchain's bytes are B, G, R, A (lavapipe's X11 surfaces offer only that):
  // device buffers given to picture() must then be in that order. upload() and screenshots
  // swap red and blue themselves.
  bool bgra() const { return bgra_; }

  // One frame: begin (ImGui's new frame; false when the window is minimised), then the caller
  // builds its ImGui panels and queues pictures, then end (compose, present). A picture is a
  // device buffer of tightly packed RGBA8 rows, copied 1:1 to (x, y) on the canvas, clipped.
  bool begin_frame();
  void picture(const gpu::Buffer& rgba, int width, int height, int x, int y);
  // A host image for a picture: uploaded into a buffer the window keeps (slot picks which).
  const gpu::Buffer& upload(int slot, const Image& image);
  // The same for an image already in the swapchain's byte order (bgra()): as the renderer warps
  // it for this window.
  const gpu::Buffer& upload_as_is(int slot, const Image& image);
  // Presents; with `screenshot`, also reads the canvas back into it.
  void end_frame(Image* screenshot = nullptr);

 private:
  void make_swapchain();
  void destroy_swapchain();
  void make_framebuffers();
  void destroy_framebuffers();

  GLFWwindow* window_ = nullptr;
  const gpu::Context* ctx_ = nullptr;
  int width_ = 0, height_ = 0;
  bool imgui_ = false;
  bool bgra_ = false;

  VkSwapchainKHR swapchain_ = VK_NULL_HANDLE;
  VkFormat swap_format_ = VK_FORMAT_UNDEFINED;
  std::vector<VkImage> swap_images_;
  std::vector<VkImageView> swap_views_;
  std::vector<VkFramebuffer> framebuffers_;  // one a swapchain image
  VkRenderPass render_pass_ = VK_NULL_HANDLE;  // ImGui over the swapchain image
  VkDescriptorPool imgui_pool_ = VK_NULL_HANDLE;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
  VkSemaphore acquired_ = VK_NULL_HANDLE, rendered_ = VK_NULL_HANDLE;
  struct Pending {
    const gpu::Buffer* buffer;
    int width, height, x, y;
  };
  std::vector<Pending> pictures_;
  std::vector<std::unique_ptr<gpu::Buffer>> uploads_;
  gpu::Buffer readback_;
  Image staged_;  // an upload with red and blue swapped
};

}  // namespace rw::app
