#!/usr/bin/env bash
# Pinocchio C++ on assets/hoap2.urdf, beside `cargo bench -p rns-control --bench model_update`.
# Not part of CI. Installs Pinocchio's C++ headers and libraries from PyPI (the `pin` wheel, with
# Eigen and the URDF headers from `cmeel-eigen`, `cmeel-urdfdom-headers`) into a virtual environment, builds model_update.cpp with g++ -O3
# (baseline x86-64, like the Rust release build) and runs it. Needs python3 (venv) and g++.
#   bench/pinocchio/run.sh [VENV]      (default VENV: target/pinocchio-venv)
#
# Status (2026-12-15): the install works (pin 4.1.0 ships Pinocchio's headers and shared
# libraries), but g++ 14 fails inside <pinocchio/parsers/urdf.hpp> against the wheel's Boost 1.90
# (`boost::get` of JointModelMimic in the joint variant, boost/variant/get.hpp:221), and the wheel
# lacks <pinocchio/serialization/model.hpp> to load a model saved by the Python bindings instead.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
venv="${1:-$root/target/pinocchio-venv}"
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
fi
"$venv/bin/pip" install --quiet "pin==4.1.0" "cmeel-eigen==3.4.1" "cmeel-urdfdom-headers==3.0.0"
prefix="$(ls -d "$venv"/lib/python3*/site-packages/cmeel.prefix | head -n 1)"
out="$root/target/pinocchio"
mkdir -p "$out"
g++ -O3 -DNDEBUG -std=c++17 "$here/model_update.cpp" -o "$out/model_update" \
  -I"$prefix/include" -I"$prefix/include/eigen3" -I"$prefix/include/urdfdom_headers" -I"$prefix/include/urdfdom" \
  -L"$prefix/lib" -Wl,-rpath,"$prefix/lib" \
  -lpinocchio_parsers -lpinocchio_default -lurdfdom_model -lconsole_bridge -ltinyxml2 -lboost_filesystem
"$out/model_update" "$root/assets/hoap2.urdf"
