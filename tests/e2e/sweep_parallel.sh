#!/usr/bin/env bash
# sweep_parallel.sh VP OUTDIR: a 4-point grid (GMU on/off x a flag timeout that makes two points
# fail) through GNU parallel: sweep.csv has one row per point with the axes, the summary keys,
# status and error; pareto.png and sweep.html are written; the sweep exits 1 (failed points) but
# keeps the others; a second run skips the finished points and leaves their outputs alone.
set -eu
vp="$1"; out="$2"
rm -rf "$out"; mkdir -p "$out"
cat >"$out/grid.yaml" <<'YAML'
run: [--frames, 2, --size, 32x24, --set, slam.init_iters=10, --set, slam.tracking_iters=5, --set, slam.mapping_iters=3]
set:
  tech.gmu: [true, false]
  sim.flag_timeout_us: [100000, 0.001]   # 1 ns: the flags cannot come in time
YAML
set +e
"$vp" sweep --grid "$out/grid.yaml" --out "$out/s" --jobs 2 >"$out/first.log" 2>&1
rc=$?
set -e
[ "$rc" = 1 ] || { echo "expected exit 1 (two failing points), got $rc:"; cat "$out/first.log"; exit 1; }
grep -q "4 points: 2 ok, 2 failed, 0 pending" "$out/first.log" || { cat "$out/first.log"; exit 1; }
grep -q "4/4 points done (2 ok, 2 failed), 0 running" "$out/first.log" || { echo "no progress line:"; cat "$out/first.log"; exit 1; }
[ -s "$out/s/pareto.png" ] && [ -s "$out/s/sweep.html" ] || { echo "pareto.png / sweep.html missing"; exit 1; }
p0=$(awk '$1 == 0 { print $2 }' "$out/s/points/index.txt")  # the folder of the grid's first point
stamp=$(stat -c %Y.%N "$out/s/points/$p0/run/report.json")
sleep 1
set +e
"$vp" sweep --grid "$out/grid.yaml" --out "$out/s" --jobs 2 >"$out/second.log" 2>&1
set -e
grep -q "4 points, 2 done before, 2 to run" "$out/second.log" || { echo "re-run did not skip:"; cat "$out/second.log"; exit 1; }
[ "$stamp" = "$(stat -c %Y.%N "$out/s/points/$p0/run/report.json")" ] || { echo "a finished point ran again"; exit 1; }
PY=python3
[ -x /usr/bin/python3 ] && PY=/usr/bin/python3
"$PY" - "$out/s" <<'PY'
import csv, json, os, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(os.path.join(d, "sweep.csv"))))
assert len(rows) == 4, rows
hdr = list(rows[0].keys())
assert hdr[:2] == ["tech.gmu", "sim.flag_timeout_us"] and hdr[-2:] == ["status", "error"], hdr
assert "modelled_fps_tracking" in hdr and "ate_rmse_m" in hdr, hdr
# Per-unit columns: utilisation and stall shares in [0, 1], bytes, energy and area per unit kind.
for kind in ("wsu", "re", "gmu", "stage_buffer", "pe", "merging_tree", "pose_unit"):
    for col in ("utilisation", "stall", "bytes", "energy_j", "area_mm2"):
        assert f"unit.{kind}.{col}" in hdr, (kind, col, hdr)
assert "energy.dram_j" in hdr and "energy.static_j" in hdr, hdr
st = [(r["tech.gmu"], r["sim.flag_timeout_us"], r["status"]) for r in rows]
assert st == [("true", "100000", "ok"), ("true", "0.001", "failed"), ("false", "100000", "ok"), ("false", "0.001", "failed")], st
for r in rows:
    if r["status"] == "failed":
        assert "never came" in r["error"] or "timeout" in r["error"], r["error"]
    else:
        assert r["error"] == "" and float(r["modelled_fps_tracking"]) > 0, r
        for kind in ("re", "pe", "pose_unit"):
            u, s = float(r[f"unit.{kind}.utilisation"]), float(r[f"unit.{kind}.stall"])
            assert 0 < u <= 1 and 0 <= s <= 1 and u + s <= 1 + 1e-9, (kind, u, s)
        assert float(r["unit.re.area_mm2"]) > 0 and float(r["unit.re.energy_j"]) > 0, r
index = [l.split() for l in open(os.path.join(d, "points", "index.txt"))]
assert [int(i) for i, _ in index] == [0, 1, 2, 3] and len({k for _, k in index}) == 4, index
for i, k in index:
    p = json.load(open(os.path.join(d, "points", k, "point.json")))
    assert p["args"][-1] != "--out" and "run" in p["args"] and p["key"] == k and p["index"] == int(i), p
print("ok: 4 points through GNU parallel: 2 ok, 2 failed rows with their errors; re-run skipped the finished points")
PY
# The grid grows: a value more on one axis runs only the new points and the failed ones; the
# finished points are found by their arguments, wherever they sit in the grid.
sed 's/sim.flag_timeout_us: \[100000, 0.001\]/sim.flag_timeout_us: [200000, 100000, 0.001]/' "$out/grid.yaml" > "$out/grid2.yaml"
set +e
"$vp" sweep --grid "$out/grid2.yaml" --out "$out/s" --jobs 2 >"$out/third.log" 2>&1
set -e
grep -q "6 points, 2 done before, 4 to run" "$out/third.log" || { echo "the grown grid did not reuse the finished points:"; cat "$out/third.log"; exit 1; }
[ "$stamp" = "$(stat -c %Y.%N "$out/s/points/$p0/run/report.json")" ] || { echo "a finished point ran again in the grown grid"; exit 1; }
grep -q "6 points: 4 ok, 2 failed, 0 pending" "$out/third.log" || { cat "$out/third.log"; exit 1; }
echo "ok: the grown grid ran only its new and failed points"
# A relative path in run: means what it meant where the sweep was started.
"$vp" gen-scene --out "$out/seq" --format tum --frames 2 --size 32x24 >"$out/gen.log"
intr=$(sed -n 's/.*--intrinsics \([0-9.,]*\).*/\1/p' "$out/gen.log")
cat >"$out/rel.yaml" <<YAML
run: [--dataset, seq, --intrinsics, "$intr", --set, slam.init_iters=10, --set, slam.tracking_iters=5]
hw: [rtgs]
YAML
(cd "$out" && "$vp" sweep --grid rel.yaml --out rel --jobs 1 >rel.log 2>&1) || { echo "relative --dataset failed:"; cat "$out/rel.log"; cat "$out"/rel/points/*/stderr.log; exit 1; }
grep -q "1 points: 1 ok" "$out/rel.log" || { cat "$out/rel.log"; exit 1; }
grep -q "^hw,.*summary.hw" "$out/rel/sweep.csv" || { echo "axis/summary column clash not resolved:"; head -1 "$out/rel/sweep.csv"; exit 1; }
echo "ok: a relative --dataset in run: works from the sweep's folder"
