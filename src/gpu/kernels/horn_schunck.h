#pragma once
// Horn–Schunck optical flow (track/horn_schunck.h) on the device, shaders/horn_schunck_*.comp:
// the same pyramid, rounded-shift linearisation, Jacobi sweeps, region cut and initial flow as
// the CPU horn_schunck(), every expression in its order and uncontracted. On lavapipe the flow
// is the CPU's bit for bit (tests/test_horn_schunck_gpu.cpp); a device whose division or square
// root is not correctly rounded differs by a few ulps in the terms, which can move a rounded
// shift where the coarser flow is at .5 px (the test's tolerance allows for that).
//
// The whole solve, every level and every sweep, is one command buffer and one submit: the
// pyramid (horn_schunck_reduce), the initial flow shrunk to the coarsest level
// (horn_schunck_shrink), then per level from the coarsest the expanded flow and the cube terms
// (horn_schunck_terms) and the sweeps, several a dispatch (horn_schunck_sweep).
//
// On lavapipe it is the slower of the two: the tracker's case (720×528 frames, a 330² region
// with its margin of 32, defaults), medians of 9 interleaved calls on 2 shared cores, took
// 129–150 ms here against the CPU's 26–28 ms (4.7–5.6×), the whole frame 291–331 ms against
// 82–87 ms (3.5–3.8×); a sweep of the 394² cut ~0.9–1.4 ms against 0.13–0.15 ms. What
// llvmpipe makes of the sweep is slower than GCC's AVX2 row loop even with no loads at all
// (0.38 ms a sweep, HornSchunckSchedule), so keep the CPU path on CPU devices.
#include <memory>
#include <vector>

#include "gpu/buffer.h"
#include "gpu/pipeline.h"
#include "image/gray_frame.h"
#include "track/horn_schunck.h"

namespace rw::gpu {

class Context;

// How the sweeps are laid out (horn_schunck_sweep.comp): each invocation carries cols × rows
// cells through `sweeps` sweeps a dispatch. The flow does not depend on it (tests).
//
// Measured on lavapipe (llvmpipe 22.3, 8 lanes of AVX2, 2 cores shared with other jobs, so
// ±50% from run to run), ms a sweep of the tracker's 394² cut at one level:
//   sweeps a dispatch, tile      1, 8×64   4, 8×64   8, 8×64   8, 16×64   6, 12×64
//                                1.5–2.6   0.84–1.7  0.93–1.9  1.34       1.26–1.6
// With constants in place of the storage-buffer reads the same kernels took 0.34 (1 a
// dispatch), 0.38 (4) and 0.64 (8): llvmpipe reads a storage buffer lane by lane, so the
// reads are most of the time at 1 a dispatch, and fusing more sweeps gains less than its
// overlap and the pipeline's registers cost past 4. The CPU's AVX2 loop takes 0.13–0.15 ms.
// Unmeasured on a real GPU, where a smaller tile and fewer sweeps (fewer registers) may do
// better: measure before changing the default.
struct HornSchunckSchedule {
  int sweeps = 4;  // 1 to 8: more measured no faster, and compile longer
  int cols = 8;    // a multiple of 4
  int rows = 64;
};

class HornSchunckKernel {
 public:
  explicit HornSchunckKernel(const Context& ctx, const HornSchunckSchedule& schedule = {});
  ~HornSchunckKernel();

  // As horn_schunck(a, b, options, region, initial), with its errors (std::invalid_argument);
  // also throws UserError for frames too large for one storage buffer of the device.
  FlowField run(const GrayFrame& a, const GrayFrame& b, const HornSchunckOptions& options,
                const Region* region = nullptr, const FlowField* initial = nullptr);
  // The same into `out`, reusing its storage when it is already the frames' size: on this
  // machine a fresh 720×528 field costs milliseconds of page faults a call, so a caller solving
  // frame after frame should keep one. `out` must not be `initial`.
  void run(const GrayFrame& a, const GrayFrame& b, const HornSchunckOptions& options, const Region* region,
           const FlowField* initial, FlowField& out);

  // Dispatches recorded by the last run (all in one submit).
  int last_dispatches() const { return dispatches_; }

 private:
  // horn_schunck_sweep specialised for `sweeps` sweeps a dispatch; made on first use.
  Pipeline& sweep_pipeline(int sweeps);
  // Grows the buffers to hold a solve of these plane sizes (never shrinks: on lavapipe the first
  // touch of fresh memory page-faults it in); rebinds the sets when one grew.
  void reserve(uint64_t frame_floats, uint64_t plane_floats);

  struct SweepPipeline {
    int sweeps;
    std::unique_ptr<Pipeline> pipeline;
  };

  const Context& ctx_;
  HornSchunckSchedule schedule_;
  Pipeline reduce_, shrink_, terms_;
  std::vector<SweepPipeline> sweeps_;  // the sweep sets' pool is in the first one
  Buffer frames_;   // every level's a and b (level 0 written by the host)
  Buffer terms_buf_;  // p_x, p_y, p_t of the level being solved
  Buffer flow_[2];  // ping-pong: u, v of one level each
  DescriptorSet reduce_set_, shrink_set_[2], terms_set_[2], sweep_set_[2];  // [i]: flow_[i] read
  std::vector<float> host_;  // the initial flow in, the result out, as the device lays them
  int dispatches_ = 0;
};

}  // namespace rw::gpu
