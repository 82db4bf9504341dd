#!/usr/bin/env bash
# rns-control's model update beside Pinocchio's, interleaved: ROUNDS rounds (default 3), each
# running, robot by robot (HOAP-2, G1, Talos), `cargo bench -p rns-control --bench model_update`
# filtered to that robot, then Pinocchio C++ on the same URDF (target/pinocchio/model_update, built
# by bench/pinocchio/run.sh), and printing the two times and their ratio. On a machine whose speed
# drifts by tens of percent within minutes, the ratio of two measurements taken seconds apart is
# what carries over; the last lines give each robot's median ratio over the rounds.
#   bench/pinocchio/side_by_side.sh [ROUNDS] [criterion args...]
#     (default criterion args: --warm-up-time 1 --measurement-time 5)
# Rust: criterion's estimate (the middle value of its `time:` line); Pinocchio: the median over 31
# runs of 5000 `all_terms` updates (computeAllTerms + G + 4 frame Jacobians).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
cd "$root"
rounds="${1:-3}"
shift || true
args=("$@")
[ ${#args[@]} -gt 0 ] || args=(--warm-up-time 1 --measurement-time 5)
pin="$root/target/pinocchio/model_update"
[ -x "$pin" ] || { echo "$pin is not built: run bench/pinocchio/run.sh --build-only" >&2; exit 1; }
declare -A urdf frames
urdf[hoap2]=assets/hoap2.urdf
frames[hoap2]="RLEGEE LLEGEE RARMEE LARMEE"
urdf[g1]=assets/robots/g1/g1_29dof_rev_1_0.urdf
frames[g1]="right_ankle_roll_link left_ankle_roll_link right_rubber_hand left_rubber_hand"
urdf[talos]=assets/robots/talos/talos_reduced.urdf
frames[talos]="right_sole_link left_sole_link gripper_right_base_link gripper_left_base_link"
# Criterion's time in µs: the middle value of the `time: [lo mid hi]` line.
us() {
  awk '/time:/ { v = $(NF-3); u = $(NF-2); sub(/^\[/, "", v); f = (u == "ns" ? 0.001 : (u == "ms" ? 1000 : 1)); printf "%.2f", v * f; exit }'
}
cargo bench -q -p rns-control --bench model_update --no-run
date -u +"%F %T UTC"; uptime
echo "round robot  rns-control_us pinocchio_us ratio"
declare -A ratios
for r in $(seq 1 "$rounds"); do
  for robot in hoap2 g1 talos; do
    rust=$(cargo bench -q -p rns-control --bench model_update -- "${args[@]}" "^$robot update_all" 2>&1 | us)
    # shellcheck disable=SC2086
    pinocchio=$("$pin" "${urdf[$robot]}" ${frames[$robot]} | awk '/^all_terms/ { print $3 }')
    ratio=$(awk -v a="$rust" -v b="$pinocchio" 'BEGIN { printf "%.2f", a / b }')
    ratios[$robot]="${ratios[$robot]:-} $ratio"
    printf "%5d %-6s %14s %12s %5s\n" "$r" "$robot" "$rust" "$pinocchio" "$ratio"
  done
done
for robot in hoap2 g1 talos; do
  # shellcheck disable=SC2086
  median=$(printf "%s\n" ${ratios[$robot]} | sort -g | awk '{ a[NR] = $1 } END { print (NR % 2 ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2) }')
  echo "$robot: median ratio rns-control / Pinocchio over $rounds rounds: $median (goal <= 0.5)"
done
uptime
