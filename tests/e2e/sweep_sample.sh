#!/usr/bin/env bash
# sweep_sample.sh VP OUTDIR: --sample N draws N points of a 4 x 4 grid (dry runs: nothing runs):
# the Latin hypercube covers every value of each axis once, the same seed draws the same points,
# random draws N distinct points, and N larger than the grid is refused (exit 2).
set -u
vp="$1"; out="$2"
rm -rf "$out"; mkdir -p "$out"
fail() { echo "FAIL: $*"; exit 1; }
printf 'run: [--frames, 2, --size, 32x24]\nset:\n  re.count: [2, 4, 8, 16]\n  gmu.count: [1, 2, 3, 4]\n' > "$out/grid.yaml"
draw() { "$vp" sweep --grid "$out/grid.yaml" --out "$out/s" --dry-run "$@" 2>&1; }
draw --sample 4 > "$out/lhs1" || fail "lhs: $(cat "$out/lhs1")"
draw --sample 4 > "$out/lhs2" || fail "lhs again"
cmp -s "$out/lhs1" "$out/lhs2" || fail "the same seed drew other points"
python3 - "$out/lhs1" <<'PY' || exit 1
import re, sys
rows = re.findall(r"^point \d+ [0-9a-f]{16}\s+re\.count=(\d+) gmu\.count=(\d+)\s+ok$", open(sys.argv[1]).read(), re.M)
assert len(rows) == 4, rows
assert sorted(r[0] for r in rows) == ["16", "2", "4", "8"] and sorted(r[1] for r in rows) == ["1", "2", "3", "4"], rows
print("ok: the Latin hypercube covers each axis:", rows)
PY
draw --sample 4 --sample-seed 7 > "$out/lhs7" || fail "seed 7"
cmp -s "$out/lhs1" "$out/lhs7" && fail "another seed drew the same points"
draw --sample 5 --sample-method random > "$out/rnd" || fail "random: $(cat "$out/rnd")"
[ "$(grep -c '^point ' "$out/rnd")" = 5 ] && [ "$(grep '^point ' "$out/rnd" | awk '{print $3, $4}' | sort -u | wc -l)" = 5 ] ||
  fail "random did not draw 5 distinct points: $(cat "$out/rnd")"
draw --sample 17 > "$out/big"; rc=$?
[ $rc = 2 ] && grep -q -- "--sample 17: the grid has only 16 points" "$out/big" || fail "an oversized sample ($rc): $(cat "$out/big")"
[ ! -e "$out/s" ] || fail "a dry run wrote its folder"
echo "ok: --sample draws Latin-hypercube and random subsets of the grid"
