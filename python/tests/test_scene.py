"""swirl.scene.run against the command: the same scene run by `swirl run` (the binary built from
the same sources, SWIRL_BIN or target/release/swirl) writes byte-identical results.json and
CSVs; the returned arrays are the CSVs' columns to the bit; a dict of the file's tables (read by
Python's tomllib) runs the same scene; bad input as OSError and ValueError."""

import csv
import os
import pathlib
import subprocess
import tomllib

import numpy as np
import pytest

from swirl import scene

HERE = pathlib.Path(__file__).parent
TINY = HERE / "scenes" / "tiny.toml"
ROOT = HERE.parent.parent


def swirl_bin():
    path = pathlib.Path(os.environ.get("SWIRL_BIN", ROOT / "target" / "release" / "swirl"))
    if not path.exists():
        pytest.skip(f"the swirl command is not built ({path}); .ci/python.sh builds it")
    return path


def files(folder):
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.suffix in (".csv", ".json") and p.name != "timing.json"}


def test_a_run_from_python_writes_the_commands_files_to_the_byte(tmp_path):
    r = scene.run(TINY, out=tmp_path / "py", progress=False)
    subprocess.run(
        [swirl_bin(), "run", TINY, "--out", tmp_path / "cli", "--no-plots"],
        check=True,
        capture_output=True,
    )
    ours, theirs = files(tmp_path / "py"), files(tmp_path / "cli")
    assert sorted(ours) == sorted(theirs) and "results.json" in ours
    for name in theirs:
        assert ours[name] == theirs[name], name
    assert os.fspath(r.out) == os.fspath(tmp_path / "py")


def test_the_arrays_are_the_csv_columns_and_a_dict_runs_the_same_scene(tmp_path):
    r = scene.run(TINY, out=tmp_path / "file", progress=False)
    assert sorted(r.curves) == [
        "mean_square_displacement",
        "velocity_autocorrelation",
        "velocity_correlation",
        "velocity_structure",
    ]
    g = r["velocity_structure"]
    path = tmp_path / "file" / "velocity_structure.csv"
    rows = list(csv.reader(l for l in path.read_text().splitlines() if not l.startswith("#")))
    header, table = rows[0], np.array([[float(x) for x in r] for r in rows[1:]])
    assert all(len(r) == len(header) for r in rows)  # labels with commas are quoted
    columns = dict(zip(header, table.T))
    np.testing.assert_array_equal(g.x, columns["q"])
    np.testing.assert_array_equal(g.y, columns["G(q)"])
    np.testing.assert_array_equal(g.se, columns["standard_error"])
    for label, values in g.predictions.items():
        np.testing.assert_array_equal(values, columns[label])
    assert any(l.startswith("modes") for l in g.predictions)
    with pytest.raises(ValueError):
        g.y[0] = 0.0  # read-only
    d = scene.run(tomllib.loads(TINY.read_text()), out=tmp_path / "dict", progress=False)
    assert files(tmp_path / "dict") == files(tmp_path / "file")
    assert d.raw == r.raw


def test_bad_input_raises_oserror_and_value_error_naming_it(tmp_path):
    with pytest.raises(OSError, match="no-such.toml"):
        scene.run(tmp_path / "no-such.toml", out=tmp_path / "x", progress=False)
    tables = tomllib.loads(TINY.read_text())
    tables["dynamics"]["persistance_time"] = tables["dynamics"].pop("persistence_time")
    with pytest.raises(ValueError, match="persistance_time"):
        scene.run(tables, out=tmp_path / "y", progress=False)
    tables = tomllib.loads(TINY.read_text())
    tables["dynamics"]["dt"] = None
    with pytest.raises(ValueError, match="null"):
        scene.run(tables, out=tmp_path / "z", progress=False)


def test_a_callable_sees_the_runs_progress_to_its_last_step(tmp_path):
    calls = []
    scene.run(TINY, out=tmp_path / "cb", progress=lambda done, total: calls.append((done, total)))
    d = tomllib.loads(TINY.read_text())["dynamics"]
    steps = round((d["transient"] + d["duration"]) / d["dt"])
    assert calls[-1] == (steps, steps)
    assert all(t == steps for _, t in calls)
    assert all(a <= b for (a, _), (b, _) in zip(calls, calls[1:]))


def test_an_exception_in_the_progress_callable_reaches_the_caller(tmp_path):
    def fail(done, total):
        raise RuntimeError(f"stop at {done} of {total}")

    with pytest.raises(RuntimeError, match="stop at"):
        scene.run(TINY, out=tmp_path / "raise", progress=fail)


def test_off_a_terminal_the_default_bar_is_tqdms(tmp_path, capsys):
    pytest.importorskip("tqdm", reason="tqdm is not installed (.ci/python.sh installs it)")
    scene.run(TINY, out=tmp_path / "bar")
    d = tomllib.loads(TINY.read_text())["dynamics"]
    steps = round((d["transient"] + d["duration"]) / d["dt"])
    assert f"{steps}/{steps}" in capsys.readouterr().err
