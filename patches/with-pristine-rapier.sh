#!/usr/bin/env bash
# Runs a cargo command against the pristine, unpatched rapier3d-f64 (the published crate of the
# pinned version) instead of vendor/rapier3d-f64, for before/after comparisons:
#
#   patches/with-pristine-rapier.sh bench -p sandbox --bench plant_step     # "before" benchmark
#   patches/with-pristine-rapier.sh run --release --bin sandbox -- --no-render --out out/pristine
#
# The pristine crate is extracted (checksum-verified, by patches/apply.sh --pristine) into
# target/rapier-pristine/ once; `--config patch.crates-io...` then takes precedence over the
# workspace's [patch.crates-io]. The target directory is shared: cargo keeps the two builds of
# Rapier and of the crates depending on it apart, so switching back and forth rebuilds nothing
# twice (only the unsuffixed copies, e.g. target/release/sandbox, belong to the last build).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
pristine="$root/target/rapier-pristine/rapier3d-f64"
if [ ! -f "$pristine/Cargo.toml" ]; then
  rm -rf "$pristine"
  "$root/patches/apply.sh" --pristine "$pristine" >&2
fi
[ $# -gt 0 ] || { echo "usage: patches/with-pristine-rapier.sh CARGO_SUBCOMMAND [ARGS...]" >&2; exit 2; }
# The `pristine-rapier` feature leaves out what only the patched crate has: rns-plant's, which the
# sandbox's forwards (and the sandbox's tests read); `-p rns-plant` alone takes rns-plant's.
subcommand="$1"
shift
feature="sandbox/pristine-rapier"
previous=""
for arg in "$@"; do
  if [ "$arg" = "--package=rns-plant" ] || { [ "$arg" = "rns-plant" ] && { [ "$previous" = "-p" ] || [ "$previous" = "--package" ]; }; }; then
    feature="rns-plant/pristine-rapier"
  fi
  previous="$arg"
done
exec cargo --config "patch.crates-io.rapier3d-f64.path=\"$pristine\"" "$subcommand" --features "$feature" "$@"
