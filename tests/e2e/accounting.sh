#!/usr/bin/env bash
# accounting.sh VP OUTDIR [--hw H | --algo A | --set K=V | --from-map]... RUN-ARGS...: a real run
# on the platform (the leading options are global ones; --from-map starts it from the map a
# one-frame run left, so its frame 0 has no work), then its accounting checked
# (accounting_check.py: activity, bytes per level, energy per action).
set -eu
vp="$1"; out="$2"; shift 2
glob=(); from_map=0
while [ $# -gt 0 ]; do
  case "$1" in
    --hw|--algo|--set) glob+=("$1" "$2"); shift 2 ;;
    --from-map) from_map=1; shift ;;
    *) break ;;
  esac
done
rm -rf "$out" "$out.init"
extra=()
if [ "$from_map" = 1 ]; then
  one=(); skip=0
  for a in "$@"; do  # the same arguments with one frame
    if [ "$skip" = 1 ]; then skip=0; continue; fi
    if [ "$a" = --frames ]; then skip=1; continue; fi
    one+=("$a")
  done
  "$vp" --quiet run --engine functional --out "$out.init" "${one[@]}" --frames 1 >/dev/null
  extra=(--init-map "$out.init/map.ply")
fi
"$vp" --quiet "${glob[@]}" run --out "$out" "$@" "${extra[@]}" >/dev/null
PY=python3
[ -x /usr/bin/python3 ] && PY=/usr/bin/python3
"$PY" "$(dirname "$0")/accounting_check.py" "$out/report.json"
