#!/usr/bin/env bash
# run_firmware.sh VP PLUGINDIR OUT: `run --firmware`: examples/firmware's own_loop runs Steps 1-2
# and the keyframe insertion of a SLAM run (--algo baseline: the SLAM result, trajectory and map,
# is the built-in firmware's bit for bit, its own kernels add SM time, report.json names it),
# and with adaptive pruning on its own pruning; a plug-in's bad insertion stops the run naming
# it; runs a plug-in cannot serve are refused before they start (exit 2).
set -u
vp="$1"; dir="$2"; out="$3"
rm -rf "$out"; mkdir -p "$out"
fail() { echo "FAIL: $*"; exit 1; }
args=(--quiet --algo baseline --set slam.init_iters=5 --set slam.tracking_iters=4 --set slam.mapping_iters=2 run --frames 3 --size 64x48)
"$vp" "${args[@]}" --out "$out/builtin" || fail "built-in run"
"$vp" "${args[@]}" --out "$out/plugin" --firmware "$dir/libown_loop.so" || fail "run with the plug-in"
for f in trajectory.txt map.ply; do cmp "$out/builtin/$f" "$out/plugin/$f" || fail "$f differs with the plug-in"; done
python3 - "$out/plugin/report.json" "$out/builtin/report.json" <<'PY' || exit 1
import json, sys
p, b = (json.load(open(x)) for x in sys.argv[1:3])
assert "libown_loop.so" in p["firmware"] and b["firmware"] == "built-in", (p["firmware"], b["firmware"])
# The plug-in's bookkeeping kernels (250 ns per Steps 1-2, 500 per insertion) are SM time the
# built-in has not.
ns_p, ns_b = (sum(f["sm_ns"] for f in r["frames"]) for r in (p, b))
assert ns_p > ns_b, f"SM time with the plug-in {ns_p} ns, built-in {ns_b} ns"
print(f"ok: SM time {ns_b} -> {ns_p} ns over {len(p['frames'])} frames (the plug-in's own kernel)")
PY
expect2() {  # expect2 REGEX ARGS...: refused before the run, exit 2, nothing written
  local regex="$1"; shift
  "$vp" "$@" > "$out/bad.txt" 2>&1; local rc=$?
  [ $rc = 2 ] || fail "expected exit 2, got $rc: $(cat "$out/bad.txt")"
  grep -Eq -- "$regex" "$out/bad.txt" || fail "message does not match /$regex/: $(cat "$out/bad.txt")"
  echo "ok: $(head -1 "$out/bad.txt")"
}
# A plug-in whose insertion leaves junk: the run stops with an error naming it.
"$vp" "${args[@]}" --out "$out/bad-insert" --firmware "$dir/libbad_insert.so" > "$out/bad-insert.txt" 2>&1
rc=$?
[ $rc = 1 ] || fail "bad_insert: expected exit 1, got $rc: $(tail -3 "$out/bad-insert.txt")"
grep -q "firmware plug-in 'bad_insert' .*insert left no Gaussian store" "$out/bad-insert.txt" ||
  fail "the failure does not name the plug-in's insertion: $(tail -3 "$out/bad-insert.txt")"
echo "ok: $(grep -o "Gaussian insertion (firmware plug-in 'bad_insert'.*" "$out/bad-insert.txt" | head -1 | cut -c1-160)"
# With adaptive pruning on (the default --algo rtgs) the pruning is the plug-in's: own_loop masks
# the lowest-scoring 5 % of each tracking frame's Gaussians after its first iteration.
"$vp" --quiet --set slam.init_iters=5 --set slam.tracking_iters=6 --set slam.mapping_iters=2 run --frames 4 --size 64x48 \
  --out "$out/prune" --firmware "$dir/libown_loop.so" || fail "run with the plug-in's pruning"
python3 - "$out/prune/report.json" <<'PY' || exit 1
import json, sys
r = json.load(open(sys.argv[1]))
pruned = [f["pruned"] for f in r["frames"]]
track = [f for f in r["frames"] if not f["keyframe"]]
assert track and all(f["pruned"] > 0 for f in track), f"the plug-in pruned nothing on tracking frames: {pruned}"
print(f"ok: the plug-in's pruning: {pruned} Gaussians per frame")
PY
expect2 "has no prune callback, and adaptive pruning is on" --quiet run --frames 1 --out "$out/x" --firmware "$dir/libbad_insert.so"
expect2 "needs --engine platform" --quiet --algo baseline run --engine functional --frames 1 --out "$out/x" --firmware "$dir/libown_loop.so"
expect2 "tech.offload=false" --quiet --algo baseline --hw edge-gpu run --frames 1 --out "$out/x" --firmware "$dir/libown_loop.so"
expect2 "has no preprocess callback" --quiet --algo baseline run --frames 1 --out "$out/x" --firmware "$dir/liblazy.so"
expect2 "built for firmware ABI version 99" --quiet --algo baseline run --frames 1 --out "$out/x" --firmware "$dir/libwrong_abi.so"
[ ! -e "$out/x" ] || fail "a refused run wrote its output folder"
echo "ok: run --firmware"
