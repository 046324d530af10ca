#!/usr/bin/env bash
# sweep_stop.sh VP OUTDIR: stopping a sweep is safe. SIGINT, then (on a fresh sweep) SIGTERM, to
# the sweep's own PID while its first point runs: the sweep exits 130 / 143 within seconds, no
# GNU parallel or rtgs-vp run is left behind, sweep.csv is written with the finished points ok
# and the others `interrupted` (not failed); running the same command again finishes the grid.
set -u
vp="$1"; out="$2"
rm -rf "$out"; mkdir -p "$out"
fail() { echo "FAIL: $*"; exit 1; }
cat >"$out/grid.yaml" <<'YAML'
run: [--frames, 8, --size, 64x48, --set, slam.init_iters=300, --set, slam.tracking_iters=10, --set, slam.mapping_iters=5]
set:
  tech.gmu: [true, false]
  re.count: [8, 16]
YAML
for sig in INT TERM; do
  s="$out/s-$sig"
  "$vp" sweep --grid "$out/grid.yaml" --out "$s" --jobs 1 > "$out/$sig.log" 2>&1 &
  pid=$!
  # wait until the first point's run has started
  for _ in $(seq 300); do compgen -G "$s/points/*/stdout.log" > /dev/null && break; sleep 0.05; done
  compgen -G "$s/points/*/stdout.log" > /dev/null || fail "$sig: the first point never started"
  sleep 0.5
  kill -$sig $pid
  for _ in $(seq 600); do kill -0 $pid 2>/dev/null || break; sleep 0.1; done
  kill -0 $pid 2>/dev/null && { kill -KILL $pid; fail "$sig: the sweep did not stop within 60 s"; }
  wait $pid; rc=$?
  want=$([ $sig = INT ] && echo 130 || echo 143)
  [ $rc = $want ] || fail "$sig: exit $rc, expected $want: $(cat "$out/$sig.log")"
  sleep 0.3
  left=$(pgrep -f -- "--out $s/points" | wc -l)
  [ "$left" = 0 ] || fail "$sig: $left processes of the sweep are still running"
  [ -s "$s/sweep.csv" ] || fail "$sig: no sweep.csv"
  python3 - "$s/sweep.csv" <<'PY' || exit 1
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
st = [r["status"] for r in rows]
assert len(rows) == 4 and "failed" not in st and "pending" not in st and "interrupted" in st, st
print("ok: statuses", st)
PY
  grep -q "stopped by SIG$sig" "$out/$sig.log" || fail "$sig: no message saying the sweep was stopped"
done
# A re-run continues: the interrupted points run, the finished ones are skipped.
"$vp" sweep --grid "$out/grid.yaml" --out "$out/s-INT" --jobs 2 > "$out/rerun.log" 2>&1 || fail "re-run: $(cat "$out/rerun.log")"
grep -q "4 points: 4 ok, 0 failed, 0 pending" "$out/rerun.log" || fail "re-run did not finish the grid: $(cat "$out/rerun.log")"
echo "ok: SIGINT and SIGTERM stop the sweep safely; the re-run finishes it"
