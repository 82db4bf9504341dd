#!/usr/bin/env bash
# CI (called by .ci/run; docs/testing.md, "Slurm and GNU parallel"): deploy/slurm_sweep.sh on a
# real one-node Slurm (slurmctld and slurmd on localhost, munge for authentication, a slurm.conf
# written here) and deploy/parallel_sweep.sh with GNU parallel, each as docs/sweeps.md says, with
# a short duration through EXTRA. Their merged sweep.csv and robustness.csv must be byte-identical
# to a one-machine `sandbox sweep` of the same definition (which gives the duration after `sweep`,
# not before it as EXTRA does, so a dropped flag would show). Needs root (apt-get, the daemons).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
t0=$(date +%s)
export DEBIAN_FRONTEND=noninteractive
missing=""
for pkg in slurmctld slurmd slurm-client munge parallel; do
  dpkg -s "$pkg" >/dev/null 2>&1 || missing="$missing $pkg"
done
if [ -n "$missing" ]; then
  apt-get update
  # shellcheck disable=SC2086
  apt-get install -y --no-install-recommends $missing
fi
# SANDBOX: a sandbox binary already built (default: build it). The jobs run in another folder,
# so a path is made absolute.
if [ -z "${SANDBOX:-}" ]; then
  cargo build -p sandbox --bin sandbox
  SANDBOX="${CARGO_TARGET_DIR:-$root/target}/debug/sandbox"
fi
case "$SANDBOX" in */*) SANDBOX=$(realpath "$SANDBOX") ;; esac
[ -x "$SANDBOX" ] || command -v "$SANDBOX" >/dev/null || { echo "cluster_sweeps: SANDBOX=$SANDBOX is not a program" >&2; exit 1; }
export SANDBOX
t1=$(date +%s)

work=$(mktemp -d /tmp/cluster_sweeps.XXXXXX)
EXTRA="--set simulation.duration=0.3"
export EXTRA
# The definition of deploy/*_sweep.sh, run on one machine.
"$SANDBOX" sweep --vary perturbation.latency.sensor_steps=0,5,10,20 --seeds 25 \
  --set perturbation.sensing.joint_angle_noise=5e-4 --set simulation.duration=0.3 --quiet --out "$work/one" >/dev/null
same() {
  for f in sweep.csv robustness.csv; do
    if ! cmp "$work/one/$f" "$1/$f"; then
      echo "cluster_sweeps: $2: $f differs from the one-machine sweep's" >&2
      exit 1
    fi
  done
  echo "cluster_sweeps: $2: sweep.csv and robustness.csv byte-identical to the one-machine sweep"
}

# --- Slurm: munge, slurmctld and slurmd on localhost.
if [ ! -s /etc/munge/munge.key ]; then
  mkdir -p /etc/munge
  dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key 2>/dev/null
fi
chown -R munge:munge /etc/munge /var/lib/munge /var/log/munge 2>/dev/null || true
mkdir -p /run/munge && chown munge:munge /run/munge
chmod 400 /etc/munge/munge.key
pgrep -x munged >/dev/null || runuser -u munge -- /usr/sbin/munged
mkdir -p /etc/slurm /var/spool/slurmctld /var/spool/slurmd /var/log/slurm
cat > /etc/slurm/slurm.conf <<EOF
# Written by .ci/cluster_sweeps.sh: a one-node cluster on localhost.
ClusterName=ci
SlurmctldHost=localhost
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
NodeName=localhost CPUs=$(nproc) State=UNKNOWN
PartitionName=ci Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
stop_slurm() {
  # No job of ours is left queued in the saved state for whoever starts Slurm next.
  scancel --user="$(id -un)" 2>/dev/null || true
  pkill_pid() { [ -f "$1" ] && kill "$(cat "$1")" 2>/dev/null || true; }
  pkill_pid /run/slurmctld.pid
  pkill_pid /run/slurmd.pid
}
trap stop_slurm EXIT
# -c: a cluster with no past. The machine may keep /var/spool from an earlier run (a job that
# waits forever on a failed array once kept `squeue` from ever emptying here).
rm -rf /var/spool/slurmd/*
slurmctld -c -i -f /etc/slurm/slurm.conf
slurmd -N localhost -f /etc/slurm/slurm.conf
for _ in $(seq 60); do
  sinfo -h -o %t 2>/dev/null | grep -q idle && break
  sleep 1
done
sinfo -h -o %t | grep -q idle || { echo "cluster_sweeps: the Slurm node never became idle" >&2; cat /var/log/slurm/*.log >&2; exit 1; }
t2=$(date +%s)

# As docs/sweeps.md says: on the login node, `bash deploy/slurm_sweep.sh` submits the array and
# the dependent merge; OUT on a folder every node sees.
mkdir -p "$work/jobs"
(cd "$work/jobs" && OUT="$work/slurm" bash "$root/deploy/slurm_sweep.sh")
job_logs() {
  squeue >&2 || true
  for f in "$work"/jobs/slurm-*.out; do
    [ -f "$f" ] && { echo "--- $f" >&2; tail -n 20 "$f" >&2; }
  done
  tail -n 30 /var/log/slurm/slurmctld.log >&2 || true
}
# Only this script's jobs are queued (slurmctld -c above); a shard that failed leaves the merge
# waiting forever, which Slurm names DependencyNeverSatisfied: stop at once and show why.
for _ in $(seq 600); do
  queue=$(squeue -h -o '%i %r' 2>/dev/null || echo "squeue failed")
  [ -z "$queue" ] && break
  if grep -q DependencyNeverSatisfied <<<"$queue"; then
    echo "cluster_sweeps: a shard of the Slurm array failed, so the merge job can never run:" >&2
    job_logs
    exit 1
  fi
  sleep 1
done
[ -z "$(squeue -h)" ] || { echo "cluster_sweeps: Slurm jobs still queued after 10 minutes" >&2; job_logs; exit 1; }
if [ ! -f "$work/slurm/robustness.csv" ]; then
  echo "cluster_sweeps: the Slurm merge job wrote no robustness.csv; job logs:" >&2
  job_logs
  exit 1
fi
same "$work/slurm" "deploy/slurm_sweep.sh on Slurm"
t3=$(date +%s)

# --- GNU parallel: the one-liner of deploy/parallel_sweep.sh.
OUT="$work/parallel" bash deploy/parallel_sweep.sh >/dev/null
same "$work/parallel" "deploy/parallel_sweep.sh with GNU parallel"
t4=$(date +%s)
echo "cluster_sweeps: install and build $((t1 - t0)) s, Slurm up $((t2 - t1)) s, Slurm sweep $((t3 - t2)) s, GNU parallel sweep $((t4 - t3)) s"
rm -rf "$work"
