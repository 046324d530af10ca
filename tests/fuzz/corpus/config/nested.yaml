re:
  count: 8
  alpha_cycles: 10
l2.ways: 8
tech:
  gmu: off
algo:
  prune_scope: tracking
dram.peak_gbps: 51.2
