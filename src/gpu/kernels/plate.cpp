#include "gpu/kernels/plate.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <mutex>
#include <optional>
#include <thread>

#include "gpu/commands.h"
#include "gpu/context.h"
#include "plate_coarse.spv.h"
#include "plate_level.spv.h"
#include "plate_maxdiff.spv.h"
#include "plate_vector.spv.h"
#include "plate_params.h"

namespace rw::gpu {

namespace {

constexpr uint32_t kLevelX = 32, kLevelY = 2;  // plate_level: one node per invocation, along rows
constexpr uint32_t kCoarseGroup = 256;  // plate_coarse: one workgroup for all coarse nodes
constexpr uint32_t kReduceGroup = 256;  // plate_maxdiff, plate_vector: must match their shared arrays

// Buffers are kept from solve to solve and only grow: fresh host-visible memory is
// page-faulted in on first touch, which on this machine costs more than the upload itself.
bool reserve(const Context& ctx, Buffer& b, size_t bytes, BufferRole role = BufferRole::DeviceLocal) {
  bytes = std::max<size_t>(bytes, 4);
  if (b && b.size() >= bytes) return false;
  b = Buffer(ctx, bytes, role);
  return true;
}

template <class T>
bool reserve_upload(const Context& ctx, Buffer& b, const std::vector<T>& data) {
  const bool grew = reserve(ctx, b, data.size() * sizeof(T));
  b.upload(ctx, data.data(), data.size() * sizeof(T));
  return grew;
}

}  // namespace

// Everything one solve keeps on the device.
struct PlateSolver::DeviceSystem {
  std::vector<glsl::PlateLevelDesc> levels;
  int total = 0;
  float membrane = 0;
  Buffer mask, spring_index, spring_table, level_table, ops, inverse, f, u, d, r, taps, snap, diff;
  Buffer x, pr, p, partial;  // conjugate gradients: solution, residual, direction, dot partials
  DescriptorSet level_set;
};

PlateSolver::PlateSolver(const Context& ctx, const PlateGpuOptions& options)
    : ctx_(ctx),
      options_(options),
      maxdiff_(ctx, PipelineDesc{"plate_maxdiff", plate_maxdiff_spv, 3, sizeof(glsl::PlateRegion), kReduceGroup, 1, 1, {}}),
      vector_(ctx, PipelineDesc{"plate_vector", plate_vector_spv, 6, sizeof(glsl::PlateVectorParams), kReduceGroup, 1, 1, {}}) {
  // Measured at 225² on lavapipe: a smoothing step took 4.4 ms with the kind in the push
  // constants (every branch of run_op_node compiled in) and 1.2–1.6 ms with it specialised.
  // The variants compile on two threads (pipeline creation is thread-safe): on lavapipe each
  // is a JIT compilation of tens of milliseconds, paid by every command-line run.
  const int kinds = PLATE_OP_APPLY + 1;
  std::vector<std::optional<Pipeline>> made(static_cast<size_t>(kinds));
  std::exception_ptr failure;
  std::mutex failure_mutex;
  const auto make = [&](int first) {
    for (int kind = first; kind < kinds; kind += 2) try {
        made[size_t(kind)].emplace(ctx, PipelineDesc{"plate_level", plate_level_spv, 11, sizeof(glsl::PlatePush),
                                                     kLevelX, kLevelY, 1, {uint32_t(kind)}});
      } catch (...) {
        std::lock_guard<std::mutex> lock(failure_mutex);
        if (!failure) failure = std::current_exception();
      }
  };
  std::thread other(make, 1);
  make(0);
  other.join();
  if (failure) std::rethrow_exception(failure);
  for (auto& p : made) level_.push_back(std::move(*p));
}

PlateSolver::~PlateSolver() = default;

SolveStats PlateSolver::solve(const PlateSystem& sys, std::vector<glm::vec2>& u, const MultigridOptions& opt) {
  const int L = int(sys.levels.size());
  if (!dev_) dev_ = std::make_unique<DeviceSystem>();
  DeviceSystem& dev = *dev_;
  dev.levels.clear();
  dev.total = 0;
  dev.membrane = float(sys.options.membrane);
  std::vector<uint32_t> mask, taps;
  std::vector<int32_t> spring_index;
  std::vector<float> spring_table;
  std::vector<glm::vec2> f;
  for (int l = 0; l < L; ++l) {
    const PlateLevel& lev = sys.levels[l];
    glsl::PlateLevelDesc desc{};
    desc.nx = lev.nx;
    desc.ny = lev.ny;
    desc.node_offset = dev.total;
    desc.spring_offset = int(spring_table.size());
    desc.spring_radius = lev.spring_radius;
    desc.plate_w = lev.plate_w;
    dev.levels.push_back(desc);
    dev.total += int(lev.nodes());
    mask.insert(mask.end(), lev.mask.begin(), lev.mask.end());
    taps.insert(taps.end(), lev.taps.begin(), lev.taps.end());
    spring_index.insert(spring_index.end(), lev.spring_index.begin(), lev.spring_index.end());
    spring_table.insert(spring_table.end(), lev.spring_table.begin(), lev.spring_table.end());
    f.insert(f.end(), lev.f.begin(), lev.f.end());
  }
  const std::vector<PlateOp> fmg = opt.fmg ? plan_fmg(sys, opt.schedule, !opt.krylov) : plan_warm(sys, opt.schedule);
  const std::vector<PlateOp> cycle = plan_cycle(sys, opt.schedule);
  std::vector<PlateOp> all = fmg;
  all.insert(all.end(), cycle.begin(), cycle.end());

  const size_t n0 = sys.levels[0].nodes();
  bool grew = false;
  grew |= reserve_upload(ctx_, dev.mask, mask);
  grew |= reserve_upload(ctx_, dev.taps, taps);
  grew |= reserve_upload(ctx_, dev.spring_index, spring_index);
  grew |= reserve_upload(ctx_, dev.spring_table, spring_table);
  grew |= reserve_upload(ctx_, dev.level_table, dev.levels);
  grew |= reserve_upload(ctx_, dev.ops, all);
  grew |= reserve_upload(ctx_, dev.inverse, sys.coarse_inverse);
  grew |= reserve_upload(ctx_, dev.f, f);
  grew |= reserve(ctx_, dev.u, sizeof(glm::vec2) * 2 * size_t(dev.total));
  grew |= reserve(ctx_, dev.d, sizeof(glm::vec2) * size_t(dev.total));
  grew |= reserve(ctx_, dev.r, sizeof(glm::vec2) * size_t(dev.total));
  grew |= reserve(ctx_, dev.snap, sizeof(glm::vec2) * n0);
  grew |= reserve(ctx_, dev.diff, 4);
  {
    Commands init(ctx_);
    init.fill(dev.u, 0);
    init.fill(dev.d, 0);
    init.fill(dev.r, 0);
    init.submit_and_wait();
  }
  if (!opt.fmg) {
    if (u.size() != n0) throw std::invalid_argument("PlateSolver: warm start of the wrong size");
    dev.u.upload(ctx_, u.data(), n0 * sizeof(glm::vec2));
  }

  if (grew || !dev.level_set.handle())
    dev.level_set = level_[0].bind({&dev.mask, &dev.spring_index, &dev.spring_table, &dev.level_table, &dev.ops,
                                    &dev.inverse, &dev.f, &dev.u, &dev.d, &dev.r, &dev.taps});
  const int coarse_nodes = options_.coarse_nodes >= 0 ? options_.coarse_nodes
                           : ctx_.properties().deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU ? 0 : 4096;
  int first_coarse = L;
  while (first_coarse > 0 && int(sys.levels[first_coarse - 1].nodes()) <= coarse_nodes) --first_coarse;
  DescriptorSet coarse_set;
  if (first_coarse < L) {
    if (!coarse_)
      coarse_ = std::make_unique<Pipeline>(
          ctx_, PipelineDesc{"plate_coarse", plate_coarse_spv, 11, sizeof(glsl::PlatePush), kCoarseGroup, 1, 1, {}});
    coarse_set = coarse_->bind({&dev.mask, &dev.spring_index, &dev.spring_table, &dev.level_table, &dev.ops,
                                &dev.inverse, &dev.f, &dev.u, &dev.d, &dev.r, &dev.taps});
  }
  DescriptorSet diff_set = maxdiff_.bind({&dev.u, &dev.snap, &dev.diff});
  const PlateGrid& grid = sys.grid;
  const glsl::PlateRegion region{grid.nx, grid.i0(), grid.j0(), grid.i1(), grid.j1(), 0, 0, 0};
  const auto record_change = [&](Commands& cmd, const DescriptorSet& set) {
    cmd.dispatch(maxdiff_, set, region, uint32_t((region.i1 - region.i0 + 1) * (region.j1 - region.j0 + 1)));
  };

  glsl::PlatePush base{};
  base.membrane = float(sys.options.membrane);
  base.half_stride = dev.total;
  base.last_level = L - 1;

  // Records ops [first, first + count) of `all`.
  const auto record_ops = [&](Commands& cmd, size_t first, size_t count) {
    for (size_t k = first; k < first + count;) {
      const PlateOp& op = all[k];
      if (op.level >= first_coarse) {
        size_t end = k;
        while (end < first + count && all[end].level >= first_coarse) ++end;
        glsl::PlatePush p = base;
        p.op_first = int(k);
        p.op_count = int(end - k);
        cmd.dispatch(*coarse_, coarse_set, p, coarse_->local_x());
        cmd.barrier();
        k = end;
        continue;
      }
      record_op(cmd, op);
      ++k;
    }
  };
  // ... preceded by a snapshot of the finest level and followed by how much they changed it.
  const auto record = [&](Commands& cmd, size_t first, size_t count) {
    cmd.copy(dev.u, dev.snap, n0 * sizeof(glm::vec2));
    cmd.fill(dev.diff, 0);
    cmd.barrier();
    record_ops(cmd, first, count);
    record_change(cmd, diff_set);
  };
  const auto read_change = [&] {
    uint32_t bits = 0;
    dev.diff.download(ctx_, &bits, 4);
    float v;
    std::memcpy(&v, &bits, 4);
    return double(v);
  };

  SolveStats stats;
  {
    Commands cmd(ctx_);
    record(cmd, 0, fmg.size());
    cmd.submit_and_wait();
    stats.corrections.push_back(read_change());
    stats.work_units += schedule_work(sys, fmg);
  }
  if (opt.krylov) {
    // Conjugate gradients preconditioned by one cycle from zero, step for step as
    // solve_krylov_ref (solve/plate_ref.cpp). The cycle and first dot product are recorded
    // once; the steps that carry this iteration's scalars are recorded each time.
    const VkDeviceSize bytes = n0 * sizeof(glm::vec2);
    const uint32_t groups = uint32_t((n0 + kReduceGroup - 1) / kReduceGroup);
    reserve(ctx_, dev.x, bytes);
    reserve(ctx_, dev.pr, bytes);
    reserve(ctx_, dev.p, bytes);
    reserve(ctx_, dev.partial, groups * sizeof(float), BufferRole::Readback);
    DescriptorSet vec_set = vector_.bind({&dev.u, &dev.x, &dev.pr, &dev.p, &dev.r, &dev.partial});
    DescriptorSet x_diff_set = maxdiff_.bind({&dev.x, &dev.snap, &dev.diff});
    const auto level_op = [&](Commands& cmd, int kind, int u_in) {
      record_op(cmd, PlateOp{kind, 0, u_in, 0, 0, 0.0f, 0.0f, 0});
    };
    const auto vector_op = [&](Commands& cmd, int mode, float scalar) {
      cmd.dispatch(vector_, vec_set, glsl::PlateVectorParams{int(n0), mode, scalar, 0}, uint32_t(n0));
      cmd.barrier();
    };
    const auto read_dot = [&] {
      std::vector<float> part(groups);
      dev.partial.download(ctx_, part.data(), groups * sizeof(float));
      double sum = 0;
      for (float v : part) sum += v;
      return sum;
    };
    {
      Commands start(ctx_);
      start.fill(dev.p, 0);
      level_op(start, PLATE_OP_RESIDUAL, 0);
      start.copy(dev.u, dev.x, bytes);
      start.copy(dev.r, dev.pr, bytes);
      start.submit_and_wait();
      stats.work_units += kKrylovStartWork;
    }
    Commands precondition(ctx_);
    precondition.copy(dev.pr, dev.f, bytes);
    precondition.barrier();
    level_op(precondition, PLATE_OP_ZERO, 0);
    record_ops(precondition, fmg.size(), cycle.size());
    vector_op(precondition, PLATE_VEC_DOT_RZ, 0.0f);
    dispatches_per_cycle_ = precondition.dispatches();
    const double step_work = krylov_step_work(sys, cycle);
    double rho_prev = 0;
    while (!done_cycling(stats, opt)) {
      precondition.submit_and_wait();
      const double rho = read_dot();
      const float beta = stats.cycles == 0 || rho_prev == 0 ? 0.0f : float(rho / rho_prev);
      Commands direction(ctx_);
      vector_op(direction, PLATE_VEC_P, beta);
      direction.copy(dev.p, dev.u, bytes, 0, VkDeviceSize(dev.total) * sizeof(glm::vec2));
      direction.barrier();
      level_op(direction, PLATE_OP_APPLY, 1);
      vector_op(direction, PLATE_VEC_DOT_PQ, 0.0f);
      direction.submit_and_wait();
      const double pq = read_dot();
      const float alpha = pq > 0 ? float(rho / pq) : 0.0f;
      Commands update(ctx_);
      update.copy(dev.x, dev.snap, bytes);
      update.fill(dev.diff, 0);
      update.barrier();
      vector_op(update, PLATE_VEC_X, alpha);
      record_change(update, x_diff_set);
      update.submit_and_wait();
      stats.corrections.push_back(read_change());
      stats.work_units += step_work;
      rho_prev = rho;
      ++stats.cycles;
    }
    stats.converged = met_tolerance(stats, opt);
    u.resize(n0);
    dev.x.download(ctx_, u.data(), bytes);
    return stats;
  }
  Commands cyc(ctx_);
  record(cyc, fmg.size(), cycle.size());
  dispatches_per_cycle_ = cyc.dispatches();
  const double cycle_work = schedule_work(sys, cycle);
  while (!done_cycling(stats, opt)) {
    cyc.submit_and_wait();
    stats.corrections.push_back(read_change());
    stats.work_units += cycle_work;
    ++stats.cycles;
  }
  stats.converged = met_tolerance(stats, opt);
  u.resize(n0);
  dev.u.download(ctx_, u.data(), n0 * sizeof(glm::vec2));
  return stats;
}

void PlateSolver::record_op(Commands& cmd, const PlateOp& op) const {
  const DeviceSystem& dev = *dev_;
  const int last = int(dev.levels.size()) - 1;
  glsl::PlatePush p{};
  p.membrane = dev.membrane;
  p.half_stride = dev.total;
  p.last_level = last;
  p.fine = dev.levels[size_t(op.level)];
  p.coarse = dev.levels[size_t(std::min(op.level + 1, last))];
  p.op = op;
  const glsl::PlateLevelDesc& out = op.kind == PLATE_OP_RESTRICT ? p.coarse : p.fine;
  cmd.dispatch(level(op.kind), dev.level_set, p, uint32_t(out.nx), uint32_t(out.ny));
  cmd.barrier();
}

double PlateSolver::time_operation(int kind, int level, int count) {
  if (!dev_) throw std::logic_error("PlateSolver: nothing solved yet");
  const int last = int(dev_->levels.size()) - 1;
  level = std::clamp(level, 0, kind == PLATE_OP_RESTRICT || kind == PLATE_OP_PROLONG ? last - 1 : last);
  Commands cmd(ctx_);
  for (int k = 0; k < count; ++k) record_op(cmd, PlateOp{kind, level, k % 2, 1 - k % 2, 0, 0.0f, 0.0f, 0});
  const auto t0 = std::chrono::steady_clock::now();
  cmd.submit_and_wait();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / count;
}

}  // namespace rw::gpu
