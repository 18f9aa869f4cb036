#!/usr/bin/env bash
# swirl's Python package (#34): a venv with maturin, numpy, scipy, pytest, tqdm, freud and GSD's
# package (the independent programs the observables and the GSD reader are compared with);
# `pip install ./python` into it and pytest against independent values; then a wheel built by
# maturin installed into a fresh venv, from which the examples run (outside the source tree, so
# the wheel is what runs).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
# The extension crate is its own workspace (it links against Python): format and lints here.
cargo fmt --manifest-path python/Cargo.toml -- --check
cargo clippy --quiet --release --manifest-path python/Cargo.toml -- -D warnings
venv=target/python-venv
fresh=target/python-fresh
python3 -m venv "$venv"
"$venv/bin/pip" install -q --disable-pip-version-check "maturin>=1.5,<2" numpy scipy pytest tqdm freud-analysis "gsd==5.0.1"
"$venv/bin/pip" install -q --disable-pip-version-check ./python
# The command, built from the same sources, that the scene tests compare a Python run with.
cargo build --quiet --release --bin swirl
SWIRL_BIN="$root/target/release/swirl" "$venv/bin/python" -m pytest -q python/tests
rm -rf target/wheels/swirl-*.whl "$fresh"
"$venv/bin/maturin" build --quiet --release -m python/Cargo.toml -o target/wheels
python3 -m venv "$fresh"
"$fresh/bin/pip" install -q --disable-pip-version-check target/wheels/swirl-*.whl
cd /tmp
for e in "$root"/python/examples/*.py; do
  echo "--- $(basename "$e")"
  "$root/$fresh/bin/python" "$e"
done
