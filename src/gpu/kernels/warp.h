#pragma once
// The per-pixel backward warp on the device (shaders/warp.comp), tiled in bands of output rows
// so that no buffer exceeds the device's storage-buffer range (128 MiB on lavapipe): each band
// uploads only the source rows its displacements reach and the grid rows it samples.
#include <cstdint>

#include "gpu/buffer.h"
#include "gpu/pipeline.h"
#include "image/image.h"
#include "solve/field.h"

namespace rw::gpu {

class Context;

class WarpKernel {
 public:
  explicit WarpKernel(const Context& ctx);

  // max_buffer_bytes = 0 uses the device's maxStorageBufferRange; tests pass less to force
  // tiling. Throws UserError when one output row alone would need more than that.
  Image run(const Image& in, const Field& field, int out_w, int out_h, uint64_t max_buffer_bytes = 0);

  int last_tile_count() const { return tiles_; }

 private:
  // Grows to the largest band seen and is kept: on lavapipe the first write to fresh device
  // memory page-faults it in (measured: 190 ms to upload 4096² RGBA8 into a new buffer).
  void reserve(Buffer& b, uint64_t bytes);

  const Context& ctx_;
  Pipeline pipeline_;
  Buffer src_, grid_, dst_;
  DescriptorSet set_;
  int tiles_ = 0;
};

}  // namespace rw::gpu
