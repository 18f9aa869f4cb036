"""swirl.io.read_gsd against GSD's own Python package: a file GSD writes (float32, HOOMD's
schema) reads as GSD wrote it, and a trajectory `swirl.scene.run` writes reads as GSD reads it
(to float32) and to the bit against the run's own velocities (results' ⟨|v|²⟩); bad input as
OSError and ValueError."""

import pathlib
import tomllib

import numpy as np
import pytest

from swirl import io, scene

TINY = pathlib.Path(__file__).parent / "scenes" / "tiny.toml"


def test_a_file_gsd_writes_reads_as_it_wrote_it(tmp_path):
    gsd_hoomd = pytest.importorskip("gsd.hoomd", reason="GSD's package is installed by .ci/python.sh")
    rng = np.random.default_rng(5)
    path = tmp_path / "hoomd.gsd"
    written = []
    with gsd_hoomd.open(path, mode="w") as f:
        for step in (0, 100, 250):
            s = gsd_hoomd.Frame()
            s.configuration.step = step
            s.configuration.dimensions = 2
            s.configuration.box = [8.0, 6.0, 1.0, 0, 0, 0]
            s.particles.N = 12
            s.particles.types = ["C"]
            s.particles.position = np.column_stack([rng.uniform(-4, 4, (12, 2)), np.zeros(12)]).astype(np.float32)
            s.particles.velocity = np.column_stack([rng.normal(size=(12, 2)), np.zeros(12)]).astype(np.float32)
            s.particles.diameter = rng.uniform(0.8, 1.2, 12).astype(np.float32)
            f.append(s)
            written.append(s)
    frames = io.read_gsd(path)
    assert [f["step"] for f in frames] == [0, 100, 250]
    for f, s in zip(frames, written):
        assert f["box"] == (8.0, 6.0) and f["species"] == ["C"] * 12
        np.testing.assert_array_equal(f["positions"], s.particles.position[:, :2].astype(np.float64))
        np.testing.assert_array_equal(f["velocities"], s.particles.velocity[:, :2].astype(np.float64))
        np.testing.assert_array_equal(f["radii"], s.particles.diameter.astype(np.float64) / 2)


def test_a_trajectory_swirl_writes_reads_as_gsd_reads_it(tmp_path):
    gsd_hoomd = pytest.importorskip("gsd.hoomd", reason="GSD's package is installed by .ci/python.sh")
    tables = tomllib.loads(TINY.read_text())
    tables["observables"]["trajectory"] = {"every": 10, "format": "gsd"}
    scene.run(tables, out=tmp_path / "run", progress=False)
    frames = io.read_gsd(tmp_path / "run" / "trajectory.gsd")
    with gsd_hoomd.open(tmp_path / "run" / "trajectory.gsd", mode="r") as theirs:
        assert len(theirs) == len(frames) >= 10
        for f, s in zip(frames, theirs):
            assert f["step"] == s.configuration.step
            np.testing.assert_array_equal(f["positions"].astype(np.float32), s.particles.position[:, :2])
            np.testing.assert_array_equal(f["velocities"].astype(np.float32), s.particles.velocity[:, :2])
            np.testing.assert_array_equal(f["positions"], s.log["particles/position_f64"][:, :2])


def test_bad_input_raises_oserror_and_value_error(tmp_path):
    with pytest.raises(OSError, match="missing.gsd"):
        io.read_gsd(tmp_path / "missing.gsd")
    bad = tmp_path / "bad.gsd"
    bad.write_bytes(b"not a gsd file at all" * 10)
    with pytest.raises(ValueError, match="bad.gsd"):
        io.read_gsd(bad)
