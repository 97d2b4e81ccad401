#!/usr/bin/env bash
# The deploy clients outside Rust: the C ABI's test program (compiled with the system cc by
# the foresight-c tests, which `cargo test --workspace` also runs) and the Python package,
# built from ./python into a throw-away venv (pip fetches maturin from PyPI for the build)
# and tested with pytest against the `foresight` binary; then clippy and rustfmt on the
# Python crate, which is outside the workspace.
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$(pwd)
export PYTHONDONTWRITEBYTECODE=1

cargo test --release -p foresight-c
cargo build --release -p foresight

venv=$(mktemp -d /tmp/foresight-venv.XXXXXX)
trap 'rm -rf "$venv"' EXIT
python3 -m venv "$venv"
"$venv/bin/pip" install --quiet pytest==9.2.0 numpy==2.4.6
# The package build shares the workspace's target folder, so the deploy crate is reused.
CARGO_TARGET_DIR="$repo/target" "$venv/bin/pip" install --quiet "$repo/python"
# Run from outside python/ so `import foresight` is the installed package, not the sources.
(cd "$venv" && FORESIGHT_BIN="$repo/target/release/foresight" \
    "$venv/bin/python" -m pytest -q -p no:cacheprovider "$repo/python/tests")

CARGO_TARGET_DIR="$repo/target" cargo clippy --release --manifest-path python/Cargo.toml -- -D warnings
cargo fmt --manifest-path python/Cargo.toml --check
