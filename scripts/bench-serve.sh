#!/usr/bin/env bash
# bench-serve.sh [--frames N] [--size WxH] [--gaussians N] [--runs R]: what the
# driver as its own process costs. Runs examples/client's demo application R times each way,
# alternated: in-process (demo_inprocess: elaboration + the frames) and through `rtgs-vp serve`
# (the server's whole life: elaboration, the client's frames, exit). Prints the wall times, the
# ratio and checks that both printed the same lines. Issue 27's must-hold: ratio <= 1.5 on a
# 12-frame 160x120 run (the default). A benchmark: never part of the test suite.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib/common.sh"
frames=12 size=160x120 gaussians=20000 runs=3 extra=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --frames) frames="$2"; shift 2 ;;
    --size) size="$2"; shift 2 ;;
    --gaussians) gaussians="$2"; shift 2 ;;
    --runs) runs="$2"; shift 2 ;;
    --irq) extra+=(--irq); shift ;;
    *) echo "bench-serve.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
build_release_vp  # build/release (Release, no tests): rtgs-vp and the demo programs
bin="$(dirname "$VP")"
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
args=(--frames "$frames" --size "$size" --gaussians "$gaussians" "${extra[@]}")
now() { date +%s.%N; }
declare -a tin tsv
for r in $(seq "$runs"); do
  t0=$(now); "$bin/rtgs-demo-inprocess" "${args[@]}" > "$tmp/in.txt"; t1=$(now)
  tin+=("$(echo "$t1 - $t0" | bc)")
  t0=$(now)
  "$bin/rtgs-vp" serve --socket "$tmp/s.sock" --clients 1 > "$tmp/serve.txt" 2>&1 &
  srv=$!
  until [[ -S "$tmp/s.sock" ]]; do sleep 0.005; done
  "$bin/rtgs-demo-client" "$tmp/s.sock" "${args[@]}" > "$tmp/cl.txt"
  wait "$srv"; t1=$(now)
  tsv+=("$(echo "$t1 - $t0" | bc)")
  cmp -s "$tmp/in.txt" "$tmp/cl.txt" || { echo "run $r: serve and in-process printed different lines" >&2; exit 1; }
  echo "run $r: in-process $(printf %.3f "${tin[-1]}") s, serve $(printf %.3f "${tsv[-1]}") s"
done
requests=$(sed -n 's/.*bye after \([0-9]*\) requests.*/\1/p' "$tmp/serve.txt")
python3 - "${tin[*]}" "${tsv[*]}" "$requests" "${args[*]}" <<'PY'
import statistics, sys
a = [float(x) for x in sys.argv[1].split()]; b = [float(x) for x in sys.argv[2].split()]
ma, mb = statistics.median(a), statistics.median(b)
print(f"demo {sys.argv[4]}: {sys.argv[3]} wire requests")
print(f"median in-process {ma:.3f} s, serve {mb:.3f} s: ratio {mb / ma:.2f} (must hold <= 1.5)")
PY
tail -1 "$tmp/cl.txt"
