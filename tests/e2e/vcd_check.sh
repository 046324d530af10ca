#!/usr/bin/env bash
# vcd_check.sh VP OUTDIR GTKW: a short real run with --vcd, converted with GTKWave's vcd2fst
# (a real consumer): every signal the GTKWave save file names is in the VCD, every unit's busy
# signal toggles and its counters rise (vcd_units.py), and --trace filters signals.
set -u
vp="$1"; out="$2"; gtkw="$3"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
mkdir -p "$out"; rm -rf "$out"/smoke.vcd "$out"/smoke.fst "$out"/filtered.vcd "$out"/run
"$vp" --set slam.init_iters=10 --set slam.tracking_iters=5 --set slam.mapping_iters=3 run --frames 2 --size 96x72 \
  --vcd "$out/smoke.vcd" --out "$out/run" >/dev/null || { echo "run failed"; exit 1; }
[ -s "$out/smoke.vcd" ] || { echo "no VCD written"; exit 1; }
command -v vcd2fst >/dev/null || { echo "vcd2fst (gtkwave) not installed"; exit 1; }
vcd2fst "$out/smoke.vcd" "$out/smoke.fst" >/dev/null 2>&1 || { echo "vcd2fst rejected the VCD"; exit 1; }
[ -s "$out/smoke.fst" ] || { echo "vcd2fst wrote nothing"; exit 1; }
# Every signal of the save file: SystemC.a.b.c[hi:lo] -> scope path a/b, var c.
while read -r sig; do
  name=${sig#SystemC.}; name=${name%%[*}; leaf=${name##*.}
  grep -q "\$var wire *[0-9]* *[^ ]* *$leaf " "$out/smoke.vcd" || { echo "signal $sig of the save file is not in the VCD"; exit 1; }
done < <(grep '^SystemC\.' "$gtkw")
# The status must change (the run really executed frames), and the units must be seen working.
n=$(grep -c '^b' "$out/smoke.vcd")
[ "$n" -gt 20 ] || { echo "VCD has almost no value changes ($n)"; exit 1; }
python3 "$here/vcd_units.py" "$out/smoke.vcd" || exit 1
grep -q '^1 RTGS_execute$' "$out/smoke.driver-calls.txt" || { echo "no driver-call translate filter beside the VCD"; exit 1; }
grep -q '^[1-9][0-9]* preprocess$' "$out/smoke.sm-kernels.txt" || { echo "no SM-kernel translate filter beside the VCD"; exit 1; }
# --vcd-fifo-peaks: every FIFO level shows its hand-offs.
"$vp" --vcd-fifo-peaks --set slam.init_iters=3 --set slam.tracking_iters=3 run --frames 2 --size 64x48 --vcd "$out/peaks.vcd" --out "$out/run-peaks" \
  >/dev/null || { echo "run with --vcd-fifo-peaks failed"; exit 1; }
python3 "$here/vcd_units.py" "$out/peaks.vcd" peaks || exit 1
# Without --vcd-fifo-peaks the VCD adds no event that could reorder the model (determinism.sh
# checks the whole report; here the frames and the summary once more).
"$vp" --set slam.init_iters=10 --set slam.tracking_iters=5 --set slam.mapping_iters=3 run --frames 2 --size 96x72 \
  --out "$out/run-novcd" >/dev/null || { echo "run without VCD failed"; exit 1; }
python3 - "$out/run/report.json" "$out/run-novcd/report.json" <<'PY' || exit 1
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
strip = lambda f: {k: v for k, v in f.items() if k != "activity"}
for fa, fb in zip(a["frames"], b["frames"]):
    if strip(fa) != strip(fb):
        diff = [k for k in strip(fa) if fa.get(k) != fb.get(k)]
        print(f"--vcd changes frame {fa['index']}: {diff}"); sys.exit(1)
sa = {k: v for k, v in a["summary"].items() if k != "sim_wall_s"}
sb = {k: v for k, v in b["summary"].items() if k != "sim_wall_s"}
if sa != sb:
    print("--vcd changes the summary:", [k for k in sa if sa[k] != sb.get(k)]); sys.exit(1)
PY
"$vp" smoke --frames 1 --vcd "$out/filtered.vcd" --trace 'rtgs.*' >/dev/null || { echo "filtered smoke failed"; exit 1; }
grep -q 'status' "$out/filtered.vcd" || { echo "--trace rtgs.* lost rtgs.status"; exit 1; }
if grep -q 'hits' "$out/filtered.vcd"; then echo "--trace rtgs.* kept l2.hits"; exit 1; fi
echo "ok: VCD converts with vcd2fst, $n value changes, save file signals present, --trace filters"
