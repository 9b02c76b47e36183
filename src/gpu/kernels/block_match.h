#pragma once
// Block matching (track/block_match.h) on the device, shaders/block_match.comp: every point of a
// frame pair in one dispatch, held to block_match_ref: the same trackable flags and whole-pixel
// peak on every point, the confidence within 1e-4 and the sub-pixel offset within 1e-3, as long
// as the float scores stay within the error bound of block_match.cpp (7× the largest measured).
//
// The work is split where each side is cheapest (figures in block_match.cpp):
// - the host gathers each point's search window of `next` (edges repeated) and its centred
//   template from `prev`, whose two-pass statistics it computes in double as the reference does,
//   so that the trackable flags are the reference's exactly;
// - the device scores every offset of every window in float (no float64 is asked of the
//   device; float is enough: 3.6e-6 at most against the doubles, block 21), one invocation per
//   window row;
// - the host takes the argmax and the parabola. Where float rounding could make the answer
//   differ from the reference's (a runner-up within rounding of the peak, a candidate on the
//   flatness threshold, a parabola too flat to be well conditioned) it scores those few offsets
//   again in double, operation for operation as block_match_ref does, and uses them instead.
#include <memory>
#include <vector>

#include <glm/vec2.hpp>

#include "gpu/buffer.h"
#include "gpu/pipeline.h"
#include "track/block_match.h"
#include "image/gray_frame.h"

namespace rw::gpu {

class Context;

class BlockMatchKernel {
 public:
  explicit BlockMatchKernel(const Context& ctx);
  ~BlockMatchKernel();

  // As block_match_ref(prev, next, points, options); throws std::invalid_argument as it does.
  std::vector<BlockMatch> run(const GrayFrame& prev, const GrayFrame& next, const std::vector<glm::dvec2>& points,
                              const BlockMatchOptions& options);
  // As block_match_ref(ref, ref_points, next, guesses, options): the blocks of `ref` searched
  // for in `next` around each guess, the tracker's call.
  std::vector<BlockMatch> run(const GrayFrame& ref, const std::vector<glm::dvec2>& ref_points, const GrayFrame& next,
                              const std::vector<glm::dvec2>& guesses, const BlockMatchOptions& options);

  // Points of the last run for which the host scored some offsets again in double.
  int last_rescored() const { return rescored_; }
  // Device dispatches of the last run: 1, or 0 when no point was trackable (more only for point
  // sets whose windows exceed one storage buffer).
  int last_dispatches() const { return dispatches_; }

 private:
  // Specialised per (block, search), so that the loops over a window row unroll; made on
  // first use and kept (on lavapipe 20–30 ms for the default sizes, ~1 s for block 31, search 31).
  Pipeline& pipeline(int block, int search);
  // Grows `b` to hold `bytes` (never shrinks): the tracker calls run() every frame, and on
  // lavapipe the first touch of fresh memory page-faults it in.
  void reserve(Buffer& b, uint64_t bytes, BufferRole role);

  struct Specialised {
    int block, search;
    std::unique_ptr<Pipeline> pipeline;
  };

  const Context& ctx_;
  std::vector<Specialised> pipelines_;  // set_'s pool is in one of them
  Buffer windows_, templates_, scores_;
  DescriptorSet set_;
  const Pipeline* set_pipeline_ = nullptr;  // the pipeline set_ was made for
  std::vector<float> window_host_, template_host_, score_host_;
  int rescored_ = 0, dispatches_ = 0;
};

}  // namespace rw::gpu
