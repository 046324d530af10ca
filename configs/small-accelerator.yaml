# Example: a quarter-size RTGS (4 REs, 1 GMU, 4 PEs) on a narrower memory system.
# Use with: rtgs-vp --config configs/small-accelerator.yaml --dump-config
re:
  count: 4
wsu:
  count: 4
gmu:
  count: 1
pe:
  count: 4
dram:
  bus_bits: 64
  peak_gbps: 51.2
l2.size_kb: 1024
