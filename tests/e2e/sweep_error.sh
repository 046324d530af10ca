#!/usr/bin/env bash
# sweep_error.sh VP OUTDIR: a grid whose run: arguments a point's run would refuse is stopped
# before anything is launched or written (each point checked with `run --dry-run`): exit 2, the
# point and the run's own message named. `--dry-run` lists and checks the points, writes nothing.
set -u
vp="$1"; out="$2"
rm -rf "$out"; mkdir -p "$out"
printf 'run: [--frames, abc, --size, 32x24]\nset:\n  tech.gmu: [true, false]\n' > "$out/bad.yaml"
"$vp" sweep --grid "$out/bad.yaml" --out "$out/s" --jobs 1 > "$out/log" 2>&1
rc=$?
[ $rc = 2 ] || { echo "FAIL: exit $rc"; cat "$out/log"; exit 1; }
grep -q "point 0 (.*--frames abc.*) would fail: --frames: Value abc not in range" "$out/log" ||
  { echo "FAIL: the error does not name the point and the run's message:"; cat "$out/log"; exit 1; }
[ ! -e "$out/s" ] || { echo "FAIL: a refused sweep wrote its folder"; exit 1; }
printf 'run: [--frames, 2, --size, 32x24]\nset:\n  tech.gmu: [true, false]\n  re.count: [8, 16]\n' > "$out/good.yaml"
"$vp" sweep --grid "$out/good.yaml" --out "$out/d" --dry-run > "$out/dry" 2>&1 || { echo "FAIL: dry run"; cat "$out/dry"; exit 1; }
[ "$(grep -c '^point [0-3] [0-9a-f]\{16\} .* ok$' "$out/dry")" = 4 ] || { echo "FAIL: the dry run lists:"; cat "$out/dry"; exit 1; }
grep -q "dry run: 4 points, 4 to run, all checked; nothing launched, nothing written" "$out/dry" || { cat "$out/dry"; exit 1; }
[ ! -e "$out/d" ] || { echo "FAIL: the dry run wrote its folder"; exit 1; }
echo "ok: a bad run: argument is refused before launch; --dry-run lists 4 points"
