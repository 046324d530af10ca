// Gradient Merging Unit (paper Sec. "Gradient Merging Unit"; Step 4 pixel -> tile-level
// gradient aggregation): a Benes network clusters the gradients of the same Gaussian coming
// from its 4 Rendering Engines, a reduction tree with bypass links sums each cluster, and a
// stage queue feeds the Stage Buffer. With tech.gmu off the same work is done by atomic adds
// to the L2 (the GPU baseline).
#pragma once

#include <cstdint>

#include <systemc>

namespace rtgs::modules {

class GradientMergingUnit : public sc_core::sc_module {
 public:
  sc_core::sc_signal<uint32_t> sig_merges;  ///< merged gradients emitted (cumulative, low 32 bits)

  GradientMergingUnit(sc_core::sc_module_name name, int index);
  int index() const { return index_; }

  struct Stats {
    uint64_t subtiles = 0, gradients_in = 0, merged_out = 0, busy_cycles = 0;
    uint64_t atomic_ops = 0, conflict_stalls_avoided = 0;
  };
  Stats stats;
  void account(uint64_t gradients_in, uint64_t merged_out, uint64_t busy_cycles, uint64_t atomic_ops,
               uint64_t conflicts_avoided);

 private:
  int index_;
};

}  // namespace rtgs::modules
