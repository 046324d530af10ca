#!/usr/bin/env bash
# sweep_error.sh VP OUTDIR: a point whose run refuses an argument keeps the run's own message in
# sweep.csv's error column (CLI11's messages do not contain the word "error").
set -u
vp="$1"; out="$2"
rm -rf "$out"; mkdir -p "$out"
printf 'run: [--frames, abc, --size, 32x24]\nset:\n  tech.gmu: [true]\n' > "$out/grid.yaml"
"$vp" sweep --grid "$out/grid.yaml" --out "$out/s" --jobs 1 > "$out/log" 2>&1
rc=$?
[ $rc = 1 ] || { echo "FAIL: exit $rc"; cat "$out/log"; exit 1; }
grep -q '^true,failed,--frames: Value abc not in range .*(exit status 2)$' "$out/s/sweep.csv" ||
  { echo "FAIL: the error column lost the run's message:"; cat "$out/s/sweep.csv"; exit 1; }
echo "ok: $(tail -1 "$out/s/sweep.csv")"
