#!/usr/bin/env bash
# Pinocchio C++ on assets/hoap2.urdf, beside `cargo bench -p rns-control --bench model_update`.
# Not part of CI. Installs Pinocchio's C++ headers and libraries from PyPI (the `pin` wheel, with
# Eigen from `cmeel-eigen`) into a virtual environment, builds model_update.cpp with g++ -O3
# (baseline x86-64, like the Rust release build) and runs it. Needs python3 (venv), g++ and about a
# minute of compiling.
#   bench/pinocchio/run.sh [VENV]      (default VENV: target/pinocchio-venv)
#
# Versions (2026-12-15): pin 3.4.0, with cmeel-urdfdom 4.0.1 and cmeel-tinyxml2 10.0.0 pinned,
# because pip otherwise resolves urdfdom 6 while the wheel's libraries link urdfdom 4 (the Python
# module itself then fails to import). pin 4.1.0 does not build: g++ 14 fails inside
# <pinocchio/parsers/urdf.hpp> against that wheel's Boost 1.90 (`boost::get` of JointModelMimic in
# the joint variant, boost/variant/get.hpp:221).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
venv="${1:-$root/target/pinocchio-venv}"
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
fi
"$venv/bin/pip" install --quiet "pin==3.4.0" "cmeel-eigen==3.4.0.2" "cmeel-urdfdom==4.0.1" "cmeel-tinyxml2==10.0.0"
prefix="$(ls -d "$venv"/lib/python3*/site-packages/cmeel.prefix | head -n 1)"
out="$root/target/pinocchio"
mkdir -p "$out"
g++ -O3 -DNDEBUG -std=c++17 "$here/model_update.cpp" -o "$out/model_update" \
  -I"$prefix/include" -I"$prefix/include/eigen3" -I"$prefix/include/urdfdom_headers" -I"$prefix/include/urdfdom" \
  -L"$prefix/lib" -Wl,-rpath,"$prefix/lib" \
  -lpinocchio_parsers -lpinocchio_default -lurdfdom_model -lconsole_bridge -ltinyxml2 -lboost_filesystem
"$out/model_update" "$root/assets/hoap2.urdf"
