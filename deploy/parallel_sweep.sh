#!/usr/bin/env bash
# GNU parallel: 4 shards of one sweep at once (add `-S host1,host2 --wd ...` to spread them over
# hosts sharing OUT), then the merge. The one-liner is the last two lines.
set -euo pipefail
SANDBOX=${SANDBOX:-sandbox}
OUT=${OUT:-out/sweep_delay}
# EXTRA: more flags for every shard, e.g. EXTRA="--set simulation.duration=0.3" for a quick try.
EXTRA=${EXTRA:-}
parallel -j 4 "$SANDBOX" $EXTRA sweep --vary perturbation.latency.sensor_steps=0,5,10,20 --seeds 25 --set perturbation.sensing.joint_angle_noise=5e-4 --jobs 1 --quiet --out "$OUT" --shard {}/4 ::: 1 2 3 4 \
  && "$SANDBOX" sweep merge "$OUT"
