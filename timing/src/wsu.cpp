// WSU pairing tables (see wsu.hpp).
#include "rtgs/timing/wsu.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>

#include "rtgs/common/config.hpp"

namespace rtgs::timing {

WsuParams WsuParams::from_config(const Config& cfg) {
  WsuParams p;
  p.fifo_depth = cfg.wsu.fifo_depth;
  p.lifo_depth = cfg.wsu.lifo_depth;
  return p;
}

namespace {
template <class K>
std::vector<int> order_by(const std::vector<K>& key) {
  std::vector<int> ids(key.size());
  std::iota(ids.begin(), ids.end(), 0);
  std::stable_sort(ids.begin(), ids.end(),
                   [&](int x, int y) { return key[static_cast<size_t>(x)] < key[static_cast<size_t>(y)]; });
  return ids;
}
}  // namespace

std::vector<int> completion_order(const std::vector<std::uint32_t>& key) { return order_by(key); }
std::vector<int> completion_order(const std::vector<Cycles>& key) { return order_by(key); }

namespace {
// The FIFO/LIFO pairing of order[0..n) into t (its capacity is reused).
void fill_pairing(const int* order, int n, const WsuParams& p, Pairing& t, bool validate = true) {
  const int light = n / 2;      // FIFO
  const int heavy = n - light;  // LIFO
  if (light > p.fifo_depth || heavy > p.lifo_depth)
    throw std::invalid_argument("WSU: FIFO/LIFO too shallow for the subtile's pixel count");
  // FIFO holds order[0..light) (pops oldest first), LIFO holds order[light..n) (pops newest first).
  t.clear();
  t.reserve(static_cast<size_t>(heavy));
  for (int i = 0; i < light; ++i) t.push_back({order[i], order[n - 1 - i]});
  if (heavy > light) t.push_back({order[light], kNoPixel});
  if (validate) validate_pairing(t, n);  // also rejects a non-permutation
}
}  // namespace

Pairing pairing_from_completion_order(const std::vector<int>& order, const WsuParams& p) {
  Pairing t;
  fill_pairing(order.data(), static_cast<int>(order.size()), p, t);
  return t;
}

void Wsu::record(std::uint32_t subtile, const std::vector<int>& order) {
  fill_pairing(order.data(), static_cast<int>(order.size()), p_, scratch_);
  slot(subtile).swap(scratch_);  // a table is replaced only by a valid one
  ++c_.tables_written;
}

void Wsu::record_completion(std::uint32_t subtile, const std::vector<std::uint32_t>& key) {
  // completion_order(key) without allocating: a stable insertion sort (a subtile has 16 pixels
  // by default, at most 256).
  const size_t n = key.size();
  order_.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const std::uint32_t k = key[i];
    size_t j = i;
    for (; j > 0 && key[static_cast<size_t>(order_[j - 1])] > k; --j) order_[j] = order_[j - 1];
    order_[j] = static_cast<int>(i);
  }
  fill_pairing(order_.data(), static_cast<int>(n), p_, scratch_, /*validate=*/false);  // a permutation by construction
  slot(subtile).swap(scratch_);
  ++c_.tables_written;
}

Pairing& Wsu::slot(std::uint32_t subtile) {
  if (subtile >= has_.size()) {
    has_.resize(size_t(subtile) + 1, 0);
    tables_.resize(size_t(subtile) + 1);
  }
  if (!has_[subtile]) {
    has_[subtile] = 1;
    ++count_;
  }
  return tables_[subtile];
}

const Pairing& Wsu::pairs(std::uint32_t subtile, int n_pixels) {
  if (const Pairing* t = table(subtile)) {
    int covered = 0;
    for (const auto& pp : *t) covered += pp.b == kNoPixel ? 1 : 2;
    if (covered == n_pixels) {
      ++c_.served_table;
      c_.pairs_used += t->size();
      return *t;
    }
  }
  ++c_.served_default;
  if (default_n_ != n_pixels) {
    default_ = default_pairing(n_pixels);
    default_n_ = n_pixels;
  }
  return default_;
}

const Pairing* Wsu::table(std::uint32_t subtile) const {
  return subtile < has_.size() && has_[subtile] ? &tables_[subtile] : nullptr;
}

}  // namespace rtgs::timing
