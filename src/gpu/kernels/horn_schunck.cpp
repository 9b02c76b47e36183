#include "gpu/kernels/horn_schunck.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <stdexcept>
#include <string>

#include "gpu/commands.h"
#include "gpu/context.h"
#include "horn_schunck_params.h"
#include "horn_schunck_reduce.spv.h"
#include "horn_schunck_shrink.spv.h"
#include "horn_schunck_sweep.spv.h"
#include "horn_schunck_terms.spv.h"
#include "io/user_error.h"

namespace rw::gpu {

static_assert(std::bit_cast<uint32_t>(average_edge_weight) == HS_EDGE_WEIGHT_BITS);
static_assert(std::bit_cast<uint32_t>(average_corner_weight) == HS_CORNER_WEIGHT_BITS);

namespace {

// One invocation a pixel for the per-level kernels, a row of 8 (lavapipe's SIMD width).
constexpr uint32_t kLocalX = 8, kLocalY = 4;

// Sweep invocations a workgroup, side by side along x.
constexpr uint32_t kSweepGroup = 8;

int round_up(int v, int m) { return (v + m - 1) / m * m; }

glsl::HornSchunckLevel level_of(int width, int height) {
  const int stride = round_up(width, 4);
  return {width, height, stride, stride * height};
}

}  // namespace

HornSchunckKernel::HornSchunckKernel(const Context& ctx, const HornSchunckSchedule& schedule)
    : ctx_(ctx),
      schedule_(schedule),
      reduce_(ctx, PipelineDesc{"horn_schunck_reduce", horn_schunck_reduce_spv, 1,
                                sizeof(glsl::HornSchunckReduceParams), kLocalX, kLocalY, 1, {}}),
      shrink_(ctx, PipelineDesc{"horn_schunck_shrink", horn_schunck_shrink_spv, 2,
                                sizeof(glsl::HornSchunckShrinkParams), kLocalX, kLocalY, 1, {}}),
      terms_(ctx, PipelineDesc{"horn_schunck_terms", horn_schunck_terms_spv, 4, sizeof(glsl::HornSchunckTermsParams),
                               kLocalX, kLocalY, 1, {}}) {
  if (schedule_.sweeps < 1 || schedule_.sweeps > 8 || schedule_.cols < 4 || schedule_.cols % 4 || schedule_.rows < 1)
    throw std::invalid_argument("horn-schunck kernel: a schedule of 1 to 8 sweeps, columns a multiple of 4");
  sweep_pipeline(schedule_.sweeps);
}

HornSchunckKernel::~HornSchunckKernel() = default;

Pipeline& HornSchunckKernel::sweep_pipeline(int sweeps) {
  for (SweepPipeline& s : sweeps_)
    if (s.sweeps == sweeps) return *s.pipeline;
  sweeps_.push_back(
      {sweeps, std::make_unique<Pipeline>(
                   ctx_, PipelineDesc{"horn_schunck_sweep", horn_schunck_sweep_spv, 3,
                                      sizeof(glsl::HornSchunckSweepParams), kSweepGroup, 1, 1,
                                      {uint32_t(sweeps), uint32_t(schedule_.cols), uint32_t(schedule_.rows)}})});
  return *sweeps_.back().pipeline;
}

void HornSchunckKernel::reserve(uint64_t frame_floats, uint64_t plane_floats) {
  const auto grow = [&](Buffer& b, uint64_t floats, BufferRole role) {
    if (b && b.size() >= floats * 4) return false;
    b = Buffer(ctx_, floats * 4, role);
    return true;
  };
  // The frames are written by the host (level 0) and the device (the coarser levels): host
  // visible, which on lavapipe all memory is.
  bool grew = grow(frames_, frame_floats, BufferRole::Upload);
  grew |= grow(terms_buf_, 3 * plane_floats, BufferRole::DeviceLocal);
  grew |= grow(flow_[0], 2 * plane_floats, BufferRole::DeviceLocal);
  grew |= grow(flow_[1], 2 * plane_floats, BufferRole::DeviceLocal);
  if (!grew) return;
  reduce_set_ = reduce_.bind({&frames_});
  Pipeline& sweep = *sweeps_.front().pipeline;  // every sweep pipeline has the same layout
  for (int i = 0; i < 2; ++i) {
    shrink_set_[i] = shrink_.bind({&flow_[i], &flow_[1 - i]});
    terms_set_[i] = terms_.bind({&frames_, &flow_[i], &terms_buf_, &flow_[1 - i]});
    sweep_set_[i] = sweep.bind({&terms_buf_, &flow_[i], &flow_[1 - i]});
  }
}

FlowField HornSchunckKernel::run(const GrayFrame& a, const GrayFrame& b, const HornSchunckOptions& options,
                                 const Region* region, const FlowField* initial) {
  FlowField out;
  run(a, b, options, region, initial, out);
  return out;
}

void HornSchunckKernel::run(const GrayFrame& a, const GrayFrame& b, const HornSchunckOptions& options,
                            const Region* region, const FlowField* initial, FlowField& out) {
  if (initial == &out) throw std::invalid_argument("horn-schunck kernel: the initial flow is also the output");
  const FlowLayout layout = flow_layout(a, b, options, region, initial);
  dispatches_ = 0;
  const int w = a.width, h = a.height;
  out.width = w;
  out.height = h;
  out.uv.assign(size_t(w) * size_t(h), glm::vec2(0));
  if (layout.empty()) return;
  const int levels = layout.levels, x0 = layout.x0, y0 = layout.y0, x1 = layout.x1, y1 = layout.y1;

  // The levels of the cut, and where their frames lie.
  std::vector<glsl::HornSchunckLevel> lv;
  std::vector<int> base;
  uint64_t frame_floats = 0;
  for (int l = 0, lw = x1 - x0, lh = y1 - y0; l < levels; ++l, lw = (lw + 1) / 2, lh = (lh + 1) / 2) {
    lv.push_back(level_of(lw, lh));
    base.push_back(int(frame_floats));
    frame_floats += 2 * uint64_t(lv.back().plane);
  }
  const uint64_t limit = ctx_.properties().limits.maxStorageBufferRange;
  if (frame_floats * 4 > limit)
    throw UserError("horn-schunck: a " + std::to_string(x1 - x0) + "x" + std::to_string(y1 - y0) + " cut takes " +
                    std::to_string((frame_floats * 4 + (1 << 20) - 1) >> 20) + " MiB on the device, over its " +
                    std::to_string(limit >> 20) + " MiB storage-buffer limit");
  const glsl::HornSchunckLevel& fine = lv.front();
  reserve(frame_floats, uint64_t(fine.plane));

  // Level 0 of a and b straight into the mapped buffer.
  auto* frames = static_cast<float*>(frames_.mapped());
  for (int y = y0; y < y1; ++y) {
    const size_t row = size_t(y - y0) * size_t(fine.stride), src = size_t(y) * size_t(w) + size_t(x0);
    std::memcpy(frames + row, &a.v[src], size_t(fine.width) * sizeof(float));
    std::memcpy(frames + fine.plane + row, &b.v[src], size_t(fine.width) * sizeof(float));
  }
  host_.assign(2 * size_t(fine.plane), 0.0f);
  if (initial) {
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) {
        const size_t k = size_t(y - y0) * size_t(fine.stride) + size_t(x - x0);
        const glm::vec2 f = initial->at(x, y);
        host_[k] = f.x;
        host_[size_t(fine.plane) + k] = f.y;
      }
    flow_[0].upload(ctx_, host_.data(), host_.size() * sizeof(float));
  }

  Commands cmd(ctx_);
  for (int l = 1; l < levels; ++l) {
    const glsl::HornSchunckReduceParams p{lv[size_t(l - 1)], lv[size_t(l)], base[size_t(l - 1)], base[size_t(l)], 0, 0};
    cmd.dispatch(reduce_, reduce_set_, p, uint32_t(lv[size_t(l)].width), uint32_t(lv[size_t(l)].height), 2);
    cmd.barrier();
  }
  int cur = 0;  // the flow_ that holds the flow so far
  if (initial)
    for (int l = 1; l < levels; ++l, cur ^= 1) {
      const glsl::HornSchunckShrinkParams p{lv[size_t(l - 1)], lv[size_t(l)]};
      cmd.dispatch(shrink_, shrink_set_[cur], p, uint32_t(lv[size_t(l)].width), uint32_t(lv[size_t(l)].height));
      cmd.barrier();
    }
  const float alpha2 = float(options.alpha * options.alpha);
  const int k = schedule_.sweeps, cols = schedule_.cols, rows = schedule_.rows;
  Pipeline& full = sweep_pipeline(k);
  Pipeline* rest = options.iterations % k ? &sweep_pipeline(options.iterations % k) : nullptr;
  for (int l = levels - 1; l >= 0; --l) {
    const glsl::HornSchunckLevel& L = lv[size_t(l)];
    const bool coarsest = l == levels - 1;
    const int start = !coarsest ? HS_START_EXPAND : initial ? HS_START_GIVEN : HS_START_ZERO;
    const glsl::HornSchunckTermsParams tp{L, coarsest ? L : lv[size_t(l + 1)], base[size_t(l)], start, alpha2, 0};
    cmd.dispatch(terms_, terms_set_[cur], tp, uint32_t(L.width), uint32_t(L.height));
    cmd.barrier();
    if (start != HS_START_GIVEN) cur ^= 1;
    // An invocation per cols × rows cells.
    const uint32_t nx = uint32_t((L.width + cols - 1) / cols), ny = uint32_t((L.height + rows - 1) / rows);
    const glsl::HornSchunckSweepParams sp{L};
    for (int done = 0; done < options.iterations; cur ^= 1) {
      const bool whole = options.iterations - done >= k;
      cmd.dispatch(whole ? full : *rest, sweep_set_[cur], sp, nx, ny);
      cmd.barrier();
      done += whole ? k : options.iterations % k;
    }
  }
  const VkMemoryBarrier to_host{VK_STRUCTURE_TYPE_MEMORY_BARRIER, nullptr, VK_ACCESS_SHADER_WRITE_BIT,
                                VK_ACCESS_HOST_READ_BIT};
  vkCmdPipelineBarrier(cmd.handle(), VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &to_host,
                       0, nullptr, 0, nullptr);
  dispatches_ = cmd.dispatches();
  cmd.submit_and_wait();

  flow_[cur].download(ctx_, host_.data(), host_.size() * sizeof(float));
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const size_t k = size_t(y - y0) * size_t(fine.stride) + size_t(x - x0);
      out.uv[size_t(y) * size_t(w) + size_t(x)] = glm::vec2(host_[k], host_[size_t(fine.plane) + k]);
    }
}

}  // namespace rw::gpu
