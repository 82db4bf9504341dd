#!/usr/bin/env bash
# Records crates/rns-plant/tests/data/rapier_pristine.json, the reference that
# crates/rns-plant/tests/rapier_patch.rs checks the patched Rapier against: the same test, compiled
# against the published, unpatched rapier3d-f64 (patches/with-pristine-rapier.sh), writes what
# that crate computes. Rerun it only if that test's scene or assets/hoap2.urdf changes.
set -euo pipefail
cd "$(dirname "$0")/.."
RECORD_RAPIER_PRISTINE_REFERENCE=1 patches/with-pristine-rapier.sh test -p rns-plant --test integration \
  -- --exact rapier_patch::patched_step_equals_the_published_crate --nocapture
