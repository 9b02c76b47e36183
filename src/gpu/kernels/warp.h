#pragma once
// The per-pixel backward warp on the device (shaders/warp.comp), tiled in bands of output rows
// so that no buffer exceeds the device's storage-buffer range (128 MiB on lavapipe): each band
// uploads only the source rows its displacements reach and the grid rows it samples.
#include <cstdint>

#include "gpu/buffer.h"
#include "gpu/image.h"
#include "gpu/pipeline.h"
#include "image/image.h"
#include "solve/field.h"

namespace rw::gpu {

class Context;

// Where the warp reads its source. Measured on lavapipe, 4096² RGBA8, kernel alone: 170 ms
// from a storage buffer, 219 ms through the sampler (llvmpipe's fixed-point filtering does not
// pay off with per-pixel coordinates), and the upload into an optimally tiled image costs
// 190 ms more than into a buffer; so storage buffers are the default, the sampler kept for
// devices with texture units.
enum class WarpSource {
  StorageBuffer,  // four loads and float weights in the shader (warp.comp)
  SampledImage,   // a linear sampler on an RGBA8 image (warp_sampled.comp)
};

class WarpKernel {
 public:
  explicit WarpKernel(const Context& ctx, WarpSource source = WarpSource::StorageBuffer);

  // max_buffer_bytes = 0 uses the device's maxStorageBufferRange; tests pass less to force
  // tiling. Throws UserError when one output row alone would need more than that. Where the
  // device has no memory for a band's buffers (VK_ERROR_OUT_OF_DEVICE_MEMORY), the bands are cut
  // smaller, for this run and the ones after; a UserError naming device memory when even bands
  // of one row do not fit. The bytes written are the same however the output is cut.
  Image run(const Image& in, const Field& field, int out_w, int out_h, uint64_t max_buffer_bytes = 0);
  // The same into `out` (its width and height give the output size), reusing its pixels when it
  // is already that size: a fresh 4096² image costs ~180 ms of page faults on this machine,
  // more than the warp, so a caller warping frame after frame should keep one.
  void run(const Image& in, const Field& field, Image& out, uint64_t max_buffer_bytes = 0);

  // The same left on the device: the output's RGBA8 rows, tightly packed, in the returned buffer
  // (valid until the next run), for a caller that shows it without a round trip through host
  // memory (the preview). Throws UserError for an output that needs more than one band, or
  // whose one band's buffers the device has no memory for.
  const Buffer& run_on_device(const Image& in, const Field& field, int out_w, int out_h);

  int last_tile_count() const { return tiles_; }

 private:
  void run_bands(const Image& in, const Field& field, int out_w, int out_h, uint64_t max_buffer_bytes, Image* out);
  // Grows to the largest band seen and is kept: on lavapipe the first write to fresh device
  // memory page-faults it in (measured: 190 ms to upload 4096² RGBA8 into a new buffer).
  void reserve(Buffer& b, uint64_t bytes);

  const Context& ctx_;
  WarpSource source_;
  Pipeline pipeline_;
  Buffer src_, grid_, dst_;
  SampledImage image_;
  DescriptorSet set_;
  int tiles_ = 0;
  uint64_t memory_budget_ = 0;  // the largest buffer the device found memory for, once it ran out
};

}  // namespace rw::gpu
