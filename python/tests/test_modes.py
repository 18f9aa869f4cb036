"""swirl.modes.SoftDisks against numpy: the Hessian of harmonic disks written out in numpy
(K_ij = −k n⊗n + (f/r) t⊗t), the mode G(q) and ⟨|v|²⟩ from numpy's eigh of it with each mode's
⟨ȧ²⟩ in closed form (continuous time and the Euler–Maruyama chain, physics §4), both solvers;
the moduli of the triangular lattice against its closed forms (physics §7); bad input as
ValueError."""

import math

import numpy as np
import pytest

from swirl.modes import SoftDisks

ZETA, V0, TAU = 1.0, 0.1, 20.0


def packing(seed=1, n=40, side=5.6):
    rng = np.random.default_rng(seed)
    radii = rng.uniform(0.4, 0.6, n)
    return SoftDisks((side, side), rng.uniform(0, side, (n, 2)), radii), radii, side


def numpy_hessian(r, radii, side, k=1.0):
    n = len(r)
    h = np.zeros((2 * n, 2 * n))
    for i in range(n):
        for j in range(i + 1, n):
            dr = r[j] - r[i]
            dr -= side * np.round(dr / side)
            dist, s = np.hypot(*dr), radii[i] + radii[j]
            if dist < s:
                nv = dr / dist
                t = np.array([-nv[1], nv[0]])
                kij = -k * np.outer(nv, nv) + (k * (s - dist) / dist) * np.outer(t, t)
                h[2 * i : 2 * i + 2, 2 * j : 2 * j + 2] += kij
                h[2 * j : 2 * j + 2, 2 * i : 2 * i + 2] += kij.T
                h[2 * i : 2 * i + 2, 2 * i : 2 * i + 2] -= kij
                h[2 * j : 2 * j + 2, 2 * j : 2 * j + 2] -= kij
    return h


def numpy_structure(r, side, q_max, lam, e, weight):
    """Shell means of G(q) = N⁻¹ Σ_ν ⟨ȧ_ν²⟩ |Σ_j e^{iq·r_j} e_νj|² over the half-plane lattice."""
    width, rows = 2 * math.pi / side, []
    m = int(q_max * side / (2 * math.pi))
    for a in range(-m, m + 1):
        for b in range(0, m + 1):
            if b == 0 and a <= 0:
                continue
            q = 2 * math.pi * np.array([a, b]) / side
            if np.hypot(*q) > q_max:
                continue
            phase = np.exp(1j * (r @ q))
            amp = np.abs(phase @ e[0::2]) ** 2 + np.abs(phase @ e[1::2]) ** 2
            rows.append((max(math.floor(np.hypot(*q) / width - 0.5), 0), (amp * weight).sum() / len(r)))
    shells = sorted({s for s, _ in rows})
    return np.array([np.mean([g for s, g in rows if s == k]) for k in shells])


def test_hessian_and_continuous_time_modes_match_numpy():
    d, radii, side = packing()
    h = numpy_hessian(d.positions, radii, side)
    np.testing.assert_allclose(d.hessian(), h, rtol=0, atol=1e-13)
    lam, e = np.linalg.eigh(h)
    weight = V0**2 / (2 * (1 + lam * TAU / ZETA))
    want = numpy_structure(d.positions, side, 4.0, lam, e, weight)
    for solver in ("dense", "sparse"):
        q, g = d.structure(4.0, (ZETA, V0, TAU), solver=solver)
        np.testing.assert_allclose(g, want, rtol=1e-11)
        msv = d.mean_square_velocity((ZETA, V0, TAU), solver=solver)
        assert msv == pytest.approx(weight.sum() / len(radii), rel=1e-11)
    assert len(q) == len(want) and np.all(np.diff(q) > 0)


def test_the_euler_maruyama_chain_matches_its_closed_form():
    d, radii, side = packing(seed=2)
    lam, e = np.linalg.eigh(numpy_hessian(d.positions, radii, side))
    dt = 0.05
    h, rho = lam * dt / ZETA, math.exp(-dt / TAU)
    s = 1 - h
    weight = V0**2 / 2 * (1 + h * (1 + s * rho) / ((2 - h) * (1 - s * rho)) - 2 * h * rho / (1 - s * rho))
    want = numpy_structure(d.positions, side, 4.0, lam, e, weight)
    for solver in ("dense", "sparse"):
        _, g = d.structure(4.0, (ZETA, V0, TAU), chain="euler", dt=dt, solver=solver)
        np.testing.assert_allclose(g, want, rtol=1e-10)
        msv = d.mean_square_velocity((ZETA, V0, TAU), chain="euler", dt=dt, solver=solver)
        assert msv == pytest.approx(weight.sum() / len(radii), rel=1e-10)


def test_triangular_lattice_moduli_have_their_closed_forms():
    d, radius, nx, ny = 1.0, 0.55, 12, 14
    pos = np.array([[(i + 0.5 * (j % 2)) * d, j * d * math.sqrt(3) / 2] for j in range(ny) for i in range(nx)])
    s = SoftDisks((nx * d, ny * d * math.sqrt(3) / 2), pos, np.full(len(pos), radius), relax=False)
    m = s.moduli()
    assert sorted(m) == ["dq", "origin", "per_component", "strain", "strain_affine"]
    k, f = 1.0, 2 * radius - d
    longitudinal, shear = 3 * d * d / 8 * (3 * k - f / d), 3 * d * d / 8 * (k - 3 * f / d)
    # The strain route's finite differences (physics §7): exact to their O(ε²).
    for route in ("strain", "strain_affine"):
        assert m[route]["mu"] == pytest.approx(shear, abs=1e-7)
        assert m[route]["B"] + m[route]["mu"] == pytest.approx(longitudinal, abs=1e-7)
    # D(q)'s intercept: a fit of λ/q² over 3 shells, within its own 2.5 standard errors.
    dq = m["dq"]
    assert abs(dq["mu"] - shear) < 2.5 * dq["mu_se"]
    assert abs(dq["B"] + dq["mu"] - longitudinal) < 2.5 * (dq["B_se"] + dq["mu_se"])


def test_bad_input_raises_value_error_naming_it():
    rng = np.random.default_rng(3)
    with pytest.raises(ValueError, match="rigid"):
        SoftDisks((20.0, 20.0), rng.uniform(0, 20, (10, 2)), np.full(10, 0.5))
    d, _, _ = packing()
    with pytest.raises(ValueError, match="chain"):
        d.structure(3.0, (ZETA, V0, TAU), chain="euler")  # no dt
    with pytest.raises(ValueError, match="solver"):
        d.structure(3.0, (ZETA, V0, TAU), solver="magic")
    with pytest.raises(ValueError, match="radius"):
        SoftDisks((5.0, 5.0), rng.uniform(0, 5, (4, 2)), np.array([0.5, -1.0, 0.5, 0.5]))
