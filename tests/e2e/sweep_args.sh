#!/usr/bin/env bash
# sweep_args.sh VP OUTDIR: run arguments as axes (args: --size, --seed): 2 x 2 points, each run
# with its own size and scene seed (the reports say so), sweep.csv with the size and seed
# columns; an args: option also in run:, or one that cannot be an axis, is refused (exit 2).
set -u
vp="$1"; out="$2"
rm -rf "$out"; mkdir -p "$out"
fail() { echo "FAIL: $*"; exit 1; }
cat > "$out/grid.yaml" <<'YAML'
run: [--frames, 2, --set, slam.init_iters=10, --set, slam.tracking_iters=5, --set, slam.mapping_iters=3]
args:
  --size: [32x24, 48x36]
  --seed: [1, 2]
YAML
"$vp" sweep --grid "$out/grid.yaml" --out "$out/s" --jobs 2 > "$out/log" 2>&1 || fail "sweep: $(cat "$out/log")"
python3 - "$out/s" <<'PY' || exit 1
import csv, json, os, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(os.path.join(d, "sweep.csv"))))
assert [(r["size"], r["seed"]) for r in rows] == [("32x24", "1"), ("32x24", "2"), ("48x36", "1"), ("48x36", "2")], rows
for i, k in (l.split() for l in open(os.path.join(d, "points", "index.txt"))):
    rep = json.load(open(os.path.join(d, "points", k, "run", "report.json")))
    r = rows[int(i)]
    w, h = r["size"].split("x")
    assert rep["frames"][0]["width"] == int(w) and rep["frames"][0]["height"] == int(h), (r, rep["frames"][0]["width"])
    assert rep["sequence"]["name"].endswith("seed" + r["seed"]), (r, rep["sequence"])
print("ok: 4 points with their own --size and --seed")
PY
printf 'run: [--frames, 2, --size, 32x24]\nargs:\n  --size: [32x24]\n' > "$out/twice.yaml"
"$vp" sweep --grid "$out/twice.yaml" --out "$out/t" > "$out/t.log" 2>&1; rc=$?
[ $rc = 2 ] && grep -q "args: --size is also in run:" "$out/t.log" || fail "an option in args: and run: ($rc): $(cat "$out/t.log")"
printf 'args:\n  --out: [x]\n' > "$out/out.yaml"
"$vp" sweep --grid "$out/out.yaml" --out "$out/o" > "$out/o.log" 2>&1; rc=$?
[ $rc = 2 ] && grep -q "args: '--out' cannot be an axis" "$out/o.log" || fail "--out as an axis ($rc): $(cat "$out/o.log")"
[ ! -e "$out/t" ] && [ ! -e "$out/o" ] || fail "a refused grid wrote its folder"
echo "ok: run arguments as axes"
