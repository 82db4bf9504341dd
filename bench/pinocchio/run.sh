#!/usr/bin/env bash
# Pinocchio C++ on the URDFs of the three shipped robots (HOAP-2, Unitree G1, PAL Talos), beside
# `cargo bench -p rns-control --bench model_update`. Not part of CI. Installs Pinocchio's C++
# headers and libraries from PyPI (the `pin` wheel, with Eigen from `cmeel-eigen`) into a virtual
# environment, builds model_update.cpp with g++ -O3 (baseline x86-64, like the Rust release build)
# once and runs it. Needs python3 (venv), g++ and about a minute of compiling. It runs
# target/pinocchio/model_update on each robot with the four frames of its profile
# (assets/robots/*/robot.toml): G1's sole frames, which the profile adds 35 mm below the
# ankle-roll links, are taken as those links (the cost is the same).
#   bench/pinocchio/run.sh [VENV]      (default VENV: target/pinocchio-venv)
#   bench/pinocchio/run.sh --build-only [VENV]
#   bench/pinocchio/run.sh --run-only  (the robots again, with the binary already built)
#
# Versions (2026-12-15): pin 3.4.0, with cmeel-urdfdom 4.0.1 and cmeel-tinyxml2 10.0.0 pinned,
# because pip otherwise resolves urdfdom 6 while the wheel's libraries link urdfdom 4 (the Python
# module itself then fails to import). pin 4.1.0 does not build: g++ 14 fails inside
# <pinocchio/parsers/urdf.hpp> against that wheel's Boost 1.90 (`boost::get` of JointModelMimic in
# the joint variant, boost/variant/get.hpp:221).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
out="$root/target/pinocchio"
mode=all
case "${1:-}" in --build-only | --run-only) mode="${1#--}"; shift ;; esac
venv="${1:-$root/target/pinocchio-venv}"

# The robots: URDF, then the right and left sole and the right and left hand frame of the profile.
robots() {
  "$out/model_update" "$root/assets/hoap2.urdf" RLEGEE LLEGEE RARMEE LARMEE
  "$out/model_update" "$root/assets/robots/g1/g1_29dof_rev_1_0.urdf" \
    right_ankle_roll_link left_ankle_roll_link right_rubber_hand left_rubber_hand
  "$out/model_update" "$root/assets/robots/talos/talos_reduced.urdf" \
    right_sole_link left_sole_link gripper_right_base_link gripper_left_base_link
}
if [ "$mode" = run-only ]; then
  robots
  exit
fi
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
fi
"$venv/bin/pip" install --quiet "pin==3.4.0" "cmeel-eigen==3.4.0.2" "cmeel-urdfdom==4.0.1" "cmeel-tinyxml2==10.0.0"
prefix="$(ls -d "$venv"/lib/python3*/site-packages/cmeel.prefix | head -n 1)"
mkdir -p "$out"
g++ -O3 -DNDEBUG -std=c++17 "$here/model_update.cpp" -o "$out/model_update" \
  -I"$prefix/include" -I"$prefix/include/eigen3" -I"$prefix/include/urdfdom_headers" -I"$prefix/include/urdfdom" \
  -L"$prefix/lib" -Wl,-rpath,"$prefix/lib" \
  -lpinocchio_parsers -lpinocchio_default -lurdfdom_model -lconsole_bridge -ltinyxml2 -lboost_filesystem
[ "$mode" = build-only ] || robots
