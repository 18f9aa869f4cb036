"""swirl.continuum against independent values: numpy's own evaluation of the closed forms,
a numpy quadrature of G(q) for ⟨|v|²⟩, scipy's K0 for C_vv(r), and the identity
⟨v(0)·v(0)⟩ = ⟨|v|²⟩."""

import math

import numpy as np
import pytest

from swirl.continuum import Elastic

PARAMS = dict(friction=1.0, speed=0.1, persistence_time=20.0, bulk_modulus=2.6,
              shear_modulus=0.99, cell_size=1.0)


def solid(**over):
    return Elastic(**{**PARAMS, **over})


def xi2(p):
    tau_over_zeta = p["persistence_time"] / p["friction"]
    return (p["bulk_modulus"] + p["shear_modulus"]) * tau_over_zeta, p["shear_modulus"] * tau_over_zeta


def test_correlation_lengths_are_the_moduli_times_tau_over_zeta():
    l2, t2 = xi2(PARAMS)
    e = solid()
    assert e.xi_longitudinal == pytest.approx(math.sqrt(l2), rel=1e-15)
    assert e.xi_transverse == pytest.approx(math.sqrt(t2), rel=1e-15)
    assert e.q_max == pytest.approx(2 * math.pi, rel=1e-15)
    assert solid(cutoff="mode_count").q_max == pytest.approx(2 * math.sqrt(math.pi), rel=1e-15)


def test_velocity_structure_is_the_closed_form_on_any_shape():
    l2, t2 = xi2(PARAMS)
    q = np.linspace(0.0, 3.0, 24).reshape(4, 6)
    g = solid().velocity_structure(q)
    want = 0.5 * PARAMS["speed"] ** 2 * (1 / (1 + l2 * q**2) + 1 / (1 + t2 * q**2))
    assert g.shape == q.shape and g.dtype == np.float64
    np.testing.assert_allclose(g, want, rtol=1e-14, atol=0)
    # A strided view and a plain list give the same numbers.
    np.testing.assert_array_equal(solid().velocity_structure(q.T[::2]), want.T[::2])
    np.testing.assert_array_equal(solid().velocity_structure([0.0, 1.5]),
                                  solid().velocity_structure(np.array([0.0, 1.5])))


def test_mean_square_velocity_is_the_integral_of_g_over_the_disk_of_modes():
    e = solid()
    q = np.linspace(0.0, e.q_max, 400_001)
    integrand = e.velocity_structure(q) * q
    dq = q[1] - q[0]
    integral = dq * (integrand.sum() - 0.5 * (integrand[0] + integrand[-1]))
    # ⟨|v|²⟩ = (a²/2π) ∫_0^{q_m} G(q) q dq (one mode per a² of the disk |q| ≤ q_m).
    assert e.mean_square_velocity() == pytest.approx(PARAMS["cell_size"] ** 2 / (2 * math.pi) * integral, rel=1e-9)


def test_velocity_correlation_is_scipys_k0():
    special = pytest.importorskip("scipy.special")
    l2, t2 = xi2(PARAMS)
    r = np.geomspace(0.5, 200.0, 40)
    pre = PARAMS["cell_size"] ** 2 * PARAMS["speed"] ** 2 / (4 * math.pi)
    want = pre * (special.k0(r / math.sqrt(l2)) / l2 + special.k0(r / math.sqrt(t2)) / t2)
    np.testing.assert_allclose(solid().velocity_correlation(r), want, rtol=1e-13, atol=0)


def test_autocorrelation_at_zero_lag_is_the_mean_square_velocity():
    e = solid()
    c0 = e.velocity_autocorrelation(np.array([0.0]))[0]
    err = e.velocity_autocorrelation_error(np.array([0.0]))[0]
    assert abs(c0 - e.mean_square_velocity()) <= max(10 * err, 1e-12 * c0)


def test_autocorrelation_is_invariant_when_time_is_rescaled():
    # t → s t with τ → s τ and ζ → s ζ leaves ξ_L, ξ_T and every mode's λτ/ζ unchanged:
    # C(s t; s τ, s ζ) = C(t; τ, ζ) exactly (the quadratures agree within their estimates).
    t = np.array([0.5, 5.0, 20.0, 80.0])
    s = 3.0
    e = solid()
    scaled = solid(persistence_time=s * PARAMS["persistence_time"], friction=s * PARAMS["friction"])
    c, c_s = e.velocity_autocorrelation(t), scaled.velocity_autocorrelation(s * t)
    err = e.velocity_autocorrelation_error(t) + scaled.velocity_autocorrelation_error(s * t)
    assert np.all(np.abs(c - c_s) <= np.maximum(10 * err, 1e-12 * abs(c[0]))), (c, c_s, err)
    # ...and C ∝ v0² at every lag.
    np.testing.assert_allclose(solid(speed=0.3).velocity_autocorrelation(t), 9 * c, rtol=1e-12)


@pytest.mark.parametrize("over, word", [
    (dict(shear_modulus=-1.0), "shear_modulus"),
    (dict(cell_size=0.0), "cell_size"),
    (dict(persistence_time=float("nan")), "persistence"),
    (dict(cutoff="bogus"), "cutoff"),
])
def test_bad_parameters_raise_value_error_naming_them(over, word):
    with pytest.raises(ValueError, match=word):
        solid(**over)


def test_bad_arguments_raise_value_error_with_swirls_message():
    with pytest.raises(ValueError, match="q"):
        solid().velocity_structure(np.array([0.5, -1.0]))
    with pytest.raises(ValueError):
        solid().velocity_correlation(np.array([0.0]))
