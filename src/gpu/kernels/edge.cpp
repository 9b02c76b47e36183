#include "gpu/kernels/edge.h"

#include <algorithm>
#include <cstring>
#include <string>

#include "edge_image.spv.h"
#include "edge_params.h"
#include "gpu/commands.h"
#include "gpu/context.h"
#include "io/user_error.h"

namespace rw::gpu {

namespace {

// A row of 8 invocations per SIMD group on lavapipe (8 lanes); 32 invocations make 8
// workgroups at 512² for its threads to share.
constexpr uint32_t kLocalX = 8, kLocalY = 4;

// The tile's width, with the taps, sets how much code the unrolled loops make: at radius 30 a
// 16-wide tile took 1.3 s to compile and ran 7.6 ms at 512², an 8-wide one 0.4 s and 9.6 ms.
// Radii up to 8 (σ ≤ 8/3, the snake's range) keep the wider tile, which reads fewer halo pixels.
int tile_width(int radius) { return radius > 8 ? 8 : EDGE_TILE_W; }

int round_up(int v, int m) { return (v + m - 1) / m * m; }

// Grows `b` to `bytes`; false when it already was that big.
bool reserve(const Context& ctx, Buffer& b, uint64_t bytes, BufferRole role) {
  if (b && b.size() >= bytes) return false;
  b = Buffer(ctx, bytes, role);
  return true;
}

}  // namespace

EdgeKernel::EdgeKernel(const Context& ctx)
    : ctx_(ctx),
      pipelines_(EDGE_MAX_RADIUS + 1),
      taps_(ctx, (2 * EDGE_MAX_RADIUS + 1) * sizeof(float), BufferRole::Upload) {}

EdgeKernel::~EdgeKernel() = default;

Pipeline& EdgeKernel::pipeline(int radius) {
  auto& p = pipelines_[size_t(radius)];
  if (!p)
    p = std::make_unique<Pipeline>(
        ctx_, PipelineDesc{"edge_image", edge_image_spv, 3, sizeof(glsl::EdgeParams), kLocalX, kLocalY, 1,
                           {uint32_t(radius), uint32_t(tile_width(radius)), EDGE_TILE_H}});
  return *p;
}

EdgeImage EdgeKernel::run(const Image& image, double sigma) {
  EdgeImage e;
  run(image, sigma, e);
  return e;
}

void EdgeKernel::run(const Image& image, double sigma, EdgeImage& e) {
  const int w = image.width, h = image.height;
  if (w == 0 || h == 0) {
    e = EdgeImage{w, h, {}};
    return;
  }
  const std::vector<float> k = sigma > 0 ? gaussian_taps(sigma) : std::vector<float>{1.0f};
  const int r = int(k.size() / 2);
  if (r > EDGE_MAX_RADIUS)
    throw UserError("edge image: smoothing of " + std::to_string(sigma) + " px is over the device kernel's 10 px");

  const int stride = round_up(w, EDGE_TILE_W), pad = round_up(r + 1, 4), in_stride = stride + 2 * pad;
  const uint64_t src_bytes = uint64_t(in_stride) * h * 4;
  const uint64_t limit = ctx_.properties().limits.maxStorageBufferRange;
  if (src_bytes > limit)
    throw UserError("edge image: a " + std::to_string(w) + "x" + std::to_string(h) + " image takes " +
                    std::to_string((src_bytes + (1 << 20) - 1) >> 20) + " MiB on the device, over its " +
                    std::to_string(limit >> 20) + " MiB storage-buffer limit");

  e.width = w;
  e.height = h;
  e.mag.resize(size_t(w) * h);  // every byte is written below
  Pipeline& pipe = pipeline(r);
  bool grew = reserve(ctx_, src_, src_bytes, BufferRole::Upload);
  grew |= reserve(ctx_, dst_, uint64_t(stride) * h, BufferRole::Readback);
  if (grew) set_ = pipe.bind({&src_, &taps_, &dst_});

  taps_.upload(ctx_, k.data(), k.size() * sizeof(float));
  // Straight into the mapped buffer (an Upload buffer always is), the edges replicated.
  auto* in = static_cast<uint32_t*>(src_.mapped());
  for (int y = 0; y < h; ++y) {
    uint32_t* row = in + size_t(y) * in_stride;
    const uint8_t* px = image.pixel(0, y);
    uint32_t first, last;
    std::memcpy(&first, px, 4);
    std::memcpy(&last, px + size_t(w - 1) * 4, 4);
    std::fill(row, row + pad, first);
    std::memcpy(row + pad, px, size_t(w) * 4);
    std::fill(row + pad + w, row + in_stride, last);
  }

  const glsl::EdgeParams params{w, h, stride, in_stride};
  Commands cmd(ctx_);
  cmd.dispatch(pipe, set_, params, uint32_t(stride / tile_width(r)), uint32_t((h + EDGE_TILE_H - 1) / EDGE_TILE_H));
  const VkMemoryBarrier to_host{VK_STRUCTURE_TYPE_MEMORY_BARRIER, nullptr, VK_ACCESS_SHADER_WRITE_BIT,
                                VK_ACCESS_HOST_READ_BIT};
  vkCmdPipelineBarrier(cmd.handle(), VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &to_host,
                       0, nullptr, 0, nullptr);
  cmd.submit_and_wait();

  if (stride == w) {
    dst_.download(ctx_, e.mag.data(), e.mag.size());
  } else {
    rows_.resize(size_t(stride) * h);
    dst_.download(ctx_, rows_.data(), rows_.size());
    for (int y = 0; y < h; ++y) std::memcpy(&e.mag[size_t(y) * w], &rows_[size_t(y) * stride], size_t(w));
  }
}

}  // namespace rw::gpu
