#!/usr/bin/env bash
# fast_forward.sh VP OUTDIR: `run --fast-forward 2` gives the same SLAM run (trajectory, map) as
# the run without it, reports frames 0-1 as fast-forwarded with no accelerator cycles or energy
# (the SM kernels' time and energy stay),
# simulates frame 2 (the same work: its cycles within 20 % of the full run's, the caches start
# colder), and keeps the fast-forwarded iterations out of the per-iteration costs and the
# modelled rates; the frames' functional statistics (fragments, early-terminated pixels, loss)
# are the same either way.
set -euo pipefail
vp="$1"; out="$2"
rm -rf "$out"; mkdir -p "$out"
args=(--quiet run --frames 3 --size 64x48 --set slam.init_iters=150 --set slam.mapping_iters=3
      --set slam.tracking_iters=10 --set slam.kf_interval=5)
"$vp" "${args[@]}" --out "$out/full"
"$vp" "${args[@]}" --out "$out/ff" --fast-forward 2
cmp "$out/full/trajectory.txt" "$out/ff/trajectory.txt"
cmp "$out/full/map.ply" "$out/ff/map.ply"
python3 - "$out" <<'PY'
import json, sys
out = sys.argv[1]
full = json.load(open(f"{out}/full/report.json"))
ff = json.load(open(f"{out}/ff/report.json"))
fr, fu = ff["frames"], full["frames"]
assert ff["summary"]["fast_forwarded_frames"] == 2, ff["summary"]["fast_forwarded_frames"]
assert full["summary"]["fast_forwarded_frames"] == 0
assert [f["fast_forwarded"] for f in fr] == [True, True, False], [f["fast_forwarded"] for f in fr]
assert not any(f["fast_forwarded"] for f in fu)
for f in fr[:2]:
    assert f["accel_cycles"] == 0 and abs(f["energy_j"] - f["sm_energy_j"]) < 1e-15, f  # the SMs' energy only
# the frames' functional statistics are the engine's, fast-forwarded or not
for a, b in zip(fr, fu):
    for k in ("fragments_visited", "fragments_blended", "pixels_rendered", "pixels_terminated", "loss", "gaussians"):
        assert a[k] == b[k], (a["index"], k, a[k], b[k])
assert fr[1]["pixels_terminated"] > 0  # (a fast-forwarded frame's early-termination count is checked)
assert fr[2]["accel_cycles"] > 0 and fu[2]["accel_cycles"] > 0
rel = abs(fr[2]["accel_cycles"] - fu[2]["accel_cycles"]) / fu[2]["accel_cycles"]
assert rel < 0.2, (fr[2]["accel_cycles"], fu[2]["accel_cycles"])
sc, scf = ff["host"]["systemc"], full["host"]["systemc"]
assert sc["fast_forwarded_iterations"] > 0 and scf["fast_forwarded_iterations"] == 0
assert sc["accelerator_iterations"] + sc["fast_forwarded_iterations"] == scf["accelerator_iterations"], (sc, scf)
mhz = ff["config"]["clock"]["freq_mhz"]
s2 = fr[2]["accel_cycles"] / (mhz * 1e6) + fr[2]["sm_ns"] * 1e-9
assert abs(ff["summary"]["modelled_fps_overall"] - 1 / s2) < 1e-6 * (1 / s2), (ff["summary"]["modelled_fps_overall"], 1 / s2)
assert abs(ff["summary"]["modelled_energy_per_frame_j"] - fr[2]["energy_j"]) < 1e-12 * max(1.0, fr[2]["energy_j"])
print("fast-forward ok: frame 2", fr[2]["accel_cycles"], "cycles vs", fu[2]["accel_cycles"], "in the full run")
PY
