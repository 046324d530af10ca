#include "rtgs/modules/wsu.hpp"

namespace rtgs::modules {

WorkloadSchedulingUnit::WorkloadSchedulingUnit(sc_core::sc_module_name name) : sc_module(name), sig_tables("tables") {}

WorkloadSchedulingUnit::Pairs WorkloadSchedulingUnit::pairs(uint32_t subtile) const {
  auto it = tables_.find(subtile);
  if (it != tables_.end()) {
    ++stats.subtiles_with_table;
    return it->second;
  }
  ++stats.subtiles_default;
  Pairs p{};
  for (uint8_t k = 0; k < 8; ++k) p[k] = {uint8_t(2 * k), uint8_t(2 * k + 1)};
  return p;
}

void WorkloadSchedulingUnit::record(uint32_t subtile, const std::array<uint8_t, 16>& order) {
  // FIFO: the first 8 to finish (light); LIFO: the last 8 (heavy). Popping both together
  // pairs the lightest with the heaviest, the second lightest with the second heaviest, ...
  Pairs p{};
  for (int k = 0; k < 8; ++k) p[size_t(k)] = {order[size_t(k)], order[size_t(15 - k)]};
  tables_[subtile] = p;
  ++stats.tables_written;
  sig_tables.write(uint32_t(stats.tables_written));
}

}  // namespace rtgs::modules
