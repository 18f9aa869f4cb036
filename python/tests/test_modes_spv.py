"""swirl.modes.Spv against independent values: each tile's area and perimeter against scipy's
Voronoi tessellation (Qhull, in double precision) of the points and their periodic images, and
against freud's periodic Voronoi (float32), the energy written out in numpy from scipy's tiles,
the forces against central differences of that energy, the Hessian against central differences of the
forces, the mode G(q) and ⟨|v|²⟩ against numpy's eigh of the Hessian with each mode's ⟨ȧ²⟩ in
closed form (both solvers), and the energy, forces, tiles and moduli against the command's own
`swirl inspect` report bit for bit; bad input as ValueError."""

import json
import math
import os
import subprocess

import numpy as np
import pytest

from swirl.modes import Spv
from test_modes import numpy_structure

ZETA, V0, TAU = 1.0, 0.1, 20.0
P0, KA, GAMMA = 3.6, 1.0, 1.0


def sheet(nx=12, ny=12, seed=1):
    """A jittered triangular lattice of cells of mean area 1 (A0 spread ±15 %), relaxed."""
    rng = np.random.default_rng(seed)
    a = math.sqrt(2 / math.sqrt(3))
    lx, ly = nx * a, ny * a * math.sqrt(3) / 2
    pts = np.array([[(i + 0.5 * (j % 2)) * a, j * a * math.sqrt(3) / 2] for j in range(ny) for i in range(nx)])
    pts += rng.normal(0, 0.1, pts.shape)
    a0 = rng.uniform(0.85, 1.15, len(pts))
    a0 *= lx * ly / a0.sum()
    return Spv((lx, ly), pts, a0, shape_index=P0), a0, (lx, ly)


def freud_tiles(r, sides):
    """(areas, perimeters) of the periodic Voronoi tiles by freud (its box is centred at 0)."""
    freud = pytest.importorskip("freud")
    lx, ly = sides
    box = freud.box.Box(lx, ly, is2D=True)
    pts = np.zeros((len(r), 3))
    pts[:, 0] = np.mod(r[:, 0], lx) - lx / 2
    pts[:, 1] = np.mod(r[:, 1], ly) - ly / 2
    vor = freud.locality.Voronoi().compute((box, pts))
    per = []
    for poly in vor.polytopes:
        v = np.asarray(poly)[:, :2]
        per.append(np.hypot(*(np.roll(v, -1, axis=0) - v).T).sum())
    return np.asarray(vor.volumes), np.asarray(per)


def scipy_tiles(r, sides):
    """(areas, perimeters) of the periodic Voronoi tiles from scipy's Voronoi of the points and
    their eight periodic images (each tile's vertices in order around its point)."""
    spatial = pytest.importorskip("scipy.spatial")
    lx, ly = sides
    folded = np.column_stack([np.mod(r[:, 0], lx), np.mod(r[:, 1], ly)])
    images = np.concatenate(
        [folded + [a * lx, b * ly] for a in (0, -1, 1) for b in (0, -1, 1)]
    )
    vor = spatial.Voronoi(images)
    area, per = np.zeros(len(r)), np.zeros(len(r))
    for i in range(len(r)):
        v = vor.vertices[vor.regions[vor.point_region[i]]]
        order = np.argsort(np.arctan2(v[:, 1] - folded[i, 1], v[:, 0] - folded[i, 0]))
        v = v[order]
        w = np.roll(v, -1, axis=0)
        area[i] = 0.5 * abs((v[:, 0] * w[:, 1] - w[:, 0] * v[:, 1]).sum())
        per[i] = np.hypot(*(w - v).T).sum()
    return area, per


def numpy_energy(r, sides, a0):
    area, per = scipy_tiles(r, sides)
    return (0.5 * KA * (area - a0) ** 2 + 0.5 * GAMMA * (per - P0 * np.sqrt(a0)) ** 2).sum()


def test_tiles_energy_and_forces_match_scipy_and_freud():
    s, a0, sides = sheet(nx=8, ny=8)
    ap = s.areas_perimeters()
    area, per = scipy_tiles(s.positions, sides)
    np.testing.assert_allclose(ap[:, 0], area, rtol=0, atol=1e-12)
    np.testing.assert_allclose(ap[:, 1], per, rtol=0, atol=1e-12)
    # freud keeps float32: its tiles agree to its precision.
    area, per = freud_tiles(s.positions, sides)
    np.testing.assert_allclose(ap[:, 0], area, rtol=0, atol=1e-6)
    np.testing.assert_allclose(ap[:, 1], per, rtol=0, atol=1e-6)
    assert s.energy() == pytest.approx(numpy_energy(s.positions, sides, a0), rel=1e-12)
    # Away from the minimum: the forces are minus the gradient of freud's energy.
    r = s.positions + np.random.default_rng(7).normal(0, 0.05, s.positions.shape)
    f, h = s.forces(r), 1e-6
    want = np.zeros_like(r)
    for i in range(len(r)):
        for c in range(2):
            up, down = r.copy(), r.copy()
            up[i, c] += h
            down[i, c] -= h
            want[i, c] = -(numpy_energy(up, sides, a0) - numpy_energy(down, sides, a0)) / (2 * h)
    # Central differences: error O(h²·V''') plus rounding ~1e-16·V/h.
    np.testing.assert_allclose(f, want, rtol=0, atol=1e-7)
    assert np.abs(f).max() > 1e-2


def test_hessian_is_the_force_jacobian_and_the_mean_square_velocity_matches_numpy():
    s, a0, sides = sheet(nx=8, ny=8, seed=2)
    r, hess, h = s.positions, s.hessian(), 1e-6
    n = len(r)
    jac = np.zeros((2 * n, 2 * n))
    for i in range(n):
        for c in range(2):
            up, down = r.copy(), r.copy()
            up[i, c] += h
            down[i, c] -= h
            jac[2 * i + c] = -(s.forces(up) - s.forces(down)).ravel() / (2 * h)
    np.testing.assert_allclose(hess, hess.T, rtol=0, atol=1e-12)
    np.testing.assert_allclose(hess, jac, rtol=0, atol=1e-7 * np.abs(hess).max())
    lam = np.linalg.eigvalsh(hess)
    assert lam[2] > 1e-6 and abs(lam[0]) < 1e-9
    weight = V0**2 / (2 * (1 + lam * TAU / ZETA))
    for solver in ("dense", "sparse"):
        msv = s.mean_square_velocity((ZETA, V0, TAU), solver=solver)
        assert msv == pytest.approx(weight.sum() / n, rel=1e-11)


def test_a_square_sheet_gives_numpy_g_of_q():
    # numpy_structure takes a square box: a random sheet of 64 cells in one, relaxed.
    rng = np.random.default_rng(4)
    side = 8.0
    s = Spv((side, side), rng.uniform(0, side, (64, 2)), np.ones(64), shape_index=P0)
    lam, e = np.linalg.eigh(s.hessian())
    weight = V0**2 / (2 * (1 + lam * TAU / ZETA))
    want = numpy_structure(s.positions, side, 4.0, lam, e, weight)
    for solver in ("dense", "sparse"):
        q, g = s.structure(4.0, (ZETA, V0, TAU), solver=solver)
        np.testing.assert_allclose(g, want, rtol=1e-10)
    assert len(q) == len(want)


def test_the_command_reports_the_same_sheet_bit_for_bit(tmp_path):
    binary = os.environ.get("SWIRL_BIN")
    if not binary or not os.path.exists(binary):
        pytest.skip("SWIRL_BIN (the swirl command built from these sources) is not set")
    s, a0, (lx, ly) = sheet()
    table = tmp_path / "sheet.txt"
    np.savetxt(table, np.column_stack([s.positions, a0]), fmt="%.17g")
    out = tmp_path / "sheet.json"
    subprocess.run(
        [binary, "inspect", "--model", "spv", "--box", f"{lx!r},{ly!r}", "--p0", repr(P0),
         str(table), "--modes", "--out", str(out)],
        check=True, capture_output=True,
    )
    report = json.loads(out.read_text())
    assert report["energy"] == s.energy()
    assert np.array_equal(np.asarray(report["forces"]), s.forces())
    assert np.array_equal(np.asarray(report["areas_perimeters"]), s.areas_perimeters())
    # The command reports the D(q) route at the scenes' q_fit = 1.5 (value, SE).
    dq = s.moduli(q_fit=1.5)["dq"]
    assert report["modes"]["bulk"] == [dq["B"], dq["B_se"]]
    assert report["modes"]["shear"] == [dq["mu"], dq["mu_se"]]
    assert report["modes"]["zero_modes"] == 2


def test_bad_input_is_a_value_error():
    with pytest.raises(ValueError, match="target area"):
        Spv((4.0, 4.0), np.random.default_rng(0).uniform(0, 4, (16, 2)), -np.ones(16))
    s, _, _ = sheet(nx=4, ny=4)
    with pytest.raises(ValueError, match="rows"):
        s.forces(np.zeros((3, 2)))
