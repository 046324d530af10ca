#!/usr/bin/env bash
# sweep_zip.sh VP OUTDIR: zipped axes (zip:) vary together: 2 (tech.gmu) x 2 (re.count and
# gmu.count in pairs) = 4 points, listed by --dry-run; zipped keys of different lengths, a zip
# of one key, a key both in set: and zip: are refused (exit 2, the line or key named).
set -u
vp="$1"; out="$2"
rm -rf "$out"; mkdir -p "$out"
fail() { echo "FAIL: $*"; exit 1; }
printf 'run: [--frames, 2, --size, 32x24]\nset:\n  tech.gmu: [true, false]\nzip:\n  re.count: [8, 16]\n  gmu.count: [2, 4]\n' > "$out/z.yaml"
"$vp" sweep --grid "$out/z.yaml" --out "$out/s" --dry-run > "$out/dry" 2>&1 || fail "dry run: $(cat "$out/dry")"
got=$(sed -n 's/^point [0-9] [0-9a-f]* *\(.*[^ ]\) *ok$/\1/p' "$out/dry" | tr '\n' ';')
want="tech.gmu=true re.count=8 gmu.count=2;tech.gmu=true re.count=16 gmu.count=4;tech.gmu=false re.count=8 gmu.count=2;tech.gmu=false re.count=16 gmu.count=4;"
[ "$got" = "$want" ] || fail "points: $got"
bad() {  # bad NAME REGEX YAML
  printf "$3" > "$out/$1.yaml"
  "$vp" sweep --grid "$out/$1.yaml" --out "$out/$1" --dry-run > "$out/$1.log" 2>&1; local rc=$?
  [ $rc = 2 ] && grep -Eq -- "$2" "$out/$1.log" || fail "$1 ($rc): $(cat "$out/$1.log")"
  echo "ok: $(cat "$out/$1.log")"
}
bad lengths "line 3: zip: gmu.count has 2 values but re.count has 3" 'zip:\n  re.count: [8, 16, 4]\n  gmu.count: [2, 4]\n'
bad single "zip: must map two or more configuration keys" 'zip:\n  re.count: [8, 16]\n'
bad twice "'re.count' is an axis twice" 'set:\n  re.count: [8]\nzip:\n  re.count: [8, 16]\n  gmu.count: [2, 4]\n'
echo "ok: zipped axes"
