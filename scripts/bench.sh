#!/usr/bin/env bash
# scripts/bench.sh [--quick] [--only GROUPS] [--accuracy-parts PARTS] [--resume]
# Benchmarks of rtgs-vp (not part of the test suite): simulation speed (platform vs functional
# engine, scaling with resolution and Gaussian count, per-unit host time, peak memory), modelled
# FPS/energy at the paper's resolutions for --hw rtgs / baseline / edge-gpu, the ablation in the
# paper's order, the analytic-estimate and GMU-vs-atomics cross-checks, and the accuracy cost of
# the algorithm. Installs what is missing, builds (Release), runs scripts/bench/bench.py.
#   default: bench/results/*.json, docs/img/*.png, docs/results.md (group times in its header:
#     speed 8 min, modelled 60, ablation 20, memory 7 once its maps are grown; growing a 100-frame
#     map is a one-off functional run per size, cached in build/bench-cache: at 1200x680 hours;
#     the accuracy group several hours, see below)
#   --quick: tiny inputs into build/bench-quick/ (a smoke test of the pipeline, ~1-2 minutes)
#   --only speed,scaling,modelled,memory,ablation,accuracy: rerun some groups, reuse the others' JSON
#   --accuracy-parts algo,caps,readings: parts of the accuracy group (algo: 5 seeds x 100 frames
#     at 320x240, baseline vs rtgs: one such run had not finished after 15 minutes here, so well
#     over an hour on 2 cores; caps and readings at 160x120: 12 and 44 minutes measured)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib/common.sh"

quick=()
pass=()
while [ "$#" -gt 0 ]; do
  case "$1" in
    --quick) quick=(--quick) ;;
    --only) pass+=(--only "$2"); shift ;;
    --accuracy-parts) pass+=(--accuracy-parts "$2"); shift ;;
    --resume) pass+=(--resume) ;;
    -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
    *) die "unknown argument '$1' (see scripts/bench.sh --help)" ;;
  esac
  shift
done

ensure_packages
build_release_vp
# Debian's interpreter, which sees python3-matplotlib (a python3 earlier on PATH may not).
PY=python3
[ -x /usr/bin/python3 ] && PY=/usr/bin/python3
if [ "${#quick[@]}" -gt 0 ]; then
  out="$RTGS_ROOT/build/bench-quick"
  exec "$PY" scripts/bench/bench.py --vp "$RTGS_BUILD_DIR/bin/rtgs-vp" --quick --results "$out/results" \
    --docs "$out/results.md" --plots "$out/img" "${pass[@]}"
fi
exec "$PY" scripts/bench/bench.py --vp "$RTGS_BUILD_DIR/bin/rtgs-vp" --results bench/results \
  --docs docs/results.md --plots docs/img "${pass[@]}"
