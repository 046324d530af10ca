#!/usr/bin/env bash
# sweep_where.sh VP OUTDIR: a where: constraint keeps the grid's points it holds for (3 of 6,
# listed by --dry-run); an expression that does not parse, names no axis, compares text with
# < or leaves no point is an error naming the line and the column or problem (exit 2).
set -u
vp="$1"; out="$2"
rm -rf "$out"; mkdir -p "$out"
fail() { echo "FAIL: $*"; exit 1; }
grid() { printf 'run: [--frames, 2, --size, 32x24]\nset:\n  re.count: [4, 8, 16]\n  tech.gmu: [true, false]\nwhere: "%s"\n' "$1"; }
grid 're.count >= 8 and (tech.gmu == true or re.count == 16)' > "$out/w.yaml"
"$vp" sweep --grid "$out/w.yaml" --out "$out/s" --dry-run > "$out/dry" 2>&1 || fail "dry run: $(cat "$out/dry")"
got=$(sed -n 's/^point [0-9] [0-9a-f]* *\(.*[^ ]\) *ok$/\1/p' "$out/dry" | tr '\n' ';')
[ "$got" = "re.count=8 tech.gmu=true;re.count=16 tech.gmu=true;re.count=16 tech.gmu=false;" ] || fail "points: $got"
bad() {  # bad NAME EXPRESSION REGEX
  grid "$2" > "$out/$1.yaml"
  "$vp" sweep --grid "$out/$1.yaml" --out "$out/$1" --dry-run > "$out/$1.log" 2>&1; local rc=$?
  [ $rc = 2 ] && grep -Eq -- "$3" "$out/$1.log" || fail "$1 ($rc): $(cat "$out/$1.log")"
  echo "ok: $(cat "$out/$1.log")"
}
bad syntax 're.count >' "line 5: where: 're.count >': expected an axis name or a value at column 11"
bad unknown 'foo == 1' "'foo' is not an axis of the grid"
bad paren '(re.count == 4' "expected '\)' at column 15"
bad text 'tech.gmu < x' "tech.gmu < x compares text"
bad empty 're.count == 99' "leaves no point of the grid"
echo "ok: where: constraints"
