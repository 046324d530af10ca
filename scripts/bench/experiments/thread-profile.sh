#!/usr/bin/env bash
# scripts/bench/experiments/thread-profile.sh [--frames F] [--size WxH] [--hz N] [-- rtgs-vp options]
# Where the platform engine's host time goes (docs/results.md, "Simulation speed"): one platform
# run (default 4 frames at 160x120) under perf (cpu-clock samples with DWARF call graphs; needs
# perf, Debian package linux-perf), then each thread's share of the samples and the SystemC
# thread's time by part (the GSC's port process, the forward pass, each unit kind, the SM
# kernels, the scheduler; thread_profile.py lists the patterns). Options after -- go to rtgs-vp
# before `run` (e.g. -- --set re.fragment_rule=tile_list). Output in build/thread-profile/.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
source "$here/../../lib/common.sh"

frames=4 size=160x120 hz=150
extra=()
while [ "$#" -gt 0 ]; do
  case "$1" in
    --frames) frames="$2"; shift ;;
    --size) size="$2"; shift ;;
    --hz) hz="$2"; shift ;;
    --) shift; extra=("$@"); break ;;
    -h|--help) sed -n '2,8p' "$0"; exit 0 ;;
    *) die "unknown argument '$1' (see $0 --help)" ;;
  esac
  shift
done
[[ "$frames" =~ ^[1-9][0-9]*$ ]] || die "--frames must be a positive integer (got '$frames')"
[[ "$hz" =~ ^[1-9][0-9]*$ ]] || die "--hz must be a positive integer (got '$hz')"
command -v perf >/dev/null || die "perf is not installed (Debian: apt-get install linux-perf)"

ensure_packages
build_release_vp
out="$RTGS_BUILD/thread-profile"
rm -rf "$out"
mkdir -p "$out"
perf record -q -F "$hz" --call-graph dwarf,16384 -o "$out/perf.data" \
  "$VP" --quiet "${extra[@]}" run --engine platform --frames "$frames" --size "$size" --out "$out/run" \
  || die "the profiled run failed (perf and rtgs-vp output above)"
perf script -i "$out/perf.data" -F tid,ip,sym 2>/dev/null > "$out/samples.txt"
PY=python3
[ -x /usr/bin/python3 ] && PY=/usr/bin/python3
"$PY" "$here/thread_profile.py" < "$out/samples.txt" | tee "$out/profile.md"
