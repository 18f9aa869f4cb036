"""G(q) of frames of 3183 cells with a long-wavelength swirl in their velocities, accumulated
frame by frame as freud's compute objects are, with block standard errors."""

import math

import numpy as np

from swirl.analysis import VelocityStructure

box = (100.0, 100.0)
rng = np.random.default_rng(7)
g = VelocityStructure(q_max=math.pi / 2, blocks=5)
for frame in range(20):
    r = rng.uniform(0.0, 100.0, (3183, 2))
    k = 2 * math.pi / 100.0
    swirl = np.column_stack([np.sin(k * r[:, 1]), np.sin(k * r[:, 0])])
    v = swirl + 0.2 * rng.normal(size=r.shape)
    g.compute(box, r, v, reset=(frame == 0))
print(f"{g.frames} frames, {len(g.q)} shells")
for q, gq, se, n in list(zip(g.q, g.G, g.standard_error, g.vectors))[:6]:
    print(f"q = {q:.4f}: G(q) = {gq:9.4f} ± {se:.4f}  ({n} vectors)")
