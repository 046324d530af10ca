#include "rtgs/modules/gmu.hpp"

namespace rtgs::modules {

GradientMergingUnit::GradientMergingUnit(sc_core::sc_module_name name, int index)
    : sc_module(name), sig_merges("merges"), index_(index) {}

void GradientMergingUnit::account(uint64_t gradients_in, uint64_t merged_out, uint64_t busy_cycles,
                                  uint64_t atomic_ops, uint64_t conflicts_avoided) {
  ++stats.subtiles;
  stats.gradients_in += gradients_in;
  stats.merged_out += merged_out;
  stats.busy_cycles += busy_cycles;
  stats.atomic_ops += atomic_ops;
  stats.conflict_stalls_avoided += conflicts_avoided;
  sig_merges.write(uint32_t(stats.merged_out));
}

}  // namespace rtgs::modules
