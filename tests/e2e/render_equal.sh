#!/usr/bin/env bash
# render_equal.sh VP PLY OUTDIR: the same render on the golden model and on the platform's
# Rendering Engines must give byte-identical colour and depth PNGs.
set -eu
vp="$1"; ply="$2"; out="$3"
mkdir -p "$out"
args=(--ply "$ply" --pose 0.05,0,0,0,0,0.02,1 --intrinsics 100,100,31.5,23.5 --size 64x48)
"$vp" render --golden "${args[@]}" --out "$out/g.png" --depth-out "$out/gd.png" >/dev/null
"$vp" render "${args[@]}" --out "$out/p.png" --depth-out "$out/pd.png"
cmp "$out/g.png" "$out/p.png"
cmp "$out/gd.png" "$out/pd.png"
echo "identical"
