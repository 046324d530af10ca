// LPDDR5 timing (see lpddr5.hpp).
#include "rtgs/platform/lpddr5.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "rtgs/common/config.hpp"

namespace rtgs::platform {

Lpddr5Params Lpddr5Params::from_config(const Config& cfg) {
  const auto& d = cfg.dram;
  Lpddr5Params p;
  p.channels = d.bus_bits / 16;  // x16 channels
  p.bank_groups = d.bank_groups;
  p.banks_per_group = d.banks / d.bank_groups;
  p.burst_bytes = uint32_t(d.burst_bytes);
  p.row_bytes = uint32_t(d.row_bytes);
  p.interleave = uint32_t(d.interleave_bytes);
  // The data bus: the configured peak over the channels (the paper's 104 GB/s over 8 x16
  // channels: 2.46 ns per 32-byte burst, LPDDR5-6400's 2 nCK are 2.5 ns).
  p.t_burst = double(p.channels) * double(d.burst_bytes) / d.peak_gbps;
  p.tCCD_L = d.tccd_l_ns;
  p.tRCD = d.trcd_ns;
  p.tRP = d.trp_ns;
  p.tRAS = d.tras_ns;
  p.tWR = d.twr_ns;
  p.RL = d.rl_ns;
  p.WL = d.wl_ns;
  p.tRRD = d.trrd_ns;
  p.tFAW = d.tfaw_ns;
  p.tWTR = d.twtr_ns;
  p.tRTW = d.trtw_ns;
  p.tREFI = d.trefi_ns;
  p.tRFC = d.trfc_ns;
  p.controller = d.controller_ns;
  return p;
}

Lpddr5::Lpddr5(const Lpddr5Params& p) : p_(p) {
  if (p.channels < 1 || p.bank_groups < 1 || p.banks_per_group < 1 || p.burst_bytes == 0 || p.interleave == 0 ||
      p.row_bytes < p.burst_bytes || p.interleave % p.burst_bytes != 0)
    throw std::invalid_argument("lpddr5: inconsistent geometry");
  ch_.resize(size_t(p.channels));
  for (auto& c : ch_) c.banks.resize(size_t(p.bank_groups * p.banks_per_group));
}

double Lpddr5::bus_free() const {
  double t = 0;
  for (const auto& c : ch_) t = std::max(t, c.bus_free);
  return t;
}

double Lpddr5::activate(Channel& ch, Bank& b, int64_t row, double t) {
  double act = t;
  if (b.row >= 0) act = std::max({t, b.act + p_.tRAS, b.wr_end + p_.tWR}) + p_.tRP;  // precharge the open row
  const int newest = (ch.act_head + 3) & 3;
  act = std::max({act, ch.acts[size_t(newest)] + p_.tRRD, ch.acts[size_t(ch.act_head)] + p_.tFAW});
  ch.acts[size_t(ch.act_head)] = act;
  ch.act_head = (ch.act_head + 1) & 3;
  b.row = row;
  b.act = act;
  b.ready = act + p_.tRCD;
  ++s_.activates;
  return b.ready;
}

double Lpddr5::run(Channel& ch, bool write, uint64_t b0, uint64_t n, double t, uint64_t weight) {
  // Refresh: rows are closed by every refresh since the channel's last access; a request that
  // arrives during one waits for its end.
  const int64_t epoch = int64_t(std::floor(t / p_.tREFI));
  if (epoch > ch.refresh_epoch) {
    for (auto& b : ch.banks) b.row = -1;
    s_.refreshes += uint64_t(epoch - ch.refresh_epoch);
    ch.refresh_epoch = epoch;
  }
  if (t - double(epoch) * p_.tREFI < p_.tRFC) t = double(epoch) * p_.tREFI + p_.tRFC;
  double col_min = t;
  if (ch.any && ch.last_write != write) {  // bus turnaround
    col_min = std::max(col_min, write ? ch.last_col + p_.tRTW : ch.last_data_end + p_.tWTR);
    ++s_.turnarounds;
  }
  const uint64_t G = uint64_t(p_.bank_groups), bpr = p_.row_bytes / p_.burst_bytes, window = G * bpr;
  const double lat = write ? p_.WL : p_.RL;
  double cur = ch.bus_free;
  for (uint64_t b = b0, end = b0 + n; b < end;) {
    const uint64_t w_end = std::min(end, (b / window + 1) * window);
    const uint64_t cg = b / G;
    const uint64_t bank_in_bg = (cg / bpr) % uint64_t(p_.banks_per_group);
    const auto row = int64_t((cg / bpr) / uint64_t(p_.banks_per_group));
    const uint64_t touched = std::min<uint64_t>(G, w_end - b);
    double ready = col_min;
    for (uint64_t j = 0; j < touched; ++j) {
      Bank& k = ch.banks[size_t(((b + j) % G) * uint64_t(p_.banks_per_group) + bank_in_bg)];
      if (k.row == row) {
        ++s_.row_hits;
        ready = std::max(ready, k.ready);
      } else {
        ++s_.row_misses;
        ready = std::max(ready, activate(ch, k, row, col_min));
      }
    }
    // Data: after the latency from the first column command, one burst per tCCD_S (the bursts
    // rotate over the bank groups); a single burst to one bank group at most one per tCCD_L.
    const uint64_t bursts = (w_end - b) * weight;
    double start = std::max(cur, ready + lat);
    if (touched == 1 && ch.any && ch.last_col + p_.tCCD_L > ready) start = std::max(start, ch.last_col + p_.tCCD_L + lat);
    double data_end = start + double(bursts) * p_.t_burst;
    // Refreshes falling inside the transfer stop the bus for tRFC each.
    const int64_t crossed = int64_t(std::floor(data_end / p_.tREFI)) - int64_t(std::floor(start / p_.tREFI));
    if (crossed > 0) {
      data_end += double(crossed) * p_.tRFC;
      s_.refreshes += uint64_t(crossed);
      ch.refresh_epoch = int64_t(std::floor(data_end / p_.tREFI));
    }
    for (uint64_t j = 0; j < touched; ++j) {
      Bank& k = ch.banks[size_t(((b + j) % G) * uint64_t(p_.banks_per_group) + bank_in_bg)];
      k.ready = std::max(k.ready, data_end - lat);
      if (write) k.wr_end = data_end;
    }
    ch.last_col = data_end - lat - p_.t_burst;
    ch.last_data_end = data_end;
    cur = data_end;
    b = w_end;
  }
  ch.bus_free = cur;
  ch.last_write = write;
  ch.any = true;
  return cur;
}

double Lpddr5::access(bool write, uint64_t addr, uint64_t bytes, double arrival, uint64_t weight) {
  if (bytes == 0) return arrival;
  const double t = arrival + p_.controller;
  const uint64_t I = p_.interleave, C = uint64_t(p_.channels), B = p_.burst_bytes;
  const uint64_t k0 = addr / I, k1 = (addr + bytes - 1) / I;
  auto local = [&](uint64_t a) { return (a / I / C) * I + a % I; };
  double done = t;
  for (uint64_t c = 0; c < C; ++c) {
    // This channel's interleave chunks of the request form one run of channel-local addresses.
    const uint64_t kf = k0 + (c + C - k0 % C) % C;
    if (kf > k1) continue;
    const uint64_t kl = k1 - (k1 % C + C - c) % C;
    const uint64_t l0 = kf == k0 ? local(addr) : local(kf * I);
    const uint64_t l1 = (kl == k1 ? local(addr + bytes - 1) : local(kl * I + I - 1)) + 1;
    const uint64_t b0 = l0 / B, b1 = (l1 - 1) / B + 1;
    done = std::max(done, run(ch_[size_t(c)], write, b0, b1 - b0, t, weight));
  }
  return done;
}

}  // namespace rtgs::platform
