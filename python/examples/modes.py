"""The normal modes of a small soft-disk packing (200 disks at φ ≈ 1, 30 % polydisperse) and of
a periodic SPV sheet (144 cells, p0 = 3.6, A0 spread ±15 %), relaxed by swirl: the
mode-predicted G(q) and ⟨|v|²⟩ of the active dynamics at τ = 20, and the moduli by every route."""

import math

import numpy as np

from swirl.modes import SoftDisks, Spv

rng = np.random.default_rng(4)
n = 200
radii = rng.uniform(0.35, 0.65, n)
side = math.sqrt(math.pi * (radii**2).sum())  # φ = 1
d = SoftDisks((side, side), rng.uniform(0, side, (n, 2)), radii)
drive = (1.0, 0.1, 20.0)  # ζ, v0, τ
q, g = d.structure(2.0, drive)
print(f"{n} disks in a {side:.3f} box; ⟨|v|²⟩/v0² = {d.mean_square_velocity(drive) / 0.01:.4f}")
for qq, gg in list(zip(q, g))[:5]:
    print(f"q = {qq:.3f}: G(q)/v0² = {gg / 0.01:.4f}")
for route, m in d.moduli().items():
    print(f"{route:>14}: B = {m['B']:.4f} ± {m['B_se']:.4f}, μ = {m['mu']:.4f} ± {m['mu_se']:.4f}")

# A periodic SPV sheet: cells of mean area 1 from random centres, relaxed.
cells = 144
a0 = rng.uniform(0.85, 1.15, cells)
side = math.sqrt(a0.sum())
sheet = Spv((side, side), rng.uniform(0, side, (cells, 2)), a0, shape_index=3.6)
shape = sheet.areas_perimeters()
p = shape[:, 1] / np.sqrt(shape[:, 0])
print(f"{cells} SPV cells: mean shape index {p.mean():.4f}, energy {sheet.energy():.4f}")
print(f"⟨|v|²⟩/v0² = {sheet.mean_square_velocity(drive) / 0.01:.4f}")
for route, m in sheet.moduli().items():
    print(f"{route:>14}: B = {m['B']:.4f} ± {m['B_se']:.4f}, μ = {m['mu']:.4f} ± {m['mu_se']:.4f}")
