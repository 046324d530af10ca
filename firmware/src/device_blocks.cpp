#include "rtgs/firmware/device_blocks.hpp"

#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

#include "rtgs/firmware/kernels.hpp"

namespace rtgs::firmware {

namespace {
uint64_t align64(uint64_t x) { return (x + 63) & ~uint64_t(63); }
}  // namespace

StatsLayout stats_layout(uint32_t records, uint32_t outputs, size_t n, int w, int h) {
  StatsLayout l;
  l.outputs = align64(kStatsRecordsOffset + uint64_t(records) * sizeof(IterationStats));
  uint64_t at = l.outputs;
  const uint64_t px = uint64_t(std::max(w, 0)) * uint64_t(std::max(h, 0));
  for (int b = 0; b < 5; ++b) {
    if (!(outputs & (1u << b))) continue;
    l.offset[size_t(b)] = at;
    at = align64(at + 4 * (b < 3 ? uint64_t(n) : px));
  }
  l.bytes = at;
  return l;
}

void parse_stats(const uint8_t* img, uint64_t bytes, FrameStats& out) {
  if (bytes < sizeof(StatsHeader)) throw std::runtime_error("statistics block smaller than its header");
  std::memcpy(&out.header, img, sizeof out.header);
  const StatsHeader& h = out.header;
  if (h.magic != kStatsMagic) throw std::runtime_error("statistics block: bad magic (the frame did not end?)");
  const StatsLayout l = stats_layout(h.records, h.outputs, h.gaussians, int(h.width), int(h.height));
  if (l.bytes > bytes || (h.outputs && l.outputs != h.outputs_offset))
    throw std::runtime_error(fmt::format("statistics block: {} records and outputs 0x{:x} need {} bytes, the block has {}",
                                         h.records, h.outputs, l.bytes, bytes));
  out.records.resize(h.records);
  if (h.records) std::memcpy(out.records.data(), img + kStatsRecordsOffset, h.records * sizeof(IterationStats));
  auto take = [&](auto& v, int bit, size_t count) {
    if (!(h.outputs & (1u << bit))) {
      v.clear();
      return;
    }
    v.resize(count);
    if (count) std::memcpy(v.data(), img + l.offset[size_t(bit)], count * 4);
  };
  const size_t px = size_t(h.width) * size_t(h.height);
  take(out.n_touched, 0, h.gaussians);
  take(out.radius, 1, h.gaussians);
  take(out.grad2d_norm, 2, h.gaussians);
  take(out.depth, 3, px);
  take(out.opacity, 4, px);
}

uint64_t optimizer_bytes(size_t n, int sh_degree, bool isotropic) {
  return kOptMomentsOffset + 2 * store_bytes(n, sh_degree, isotropic);
}

void serialize_optimizer_into(const golden::GaussianAdam<float>& adam, const golden::GaussianMap<float>& params,
                              uint8_t* dst, int threads) {
  OptimizerHeader h;
  h.gaussians = uint32_t(params.size());
  h.sh_degree = uint32_t(params.sh_degree);
  h.isotropic = params.isotropic ? 1u : 0u;
  h.initialized = adam.initialized() ? 1u : 0u;
  for (size_t g = 0; g < 6; ++g) {
    h.steps[g] = adam.steps()[g];
    h.lr[g] = adam.lrs()[g];
  }
  h.beta1 = adam.config().beta1;
  h.beta2 = adam.config().beta2;
  h.eps = adam.config().eps;
  std::memcpy(dst, &h, sizeof h);
  const uint64_t sb = store_bytes(params.size(), params.sh_degree, params.isotropic);
  if (adam.initialized()) {
    if (adam.size() != params.size() || adam.exp_avg().sh_degree != params.sh_degree ||
        adam.exp_avg().isotropic != params.isotropic)
      throw std::runtime_error(fmt::format("optimiser state of {} Gaussians for a map of {}", adam.size(), params.size()));
    serialize_store_into(adam.exp_avg(), dst + kOptMomentsOffset, threads);
    serialize_store_into(adam.exp_avg_sq(), dst + kOptMomentsOffset + sb, threads);
  } else {
    const auto zero = params.zeros_like();
    serialize_store_into(zero, dst + kOptMomentsOffset, threads);
    serialize_store_into(zero, dst + kOptMomentsOffset + sb, threads);
  }
}

void parse_optimizer_into(const uint8_t* img, uint64_t bytes, const golden::GaussianMap<float>& params,
                          golden::GaussianAdam<float>& adam, int threads) {
  if (bytes < sizeof(OptimizerHeader)) throw std::runtime_error("optimiser block smaller than its header");
  OptimizerHeader h;
  std::memcpy(&h, img, sizeof h);
  if (h.magic != kOptMagic || h.version != 1) throw std::runtime_error("optimiser block: bad magic or version");
  if (h.gaussians != params.size() || int(h.sh_degree) != params.sh_degree || (h.isotropic != 0) != params.isotropic)
    throw std::runtime_error(fmt::format("optimiser block holds {} Gaussians (SH degree {}, isotropic {}), the store {} "
                                         "(SH degree {}, isotropic {})",
                                         h.gaussians, h.sh_degree, h.isotropic, params.size(), params.sh_degree,
                                         params.isotropic ? 1 : 0));
  const uint64_t need = optimizer_bytes(params.size(), params.sh_degree, params.isotropic);
  if (need > bytes) throw std::runtime_error(fmt::format("optimiser block needs {} bytes, OPT_SIZE is {}", need, bytes));
  std::array<double, 6> lr{};
  std::array<long, 6> steps{};
  for (size_t g = 0; g < 6; ++g) {
    lr[g] = h.lr[g];
    steps[g] = long(h.steps[g]);
  }
  adam.restore(lr, steps, h.initialized != 0, h.beta1, h.beta2, h.eps);
  if (!h.initialized) return;
  const uint64_t sb = store_bytes(params.size(), params.sh_degree, params.isotropic);
  auto& m = adam.exp_avg_mut();
  auto& v = adam.exp_avg_sq_mut();
  m.sh_degree = v.sh_degree = params.sh_degree;
  m.isotropic = v.isotropic = params.isotropic;
  parse_store_into(img + kOptMomentsOffset, m, int64_t(params.size()), threads);
  parse_store_into(img + kOptMomentsOffset + sb, v, int64_t(params.size()), threads);
}

OptimizerLayout optimizer_layout(size_t n, int sh_degree, bool isotropic) {
  const StoreLayout s = store_layout(n, sh_degree, isotropic);
  OptimizerLayout l;
  l.elem_bytes = s.elem_bytes;
  for (uint64_t a : s.arrays) {
    l.m_arrays.push_back(kOptMomentsOffset + a);
    l.v_arrays.push_back(kOptMomentsOffset + s.bytes + a);
  }
  l.bytes = kOptMomentsOffset + 2 * s.bytes;
  return l;
}

}  // namespace rtgs::firmware
