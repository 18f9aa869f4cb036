"""What crossing the Python boundary costs (#34), at the paper's N = 3183 in its 100 × 100 box:
the Python call (best of many) against the same call's Rust time from criterion, given on the
command line in ns: `python benchmarks/boundary.py [G_NS [CVV_NS]]` with criterion's
`velocity_structure_3183_q_le_pi` (G(q), q ≤ π) and `velocity_correlation_3183_r_le_25` (C_vv(r),
r ≤ 25, bins of 0.5). The mode G(q) of a relaxed packing (sparse path, every shell q ≤ π) is
timed too; criterion's `sparse_structure_3183_q_le_pi` relaxes another packing (its cost
depends on the factor's fill), so compare it with the Rust call on this script's packing, which
it writes to `boundary_packing.txt` (x, y, radius; box 100 × 100)."""

import math
import sys
import timeit

import numpy as np

from swirl.analysis import VelocityCorrelation, VelocityStructure
from swirl.modes import SoftDisks

rng = np.random.default_rng(1)
r = 100.0 * rng.random((3183, 2))
v = rng.random((3183, 2)) - 0.5
box = (100.0, 100.0)


def best(call, number, repeat):
    return min(timeit.repeat(call, number=number, repeat=repeat)) / number


g = VelocityStructure(math.pi)
g.compute(box, r, v)
cvv = VelocityCorrelation(25.0, 0.5)
cvv.compute(box, r, v)
radii = rng.uniform(0.85, 1.15, 3183)
disks = SoftDisks(box, rng.uniform(0, 100.0, (3183, 2)), radii, tolerance=1e-10)
np.savetxt("boundary_packing.txt", np.column_stack([disks.positions, radii]), fmt="%.17g")
drive = (1.0, math.sqrt(0.01 / 20.0), 20.0)  # ζ, v0, τ at T_eff = 0.005
rows = [
    ("G(q), q ≤ π", best(lambda: g.compute(box, r, v, reset=False), 20, 15)),
    ("C_vv(r), r ≤ 25", best(lambda: cvv.compute(box, r, v, reset=False), 10, 15)),
    ("mode G(q), sparse", best(lambda: disks.structure(math.pi, drive, solver="sparse"), 1, 5)),
]
rust = [float(x) * 1e-9 for x in sys.argv[1:]]
for k, (name, py) in enumerate(rows):
    line = f"{name:>18}: python {py * 1e3:9.3f} ms"
    if k < len(rust):
        line += f", rust {rust[k] * 1e3:9.3f} ms: the boundary costs {100 * (py / rust[k] - 1):+.1f} %"
    print(line)
