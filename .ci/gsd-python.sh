#!/usr/bin/env bash
# GSD's own Python package as the independent reader/writer of swirl's GSD files: installs it
# into a virtual environment under target/ci (nothing system-wide), then runs the tests that need
# it (tests/gsd_python.rs, ignored by a plain `cargo test`). Fails if it cannot be installed.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=target/ci/gsd-venv
if ! "$venv/bin/python3" -c "import gsd.hoomd, numpy" 2>/dev/null; then
  python3 -m venv "$venv"
  "$venv/bin/python3" -m pip install --quiet --disable-pip-version-check "gsd==5.0.1" numpy
fi
"$venv/bin/python3" -c "import gsd.version; print('GSD Python package', gsd.version.version)"
PATH="$PWD/$venv/bin:$PATH" cargo test --test gsd_python -- --ignored
