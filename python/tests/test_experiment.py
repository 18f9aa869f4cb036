"""swirl.experiment.fit against the command: a series made here in numpy (a random field with an Ornstein–Zernike spectrum,
correlated over 3 frames) written as a PIV CSV and fitted by `swirl run` of a PIV scene gives the
same results.json numbers, to the bit, as fit() on the file and fit() on the arrays; bad input
as ValueError and OSError."""

import json
import math
import os
import pathlib
import subprocess

import numpy as np
import pytest

from swirl import experiment

ROOT = pathlib.Path(__file__).parent.parent.parent
NY, NX, FRAMES, SPACING, DT = 24, 32, 96, 16.0, 0.25


def field(seed=9):
    """(T, ny, nx, 2): white noise with the Ornstein–Zernike spectrum 1/(1 + ξ²q²), ξ = 40 µm,
    an AR(1) in time over 3 frames."""
    rng = np.random.default_rng(seed)
    qy = 2 * np.pi * np.fft.fftfreq(NY, SPACING)[:, None]
    qx = 2 * np.pi * np.fft.fftfreq(NX, SPACING)[None, :]
    filt = 1 / np.sqrt(1 + (qx**2 + qy**2) * 40.0**2)
    a = math.exp(-1 / 3)
    out = np.empty((FRAMES, NY, NX, 2))
    state = rng.normal(size=(NY, NX, 2))
    for t in range(FRAMES):
        state = a * state + math.sqrt(1 - a * a) * rng.normal(size=(NY, NX, 2))
        for c in range(2):
            out[t, :, :, c] = np.real(np.fft.ifft2(np.fft.fft2(state[:, :, c]) * filt)) * 10
    return out


def write_csv(path, v):
    with open(path, "w", encoding="utf-8") as f:
        f.write("frame,x [µm],y [µm],vx [µm/h],vy [µm/h]\n")
        for t in range(FRAMES):
            for iy in range(NY):
                for ix in range(NX):
                    f.write(f"{t},{ix * SPACING!r},{iy * SPACING!r},{float(v[t, iy, ix, 0])!r},{float(v[t, iy, ix, 1])!r}\n")


def numbers(raw):
    """The fitted numbers of a result (the scene, which names the source, left out)."""
    return {k: raw[k] for k in ("windowed", "xi_transverse", "persistence_time", "blocks", "failures", "units")}


def test_fit_on_a_file_and_on_arrays_gives_the_commands_numbers(tmp_path):
    v = field()
    write_csv(tmp_path / "piv.csv", v)
    (tmp_path / "scene.toml").write_text(
        f'name = "py"\n[piv]\ncsv = "piv.csv"\nframe_interval = {DT}\n[fit]\nmodulus_ratio = 4.3\n',
        encoding="utf-8",
    )
    from_file = experiment.fit(tmp_path / "piv.csv", DT, fit={"modulus_ratio": 4.3})
    from_arrays = experiment.fit(v, DT, spacing=(SPACING, SPACING), fit={"modulus_ratio": 4.3})
    assert numbers(from_file.raw) == numbers(from_arrays.raw)
    w = from_file.windowed
    assert w["xi_transverse"] is not None and w["xi_transverse"].low <= w["xi_transverse"].value <= w["xi_transverse"].high
    assert from_file.units == ("µm", "h")
    path = pathlib.Path(os.environ.get("SWIRL_BIN", ROOT / "target" / "release" / "swirl"))
    if not path.exists():
        pytest.skip(f"the swirl command is not built ({path}); .ci/python.sh builds it")
    subprocess.run([path, "run", tmp_path / "scene.toml", "--out", tmp_path / "cli", "--no-plots"], check=True, capture_output=True)
    cli = json.loads((tmp_path / "cli" / "results.json").read_text(encoding="utf-8"))
    assert numbers(cli) == numbers(from_file.raw)


def test_bad_input_raises_value_error_and_oserror(tmp_path):
    v = field()[:20]
    with pytest.raises(ValueError, match=r"\(frames, ny, nx, 2\)"):
        experiment.fit(v[..., 0], DT, spacing=(SPACING, SPACING))
    with pytest.raises(ValueError, match="spacing"):
        experiment.fit(v, DT)
    with pytest.raises(ValueError, match="frame_interval"):
        experiment.fit(v, -1.0, spacing=(SPACING, SPACING))
    with pytest.raises(ValueError, match="modulus_ratoi"):
        experiment.fit(v, DT, spacing=(SPACING, SPACING), fit={"modulus_ratoi": 4.3})
    with pytest.raises(OSError, match="missing.csv"):
        experiment.fit(tmp_path / "missing.csv", DT)
