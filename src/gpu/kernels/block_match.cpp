#include "gpu/kernels/block_match.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "block_match.spv.h"
#include "block_match_params.h"
#include "gpu/commands.h"
#include "gpu/context.h"

namespace rw::gpu {

namespace {

// How the work is laid out, measured on lavapipe (llvmpipe, 2 cores, a shared and noisy
// machine), 720×528 frames, the kernel alone, medians of 21 interleaved runs; the same float
// scores from all four to the bit:
//                                      block 13, search 9      block 7, search 13
//                                      40 pts     200 pts      40 pts     200 pts
//   one invocation per window row      0.50 ms    1.93 ms      0.36 ms    1.39 ms   (chosen)
//   one invocation per offset          2.61       8.52         0.93       4.03
//   one workgroup per point (a row
//   per invocation, template loads
//   uniform across the workgroup)      0.65       2.49         0.32       1.35
//   whole frame, clamped indices       0.59       1.98         0.37       1.37
// llvmpipe runs 8 invocations as one SIMD vector and gathers every storage-buffer load lane by
// lane, so loads dominate: an invocation per offset loads 3·block² values for one score, one
// per row (block + search − 1 values per block row, in a register array) serves `search`
// scores with them. A workgroup per point pads 9 rows to 16 lanes. Reading the whole frame
// with clamped indices costs the same in the kernel but needs the frame on the device (1.5 MB
// a frame here, 0.04 ms to copy from a hot cache; over PCIe on a discrete GPU) where gathering
// 200 windows on the host takes 0.06–0.07 ms and 350 KB; the windows are also what lets the
// kernel read without a clamp.
constexpr uint32_t kLocal = 64;

// The device's scores are float. Against the reference's doubles, over every offset of 400
// points' windows of 300×200 textures, they differed by at most 3.7e-7 (block 5), 5.9e-7 (7),
// 1.8e-6 (13), 3.6e-6 (21): about 8e-9·block². score_error() is block²·2⁻²⁴ = 6e-8·block²,
// 7× that; the guards below are derived from it.
double score_error(int block) { return double(block) * block * 0x1p-24; }
// A runner-up within tie(block) of the float peak might be the double peak.
double tie(int block) { return 2 * score_error(block); }
// A parabola's vertex moves by at most 2·error/|l − 2c + r| (|step| ≤ 0.5) for errors of its
// three scores; under this curvature that could reach 1e-3 px, and the three are rescored. At
// the errors measured the step is then within 1.5e-4 px. (The curvature at the peak was under
// 0.02 for 0–1.3 % of the directions there, median 0.19.)
double min_curvature(int block) { return 2 * score_error(block) / 1e-3; }
// Σ(h − h̄)² in float is within about block²·2⁻²⁴ relative of the double sum; a candidate
// within flat_band(block) (relative) of the flatness threshold is left to the host.
double flat_band(int block) { return std::max(1e-4, 4 * score_error(block)); }

// Rows [y0, y0 + n) × columns [x0, x0 + n) of f, edges repeated, into out (n × n).
void gather(const GrayFrame& f, int x0, int y0, int n, float* out) {
  const bool inside = x0 >= 0 && y0 >= 0 && x0 + n <= f.width && y0 + n <= f.height;
  for (int y = 0; y < n; ++y, out += n) {
    if (inside) {
      std::memcpy(out, &f.v[size_t(y0 + y) * size_t(f.width) + size_t(x0)], size_t(n) * sizeof(float));
    } else {
      const float* row = &f.v[size_t(std::clamp(y0 + y, 0, f.height - 1)) * size_t(f.width)];
      for (int x = 0; x < n; ++x) out[x] = row[std::clamp(x0 + x, 0, f.width - 1)];
    }
  }
}

}  // namespace

BlockMatchKernel::BlockMatchKernel(const Context& ctx) : ctx_(ctx) {}

BlockMatchKernel::~BlockMatchKernel() = default;

Pipeline& BlockMatchKernel::pipeline(int block, int search) {
  for (Specialised& s : pipelines_)
    if (s.block == block && s.search == search) return *s.pipeline;
  pipelines_.push_back({block, search,
                        std::make_unique<Pipeline>(
                            ctx_, PipelineDesc{"block_match", block_match_spv, 3, sizeof(glsl::BlockMatchParams),
                                               kLocal, 1, 1, {uint32_t(block), uint32_t(search)}})});
  return *pipelines_.back().pipeline;
}

void BlockMatchKernel::reserve(Buffer& b, uint64_t bytes, BufferRole role) {
  if (b.size() >= bytes) return;
  set_ = DescriptorSet{};
  set_pipeline_ = nullptr;
  b = Buffer(ctx_, std::max<uint64_t>(bytes, b.size() + b.size() / 2), role);
}

std::vector<BlockMatch> BlockMatchKernel::run(const GrayFrame& prev, const GrayFrame& next,
                                              const std::vector<glm::dvec2>& points, const BlockMatchOptions& o) {
  return run(prev, points, next, points, o);
}

std::vector<BlockMatch> BlockMatchKernel::run(const GrayFrame& ref, const std::vector<glm::dvec2>& ref_points,
                                              const GrayFrame& next, const std::vector<glm::dvec2>& guesses,
                                              const BlockMatchOptions& o) {
  check_block_match_options(o);
  if (ref_points.size() != guesses.size()) throw std::invalid_argument("block matching: one guess per point");
  rescored_ = 0;
  dispatches_ = 0;
  const int r = o.block / 2, s = o.search / 2, side = o.search, B = o.block;
  const int W = B + side - 1;  // window side
  const size_t T = size_t(B) * B + 1, win = size_t(W) * W, cells = size_t(side) * side;
  const double flat = o.min_std * o.min_std * double(B) * B;

  // Templates: the reference's statistics in double, so that `trackable` is its verdict.
  const size_t count = ref_points.size();
  std::vector<BlockMatch> out(count);
  std::vector<double> tmean(count), tss(count);
  std::vector<int> todo;
  todo.reserve(count);
  for (size_t i = 0; i < count; ++i) {
    block_stats(ref, block_centre(ref_points[i]), r, tmean[i], tss[i]);
    out[i].trackable = tss[i] >= flat;
    if (out[i].trackable) todo.push_back(int(i));
  }

  // Batches only when the windows would not fit one storage buffer (3 MB for 200 points of
  // block 31, search 31; lavapipe allows 128 MiB): one dispatch in practice.
  const uint64_t limit = ctx_.properties().limits.maxStorageBufferRange;
  const size_t per_batch = std::max<size_t>(1, size_t(limit / (std::max(win, T) * sizeof(float))));
  Pipeline& pipe = pipeline(B, side);
  score_host_.resize(todo.size() * cells);
  for (size_t b0 = 0; b0 < todo.size(); b0 += per_batch) {
    const size_t n = std::min(per_batch, todo.size() - b0);
    reserve(windows_, n * win * sizeof(float), BufferRole::Upload);
    reserve(templates_, n * T * sizeof(float), BufferRole::Upload);
    reserve(scores_, n * cells * sizeof(float), BufferRole::Readback);
    if (!set_.handle() || set_pipeline_ != &pipe) {
      set_ = pipe.bind({&windows_, &templates_, &scores_});
      set_pipeline_ = &pipe;
    }
    // Upload buffers are host-visible and coherent: written in place.
    float* wdst = static_cast<float*>(windows_.mapped());
    float* tdst = static_cast<float*>(templates_.mapped());
    for (size_t j = 0; j < n; ++j) {
      const size_t i = size_t(todo[b0 + j]);
      const glm::ivec2 cr = block_centre(ref_points[i]), cs = block_centre(guesses[i]);
      gather(next, cs.x - s - r, cs.y - s - r, W, wdst + j * win);
      float* t = tdst + j * T;
      for (int y = -r; y <= r; ++y)
        for (int x = -r; x <= r; ++x) *t++ = float(ref.clamped(cr.x + x, cr.y + y) - tmean[i]);
      *t = float(tss[i]);
    }
    glsl::BlockMatchParams p{};
    p.rows = int(n) * side;
    p.flat_ss = float(flat);
    p.band = float(flat_band(B) * flat);
    Commands cmd(ctx_);
    cmd.dispatch(pipe, set_, p, uint32_t(p.rows));
    cmd.submit_and_wait();
    ++dispatches_;
    scores_.download(ctx_, &score_host_[b0 * cells], n * cells * sizeof(float));
  }

  // The argmax and the parabola, as block_match_ref takes them, on the float scores; offsets
  // whose float score leaves the answer in doubt are scored again in double.
  const double tol_tie = tie(B), curvature = min_curvature(B);
  std::vector<double> c(cells);
  std::vector<char> exact(cells);
  for (size_t j = 0; j < todo.size(); ++j) {
    const size_t i = size_t(todo[j]);
    const float* f = &score_host_[j * cells];
    const glm::ivec2 cr = block_centre(ref_points[i]), cs = block_centre(guesses[i]);
    bool redo = false;
    const auto rescore = [&](int k) {
      if (exact[size_t(k)]) return;
      c[size_t(k)] = block_score(ref, cr, next, cs + glm::ivec2(k % side - s, k / side - s), r, tmean[i], tss[i], flat);
      exact[size_t(k)] = 1;
      redo = true;
    };
    const auto unsure = [](float v) { return v == float(RW_BLOCK_MATCH_UNSURE); };
    double top = -2;
    for (size_t k = 0; k < cells; ++k) {
      exact[k] = 0;
      c[k] = f[k];
      if (!unsure(f[k])) top = std::max(top, c[k]);
    }
    // Every offset that could be the double argmax is rescored: the unsure ones and those within
    // tie(block) of the float peak, unless that is one alone. A tie at exactly 0 is between flat
    // candidates, exactly 0 in double too. (Offsets whose blocks lie wholly beyond the same edge
    // are the same block and tie exactly: points within block/2 + search/2 px of the edge.)
    int near = 0;
    for (size_t k = 0; k < cells; ++k) near += unsure(f[k]) || c[k] >= top - tol_tie;
    if (near > 1 && !(top == 0.0 && near == std::count(f, f + cells, 0.0f)))
      for (int k = 0; k < int(cells); ++k)
        if (unsure(f[k]) || c[size_t(k)] >= top - tol_tie) rescore(k);
    int best = -1;
    for (int k = 0; k < int(cells); ++k) {
      if (!exact[size_t(k)] && (unsure(f[k]) || c[size_t(k)] < top - tol_tie)) continue;
      if (best < 0 || c[size_t(k)] > c[size_t(best)]) best = k;  // ties: the first in scan order
    }
    const int bx = best % side, by = best / side;
    BlockMatch& m = out[i];
    m.peak = glm::ivec2(bx - s, by - s);
    // The parabolas: rescored when a score is unsure or the curvature too small for float.
    const auto parabola = [&](int lo, int hi) {
      if (unsure(f[lo]) || unsure(f[hi]) || std::abs(c[size_t(lo)] - 2 * c[size_t(best)] + c[size_t(hi)]) < curvature) {
        rescore(lo);
        rescore(best);
        rescore(hi);
      }
    };
    if (bx > 0 && bx + 1 < side) parabola(best - 1, best + 1);
    if (by > 0 && by + 1 < side) parabola(best - side, best + side);
    m.confidence = c[size_t(best)];
    // From the guess, as block_match_ref has it.
    m.offset = glm::dvec2(cs) + glm::dvec2(m.peak) + (ref_points[i] - glm::dvec2(cr)) - guesses[i];
    if (bx > 0 && bx + 1 < side) m.offset.x += parabola_peak(c[size_t(best - 1)], c[size_t(best)], c[size_t(best + 1)]);
    if (by > 0 && by + 1 < side)
      m.offset.y += parabola_peak(c[size_t(best - side)], c[size_t(best)], c[size_t(best + side)]);
    rescored_ += redo;
  }
  return out;
}

}  // namespace rw::gpu
