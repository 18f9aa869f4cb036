"""swirl.analysis.VelocityStructure against numpy's own direct sum
G(q) = ⟨|N^{-1/2} Σ_j e^{iq·r_j} v_j|²⟩ over the half-plane lattice shells, and numpy's block
standard error; bad input as ValueError."""

import math

import numpy as np
import pytest

from swirl.analysis import VelocityStructure


def frames(n, count, box, seed):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        r = rng.uniform(0, 1, (n, 2)) * np.asarray(box)
        v = rng.normal(0, 1, (n, 2)) + 0.3 * np.sin(2 * math.pi * r[:, ::-1] / np.asarray(box))
        yield r, v


def numpy_shells(box, q_max, r, v):
    """(|q|, shell index, |v(q)|²) over the half plane 0 < |q| ≤ q_max, by a direct sum."""
    lx, ly = box
    width = 2 * math.pi / min(lx, ly)
    rows = []
    for m in range(-int(q_max * lx / (2 * math.pi)), int(q_max * lx / (2 * math.pi)) + 1):
        for n in range(0, int(q_max * ly / (2 * math.pi)) + 1):
            if n == 0 and m <= 0:
                continue
            q = 2 * math.pi * np.array([m / lx, n / ly])
            norm = float(np.hypot(*q))
            if norm > q_max:
                continue
            phase = np.exp(1j * (r @ q))
            s = (phase[:, None] * v).sum(axis=0)
            rows.append((norm, max(math.floor(norm / width - 0.5), 0), float(np.sum(np.abs(s) ** 2)) / len(r)))
    return rows


def test_g_of_one_frame_is_the_direct_sum_per_shell():
    box, q_max = (12.0, 9.0), 3.0
    (r, v), = frames(200, 1, box, seed=1)
    g = VelocityStructure(q_max).compute(box, r, v)
    rows = numpy_shells(box, q_max, r, v)
    shells = sorted({s for _, s, _ in rows})
    want = [np.mean([p for _, s, p in rows if s == k]) for k in shells]
    count = [sum(1 for _, s, _ in rows if s == k) for k in shells]
    qmean = [np.mean([q for q, s, _ in rows if s == k]) for k in shells]
    np.testing.assert_allclose(g.G, want, rtol=1e-12)
    np.testing.assert_array_equal(g.vectors, count)
    np.testing.assert_allclose(g.q, qmean, rtol=1e-14)
    assert g.frames == 1 and np.all(np.isnan(g.standard_error))


def test_frames_average_with_block_standard_errors():
    box, q_max, blocks = (10.0, 10.0), 2.0, 4
    g = VelocityStructure(q_max, blocks=blocks)
    per_frame = []
    for k, (r, v) in enumerate(frames(80, 12, box, seed=2)):
        g.compute(box, r, v, reset=(k == 0))
        rows = numpy_shells(box, q_max, r, v)
        shells = sorted({s for _, s, _ in rows})
        per_frame.append([np.mean([p for _, s, p in rows if s == j]) for j in shells])
    per_frame = np.array(per_frame)
    means = per_frame.reshape(blocks, -1, per_frame.shape[1]).mean(axis=1)
    np.testing.assert_allclose(g.G, means.mean(axis=0), rtol=1e-12)
    np.testing.assert_allclose(g.standard_error, means.std(axis=0, ddof=1) / math.sqrt(blocks), rtol=1e-9)
    assert g.frames == 12
    # reset=True starts over: the last frame alone.
    r, v = next(frames(80, 1, box, seed=3))
    assert g.compute(box, r, v).frames == 1


def test_bad_input_raises_value_error_naming_it():
    box = (10.0, 10.0)
    r, v = next(frames(20, 1, box, seed=4))
    with pytest.raises(ValueError, match="shape"):
        VelocityStructure(2.0).compute(box, r[:, :1], v)
    with pytest.raises(ValueError, match="q_max"):
        VelocityStructure(-1.0)
    with pytest.raises(ValueError, match="blocks"):
        VelocityStructure(2.0, blocks=1)
    g = VelocityStructure(2.0).compute(box, r, v)
    with pytest.raises(ValueError, match="box"):
        g.compute((11.0, 10.0), r, v, reset=False)
    with pytest.raises(ValueError):
        VelocityStructure(2.0).compute(box, r, v[:-1])
    with pytest.raises(ValueError, match="compute"):
        VelocityStructure(2.0).G
