#!/usr/bin/env bash
# scripts/gtkwave-shot.sh [OUT.png]: docs/img/gtkwave.png, a screenshot of GTKWave opening a short
# run's VCD with docs/rtgs-vp.gtkw, under a virtual X server (needs the Debian packages gtkwave,
# xvfb, x11-apps and imagemagick; installed if missing). Regenerate it after changing the save file.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
source "$here/lib/common.sh"
out="${1:-$RTGS_ROOT/docs/img/gtkwave.png}"
ensure_packages gtkwave xvfb x11-apps imagemagick
build_release_vp
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
"$VP" --quiet --set slam.init_iters=10 --set slam.tracking_iters=5 --set slam.mapping_iters=3 \
  run --frames 2 --size 96x72 --vcd "$tmp/run.vcd" --out "$tmp/run" >/dev/null
cat > "$tmp/shot.sh" <<SH
#!/bin/bash
gtkwave "$tmp/run.vcd" "$RTGS_ROOT/docs/rtgs-vp.gtkw" > "$tmp/gtkwave.log" 2>&1 &
pid=\$!
sleep 12
xwd -root -silent > "$tmp/screen.xwd"
kill \$pid
SH
chmod +x "$tmp/shot.sh"
timeout 120 xvfb-run -s "-screen 0 1600x1000x24" "$tmp/shot.sh"
convert "$tmp/screen.xwd" -resize 1200x "$out"
log "wrote $out"
