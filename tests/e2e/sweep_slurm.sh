#!/usr/bin/env bash
# sweep_slurm.sh VP OUTDIR: the sweep's Slurm executor against a single-node Slurm started here
# (slurm_local.sh): `sweep --executor slurm` submits one job array (--cpus-per-task from the
# points' sim.threads, the --max-running throttle, --sbatch-arg passed through) and a dependent
# collect job, and returns at once; once they have run, sweep.csv holds the 4 points (2 ok, 2
# failing by design) without a manual step.
set -eu
vp="$1"; out="$2"
here="$(cd "$(dirname "$0")" && pwd)"
rm -rf "$out"; mkdir -p "$out"
trap 'bash "$here/slurm_local.sh" stop "$out/slurm"' EXIT
conf=$(bash "$here/slurm_local.sh" start "$out/slurm" | sed -n 's/^SLURM_CONF=//p')
[ -n "$conf" ] || { echo "local Slurm did not start"; exit 1; }
export SLURM_CONF="$conf"
cat >"$out/grid.yaml" <<'YAML'
run: [--frames, 2, --size, 32x24, --set, slam.init_iters=10, --set, slam.tracking_iters=5, --set, slam.mapping_iters=3]
set:
  tech.gmu: [true, false]
  sim.flag_timeout_us: [100000, 0.001]
YAML
"$vp" sweep --grid "$out/grid.yaml" --out "$out/s" --executor slurm --partition test --time 10 --max-running 2 \
  --sbatch-arg=--comment=rtgs-sweep-test >"$out/submit.log" 2>&1 \
  || { echo "submission failed:"; cat "$out/submit.log"; exit 1; }
grep -q "submitted Slurm job array" "$out/submit.log" || { cat "$out/submit.log"; exit 1; }
grep -q "^#SBATCH --array=0,1,2,3%2$" "$out/s/sweep.sbatch" || { echo "array line:"; cat "$out/s/sweep.sbatch"; exit 1; }
grep -q "^#SBATCH --cpus-per-task=2$" "$out/s/sweep.sbatch" || { echo "cpus-per-task line:"; cat "$out/s/sweep.sbatch"; exit 1; }
job=$(cat "$out/s/slurm-job")
cjob=$(cat "$out/s/slurm-collect-job")
scontrol show job "$job" | grep -q "Comment=rtgs-sweep-test" || { echo "--sbatch-arg not passed:"; scontrol show job "$job"; exit 1; }
scontrol show job "$cjob" | grep -q "Dependency=afterany:$job" || { echo "collect job without its dependency:"; scontrol show job "$cjob"; exit 1; }
for _ in $(seq 600); do
  [ -z "$(squeue -h -j "$job" 2>/dev/null)" ] && break
  sleep 0.5
done
[ -z "$(squeue -h -j "$job" 2>/dev/null)" ] || { echo "job array $job still queued after 300 s"; squeue; exit 1; }
for _ in $(seq 120); do
  [ -z "$(squeue -h -j "$cjob" 2>/dev/null)" ] && [ -s "$out/s/sweep.csv" ] && break
  sleep 0.5
done
[ -s "$out/s/sweep.csv" ] || { echo "the collect job $cjob wrote no sweep.csv:"; cat "$out/s/collect.out" 2>/dev/null; exit 1; }
grep -q "4 points: 2 ok, 2 failed, 0 pending" "$out/s/collect.out" || { cat "$out/s/collect.out"; tail -3 "$out"/s/points/*/stderr.log; exit 1; }
echo "ok: Slurm job array $job ran 4 points (2 ok, 2 failed as intended); its collect job $cjob wrote sweep.csv"
