"""swirl.analysis's time correlations against numpy's own sums over every time origin and
swirl's block standard errors written out in numpy (blocks of W = ⌈T/B⌉ origins, each weighted
by its share of the origins at the lag); the MSD also against freud's (mode 'window', which keeps
the drift); F_s in the open plane over its 32 directions in [0, π); bad input as ValueError."""

import math

import numpy as np
import pytest

from swirl.analysis import (
    MeanSquareDisplacement,
    SelfIntermediateScattering,
    VelocityAutocorrelation,
)


def walk(t, n, seed, step=0.3):
    """A persistent random walk of n cells over t frames, (T, N, 2) positions and velocities."""
    rng = np.random.default_rng(seed)
    v = np.empty((t, n, 2))
    v[0] = rng.normal(size=(n, 2))
    for k in range(1, t):
        v[k] = 0.8 * v[k - 1] + 0.6 * rng.normal(size=(n, 2))
    r = np.cumsum(step * v, axis=0) + rng.uniform(0, 10, (1, n, 2))
    return r, v


def block_reference(pair, t, max_lag, blocks):
    """Mean over every (cell, origin) and swirl's block SE; pair(t0, l) -> per-cell values."""
    width = -(-t // blocks)
    value, se = [], []
    for l in range(max_lag + 1):
        origins = t - l
        per = np.array([pair(t0, l).mean() for t0 in range(origins)])
        mean = per.mean()
        var, used = 0.0, 0
        for b in range(-(-t // width)):
            a, c = b * width, min((b + 1) * width, origins)
            if c <= a:
                continue
            used += 1
            var += ((c - a) / origins * (per[a:c].mean() - mean)) ** 2
        value.append(mean)
        se.append(math.sqrt(var * used / (used - 1)))
    return np.array(value), np.array(se)


def test_velocity_autocorrelation_is_numpys_sum_with_block_errors():
    t, max_lag, blocks = 60, 8, 5
    _, v = walk(t, 40, seed=1)
    c = VelocityAutocorrelation(max_lag, dt=0.5, blocks=blocks).compute(v)
    want, se = block_reference(lambda t0, l: (v[t0] * v[t0 + l]).sum(axis=1), t, max_lag, blocks)
    np.testing.assert_allclose(c.C, want, rtol=1e-12)
    np.testing.assert_allclose(c.standard_error, se, rtol=1e-9)
    np.testing.assert_allclose(c.normalised, want / want[0], rtol=1e-12)
    np.testing.assert_array_equal(c.lag, 0.5 * np.arange(max_lag + 1))
    assert c.frames == t
    # Frame by frame (reset=False) is the same as the whole trajectory at once.
    d = VelocityAutocorrelation(max_lag, dt=0.5, blocks=blocks)
    for k in range(t):
        d.compute(v[k], reset=(k == 0))
    np.testing.assert_array_equal(d.C, c.C)
    with pytest.raises(ValueError):
        c.C[0] = 1.0  # results are read-only


def test_msd_removes_the_drift_and_matches_freud_when_kept():
    t, max_lag, blocks, side = 50, 10, 5, 10.0
    r, _ = walk(t, 30, seed=2)
    r += 0.05 * np.arange(t)[:, None, None]  # a common drift
    folded = np.mod(r, side)
    m = MeanSquareDisplacement(max_lag, box=(side, side), blocks=blocks).compute(folded)
    drift = (r - r[0]).mean(axis=1)
    u = r - drift[:, None, :]
    want, se = block_reference(
        lambda t0, l: ((u[t0 + l] - u[t0]) ** 2).sum(axis=1), t, max_lag, blocks
    )
    np.testing.assert_allclose(m.msd, want, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(m.standard_error, se, rtol=1e-8, atol=1e-12)
    freud = pytest.importorskip("freud", reason="freud is installed by .ci/python.sh")
    # freud keeps positions in float32 and sums its FFTs in float32: both are given the same
    # float32 positions, and the tolerance is float32's rounding of the |r|² it sums (freud's
    # precision, not a model's accuracy).
    r32 = (r - r.mean(axis=(0, 1))).astype(np.float32).astype(np.float64)
    kept = MeanSquareDisplacement(max_lag, blocks=blocks, keep_drift=True).compute(r32)
    points = np.concatenate([r32, np.zeros((t, r.shape[1], 1))], axis=2)
    f = freud.msd.MSD(mode="window").compute(points).msd
    atol = 8 * np.finfo(np.float32).eps * (r32**2).sum(axis=2).max()
    np.testing.assert_allclose(kept.msd, f[: max_lag + 1], rtol=0, atol=atol)
    assert kept.msd[-1] > 1e3 * atol


def test_self_intermediate_scattering_and_tau_alpha_in_the_open_plane():
    t, max_lag, blocks, q = 60, 30, 3, 2.0
    r, _ = walk(t, 25, seed=3)
    fs = SelfIntermediateScattering(q, max_lag, dt=2.0, blocks=blocks).compute(r)
    angles = np.pi * np.arange(32) / 32
    qs = q * np.stack([np.cos(angles), np.sin(angles)], axis=1)
    np.testing.assert_allclose(fs.wave_vectors, qs, rtol=1e-15, atol=1e-15)
    drift = (r - r[0]).mean(axis=1)
    u = r - drift[:, None, :]
    want, se = block_reference(
        lambda t0, l: np.cos((u[t0 + l] - u[t0]) @ qs.T).mean(axis=1), t, max_lag, blocks
    )
    np.testing.assert_allclose(fs.F_s, want, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(fs.standard_error, se, rtol=1e-7, atol=1e-12)
    below = np.flatnonzero(want < 0.5)
    assert below.size > 0 and fs.tau_alpha_reached
    assert fs.tau_alpha == 2.0 * below[0]


def test_tau_alpha_is_a_bound_when_f_s_stays_high_and_the_shell_is_the_lattices():
    t, side = 30, 20.0
    r, _ = walk(t, 20, seed=4, step=0.001)
    fs = SelfIntermediateScattering(1.0, 10, box=(side, side), blocks=2).compute(np.mod(r, side))
    assert not fs.tau_alpha_reached and fs.tau_alpha == 10.0
    k = fs.wave_vectors * side / (2 * math.pi)  # integer lattice indices
    np.testing.assert_allclose(k, np.round(k), atol=1e-12)
    norms = np.hypot(*fs.wave_vectors.T)
    assert np.all(np.abs(norms - 1.0) <= math.pi / side + 1e-12)


def test_bad_input_raises_value_error_naming_it():
    with pytest.raises(ValueError, match="dt"):
        VelocityAutocorrelation(5, dt=0.0)
    with pytest.raises(ValueError, match="blocks"):
        MeanSquareDisplacement(5, blocks=1)
    with pytest.raises(ValueError, match="q = "):
        SelfIntermediateScattering(-1.0, 5)
    with pytest.raises(ValueError, match=r"\(T, N, 2\)"):
        VelocityAutocorrelation(5).compute(np.zeros((4, 3, 3)))
    with pytest.raises(ValueError, match="frames"):
        VelocityAutocorrelation(50).compute(np.ones((10, 3, 2))).C
