#!/usr/bin/env bash
# VTK's own Python package (vtkXMLPolyDataReader, as ParaView reads files) as the independent
# reader of swirl's .vtp series: installs it into a virtual environment under target/ci (nothing
# system-wide), then runs the test that needs it (tests/vtk.rs, ignored by a plain
# `cargo test`). Fails if it cannot be installed.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=target/ci/vtk-venv
if ! "$venv/bin/python3" -c "import vtk, numpy" 2>/dev/null; then
  python3 -m venv "$venv"
  "$venv/bin/python3" -m pip install --quiet --disable-pip-version-check "vtk==9.7.2" numpy
fi
"$venv/bin/python3" -c "import vtk; print('VTK Python package', vtk.vtkVersion.GetVTKVersion())"
PATH="$PWD/$venv/bin:$PATH" cargo test --test vtk -- --ignored
