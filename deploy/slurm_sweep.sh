#!/usr/bin/env bash
# Slurm job array: 4 shards of one sweep, then a dependent merge job.
#
#   bash deploy/slurm_sweep.sh     # on the login node: submits the array and a dependent merge job
#   sbatch deploy/slurm_sweep.sh   # the array alone; merge later with: sandbox sweep merge "$OUT"
#
# Shard m of the array runs `sandbox sweep ... --shard-from-env`: m = SLURM_ARRAY_TASK_ID -
# SLURM_ARRAY_TASK_MIN + 1 and n = SLURM_ARRAY_TASK_COUNT, so --array=1-4 and --array=0-3 both work.
# OUT must be on a file system every node sees (all shards write into it, each its own files).
#SBATCH --job-name=sandbox-sweep
#SBATCH --array=1-4
#SBATCH --cpus-per-task=2
#SBATCH --time=01:00:00
#SBATCH --requeue
set -euo pipefail
SANDBOX=${SANDBOX:-sandbox}          # `cargo install --path crates/sandbox` puts it on PATH
OUT=${OUT:-$PWD/out/sweep_delay}
SWEEP=(--vary perturbation.latency.sensor_steps=0,5,10,20 --seeds 25 --set perturbation.sensing.joint_angle_noise=5e-4)
# EXTRA: more flags for every shard, e.g. EXTRA="--set simulation.duration=0.3" for a quick try.
read -r -a EXTRA_ARGS <<< "${EXTRA:-}"

if [[ -z "${SLURM_ARRAY_TASK_ID:-}" ]]; then
  # Not inside the array: submit it, and the merge to run after every shard succeeded.
  array=$(sbatch --parsable "$0")
  sbatch --dependency=afterok:"$array" --job-name=sandbox-merge --wrap "$SANDBOX sweep merge $OUT"
  exit 0
fi
# A requeued (preempted) task resumes: rows already in OUT/shard-M-of-N.csv are not run again.
exec "$SANDBOX" "${EXTRA_ARGS[@]}" sweep "${SWEEP[@]}" --jobs "${SLURM_CPUS_PER_TASK:-1}" --out "$OUT" --shard-from-env --quiet
