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
"$vp" smoke --frames 1 --vcd "$out/filtered.vcd" --trace 'rtgs.*' >/dev/null || { echo "filtered smoke failed"; exit 1; }
grep -q 'status' "$out/filtered.vcd" || { echo "--trace rtgs.* lost rtgs.status"; exit 1; }
if grep -q 'hits' "$out/filtered.vcd"; then echo "--trace rtgs.* kept l2.hits"; exit 1; fi
echo "ok: VCD converts with vcd2fst, $n value changes, save file signals present, --trace filters"
