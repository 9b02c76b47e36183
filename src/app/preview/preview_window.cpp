#include "app/preview/preview_window.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_vulkan.h>

#include <algorithm>
#include <cstring>

#include "gpu/vk_error.h"
#include "io/user_error.h"

namespace rw::app {

namespace {


void check_imgui(VkResult r) {
  if (r != VK_SUCCESS) throw std::runtime_error("ImGui's Vulkan backend: VkResult " + std::to_string(int(r)));
}

void image_barrier(VkCommandBuffer cmd, VkImage image, VkImageLayout from, VkImageLayout to, VkAccessFlags src_access,
                   VkAccessFlags dst_access, VkPipelineStageFlags src_stage, VkPipelineStageFlags dst_stage) {
  VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
  b.oldLayout = from;
  b.newLayout = to;
  b.srcAccessMask = src_access;
  b.dstAccessMask = dst_access;
  b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.image = image;
  b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  vkCmdPipelineBarrier(cmd, src_stage, dst_stage, 0, 0, nullptr, 0, nullptr, 1, &b);
}

// The parts of a width × height window that no picture covers, as rectangles: cut into bands
// at the pictures' top and bottom edges, and each band into the runs between the pictures in
// it. Only these are cleared: on lavapipe clearing the whole swapchain image each frame cost
// a pass over every presented byte.
std::vector<VkClearRect> uncovered(int width, int height, const std::vector<VkRect2D>& pictures) {
  std::vector<int> cuts{0, height};
  for (const VkRect2D& p : pictures) {
    cuts.push_back(std::clamp(p.offset.y, 0, height));
    cuts.push_back(std::clamp(p.offset.y + int(p.extent.height), 0, height));
  }
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
  std::vector<VkClearRect> out;
  for (size_t k = 0; k + 1 < cuts.size(); ++k) {
    const int y0 = cuts[k], y1 = cuts[k + 1];
    std::vector<std::pair<int, int>> spans;  // the pictures' columns in this band
    for (const VkRect2D& p : pictures)
      if (p.offset.y <= y0 && p.offset.y + int(p.extent.height) >= y1)
        spans.emplace_back(p.offset.x, p.offset.x + int(p.extent.width));
    std::sort(spans.begin(), spans.end());
    int x = 0;
    const auto gap = [&](int x1) {
      if (x1 > x) out.push_back({{{x, y0}, {uint32_t(x1 - x), uint32_t(y1 - y0)}}, 0, 1});
    };
    for (const auto& [a, b] : spans) {
      gap(std::min(a, width));
      x = std::max(x, std::min(b, width));
    }
    gap(width);
  }
  return out;
}

}  // namespace

GlfwWindow::GlfwWindow(int width, int height, const std::string& title) {
  if (!glfwInit()) throw UserError("preview: no display to open a window on (is DISPLAY set? in CI, run it under xvfb-run)");
  if (!glfwVulkanSupported()) {
    glfwTerminate();
    throw UserError("preview: GLFW finds no Vulkan loader for windows");
  }
  glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
  window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (!window_) {
    glfwTerminate();
    throw UserError("preview: the window could not be opened");
  }
}

GlfwWindow::~GlfwWindow() {
  glfwDestroyWindow(window_);
  glfwTerminate();
}

gpu::ContextOptions GlfwWindow::context_options() const {
  gpu::ContextOptions o;
  uint32_t n = 0;
  const char** names = glfwGetRequiredInstanceExtensions(&n);
  for (uint32_t i = 0; i < n; ++i) o.instance_extensions.emplace_back(names[i]);
  GLFWwindow* w = window_;
  o.make_surface = [w](VkInstance instance) {
    VkSurfaceKHR s = VK_NULL_HANDLE;
    return glfwCreateWindowSurface(instance, w, nullptr, &s) == VK_SUCCESS ? s : VK_NULL_HANDLE;
  };
  return o;
}

PreviewWindow::~PreviewWindow() {
  const VkDevice dev = ctx_->device();
  vkDeviceWaitIdle(dev);
  if (imgui_) {
    ImGui_ImplVulkan_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
  }
  destroy_framebuffers();
  destroy_swapchain();
  if (render_pass_) vkDestroyRenderPass(dev, render_pass_, nullptr);
  if (imgui_pool_) vkDestroyDescriptorPool(dev, imgui_pool_, nullptr);
  if (fence_) vkDestroyFence(dev, fence_, nullptr);
  if (acquired_) vkDestroySemaphore(dev, acquired_, nullptr);
  if (rendered_) vkDestroySemaphore(dev, rendered_, nullptr);
  if (cmd_) vkFreeCommandBuffers(dev, ctx_->command_pool(), 1, &cmd_);
}

PreviewWindow::PreviewWindow(const GlfwWindow& window, const gpu::Context& ctx) : window_(window.handle()), ctx_(&ctx) {
  if (!ctx.surface()) throw std::invalid_argument("PreviewWindow: a Context without this window's surface");
  glfwGetFramebufferSize(window_, &width_, &height_);
  const VkDevice dev = ctx.device();
  VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  ai.commandPool = ctx.command_pool();
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 1;
  VK_CHECK(vkAllocateCommandBuffers(dev, &ai, &cmd_));
  VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  fi.flags = VK_FENCE_CREATE_SIGNALED_BIT;
  VK_CHECK(vkCreateFence(dev, &fi, nullptr, &fence_));
  VkSemaphoreCreateInfo si{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
  VK_CHECK(vkCreateSemaphore(dev, &si, nullptr, &acquired_));
  VK_CHECK(vkCreateSemaphore(dev, &si, nullptr, &rendered_));

  make_swapchain();
  // ImGui draws over the swapchain image, which already holds the pictures: load, and leave it
  // ready to be read back for a screenshot (then made ready to present).
  VkAttachmentDescription color{};
  color.format = swap_format_;
  color.samples = VK_SAMPLE_COUNT_1_BIT;
  color.loadOp = VK_ATTACHMENT_LOAD_OP_LOAD;
  color.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  color.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
  color.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  color.initialLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
  color.finalLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
  VkAttachmentReference ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
  VkSubpassDescription sub{};
  sub.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  sub.colorAttachmentCount = 1;
  sub.pColorAttachments = &ref;
  VkSubpassDependency deps[2]{};
  deps[0].srcSubpass = VK_SUBPASS_EXTERNAL;
  deps[0].dstSubpass = 0;
  deps[0].srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  deps[0].dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  deps[0].dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  deps[1].srcSubpass = 0;
  deps[1].dstSubpass = VK_SUBPASS_EXTERNAL;
  deps[1].srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  deps[1].dstStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT;
  deps[1].srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  deps[1].dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
  VkRenderPassCreateInfo rp{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
  rp.attachmentCount = 1;
  rp.pAttachments = &color;
  rp.subpassCount = 1;
  rp.pSubpasses = &sub;
  rp.dependencyCount = 2;
  rp.pDependencies = deps;
  VK_CHECK(vkCreateRenderPass(dev, &rp, nullptr, &render_pass_));

  make_framebuffers();

  VkDescriptorPoolSize pool_size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 16};
  VkDescriptorPoolCreateInfo dp{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  dp.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
  dp.maxSets = 16;
  dp.poolSizeCount = 1;
  dp.pPoolSizes = &pool_size;
  VK_CHECK(vkCreateDescriptorPool(dev, &dp, nullptr, &imgui_pool_));

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini left behind in the user's folder
  ImGui::StyleColorsDark();
  ImGui_ImplGlfw_InitForVulkan(window_, true);
  ImGui_ImplVulkan_InitInfo ii{};
  ii.Instance = ctx.instance();
  ii.PhysicalDevice = ctx.physical_device();
  ii.Device = dev;
  ii.QueueFamily = ctx.queue_family();
  ii.Queue = ctx.queue();
  ii.PipelineCache = ctx.pipeline_cache();
  ii.DescriptorPool = imgui_pool_;
  ii.MinImageCount = 2;
  ii.ImageCount = 2;
  ii.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
  ii.CheckVkResultFn = check_imgui;
  ImGui_ImplVulkan_Init(&ii, render_pass_);
  imgui_ = true;
  // The font atlas, uploaded once.
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  VK_CHECK(vkResetFences(dev, 1, &fence_));
  VK_CHECK(vkBeginCommandBuffer(cmd_, &bi));
  ImGui_ImplVulkan_CreateFontsTexture(cmd_);
  VK_CHECK(vkEndCommandBuffer(cmd_));
  VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  submit.commandBufferCount = 1;
  submit.pCommandBuffers = &cmd_;
  if (const VkResult r = ctx.submit(submit, fence_); r != VK_SUCCESS)
    throw gpu::VkError(r, "vkQueueSubmit", __FILE__, __LINE__);
  VK_CHECK(vkWaitForFences(dev, 1, &fence_, VK_TRUE, UINT64_MAX));
  ImGui_ImplVulkan_DestroyFontUploadObjects();
}

void PreviewWindow::make_swapchain() {
  const VkPhysicalDevice pd = ctx_->physical_device();
  const VkSurfaceKHR surface = ctx_->surface();
  VkSurfaceCapabilitiesKHR caps;
  VK_CHECK(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(pd, surface, &caps));
  const VkImageUsageFlags usage =
      VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
  if ((caps.supportedUsageFlags & usage) != usage)
    throw std::runtime_error("preview: the window's swapchain images cannot be drawn, copied to and read back");
  uint32_t n = 0;
  vkGetPhysicalDeviceSurfaceFormatsKHR(pd, surface, &n, nullptr);
  std::vector<VkSurfaceFormatKHR> formats(n);
  vkGetPhysicalDeviceSurfaceFormatsKHR(pd, surface, &n, formats.data());
  VkSurfaceFormatKHR format = formats.front();
  for (const VkSurfaceFormatKHR& f : formats)
    if ((f.format == VK_FORMAT_B8G8R8A8_UNORM || f.format == VK_FORMAT_R8G8B8A8_UNORM) &&
        f.colorSpace == VK_COLOR_SPACE_SRGB_NONLINEAR_KHR)
      format = f;
  if (swap_format_ != VK_FORMAT_UNDEFINED && format.format != swap_format_)
    throw std::runtime_error("preview: the window's surface changed its format");  // the render pass is made for one
  swap_format_ = format.format;
  bgra_ = format.format == VK_FORMAT_B8G8R8A8_UNORM;
  // Not FIFO where there is a choice: the preview's frame rate is what the pipeline sustains
  // (--stats), not the display's.
  vkGetPhysicalDeviceSurfacePresentModesKHR(pd, surface, &n, nullptr);
  std::vector<VkPresentModeKHR> modes(n);
  vkGetPhysicalDeviceSurfacePresentModesKHR(pd, surface, &n, modes.data());
  VkPresentModeKHR mode = VK_PRESENT_MODE_FIFO_KHR;
  for (VkPresentModeKHR m : modes)
    if (m == VK_PRESENT_MODE_MAILBOX_KHR || (m == VK_PRESENT_MODE_IMMEDIATE_KHR && mode == VK_PRESENT_MODE_FIFO_KHR))
      mode = m;
  VkExtent2D extent = caps.currentExtent;
  if (extent.width == UINT32_MAX) {
    glfwGetFramebufferSize(window_, &width_, &height_);
    extent = {uint32_t(width_), uint32_t(height_)};
  }
  width_ = int(extent.width);
  height_ = int(extent.height);
  VkSwapchainCreateInfoKHR sci{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
  sci.surface = surface;
  sci.minImageCount = caps.maxImageCount ? std::min(caps.minImageCount + 1, caps.maxImageCount) : caps.minImageCount + 1;
  sci.imageFormat = format.format;
  sci.imageColorSpace = format.colorSpace;
  sci.imageExtent = extent;
  sci.imageArrayLayers = 1;
  sci.imageUsage = usage;
  sci.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
  sci.preTransform = caps.currentTransform;
  sci.compositeAlpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
  sci.presentMode = mode;
  sci.clipped = VK_TRUE;
  VK_CHECK(vkCreateSwapchainKHR(ctx_->device(), &sci, nullptr, &swapchain_));
  vkGetSwapchainImagesKHR(ctx_->device(), swapchain_, &n, nullptr);
  swap_images_.resize(n);
  vkGetSwapchainImagesKHR(ctx_->device(), swapchain_, &n, swap_images_.data());
}

void PreviewWindow::destroy_swapchain() {
  if (swapchain_) vkDestroySwapchainKHR(ctx_->device(), swapchain_, nullptr);
  swapchain_ = VK_NULL_HANDLE;
  swap_images_.clear();
}

void PreviewWindow::make_framebuffers() {
  const VkDevice dev = ctx_->device();
  for (VkImage image : swap_images_) {
    VkImageViewCreateInfo vci{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    vci.image = image;
    vci.viewType = VK_IMAGE_VIEW_TYPE_2D;
    vci.format = swap_format_;
    vci.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    VkImageView view = VK_NULL_HANDLE;
    VK_CHECK(vkCreateImageView(dev, &vci, nullptr, &view));
    swap_views_.push_back(view);
    VkFramebufferCreateInfo fci{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
    fci.renderPass = render_pass_;
    fci.attachmentCount = 1;
    fci.pAttachments = &view;
    fci.width = uint32_t(width_);
    fci.height = uint32_t(height_);
    fci.layers = 1;
    VkFramebuffer fb = VK_NULL_HANDLE;
    VK_CHECK(vkCreateFramebuffer(dev, &fci, nullptr, &fb));
    framebuffers_.push_back(fb);
  }
}

void PreviewWindow::destroy_framebuffers() {
  const VkDevice dev = ctx_->device();
  for (VkFramebuffer fb : framebuffers_) vkDestroyFramebuffer(dev, fb, nullptr);
  for (VkImageView v : swap_views_) vkDestroyImageView(dev, v, nullptr);
  framebuffers_.clear();
  swap_views_.clear();
}

bool PreviewWindow::should_close() const { return glfwWindowShouldClose(window_); }
void PreviewWindow::poll() { glfwPollEvents(); }

bool PreviewWindow::begin_frame() {
  int w = 0, h = 0;
  glfwGetFramebufferSize(window_, &w, &h);
  if (w == 0 || h == 0) return false;  // minimised
  if (w != width_ || h != height_) {
    vkDeviceWaitIdle(ctx_->device());
    destroy_framebuffers();
    destroy_swapchain();
    make_swapchain();
    make_framebuffers();
  }
  pictures_.clear();
  ImGui_ImplVulkan_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
  return true;
}

void PreviewWindow::picture(const gpu::Buffer& rgba, int width, int height, int x, int y) {
  pictures_.push_back({&rgba, width, height, x, y});
}

const gpu::Buffer& PreviewWindow::upload(int slot, const Image& image) {
  if (!bgra_) return upload_as_is(slot, image);
  staged_ = image;
  staged_.swap_red_blue();
  return upload_as_is(slot, staged_);
}

const gpu::Buffer& PreviewWindow::upload_as_is(int slot, const Image& image) {
  if (size_t(slot) >= uploads_.size()) uploads_.resize(size_t(slot) + 1);
  auto& b = uploads_[size_t(slot)];
  const VkDeviceSize bytes = image.rgba.size();
  if (!b || b->size() < bytes) b = std::make_unique<gpu::Buffer>(*ctx_, bytes, gpu::BufferRole::Upload);
  b->upload(*ctx_, image.rgba.data(), bytes);
  return *b;
}

void PreviewWindow::end_frame(Image* screenshot) {
  const int cw = width_, ch = height_;  // a present that finds the window resized marks them stale
  const VkDevice dev = ctx_->device();
  ImGui::Render();
  VK_CHECK(vkWaitForFences(dev, 1, &fence_, VK_TRUE, UINT64_MAX));
  uint32_t index = 0;
  VkResult r = vkAcquireNextImageKHR(dev, swapchain_, UINT64_MAX, acquired_, VK_NULL_HANDLE, &index);
  if (r == VK_ERROR_OUT_OF_DATE_KHR) {
    // Resized between begin and end: the next begin_frame() remakes everything.
    width_ = height_ = -1;
    return;
  }
  if (r != VK_SUBOPTIMAL_KHR) VK_CHECK(r);
  VK_CHECK(vkResetFences(dev, 1, &fence_));

  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  VK_CHECK(vkBeginCommandBuffer(cmd_, &bi));
  // The pictures, the device's buffers (kernels' outputs among them), copied straight into the
  // swapchain image: on lavapipe a blit from a canvas of the window's size cost 6–7 ms a frame.
  const VkImage target = swap_images_[index];
  image_barrier(cmd_, target, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 0,
                VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT);
  // The kernels wrote the buffers: ordered before the copies.
  VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  mb.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_HOST_WRITE_BIT;
  mb.dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
  vkCmdPipelineBarrier(cmd_, VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_HOST_BIT,
                       VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 1, &mb, 0, nullptr, 0, nullptr);
  std::vector<VkRect2D> covered;
  for (const Pending& p : pictures_) {
    if (p.x < 0 || p.y < 0 || p.x >= width_ || p.y >= height_) continue;
    covered.push_back({{p.x, p.y}, {uint32_t(std::min(p.width, width_ - p.x)), uint32_t(std::min(p.height, height_ - p.y))}});
    VkBufferImageCopy c{};
    c.bufferRowLength = uint32_t(p.width);
    c.bufferImageHeight = uint32_t(p.height);
    c.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    c.imageOffset = {p.x, p.y, 0};
    c.imageExtent = {uint32_t(std::min(p.width, width_ - p.x)), uint32_t(std::min(p.height, height_ - p.y)), 1};
    vkCmdCopyBufferToImage(cmd_, p.buffer->handle(), target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &c);
  }
  // ImGui over them.
  image_barrier(cmd_, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                VK_ACCESS_TRANSFER_WRITE_BIT, VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
                VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT);
  VkRenderPassBeginInfo rbi{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
  rbi.renderPass = render_pass_;
  rbi.framebuffer = framebuffers_[index];
  rbi.renderArea = {{0, 0}, {uint32_t(width_), uint32_t(height_)}};
  vkCmdBeginRenderPass(cmd_, &rbi, VK_SUBPASS_CONTENTS_INLINE);
  // The background, around the pictures.
  const std::vector<VkClearRect> rects = uncovered(width_, height_, covered);
  if (!rects.empty()) {
    VkClearAttachment clear{VK_IMAGE_ASPECT_COLOR_BIT, 0, {}};
    clear.clearValue.color = {{0.09f, 0.09f, 0.1f, 1.0f}};
    vkCmdClearAttachments(cmd_, 1, &clear, uint32_t(rects.size()), rects.data());
  }
  ImGui_ImplVulkan_RenderDrawData(ImGui::GetDrawData(), cmd_);
  vkCmdEndRenderPass(cmd_);
  // Now TRANSFER_SRC: read back for a screenshot, then ready to present.
  const VkDeviceSize shot_bytes = VkDeviceSize(width_) * height_ * 4;
  if (screenshot) {
    if (!readback_ || readback_.size() < shot_bytes) readback_ = gpu::Buffer(*ctx_, shot_bytes, gpu::BufferRole::Readback);
    VkBufferImageCopy c{};
    c.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    c.imageExtent = {uint32_t(width_), uint32_t(height_), 1};
    vkCmdCopyImageToBuffer(cmd_, target, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback_.handle(), 1, &c);
    VkMemoryBarrier hb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    hb.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    hb.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    vkCmdPipelineBarrier(cmd_, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &hb, 0, nullptr, 0,
                         nullptr);
  }
  // The render pass' dependency made ImGui's writes available to the transfer stage, and the
  // read-back only reads: an execution dependency orders the transition after both.
  image_barrier(cmd_, target, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, 0, 0,
                VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT);
  VK_CHECK(vkEndCommandBuffer(cmd_));

  const VkPipelineStageFlags wait = VK_PIPELINE_STAGE_TRANSFER_BIT;
  VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  submit.waitSemaphoreCount = 1;
  submit.pWaitSemaphores = &acquired_;
  submit.pWaitDstStageMask = &wait;
  submit.commandBufferCount = 1;
  submit.pCommandBuffers = &cmd_;
  submit.signalSemaphoreCount = 1;
  submit.pSignalSemaphores = &rendered_;
  // Through the Context, for its device-lost test hook.
  if (const VkResult sr = ctx_->submit(submit, fence_); sr != VK_SUCCESS)
    throw gpu::VkError(sr, "vkQueueSubmit", __FILE__, __LINE__);
  VkPresentInfoKHR pi{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
  pi.waitSemaphoreCount = 1;
  pi.pWaitSemaphores = &rendered_;
  pi.swapchainCount = 1;
  pi.pSwapchains = &swapchain_;
  pi.pImageIndices = &index;
  r = vkQueuePresentKHR(ctx_->queue(), &pi);
  if (r == VK_ERROR_OUT_OF_DATE_KHR || r == VK_SUBOPTIMAL_KHR)
    width_ = height_ = -1;  // remade by the next begin_frame()
  else
    VK_CHECK(r);
  if (screenshot) {
    VK_CHECK(vkWaitForFences(dev, 1, &fence_, VK_TRUE, UINT64_MAX));
    *screenshot = Image::blank(cw, ch);
    readback_.download(*ctx_, screenshot->rgba.data(), shot_bytes);
    if (bgra_) screenshot->swap_red_blue();
  }
}

}  // namespace rw::app
