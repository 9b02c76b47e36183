#include "gpu/kernels/patch_align.h"

#include <vulkan/vulkan.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "gpu/commands.h"
#include "gpu/context.h"
#include "io/elapsed.h"
#include "io/user_error.h"
#include "patch_align.spv.h"
#include "patch_align_params.h"

namespace rw::gpu {

namespace {

// How the work is laid out, measured on lavapipe (llvmpipe, 2 cores, a shared and noisy
// machine: another build ran beside it), a 720×528 frame, radius 7, medians of 21 interleaved
// runs of run() (templates, upload and readback included) against align_patch_ref:
//                                                 200 translation-only   100 affine
//   align_patch_ref (one core)                    4.7–6.8 ms             5.8–6.9 ms
//   64 invocations a request, two passes a step,
//     invocation 0 solving and broadcasting       56 ms                  44 ms
//   8 invocations (llvmpipe's subgroup), same     38                     26
//   8 invocations, one pass of raw sums a step,
//     every invocation solving (no barrier)       28                     20
//   the same, 64 invocations (8 subgroups)        79                     90
//   8 invocations, no edge branch in sampling     21–29                  18–20    (chosen)
// The device is 3–4× slower than the CPU loop here, and no layout tried came near it: llvmpipe
// gathers every storage-buffer load lane by lane, and each sample of each step needs 12 (four
// corners of three planes) that nothing else reuses, unlike block matching's window rows.
// Replacing those loads by arithmetic took a 10-step run from 92 to 28 ms; the host's share
// (templates, the frame's 4.5 MB, readback) is about 1.5 ms. Interleaving the planes as vec4
// (one load a corner) changed nothing: llvmpipe still loads lane by lane and component by
// component. On lavapipe the tracker is better off with align_patch_ref; the layout is the one
// a GPU wants (a request's samples across a subgroup, its sums by subgroupAdd, no barrier
// where the workgroup is one subgroup), but it has not been timed on one.

// Bands of the RW_PATCH_UNSURE tests: 40× the largest position difference measured against
// align_patch (5e-6 px, tests/test_patch_align_gpu.cpp), which a step's length differs by about
// as much. Over the tests' ~1150 requests they send 2 % back to the host, and none of those
// would have come out differently without them (with both bands 0 the tests pass as well):
// a guard for the rare step that ends within rounding of epsilon, not a measured need.
constexpr float kStepBand = 2e-4f;
constexpr float kEdgeBand = 2e-4f;

VkPhysicalDeviceSubgroupProperties subgroups(const Context& ctx) {
  VkPhysicalDeviceSubgroupProperties sub{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES};
  VkPhysicalDeviceProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
  props.pNext = &sub;
  vkGetPhysicalDeviceProperties2(ctx.physical_device(), &props);
  return sub;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

}  // namespace

PatchAlignKernel::PatchAlignKernel(const Context& ctx, uint32_t local) : ctx_(ctx) {
  const VkPhysicalDeviceSubgroupProperties sub = subgroups(ctx);
  if (!(sub.supportedStages & VK_SHADER_STAGE_COMPUTE_BIT) || !(sub.supportedOperations & VK_SUBGROUP_FEATURE_ARITHMETIC_BIT))
    throw std::runtime_error("patch alignment: " + ctx.device_name() +
                             " has no subgroup arithmetic in compute shaders");
  local_ = std::clamp<uint32_t>(local ? local : sub.subgroupSize, 8, 64);
}

PatchAlignKernel::~PatchAlignKernel() = default;

Pipeline& PatchAlignKernel::pipeline(int radius) {
  for (Specialised& s : pipelines_)
    if (s.radius == radius) return *s.pipeline;
  const uint32_t n = uint32_t(2 * radius + 1) * uint32_t(2 * radius + 1);
  pipelines_.push_back({radius, std::make_unique<Pipeline>(
                                    ctx_, PipelineDesc{"patch_align", patch_align_spv, 4, sizeof(glsl::PatchAlignParams),
                                                       local_, 1, 1, {uint32_t(radius), (n + local_ - 1) / local_}})});
  return *pipelines_.back().pipeline;
}

void PatchAlignKernel::reserve(Buffer& b, uint64_t bytes, BufferRole role) {
  if (b.size() >= bytes) return;
  set_ = DescriptorSet{};
  set_pipeline_ = nullptr;
  b = Buffer(ctx_, std::max<uint64_t>(bytes, b.size() + b.size() / 2), role);
}

std::vector<PatchFit> PatchAlignKernel::run(const GrayFrame& ref, const std::vector<PatchRequest>& requests,
                                            const GrayPyramid& pyramid, const PatchAlignOptions& o) {
  set_frame(pyramid);
  return run(ref, requests, o);
}

void PatchAlignKernel::set_frame(const GrayPyramid& pyramid) {
  const GrayFrame &f = pyramid.levels.at(0), &fdx = pyramid.dx.at(0), &fdy = pyramid.dy.at(0);
  // The frame's three planes, one after the other, in one buffer bound whole.
  const size_t plane = f.v.size();
  if (fdx.v.size() != plane || fdy.v.size() != plane)
    throw std::invalid_argument("patch alignment: the frame's derivatives are not its size");
  const uint64_t bytes = 3 * plane * sizeof(float), limit = ctx_.properties().limits.maxStorageBufferRange;
  if (bytes > limit)
    throw UserError("patch alignment on the device: a " + std::to_string(f.width) + "x" + std::to_string(f.height) +
                    " frame's planes exceed the device's " + std::to_string(limit >> 20) +
                    " MiB storage buffers; align on the CPU (without --align-on-device)");
  reserve(frame_, bytes, BufferRole::DeviceLocal);
  frame_.upload(ctx_, f.v.data(), plane * sizeof(float), 0);
  frame_.upload(ctx_, fdx.v.data(), plane * sizeof(float), plane * sizeof(float));
  frame_.upload(ctx_, fdy.v.data(), plane * sizeof(float), 2 * plane * sizeof(float));
  frame_set_ = &pyramid;
}

std::vector<PatchFit> PatchAlignKernel::run(const GrayFrame& ref, const std::vector<PatchRequest>& requests,
                                            const PatchAlignOptions& o) {
  realigned_ = 0;
  if (o.radius < 0) throw std::invalid_argument("patch alignment: negative radius");
  if (!frame_set_) throw std::logic_error("patch alignment: run() before set_frame()");
  const GrayPyramid& pyramid = *frame_set_;
  const GrayFrame& f = pyramid.levels.at(0);
  const int r = o.radius, side = 2 * r + 1;
  const size_t n = size_t(side) * size_t(side);

  // The templates and the verdicts on the guesses, as align_patch makes them.
  std::vector<PatchFit> out(requests.size());
  std::vector<double> weight(n), t(n);
  const double s2 = 2 * (r / 1.5) * (r / 1.5);
  double sum_weight = 0;
  for (int j = -r, k = 0; j <= r; ++j)
    for (int i = -r; i <= r; ++i, ++k) {
      weight[size_t(k)] = std::exp(-(i * i + j * j) / s2);
      sum_weight += weight[size_t(k)];
    }
  std::vector<int> todo;
  std::vector<float> tpl(n);
  for (size_t k = 0; k < n; ++k) tpl[k] = float(weight[k]);
  std::vector<glsl::PatchAlignRequest> gpu_requests;
  for (size_t q = 0; q < requests.size(); ++q) {
    const PatchRequest& rq = requests[q];
    out[q].position = rq.guess;
    out[q].linear = rq.linear_guess;
    for (int j = -r, k = 0; j <= r; ++j)
      for (int i = -r; i <= r; ++i, ++k) t[size_t(k)] = sample(ref, rq.ref_point + glm::dvec2(i, j));
    double tm, ts;
    window_moments(t, tm, ts);
    if (ts < o.min_std || !patch_in_frame(f, rq.guess)) continue;
    for (double& v : t) v = (v - tm) / ts;
    glsl::PatchAlignRequest g{};
    window_moments(t, tm, ts);
    g.t_mean = float(tm);
    g.t_sd = float(ts);
    g.v0 = sample(f, rq.guess);
    const glm::ivec2 origin(int(std::lround(rq.guess.x)), int(std::lround(rq.guess.y)));
    g.origin_x = origin.x;
    g.origin_y = origin.y;
    g.guess_x = float(rq.guess.x - origin.x);
    g.guess_y = float(rq.guess.y - origin.y);
    const glm::dmat2& a = rq.linear_guess;  // glm is column-major: a[col][row]
    g.a11 = float(a[0][0]);
    g.a12 = float(a[1][0]);
    g.a21 = float(a[0][1]);
    g.a22 = float(a[1][1]);
    gpu_requests.push_back(g);
    for (double v : t) tpl.push_back(float(v));
    todo.push_back(int(q));
  }
  if (todo.empty()) return out;

  // The templates' buffer is bound whole too.
  const uint64_t limit = ctx_.properties().limits.maxStorageBufferRange;
  if (tpl.size() * sizeof(float) > limit)
    throw UserError("patch alignment on the device: " + std::to_string(todo.size()) + " windows exceed the device's " +
                    std::to_string(limit >> 20) + " MiB storage buffers; align on the CPU (without --align-on-device)");
  reserve(templates_, tpl.size() * sizeof(float), BufferRole::Upload);
  reserve(requests_, gpu_requests.size() * sizeof(glsl::PatchAlignRequest), BufferRole::Upload);
  reserve(results_, todo.size() * sizeof(glsl::PatchAlignResult), BufferRole::Readback);
  Pipeline& pipe = pipeline(r);
  if (!set_.handle() || set_pipeline_ != &pipe) {
    set_ = pipe.bind({&frame_, &templates_, &requests_, &results_});
    set_pipeline_ = &pipe;
  }
  // Upload buffers are host-visible and coherent: written in place.
  std::memcpy(templates_.mapped(), tpl.data(), tpl.size() * sizeof(float));
  std::memcpy(requests_.mapped(), gpu_requests.data(), gpu_requests.size() * sizeof(glsl::PatchAlignRequest));

  glsl::PatchAlignParams p{};
  p.width = f.width;
  p.height = f.height;
  p.iterations = o.iterations;
  p.translation_only = o.translation_only ? 1 : 0;
  p.epsilon = float(o.epsilon);
  p.stiffness = float(o.stiffness);
  p.max_step = float(o.max_step);
  p.sum_weight = float(sum_weight);
  p.step_band = kStepBand;
  p.edge_band = kEdgeBand;
  Commands cmd(ctx_);
  const int per_dispatch = int(std::min<uint32_t>(ctx_.properties().limits.maxComputeWorkGroupCount[0], 1u << 30));
  for (int first = 0; first < int(todo.size()); first += per_dispatch) {
    p.first = first;
    p.count = std::min(per_dispatch, int(todo.size()) - first);
    cmd.dispatch(pipe, set_, p, uint32_t(p.count) * local_);
  }
  cmd.submit_and_wait();
  std::vector<glsl::PatchAlignResult> res(todo.size());
  results_.download(ctx_, res.data(), res.size() * sizeof(glsl::PatchAlignResult));

  for (size_t j = 0; j < todo.size(); ++j) {
    const size_t q = size_t(todo[j]);
    const glsl::PatchAlignResult& g = res[j];
    if (g.status & RW_PATCH_UNSURE) {
      out[q] = align_patch(ref, requests[q].ref_point, pyramid, requests[q].guess, requests[q].linear_guess, o);
      ++realigned_;
      continue;
    }
    const glsl::PatchAlignRequest& rq = gpu_requests[j];
    PatchFit& fit = out[q];
    fit.position = glm::dvec2(rq.origin_x + double(g.x), rq.origin_y + double(g.y));
    if (o.translation_only) {
      fit.linear = requests[q].linear_guess;  // held, as align_patch holds it: not rounded through float
    } else {
      fit.linear[0][0] = g.a11;
      fit.linear[1][0] = g.a12;
      fit.linear[0][1] = g.a21;
      fit.linear[1][1] = g.a22;
    }
    fit.zncc = g.zncc;
    fit.aligned = (g.status & RW_PATCH_ALIGNED) != 0;
  }
  return out;
}

PatchAlignTiming time_patch_align(const Context& ctx, const GrayFrame& ref, const std::vector<PatchRequest>& requests,
                                  const GrayPyramid& frame, const PatchAlignOptions& options, int runs) {
  PatchAlignKernel kernel(ctx);
  kernel.run(ref, requests, frame, options);  // the pipeline made, the buffers grown
  std::vector<double> cpu, device;
  for (int k = 0; k < runs; ++k) {
    auto t0 = Clock::now();
    const std::vector<PatchFit> a = align_patch_ref(ref, requests, frame, options);
    cpu.push_back(ms_since(t0));
    t0 = Clock::now();
    const std::vector<PatchFit> b = kernel.run(ref, requests, frame, options);
    device.push_back(ms_since(t0));
  }
  return {median(cpu), median(device), kernel.last_realigned()};
}

}  // namespace rw::gpu
