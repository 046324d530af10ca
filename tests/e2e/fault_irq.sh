#!/usr/bin/env bash
# fault_irq.sh VP OUTDIR lost|clean: a 2-frame run with the interrupt line lost (fault.drop_interrupts)
# or not; requires report.json -> driver to say what happened: lost, no interrupt and a watchdog
# wake-up per device frame (and the run's warning); clean, an interrupt per frame, no wake-up,
# and no protocol-checker finding (under --strict-protocol).
set -eu
vp="$1"; out="$2"; mode="$3"
rm -rf "$out"
args=(--quiet --set slam.init_iters=20 --set slam.tracking_iters=10 --set sim.flag_timeout_us=200)
[ "$mode" = lost ] && args+=(--set fault.drop_interrupts=true)
[ "$mode" = clean ] && args+=(--strict-protocol)  # a finding would stop the clean run
"$vp" "${args[@]}" run --frames 2 --size 64x48 --out "$out" 2>&1
python3 - "$out/report.json" "$mode" <<'PY'
import json, sys
rep = json.load(open(sys.argv[1]))
d = rep["driver"]
if sys.argv[2] == "lost":
    assert d["interrupts"] == 0 and d["watchdog_wakeups"] >= d["device_frames"] > 0, d
else:
    assert d["interrupts"] >= d["device_frames"] > 0 and d["watchdog_wakeups"] == 0, d
    assert rep["protocol"] == {"findings": [], "counts": {}}, rep["protocol"]
print("ok: driver", d)
PY
