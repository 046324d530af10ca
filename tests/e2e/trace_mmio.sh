#!/usr/bin/env bash
# trace_mmio.sh VP OUTDIR: --trace-mmio on a short run: the trace holds the driver's doorbell,
# the device's state changes and the SMs' flag writes in protocol order, and two identical runs
# give identical traces (a diff of two runs reads only their differences).
set -eu
vp="$1"; out="$2"
rm -rf "$out"; mkdir -p "$out"
for r in a b; do
  "$vp" --quiet --set slam.init_iters=3 run --frames 2 --size 64x48 --out "$out/$r" --trace-mmio "$out/$r.trace"
done
cmp "$out/a.trace" "$out/b.trace" || { echo "two identical runs gave different traces"; exit 1; }
python3 - "$out/a.trace" <<'PY'
import sys
lines = open(sys.argv[1]).read().splitlines()
assert lines[0].startswith("# rtgs-vp register trace"), lines[0]
body = [l.split(None, 3) for l in lines[1:]]
def first(pred):
    return next(i for i, l in enumerate(body) if pred(l))
seq = first(lambda l: l[1] == "host" and l[3].startswith("FRAME_SEQ"))
bell = first(lambda l: l[1] == "host" and l[3].startswith("DOORBELL"))
run = first(lambda l: l[1] == "rtgs" and "IDLE -> EXECUTING" in l[3])
inp = first(lambda l: l[1] == "sm" and l[3].startswith("flag Input_done") and "seq=" in l[3])
grad = first(lambda l: l[1] == "rtgs" and l[3].startswith("flag gradient_ready") and "seq=" in l[3])
done = first(lambda l: l[1] == "rtgs" and "EXECUTING -> IDLE" in l[3])
assert seq < bell and bell <= run + 1 and run < inp < grad < done, (seq, bell, run, inp, grad, done)
print(f"ok: {len(body)} lines; FRAME_SEQ, DOORBELL, IDLE -> EXECUTING, Input_done, gradient_ready, -> IDLE in order")
PY
