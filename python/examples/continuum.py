"""G(q), ⟨|v|²⟩ and the velocity autocorrelation of a continuum solid with moduli like the paper's
soft disks ((B + μ)/μ ≈ 3.6; τ = 20, v0 = 0.1, a = 1, ζ = 1), each over v0² or ⟨|v|²⟩ as the
paper's Fig. 3 draws them."""

import numpy as np

from swirl.continuum import Elastic

e = Elastic(friction=1.0, speed=0.1, persistence_time=20.0, bulk_modulus=2.6,
            shear_modulus=0.99, cell_size=1.0)
print(e)
print(f"ξ_T = {e.xi_transverse:.4f}, ξ_L = {e.xi_longitudinal:.4f} (cell sizes)")
print(f"<|v|²>/v0² = {e.mean_square_velocity() / 0.1**2:.4f}")
q = np.array([0.05, 0.1, 0.2, 0.5, 1.0, 2.0])
for qi, g in zip(q, e.velocity_structure(q) / 0.1**2):
    print(f"q = {qi:5.2f}: G(q)/v0² = {g:.5f}")
t = np.array([0.0, 5.0, 20.0, 80.0])
for ti, c in zip(t, e.velocity_autocorrelation(t) / e.mean_square_velocity()):
    print(f"t = {ti:5.1f}: <v(t)·v(0)>/<|v|²> = {c:.4f}")
