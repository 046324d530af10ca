#!/usr/bin/env bash
# timeline.sh VP OUTDIR FRAMES ARGS...: `rtgs-vp run --out OUTDIR --timeline OUTDIR.json ARGS` and
# timeline_check.py on the file (FRAMES: the frame indices it must hold, e.g. 0,1,2,3).
# RTGS_TL_GZ=1: the timeline as OUTDIR.json.gz, which must be gzip (and, unpacked, the same checks).
set -eu
vp="$1"; out="$2"; frames="$3"; shift 3
rm -rf "$out" "$out.json" "$out.json.gz"
PY=python3
[ -x /usr/bin/python3 ] && PY=/usr/bin/python3
if [ "${RTGS_TL_GZ:-0}" = 1 ]; then
  "$vp" --quiet run --out "$out" --timeline "$out.json.gz" "$@"
  gzip -t "$out.json.gz" || { echo "the .json.gz timeline is not gzip"; exit 1; }
  gzip -dc "$out.json.gz" > "$out.json"
  echo "gzip: $(stat -c %s "$out.json.gz") bytes for $(stat -c %s "$out.json")"
else
  "$vp" --quiet run --out "$out" --timeline "$out.json" "$@"
fi
"$PY" "$(dirname "$0")/timeline_check.py" "$out.json" --frames "$frames"
