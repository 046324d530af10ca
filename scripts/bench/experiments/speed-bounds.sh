#!/usr/bin/env bash
# scripts/bench/experiments/speed-bounds.sh [--reps N] [--frames F] [--size WxH]
# How fast the platform engine could be at best (docs/results.md, "Simulation speed"): the speed
# group's run (12 frames, 160x120, default configuration) with
#   functional        the golden model alone (--engine functional)
#   platform          the platform engine as built
#   free-gsc          the platform engine with a Gaussian Sharing Cache that answers every unit
#                     request at its hit latency (no tags, no L2 or DRAM traffic behind it)
#   no-units          the platform engine with no unit simulation at all (SoC, driver, SM
#                     firmware and the golden arithmetic only): run --fast-forward on every frame
# free-gsc is an experiment, not a model: speed-bounds.patch, applied to a git worktree of HEAD
# under build/speed-bounds/ and built there (Release), switched on by RTGS_FREE_GSC. The
# configurations run alternately, N times each (default 3); the table shows medians and each
# one's ratio to the functional engine's median.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
source "$here/../../lib/common.sh"

reps=3 frames=12 size=160x120
while [ "$#" -gt 0 ]; do
  case "$1" in
    --reps) reps="$2"; shift ;;
    --frames) frames="$2"; shift ;;
    --size) size="$2"; shift ;;
    -h|--help) sed -n '2,14p' "$0"; exit 0 ;;
    *) die "unknown argument '$1' (see $0 --help)" ;;
  esac
  shift
done
[[ "$reps" =~ ^[1-9][0-9]*$ ]] || die "--reps must be a positive integer (got '$reps')"

ensure_packages
build_release_vp
base_vp="$VP"
work="$RTGS_BUILD/speed-bounds"
src="$work/src"
if [ -d "$src" ]; then git -C "$RTGS_ROOT" worktree remove --force "$src" >/dev/null 2>&1 || rm -rf "$src"; fi
git -C "$RTGS_ROOT" worktree prune
mkdir -p "$work"
git -C "$RTGS_ROOT" worktree add --detach "$src" HEAD >/dev/null
git -C "$src" apply "$here/speed-bounds.patch" || die "speed-bounds.patch does not apply to HEAD any more"
cmake -S "$src" -B "$work/build" -DCMAKE_PREFIX_PATH="$SYSTEMC_PREFIX" -DCMAKE_BUILD_TYPE=Release \
  -DRTGS_BUILD_TESTS=OFF >/dev/null || die "configure of the experiment build failed"
cmake --build "$work/build" -j "$RTGS_JOBS" --target rtgs-vp >&2 || die "experiment build failed"
exp_vp="$work/build/bin/rtgs-vp"

PY=python3
[ -x /usr/bin/python3 ] && PY=/usr/bin/python3
exec "$PY" - "$base_vp" "$exp_vp" "$work/runs" "$reps" "$frames" "$size" <<'EOF'
import json, os, subprocess, sys
base_vp, exp_vp, runs, reps, frames, size = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4]), sys.argv[5], sys.argv[6]
configs = [("functional", base_vp, "functional", {}, []), ("platform", base_vp, "platform", {}, []),
           ("free-gsc", exp_vp, "platform", {"RTGS_FREE_GSC": "1"}, []),
           ("no-units", base_vp, "platform", {}, ["--fast-forward", "100000000"])]
wall = {c[0]: [] for c in configs}
units = {c[0]: [] for c in configs}
for i in range(reps):
    for name, vp, engine, env, extra in configs:
        out = os.path.join(runs, f"{name}-{i}")
        cmd = [vp, "run", "--engine", engine, "--frames", frames, "--size", size, "--out", out, "-q", *extra]
        subprocess.run(cmd, check=True, env={**os.environ, **env}, stdout=subprocess.DEVNULL)
        h = json.load(open(os.path.join(out, "report.json")))["host"]
        wall[name].append(h["wall_s"])
        units[name].append(h["profile"].get("units", {}).get("s", 0.0))
        print(f"{name:10s} run {i}: {h['wall_s']:.2f} s", file=sys.stderr)
med = lambda xs: sorted(xs)[len(xs) // 2]
f = med(wall["functional"])
print(f"| configuration | host s (median of {reps}) | units s | vs functional |")
print("|---|---|---|---|")
for name, *_ in configs:
    print(f"| {name} | {med(wall[name]):.1f} | {med(units[name]):.1f} | {med(wall[name]) / f:.2f}x |")
json.dump({"frames": frames, "size": size, "reps": reps, "wall_s": wall, "units_s": units},
          open(os.path.join(runs, "..", "speed-bounds.json"), "w"), indent=2)
EOF
