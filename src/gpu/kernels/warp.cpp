#include "gpu/kernels/warp.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "gpu/buffer.h"
#include "gpu/commands.h"
#include "gpu/context.h"
#include "gpu/vk_error.h"
#include "io/user_error.h"
#include "warp.spv.h"
#include "warp_sampled.spv.h"
#include "warp_params.h"

namespace rw::gpu {

namespace {

// 16×16 = 256 invocations; on lavapipe the workgroup shape hardly matters for this
// memory-bound kernel, and 256 is a safe size on every desktop GPU.
constexpr uint32_t kLocal = 16;

struct Band {
  int out_y0, out_rows;     // output rows
  int in_y0, in_rows;       // source rows they sample
  int grid_j0, grid_rows;   // grid rows they interpolate
};

// Grid rows that output rows [y0, y1) interpolate between, and the source rows their
// displacements reach (one row of slack each side for float rounding).
Band band_for(const Field& f, int in_h, int y0, int y1) {
  Band b{y0, y1 - y0, 0, 0, 0, 0};
  const double g0 = std::clamp((y0 - f.origin_y) / f.step, 0.0, double(f.ny - 1));
  const double g1 = std::clamp((y1 - 1 - f.origin_y) / f.step, 0.0, double(f.ny - 1));
  b.grid_j0 = std::max(0, int(std::floor(g0)) - 1);
  const int grid_j1 = std::min(f.ny - 1, int(std::ceil(g1)) + 1);
  b.grid_rows = grid_j1 - b.grid_j0 + 1;
  float lo = 0, hi = 0;
  for (int j = b.grid_j0; j <= grid_j1; ++j)
    for (int i = 0; i < f.nx; ++i) {
      lo = std::min(lo, f.at(i, j).y);
      hi = std::max(hi, f.at(i, j).y);
    }
  b.in_y0 = std::clamp(int(std::floor(y0 + lo)) - 1, 0, in_h - 1);
  const int in_y1 = std::clamp(int(std::ceil(y1 - 1 + hi)) + 2, 0, in_h - 1);
  b.in_rows = in_y1 - b.in_y0 + 1;
  return b;
}

}  // namespace

WarpKernel::WarpKernel(const Context& ctx, WarpSource source)
    : ctx_(ctx),
      source_(source),
      pipeline_(ctx, source == WarpSource::StorageBuffer
                         ? PipelineDesc{"warp", warp_spv, 3, sizeof(glsl::WarpParams), kLocal, kLocal, 1, {}}
                         : PipelineDesc{"warp_sampled", warp_sampled_spv, 2, sizeof(glsl::WarpParams), kLocal, kLocal,
                                        1, {}, 1}) {}

Image WarpKernel::run(const Image& in, const Field& field, int out_w, int out_h, uint64_t max_buffer_bytes) {
  Image out;
  out.width = out_w;
  out.height = out_h;
  run(in, field, out, max_buffer_bytes);
  return out;
}

void WarpKernel::run(const Image& in, const Field& field, Image& out, uint64_t max_buffer_bytes) {
  run_bands(in, field, out.width, out.height, max_buffer_bytes, &out);
}

const Buffer& WarpKernel::run_on_device(const Image& in, const Field& field, int out_w, int out_h) {
  run_bands(in, field, out_w, out_h, 0, nullptr);
  return dst_;
}

void WarpKernel::run_bands(const Image& in, const Field& field, int out_w, int out_h, uint64_t max_buffer_bytes,
                           Image* out) {
  const uint64_t limit = ctx_.properties().limits.maxStorageBufferRange;
  const uint32_t max_side = ctx_.properties().limits.maxImageDimension2D;
  if (source_ == WarpSource::SampledImage && uint32_t(in.width) > max_side)
    throw UserError("warp: the image is " + std::to_string(in.width) + " px wide, over the device's " +
                    std::to_string(max_side) + " for a sampled image");
  uint64_t budget = max_buffer_bytes ? std::min<uint64_t>(max_buffer_bytes, limit) : limit;
  if (memory_budget_) budget = std::min(budget, memory_budget_);
  const uint64_t in_row = uint64_t(in.width) * 4, out_row = uint64_t(out_w) * 4, grid_row = uint64_t(field.nx) * 8;
  const bool sampled = source_ == WarpSource::SampledImage;

  // Cuts the output into bands greedily, each as tall as `budget` allows; false when one row
  // does not fit.
  std::vector<Band> bands;
  const auto cut = [&](uint64_t bytes) {
    const auto fits = [&](const Band& b) {
      return uint64_t(b.out_rows) * out_row <= bytes && uint64_t(b.in_rows) * in_row <= bytes &&
             uint64_t(b.grid_rows) * grid_row <= bytes && (!sampled || uint32_t(b.in_rows) <= max_side);
    };
    bands.clear();
    for (int y0 = 0; y0 < out_h;) {
      int rows = int(std::min<uint64_t>(out_h - y0, std::max<uint64_t>(1, bytes / out_row)));
      Band b = band_for(field, in.height, y0, y0 + rows);
      while (!fits(b) && rows > 1) {
        rows = (rows + 1) / 2;
        b = band_for(field, in.height, y0, y0 + rows);
      }
      if (!fits(b)) return false;
      bands.push_back(b);
      y0 += rows;
    }
    return true;
  };
  if (!cut(budget))
    throw UserError("warp: one output row reaches more source rows than fit in " + std::to_string(budget) +
                    " bytes; the displacement field is too wild for tiling");
  if (!out && bands.size() > 1)
    throw UserError("warp: a " + std::to_string(out_w) + "x" + std::to_string(out_h) +
                    " output does not fit one device buffer; it can only be warped to the host, in bands");

  // The buffers for the largest band. Where the device has no memory left for them, the bands
  // are cut smaller (each buffer at most half the largest that failed) down to one output row.
  for (;;) {
    uint64_t in_bytes = 0, out_bytes = 0, grid_bytes = 0;
    int in_rows_max = 0;
    for (const Band& b : bands) {
      in_bytes = std::max(in_bytes, uint64_t(b.in_rows) * in_row);
      out_bytes = std::max(out_bytes, uint64_t(b.out_rows) * out_row);
      grid_bytes = std::max(grid_bytes, uint64_t(b.grid_rows) * grid_row);
      in_rows_max = std::max(in_rows_max, b.in_rows);
    }
    try {
      bool grew = grid_.size() < grid_bytes || dst_.size() < out_bytes;
      if (sampled && (image_.width() != uint32_t(in.width) || image_.height() < uint32_t(in_rows_max))) {
        set_ = DescriptorSet{};
        image_ = SampledImage{};
        image_ = SampledImage(ctx_, uint32_t(in.width), uint32_t(in_rows_max));
        grew = true;
      }
      if (!sampled) {
        grew = grew || src_.size() < in_bytes;
        reserve(src_, in_bytes);
      }
      reserve(grid_, grid_bytes);
      reserve(dst_, out_bytes);
      if (grew || !set_.handle())
        set_ = sampled ? pipeline_.bind({&image_, &grid_, &dst_}) : pipeline_.bind({&src_, &grid_, &dst_});
      break;
    } catch (const VkError& e) {
      if (e.result() != VK_ERROR_OUT_OF_DEVICE_MEMORY) throw;
      set_ = DescriptorSet{};
      src_ = Buffer{};
      grid_ = Buffer{};
      dst_ = Buffer{};
      image_ = SampledImage{};
      const uint64_t need = in_bytes + grid_bytes + out_bytes;
      const std::string what = "warp: out of device memory for the " + std::to_string(need / 1024) + " KiB of " +
                               std::to_string(out_w) + "x" + std::to_string(out_h) + " output's buffers";
      if (!out) throw UserError(what + " (on the device it is warped in one band)");
      budget = std::max({in_bytes, grid_bytes, out_bytes}) / 2;
      if (!cut(budget)) throw UserError(what + ", even in bands of one output row");
      memory_budget_ = budget;
    }
  }
  tiles_ = int(bands.size());
  Buffer &grid = grid_, &dst = dst_;

  if (out) out->rgba.resize(size_t(out_w) * out_h * 4);
  for (const Band& b : bands) {
    if (sampled)
      image_.upload(ctx_, &in.rgba[size_t(b.in_y0) * in_row], uint32_t(b.in_rows));
    else
      src_.upload(ctx_, &in.rgba[size_t(b.in_y0) * in_row], uint64_t(b.in_rows) * in_row);
    grid.upload(ctx_, &field.d[size_t(b.grid_j0) * field.nx], uint64_t(b.grid_rows) * grid_row);
    glsl::WarpParams p{};
    p.out_w = out_w;
    p.out_h = out_h;
    p.out_y0 = b.out_y0;
    p.tile_h = b.out_rows;
    p.in_w = in.width;
    p.in_h = in.height;
    p.in_y0 = b.in_y0;
    p.in_rows = b.in_rows;
    p.grid_nx = field.nx;
    p.grid_ny = field.ny;
    p.grid_j0 = b.grid_j0;
    p.grid_rows = b.grid_rows;
    p.grid_ox = float(field.origin_x);
    p.grid_oy = float(field.origin_y);
    p.grid_step = float(field.step);
    Commands cmd(ctx_);
    cmd.dispatch(pipeline_, set_, p, uint32_t(out_w), uint32_t(b.out_rows));
    cmd.submit_and_wait();
    if (out) dst.download(ctx_, &out->rgba[size_t(b.out_y0) * out_row], uint64_t(b.out_rows) * out_row);
  }
}

void WarpKernel::reserve(Buffer& b, uint64_t bytes) {
  if (b.size() >= bytes) return;
  set_ = DescriptorSet{};
  b = Buffer{};  // freed before the larger one is made, so that both are never live at once
  b = Buffer(ctx_, bytes);
}

}  // namespace rw::gpu
