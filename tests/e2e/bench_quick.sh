#!/usr/bin/env bash
# bench_quick.sh VP SRC OUT: the benchmark pipeline (scripts/bench/bench.py --quick) on tiny
# inputs end to end: every group runs, the JSON, the plots and the results page are written.
set -eu
vp="$1"; src="$2"; out="$3"
PY=python3
[ -x /usr/bin/python3 ] && PY=/usr/bin/python3
rm -rf "$out"
"$PY" "$src/scripts/bench/bench.py" --vp "$vp" --quick --results "$out/results" --docs "$out/results.md" --plots "$out/img"
for g in speed scaling modelled ablation accuracy meta; do [ -s "$out/results/$g.json" ] || { echo "missing $g.json"; exit 1; }; done
for p in sim_scaling modelled_fps ablation ate_vs_prune_cap; do [ -s "$out/img/$p.png" ] || { echo "missing $p.png"; exit 1; }; done
for h in "Simulation speed" "Host time vs resolution" "Modelled FPS" "analytic estimate" "GMU vs atomics" "Ablation" "Accuracy cost"; do
  grep -q "$h" "$out/results.md" || { echo "results.md lacks '$h'"; exit 1; }
done
echo "bench quick ok"
