#!/usr/bin/env bash
# bad_input_data.sh VP DIR: writes the malformed inputs of the "bad input" e2e tests under DIR
# (fresh each time): corrupted copies of small gen-scene outputs (TUM and Replica layouts),
# malformed PLY maps and configuration files. docs/bad-input.md lists every case.
set -euo pipefail
vp="$1"; d="$2"
rm -rf "$d"; mkdir -p "$d"
export SC_COPYRIGHT_MESSAGE=DISABLE
"$vp" gen-scene --out "$d/base-tum" --format tum --frames 3 --size 64x48 >/dev/null
"$vp" gen-scene --out "$d/base-rep" --format replica --frames 3 --size 64x48 >/dev/null
"$vp" gen-scene --out "$d/small-tum" --format tum --frames 1 --size 32x24 >/dev/null

# Line number of the n-th data line (not blank, not '#') of a list file.
data_line() { awk -v n="$2" '!/^[ \t]*(#|$)/ { if (++k == n) { print NR; exit } }' "$1"; }
# Path (relative to the sequence) of the n-th entry of rgb.txt / depth.txt.
entry() { awk -v n="$2" '!/^[ \t]*(#|$)/ { if (++k == n) { print $2; exit } }' "$1"; }
replace_line() { sed -i "${2}s|.*|$3|" "$1"; }
tum() { cp -r "$d/base-tum" "$d/$1"; echo "$d/$1"; }
rep() { cp -r "$d/base-rep" "$d/$1"; echo "$d/$1"; }
# Deterministic "random" bytes: rand_bytes N SEED FILE (no newline or '#' with NOLINES=1).
rand_bytes() {
  python3 - "$@" <<'PY'
import random, sys, os
n, seed, path = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
rng = random.Random(seed)
b = bytes(rng.randrange(256) for _ in range(n))
if os.environ.get("NOLINES"):
    b = bytes(c for c in b if c not in (10, 35)) + b"\n"
open(path, "wb").write(b)
PY
}
cut_file() { local n; n=$(( $(stat -c %s "$1") * $2 / 100 )); truncate -s "$n" "$1"; }

# ---- TUM layout ----------------------------------------------------------------------------
t=$(tum tum-truncated-rgb); cut_file "$t/$(entry "$t/rgb.txt" 1)" 60
t=$(tum tum-truncated-rgb-later); cut_file "$t/$(entry "$t/rgb.txt" 3)" 60
t=$(tum tum-garbage-rgb); printf 'this is not an image\n' >"$t/$(entry "$t/rgb.txt" 1)"
t=$(tum tum-empty-rgb); : >"$t/$(entry "$t/rgb.txt" 1)"
t=$(tum tum-missing-depth); rm "$t/$(entry "$t/depth.txt" 2)"
t=$(tum tum-depth-8bit); cp "$t/$(entry "$t/rgb.txt" 1)" "$t/$(entry "$t/depth.txt" 1)"
t=$(tum tum-depth-wrong-size); cp "$d/small-tum/$(entry "$d/small-tum/depth.txt" 1)" "$t/$(entry "$t/depth.txt" 1)"
t=$(tum tum-depth-wrong-size-later); cp "$d/small-tum/$(entry "$d/small-tum/depth.txt" 1)" "$t/$(entry "$t/depth.txt" 3)"
t=$(tum tum-rgb-wrong-size-later); cp "$d/small-tum/$(entry "$d/small-tum/rgb.txt" 1)" "$t/$(entry "$t/rgb.txt" 2)"
t=$(tum tum-rgb-garbage-line); replace_line "$t/rgb.txt" "$(data_line "$t/rgb.txt" 2)" "garbage line here"
t=$(tum tum-rgb-binary); NOLINES=1 rand_bytes 300 1 "$t/rgb.txt"
t=$(tum tum-rgb-bad-timestamp); replace_line "$t/rgb.txt" "$(data_line "$t/rgb.txt" 2)" "0.03x3 $(entry "$t/rgb.txt" 2)"
t=$(tum tum-rgb-listed-missing); replace_line "$t/rgb.txt" "$(data_line "$t/rgb.txt" 3)" "0.066667 rgb/nothere.png"
t=$(tum tum-rgb-empty); printf '# no images\n\n' >"$t/rgb.txt"
t=$(tum tum-no-rgb-txt); rm "$t/rgb.txt"; mkdir "$t/rgb.txt"
t=$(tum tum-no-depth-txt); rm "$t/depth.txt"
t=$(tum tum-unassociated); awk '/^[ \t]*(#|$)/ { print; next } { $1 = $1 + 100; print }' "$d/base-tum/depth.txt" >"$t/depth.txt"
t=$(tum tum-gt-bad-timestamp); replace_line "$t/groundtruth.txt" "$(data_line "$t/groundtruth.txt" 2)" "abc 0 0 0 0 0 0 1"
t=$(tum tum-gt-nan); replace_line "$t/groundtruth.txt" "$(data_line "$t/groundtruth.txt" 1)" "0.000000 0 nan 0 0 0 0 1"
t=$(tum tum-gt-short-line); replace_line "$t/groundtruth.txt" "$(data_line "$t/groundtruth.txt" 3)" "0.066667 0 0 0 0 0 1"
t=$(tum tum-gt-zero-quaternion); replace_line "$t/groundtruth.txt" "$(data_line "$t/groundtruth.txt" 1)" "0.000000 0 0 0 0 0 0 0"
t=$(tum tum-gt-empty); printf '# nothing\n' >"$t/groundtruth.txt"
mkdir -p "$d/empty-folder"
printf 'not a folder\n' >"$d/a-file"

# ---- Replica layout ------------------------------------------------------------------------
r=$(rep rep-traj-nan); replace_line "$r/traj.txt" 2 "1 0 0 nan 0 1 0 0 0 0 1 0 0 0 0 1"
r=$(rep rep-traj-short); sed -i '2,$d' "$r/traj.txt"
r=$(rep rep-traj-not-rotation); replace_line "$r/traj.txt" 1 "2 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1"
r=$(rep rep-traj-15-fields); replace_line "$r/traj.txt" 3 "1 0 0 0 0 1 0 0 0 0 1 0 0 0 0"
r=$(rep rep-traj-bad-last-row); replace_line "$r/traj.txt" 1 "1 0 0 0 0 1 0 0 0 0 1 0 0 0 1 1"
r=$(rep rep-no-traj); rm "$r/traj.txt"
r=$(rep rep-empty-results); rm "$r"/results/*
r=$(rep rep-truncated-jpg); cut_file "$r/results/frame000000.jpg" 70
r=$(rep rep-truncated-jpg-later); cut_file "$r/results/frame000002.jpg" 70
r=$(rep rep-missing-depth); rm "$r/results/depth000001.png"
r=$(rep rep-depth-jpg); cp "$r/results/frame000000.jpg" "$r/results/depth000000.png"

# ---- PLY maps ------------------------------------------------------------------------------
p="$d/ply"; mkdir -p "$p"
good="$(dirname "${BASH_SOURCE[0]}")/data/two_gaussians.ply"   # ascii, 2 vertices
: >"$p/empty.ply"
printf 'PLY\nformat ascii 1.0\n' >"$p/not-ply.ply"
head -n 5 "$good" >"$p/no-end-header.ply"
sed 's/^element vertex 2$/element vertex 3/' "$good" >"$p/truncated-ascii.ply"
sed '/^property float opacity$/d' "$good" >"$p/missing-opacity.ply"
sed 's/^format ascii 1.0$/format binary_big_endian 1.0/' "$good" >"$p/big-endian.ply"
sed 's/^element vertex 2$/element vertex 4000000000/' "$good" | sed 's/^format ascii 1.0$/format binary_little_endian 1.0/' >"$p/huge-count.ply"
awk 'done { $1 = "nan" } /^end_header/ { done = 1 } { print }' "$good" >"$p/nan.ply"
awk 'done && !x { $5 = "zz"; x = 1 } /^end_header/ { done = 1 } { print }' "$good" >"$p/non-numeric.ply"
sed 's/^element vertex 2$/element vertex 2x/' "$good" >"$p/bad-count.ply"
sed 's/^property float x$/property float128 x/' "$good" >"$p/bad-type.ply"
rand_bytes 2000 2 "$p/random.ply"
mkdir -p "$p/folder.ply"

# ---- configuration files -------------------------------------------------------------------
c="$d/config"; mkdir -p "$c"
printf 're:\n  count: 8\n  alpha_cycles: [1, 2\n' >"$c/syntax.yaml"
printf '{"re": {"count": 8,}\n' >"$c/syntax.json"
printf 're:\n  count: 8\n  bogus: 1\n' >"$c/unknown-key.yaml"
printf 're:\n  count: 5000\n' >"$c/out-of-range.yaml"
printf '{"l2": {"ways": "many"}}\n' >"$c/wrong-type.json"
printf 're:\n  count: [1, 2]\n' >"$c/list-value.yaml"
printf 're:\n  count:\n' >"$c/no-value.yaml"
printf 're: &x\n  y: *x\n' >"$c/self-alias.yaml"
printf 'just a string\n' >"$c/scalar.yaml"
printf 'tile:\n  subtile: 3\n' >"$c/cross-key.yaml"
rand_bytes 400 3 "$c/random.yaml"
: >"$c/empty.yaml"
echo "bad-input data written to $d"
