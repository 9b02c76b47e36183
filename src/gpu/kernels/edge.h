#pragma once
// The snake's edge image (snap/edge_image.h) on the device, shaders/edge_image.comp: within one
// gray level of edge_image() at every pixel, float contraction being free to round a .5 the
// other way (on lavapipe none of 8.1 million pixels differed, σ from 0 to 10).
#include <memory>
#include <vector>

#include "gpu/buffer.h"
#include "gpu/pipeline.h"
#include "image/image.h"
#include "snap/edge_image.h"

namespace rw::gpu {

class Context;

class EdgeKernel {
 public:
  explicit EdgeKernel(const Context& ctx);
  ~EdgeKernel();

  // Throws UserError for σ over 10 and for an image whose padded pixels would not fit in one
  // storage buffer.
  EdgeImage run(const Image& image, double sigma);
  // The same into `out`, reusing its pixels when it is already that size: a fresh 512² result
  // cost 0.1–0.3 ms of page faults per call on this machine, against 1–1.5 ms for the whole
  // run, so a caller computing edges frame after frame should keep one.
  void run(const Image& image, double sigma, EdgeImage& out);

 private:
  // Specialised per radius, so that the loops over taps unroll; made on first use.
  Pipeline& pipeline(int radius);

  const Context& ctx_;
  std::vector<std::unique_ptr<Pipeline>> pipelines_;  // by radius; set_'s pool is in one of them
  // Kept and grown only: on lavapipe the first touch of fresh device memory page-faults it in.
  Buffer src_, taps_, dst_;
  DescriptorSet set_;
  std::vector<uint8_t> rows_;  // the output as the device pads it, when wider than the image
};

}  // namespace rw::gpu
