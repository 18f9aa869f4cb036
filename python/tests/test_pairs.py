"""swirl.analysis.VelocityCorrelation against numpy's direct sum over every pair (minimum
image) and against freud's CorrelationFunction on the velocity components; the speed
distribution against numpy's histogram; bad input as ValueError."""

import math

import numpy as np
import pytest

from swirl.analysis import SpeedDistribution, VelocityCorrelation


def frame(n, box, seed):
    rng = np.random.default_rng(seed)
    r = rng.uniform(0, 1, (n, 2)) * np.asarray(box)
    v = rng.normal(0, 1, (n, 2)) + np.cos(2 * math.pi * r / np.asarray(box))
    return r, v


def numpy_cvv(box, r, v, r_max, width):
    """(Σ v_i·v_j, pairs) per bin over ordered pairs i ≠ j at minimum-image distance."""
    d = r[:, None, :] - r[None, :, :]
    d -= np.asarray(box) * np.round(d / np.asarray(box))
    dist = np.hypot(d[..., 0], d[..., 1])
    dots = v @ v.T
    off = ~np.eye(len(r), dtype=bool)
    bins = int(round(r_max / width))
    k = np.floor(dist / width).astype(int)
    sums, counts = np.zeros(bins), np.zeros(bins)
    keep = off & (dist < r_max)
    np.add.at(sums, k[keep], dots[keep])
    np.add.at(counts, k[keep], 1)
    return sums, counts


def test_cvv_is_the_direct_pair_sum_and_its_block_average():
    box, r_max, width, blocks = (12.0, 10.0), 4.0, 0.5, 3
    c = VelocityCorrelation(r_max, width, blocks=blocks)
    per = []
    for k in range(7):  # 7 frames in 3 blocks of 2: the last frame is left out
        r, v = frame(150, box, seed=k)
        c.compute(box, r, v, reset=(k == 0))
        per.append(numpy_cvv(box, r, v, r_max, width))
    blocks_mean = np.array(
        [sum(per[j][0] for j in (2 * b, 2 * b + 1)) / sum(per[j][1] for j in (2 * b, 2 * b + 1)) for b in range(3)]
    )
    np.testing.assert_allclose(c.C, blocks_mean.mean(axis=0), rtol=1e-12)
    np.testing.assert_allclose(c.standard_error, blocks_mean.std(axis=0, ddof=1) / math.sqrt(3), rtol=1e-9)
    np.testing.assert_array_equal(c.pairs, sum(p[1] for p in per[:6]) / 2)  # unordered pairs
    np.testing.assert_allclose(c.r, (np.arange(8) + 0.5) * width, rtol=1e-15)
    assert c.frames == 7


def test_one_frame_agrees_with_freuds_correlation_function():
    box, r_max, width = (15.0, 15.0), 5.0, 0.25
    r, v = frame(400, box, seed=11)
    c = VelocityCorrelation(r_max, width).compute(box, r, v)
    assert np.all(np.isnan(c.standard_error))
    freud = pytest.importorskip("freud", reason="freud is installed by .ci/python.sh")
    fbox = freud.box.Box.from_box([box[0], box[1]])
    points = np.concatenate([r - np.asarray(box) / 2, np.zeros((len(r), 1))], axis=1)
    bins = int(round(r_max / width))
    parts = []
    for comp in range(2):
        f = freud.density.CorrelationFunction(bins, r_max)
        f.compute((fbox, points), v[:, comp].astype(np.complex128))
        parts.append(np.real(f.correlation))
    np.testing.assert_allclose(c.C, parts[0] + parts[1], rtol=1e-10, atol=1e-12)


def test_speed_distribution_is_numpys_histogram():
    bins, s_max = 20, 3.0
    d = SpeedDistribution(bins, s_max)
    all_s = []
    for k in range(3):
        _, v = frame(500, (10.0, 10.0), seed=20 + k)
        d.compute(v, reset=(k == 0))
        all_s.append(np.hypot(*v.T) / math.sqrt((v**2).sum(axis=1).mean()))
    s = np.concatenate(all_s)
    counts, edges = np.histogram(s, bins=bins, range=(0, s_max))
    width = s_max / bins
    np.testing.assert_allclose(d.density, counts / (len(s) * width), rtol=1e-12)
    np.testing.assert_allclose(d.s, 0.5 * (edges[1:] + edges[:-1]), rtol=1e-14)
    assert d.samples == len(s) and d.beyond == np.count_nonzero(s >= s_max) / len(s)


def test_bad_input_raises_value_error_naming_it():
    with pytest.raises(ValueError, match="r_max|bin"):
        VelocityCorrelation(-1.0, 0.1)
    box = (4.0, 4.0)
    r, v = frame(10, box, seed=1)
    with pytest.raises(ValueError, match="r_max"):
        VelocityCorrelation(3.0, 0.5).compute(box, r, v)  # beyond half the box
    with pytest.raises(ValueError, match="zero"):
        SpeedDistribution().compute(np.zeros((5, 2)))
    with pytest.raises(ValueError, match="velocities"):
        VelocityCorrelation(1.0, 0.5).compute(box, r, v[:5])
