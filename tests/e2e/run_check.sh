#!/usr/bin/env bash
# run_check.sh VP OUTDIR ENGINE ARGS...: a short SLAM run; the report must have every
# summary field, one record per frame, a trajectory line per frame, a map, and a small ATE.
set -eu
vp="$1"; out="$2"; engine="$3"; shift 3
rm -rf "$out"
"$vp" run --engine "$engine" --out "$out" --quiet "$@"
for f in report.json trajectory.txt map.ply; do [ -s "$out/$f" ] || { echo "missing $f"; exit 1; }; done
python3 - "$out" <<'PY'
import json, sys
d = json.load(open(sys.argv[1] + "/report.json"))
s = d["summary"]
need = ["frames", "keyframes", "ate_rmse_m", "ate_rmse_keyframes_m", "psnr_db", "ssim", "gaussians_final",
        "modelled_fps_tracking", "modelled_fps_overall", "modelled_energy_per_frame_j", "modelled_power_w", "sim_wall_s"]
missing = [k for k in need if k not in s]
assert not missing, f"summary misses {missing}"
assert s["frames"] == 4 and len(d["frames"]) == 4, s["frames"]
assert s["keyframes"] >= 1
assert s["ate_rmse_m"] is not None and s["ate_rmse_m"] < 0.05, f"ATE {s['ate_rmse_m']}"
assert s["gaussians_final"] > 50
for f in d["frames"]:
    for k in ["keyframe", "width", "height", "tracking_iterations", "loss", "gaussians", "accel_cycles", "energy_j"]:
        assert k in f, k
if d["engine"] == "platform":
    assert s["modelled_fps_overall"] and s["modelled_fps_overall"] > 0
    assert "units" in d and len(d["units"]["re"]) == 16
    m = d["memory"]
    assert m["dram"]["model"] == "lpddr5" and 0 < m["dram"]["bus_utilization"] < 1, m["dram"]
    assert 0 <= m["dram"]["row_hit_rate"] <= 1 and m["dram"]["activates"] > 0
    dram_read = sum(v["dram_bytes_read"] for v in m["by_initiator"].values())
    assert 0 < dram_read <= m["dram"]["bytes_read"]
    # the RTGS units read at least what the GSC filled from the L2, and the L2 is far from
    # moving more than its ports could (4 x 64 B per 500 MHz cycle)
    sc = d["host"]["systemc"]
    assert sc["accelerator_iterations"] > 0 and sc["thread_waits"] > sc["accelerator_iterations"], sc
    assert sc["transactions"] > 0 and sc["delta_cycles"] > 0, sc
    rt = m["by_initiator"]["rtgs"]
    assert rt["l2_bytes_read"] >= d["units"]["gaussian_sharing_cache"]["fill_bytes"] * 0.99
    assert rt["l2_bytes_read"] + rt["l2_bytes_written"] <= 128e9 * s["simulated_seconds"]
print(f"ok: {s['frames']} frames, {s['keyframes']} keyframes, ATE {100*s['ate_rmse_m']:.2f} cm")
PY
n=$(grep -vc '^#' "$out/trajectory.txt")
[ "$n" = 4 ] || { echo "trajectory has $n poses"; exit 1; }
