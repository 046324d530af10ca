#!/usr/bin/env bash
# engines_equal.sh VP OUTDIR ARGS...: runs `rtgs-vp run ARGS` with --engine functional and with
# --engine platform under --hw rtgs, baseline and edge-gpu, and requires the same SLAM run:
# byte-identical trajectory.txt and map.ply, and per frame the same Gaussian count, iteration
# counts, pruned count, tracking resolution and loss. The platform computes every image and
# gradient on the modelled units with the golden arithmetic, so only timing may differ
# (docs/slam.md, "The two engines"). The run must exercise what could make the engines drift apart: mapping
# on a keyframe after frame 0 (keyframe pose refinement), adaptive pruning and downsampling.
# The platform run is also repeated with sim.lookahead=false (Steps 1-3 always computed in
# place): its report must be the same in every modelled figure, and the default run must have
# taken results from the lookahead.
set -eu
vp="$1"; out="$2"; shift 2
rm -rf "$out"
"$vp" --quiet run --engine functional --out "$out/functional" "$@"
"$vp" --quiet run --engine platform --out "$out/platform" "$@"
"$vp" --quiet --hw baseline run --engine platform --out "$out/platform-baseline" "$@"
"$vp" --quiet --hw edge-gpu run --engine platform --out "$out/platform-edge-gpu" "$@"
"$vp" --quiet --set sim.lookahead=false run --engine platform --out "$out/platform-no-lookahead" "$@"
for r in platform platform-baseline platform-edge-gpu; do
  for f in trajectory.txt map.ply; do
    cmp "$out/functional/$f" "$out/$r/$f" || { echo "$f differs between the functional engine and $r"; exit 1; }
  done
done
python3 - "$out" <<'PY'
import json, sys
out = sys.argv[1]
keys = ("index", "keyframe", "gaussians", "tracking_iterations", "refine_iterations", "mapping_iterations",
        "pruned", "width", "height", "loss", "intersections", "fragments_visited", "fragments_blended",
        "pixels_rendered", "pixels_terminated")
ref = json.load(open(f"{out}/functional/report.json"))
frames = ref["frames"]
assert any(f["keyframe"] and f["index"] > 0 and f["mapping_iterations"] > 0 for f in frames), \
    "the run maps no keyframe after frame 0: choose arguments that do"
assert any(f["pruned"] > 0 for f in frames), "the run prunes nothing: choose arguments that do"
assert any(f["width"] < frames[0]["width"] for f in frames), "the run never downsamples: choose arguments that do"
for run in ("platform", "platform-baseline", "platform-edge-gpu"):
    got = json.load(open(f"{out}/{run}/report.json"))
    assert len(got["frames"]) == len(frames), f"{run}: {len(got['frames'])} frames, functional {len(frames)}"
    for a, b in zip(frames, got["frames"]):
        for k in keys:
            assert a[k] == b[k], f"{run}: frame {a['index']}: {k} = {b[k]}, functional engine {a[k]}"
    for k in ("ate_rmse_m", "psnr_db", "gaussians_final", "fragments_visited_per_pixel",
              "fragments_blended_per_pixel", "early_termination_fraction"):
        assert ref["summary"][k] == got["summary"][k], f"{run}: summary.{k} = {got['summary'][k]}, functional {ref['summary'][k]}"
def modelled(rep):
    rep = dict(rep)
    rep.pop("host", None)  # host time and the lookahead's own counts
    rep.pop("config", None)
    rep["summary"] = {k: v for k, v in rep["summary"].items() if k != "sim_wall_s"}
    return rep
la = json.load(open(f"{out}/platform/report.json"))
hits = la["host"]["systemc"]["lookahead"]["forward_hits"]
assert hits > 0, "the platform run took nothing from the lookahead (sim.lookahead)"
assert modelled(la) == modelled(json.load(open(f"{out}/platform-no-lookahead/report.json"))), \
    "sim.lookahead=false changes the platform's report"
kfs = sum(1 for f in frames if f["keyframe"])
print(f"ok: engines agree: {len(frames)} frames ({kfs} keyframes, {sum(f['pruned'] for f in frames)} pruned), "
      f"trajectory.txt, map.ply, per-frame counts and losses identical; the lookahead's {hits} hits change no figure")
PY
