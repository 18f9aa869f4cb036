"""What crossing the Python boundary costs (#34): VelocityStructure.compute at N = 3183 in the
paper's 100 × 100 box, q ≤ π (the criterion bench velocity_structure_3183_q_le_pi's case), best
of many calls, and the same call's Rust time given on the command line (ns, from criterion):
`python benchmarks/boundary.py RUST_NS`."""

import math
import sys
import timeit

import numpy as np

from swirl.analysis import VelocityStructure

rng = np.random.default_rng(1)
r = 100.0 * rng.random((3183, 2))
v = rng.random((3183, 2)) - 0.5
g = VelocityStructure(math.pi)
g.compute((100.0, 100.0), r, v)
best = min(timeit.repeat(lambda: g.compute((100.0, 100.0), r, v, reset=False), number=20, repeat=15)) / 20
print(f"python: {best * 1e6:.1f} µs per compute (N = 3183, q ≤ π)")
if len(sys.argv) > 1:
    rust = float(sys.argv[1]) * 1e-9
    print(f"rust:   {rust * 1e6:.1f} µs; the boundary costs {100 * (best / rust - 1):+.1f} %")
