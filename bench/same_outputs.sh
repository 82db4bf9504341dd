#!/usr/bin/env bash
# bench/same_outputs.sh REV [SANDBOX ARGS...]: is every output of a run the same, byte for byte,
# with this checkout as with the commit REV? For refactors that must not change results (the
# house move of 2026-12-20 was checked with it). Builds REV in a temporary worktree (its own
# target folder, target/same-outputs, kept for the next call), runs both release binaries with
# the same arguments (default: the shipped run, frames and video included) and compares every
# file of the two output folders. Each binary runs in its own checkout's root, so it reads that
# commit's assets/ (and a relative `--config` names each commit's own file). Only what must
# differ is left out: the wall-time keys of summary.json and the two absolute paths of
# config_used.toml (output folder, URDF). Exit status 0: all the same.
#   bench/same_outputs.sh a93489c
#   bench/same_outputs.sh a93489c --no-render --set simulation.engine=exact
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
[ $# -ge 1 ] || { echo "usage: bench/same_outputs.sh REV [SANDBOX ARGS...]" >&2; exit 2; }
rev="$1"
shift
work="$(mktemp -d)"
cleanup() {
  git -C "$root" worktree remove --force "$work/base" >/dev/null 2>&1 || true
  rm -rf "$work"
}
trap cleanup EXIT
git -C "$root" worktree add --detach --quiet "$work/base" "$rev"
# The base keeps the patched Rapier it had: the vendored crate is part of the commit.
(cd "$work/base" && cargo build -q --release --bin sandbox --target-dir "$root/target/same-outputs")
(cd "$root" && cargo build -q --release --bin sandbox)
(cd "$work/base" && "$root/target/same-outputs/release/sandbox" --quiet --out "$work/a" "$@" >/dev/null) || echo "note: $rev's run exited with status $?"
(cd "$root" && "$root/target/release/sandbox" --quiet --out "$work/b" "$@" >/dev/null) || echo "note: this checkout's run exited with status $?"
differ=0
while IFS= read -r -d '' file; do
  rel="${file#"$work/a/"}"
  other="$work/b/$rel"
  case "$rel" in
    .sandbox-run.toml | .sandbox.lock) continue ;;  # the folder's manifest and lock: paths and the process
    summary.json) same() { cmp -s <(grep -v '"wall_time_s"\|"real_time_factor"' "$1") <(grep -v '"wall_time_s"\|"real_time_factor"' "$2"); } ;;
    config_used.toml) same() { cmp -s <(grep -v '^dir = \|^urdf = ' "$1") <(grep -v '^dir = \|^urdf = ' "$2"); } ;;
    *) same() { cmp -s "$1" "$2"; } ;;
  esac
  if [ ! -e "$other" ]; then
    echo "only with $rev: $rel"; differ=1
  elif ! same "$file" "$other"; then
    echo "differs: $rel"; differ=1
  fi
done < <(find "$work/a" -type f -print0 | sort -z)
while IFS= read -r -d '' file; do
  rel="${file#"$work/b/"}"
  [ -e "$work/a/$rel" ] || { echo "only in this checkout: $rel"; differ=1; }
done < <(find "$work/b" -type f -print0 | sort -z)
count="$(find "$work/a" -type f | wc -l)"
if [ "$differ" = 0 ]; then
  echo "same: all $count files of the run (wall time and absolute paths aside)"
fi
exit "$differ"
