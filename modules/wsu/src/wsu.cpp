#include "rtgs/modules/wsu.hpp"

namespace rtgs::modules {

WorkloadSchedulingUnit::WorkloadSchedulingUnit(sc_core::sc_module_name name) : sc_module(name), sig_tables("tables") {}

void WorkloadSchedulingUnit::account(uint64_t tables, uint64_t served_table, uint64_t served_default) {
  stats.tables_written += tables;
  stats.subtiles_with_table += served_table;
  stats.subtiles_default += served_default;
  sig_tables.write(uint32_t(stats.tables_written));
}

}  // namespace rtgs::modules
