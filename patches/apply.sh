#!/usr/bin/env bash
# The project's patch to Rapier, kept honest: vendor/rapier3d-f64 is exactly the published
# rapier3d-f64 crate of the version pinned in Cargo.lock, plus patches/*.diff, plus a
# rustfmt.toml that keeps `cargo fmt --all` from reformatting Rapier's code with ours.
#
#   patches/apply.sh           rebuild vendor/rapier3d-f64 from the pristine crate and the diff
#   patches/apply.sh --check   verify that the committed vendor/rapier3d-f64 is pristine + diff
#                              (.ci/run does this; exits 1 and shows the difference otherwise)
#   patches/apply.sh --diff    after editing vendor/rapier3d-f64: rewrite the diff from it
#   patches/apply.sh --pristine DIR   extract the pristine crate into DIR (for benchmarks and
#                              for recording reference data against the unpatched crate)
#
# The pristine crate is taken from cargo's download cache when it is there, else downloaded from
# static.crates.io; either way its SHA-256 must equal the checksum crates.io publishes (the one
# Cargo.lock recorded before the patch was wired in).
set -euo pipefail

CRATE=rapier3d-f64
VERSION=0.36.1
SHA256=f4588855e9c5451702147b5c6ddff4d93887f1e59c9504b6ac3571818f6ec3d2
DIFF=rapier3d-f64-0.36.1-multibody-mass-matrix.diff

root="$(cd "$(dirname "$0")/.." && pwd)"
vendor="$root/vendor/$CRATE"
diff_file="$root/patches/$DIFF"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

# Extracts the verified pristine crate into "$1" (which must not exist).
pristine() {
  local dest="$1" file="$work/$CRATE-$VERSION.crate" cached
  cached="$(ls "${CARGO_HOME:-$HOME/.cargo}"/registry/cache/*/"$CRATE-$VERSION.crate" 2>/dev/null | head -n 1 || true)"
  if [ -n "$cached" ]; then
    cp "$cached" "$file"
  else
    curl --fail --silent --show-error --location --retry 3 \
      "https://static.crates.io/crates/$CRATE/$CRATE-$VERSION.crate" -o "$file"
  fi
  local got
  got="$(sha256sum "$file" | cut -d' ' -f1)"
  if [ "$got" != "$SHA256" ]; then
    echo "patches/apply.sh: $CRATE-$VERSION.crate has SHA-256 $got, expected $SHA256" >&2
    exit 1
  fi
  mkdir -p "$work/extract"
  tar -xzf "$file" -C "$work/extract"
  mv "$work/extract/$CRATE-$VERSION" "$dest"
}

# Pristine + diff + rustfmt.toml into "$1".
build() {
  local dest="$1"
  pristine "$dest"
  (cd "$dest" && patch --quiet --strip=1 --forward --no-backup-if-mismatch < "$diff_file")
  cat > "$dest/rustfmt.toml" <<'TOML'
# Not part of the published crate: written by patches/apply.sh so that `cargo fmt --all` in the
# sandbox workspace formats this vendored crate the way upstream does (rustfmt defaults, the
# crate's edition), not with the workspace's rustfmt.toml.
edition = "2024"
style_edition = "2024"
TOML
}

case "${1:-}" in
  "")
    build "$work/new"
    rm -rf "$vendor"
    mkdir -p "$(dirname "$vendor")"
    mv "$work/new" "$vendor"
    echo "vendor/$CRATE = $CRATE $VERSION + patches/$DIFF"
    ;;
  --check)
    build "$work/new"
    if ! diff -r "$work/new" "$vendor"; then
      echo "patches/apply.sh --check: vendor/$CRATE is not $CRATE $VERSION + patches/$DIFF;" \
        "run patches/apply.sh (or --diff after editing vendor/$CRATE)" >&2
      exit 1
    fi
    echo "vendor/$CRATE == $CRATE $VERSION + patches/$DIFF"
    ;;
  --diff)
    pristine "$work/a"
    cp -r "$vendor" "$work/b"
    rm -f "$work/b/rustfmt.toml"
    # No timestamps in the file headers, so that an unchanged patch gives an unchanged diff.
    (cd "$work" && { diff -ruN a b || [ $? -eq 1 ]; } | sed -E 's/^(---|\+\+\+) ([^\t]+)\t.*$/\1 \2/' > "$diff_file")
    echo "patches/$DIFF rewritten from vendor/$CRATE"
    ;;
  --pristine)
    [ -n "${2:-}" ] || { echo "usage: patches/apply.sh --pristine DIR" >&2; exit 2; }
    [ ! -e "$2" ] || { echo "patches/apply.sh: $2 exists" >&2; exit 2; }
    pristine "$work/p"
    mkdir -p "$(dirname "$2")"
    mv "$work/p" "$2"
    echo "pristine $CRATE $VERSION in $2"
    ;;
  *)
    echo "usage: patches/apply.sh [--check | --diff | --pristine DIR]" >&2
    exit 2
    ;;
esac
