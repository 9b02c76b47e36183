#pragma once
// align_patch (track/patch_align.h) on the device, shaders/patch_align.comp: a batch of windows
// of one reference frame aligned in one frame, the region tracker's few hundred calls a frame,
// held to align_patch_ref: the same `aligned` on every request, the position within 5e-5 px,
// A within 5e-6 and the ZNCC within 4e-6, 6–15× the largest differences measured
// (tests/test_patch_align_gpu.cpp). On lavapipe it is 3–4× slower than align_patch_ref
// (figures in patch_align.cpp): there, use that.
//
// The work is split where each side is cheapest and exact (figures in patch_align.cpp):
// - the host samples each request's template from `ref` in double as align_patch does, and
//   makes its flatness and in-frame checks of the guess, so that those verdicts are its own;
// - the device runs the Gauss–Newton iterations and the final ZNCC in float, one workgroup a
//   request, reading the frame's level 0 and its dx, dy planes (uploaded once a run);
// - where a decision of the iteration came within float rounding of its threshold (a step
//   about epsilon long, a position at the frame's edge, a badly conditioned system), the
//   device says so and the host aligns that request again with align_patch.
#include <cstdint>
#include <memory>
#include <vector>

#include <glm/mat2x2.hpp>
#include <glm/vec2.hpp>

#include "gpu/buffer.h"
#include "gpu/pipeline.h"
#include "image/gray_frame.h"
#include "track/gray_pyramid.h"
#include "track/patch_align.h"

namespace rw::gpu {

class Context;

// The CPU reference: align_patch for each request in turn, on one thread.
inline std::vector<PatchFit> align_patch_ref(const GrayFrame& ref, const std::vector<PatchRequest>& requests,
                                             const GrayPyramid& frame, const PatchAlignOptions& options) {
  return align_patches(ref, requests, frame, options, 1);
}

class PatchAlignKernel {
 public:
  // Throws std::runtime_error where the device has no subgroup arithmetic in compute shaders
  // (the kernel's sums); Vulkan 1.1 devices in practice all have it, lavapipe included.
  // `local`: invocations a workgroup, 8 to 64; 0 is the device's subgroup size (one subgroup a
  // request, no barrier). The tests also run 64, where several subgroups add up through shared
  // memory, the path devices whose subgroups are smaller than reported take.
  explicit PatchAlignKernel(const Context& ctx, uint32_t local = 0);
  ~PatchAlignKernel();

  // As align_patch_ref(ref, requests, frame, options), within float precision: set_frame(frame),
  // then the run below.
  std::vector<PatchFit> run(const GrayFrame& ref, const std::vector<PatchRequest>& requests, const GrayPyramid& frame,
                            const PatchAlignOptions& options);

  // The frame later runs align in: its level 0 and derivatives, copied once into device memory
  // (the region tracker aligns several batches a frame, all in the same frame). Throws
  // UserError for a frame whose planes exceed one storage buffer.
  void set_frame(const GrayPyramid& frame);
  // A batch in the frame of the last set_frame, which must still exist (the host reads it for
  // its checks and the windows it aligns again).
  std::vector<PatchFit> run(const GrayFrame& ref, const std::vector<PatchRequest>& requests,
                            const PatchAlignOptions& options);

  // Requests of the last run that the host aligned again (RW_PATCH_UNSURE).
  int last_realigned() const { return realigned_; }

 private:
  // Specialised per radius, so that the window's loops unroll; made on first use and kept.
  Pipeline& pipeline(int radius);
  // Grows `b` to hold `bytes` (never shrinks): the tracker calls run() several times a frame,
  // and on lavapipe the first touch of fresh memory page-faults it in.
  void reserve(Buffer& b, uint64_t bytes, BufferRole role);

  struct Specialised {
    int radius;
    std::unique_ptr<Pipeline> pipeline;
  };

  const Context& ctx_;
  std::vector<Specialised> pipelines_;
  Buffer frame_, templates_, requests_, results_;
  DescriptorSet set_;
  const Pipeline* set_pipeline_ = nullptr;  // the pipeline set_ was made for
  uint32_t local_ = 64;  // invocations a workgroup
  int realigned_ = 0;
  const GrayPyramid* frame_set_ = nullptr;  // the last set_frame's
};

// Median milliseconds of align_patch_ref and of PatchAlignKernel::run (upload and readback
// included) over `runs` interleaved runs of the same batch, for the bench and the figures in
// patch_align.cpp.
struct PatchAlignTiming {
  double cpu_ms = 0, device_ms = 0;
  int realigned = 0;  // by the host, in the device's last run
};
PatchAlignTiming time_patch_align(const Context& ctx, const GrayFrame& ref, const std::vector<PatchRequest>& requests,
                                  const GrayPyramid& frame, const PatchAlignOptions& options, int runs = 21);

}  // namespace rw::gpu
