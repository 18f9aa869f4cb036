"""Time and pair correlations of 400 self-propelled cells in a periodic box (a persistent
random walk with a long-wavelength swirl, made here in numpy): the velocity autocorrelation,
the MSD with the drift removed, F_s(q, t) at q = π with τ_α, C_vv(r) and the
speed distribution, each with swirl's block standard errors."""

import math

import numpy as np

from swirl.analysis import (
    MeanSquareDisplacement,
    SelfIntermediateScattering,
    SpeedDistribution,
    VelocityAutocorrelation,
    VelocityCorrelation,
)

side, n, frames, dt = 20.0, 400, 400, 0.1
rng = np.random.default_rng(3)
k = 2 * math.pi / side
r = np.empty((frames, n, 2))
v = np.empty((frames, n, 2))
r[0] = rng.uniform(0, side, (n, 2))
noise = rng.normal(size=(n, 2))
for t in range(frames):
    if t > 0:  # the noise persists over about 10 frames (1 time unit); positions folded
        noise = 0.9 * noise + math.sqrt(1 - 0.81) * rng.normal(size=(n, 2))
        r[t] = np.mod(r[t - 1] + dt * v[t - 1], side)
    swirl = np.stack([np.sin(k * r[t, :, 1]), np.sin(k * r[t, :, 0])], axis=1)
    v[t] = 0.3 * noise + swirl  # a flow that cells follow, and their own persistent motion

vacf = VelocityAutocorrelation(max_lag=30, dt=dt).compute(v)
msd = MeanSquareDisplacement(max_lag=100, dt=dt, box=(side, side)).compute(r)
fs = SelfIntermediateScattering(q=math.pi, max_lag=100, dt=dt, box=(side, side)).compute(r)
cvv = VelocityCorrelation(r_max=8.0, bin_width=0.5)
speeds = SpeedDistribution(bins=30, s_max=3.0)
for t in range(0, frames, 10):
    cvv.compute((side, side), r[t], v[t], reset=(t == 0))
    speeds.compute(v[t], reset=(t == 0))

print(f"{vacf.frames} frames of {n} cells, dt = {dt}")
for lag in (0, 5, 10, 20):
    print(f"⟨v(t)·v(0)⟩/⟨|v|²⟩ at t = {vacf.lag[lag]:4.1f}: {vacf.normalised[lag]:.4f}")
for lag in (10, 50, 100):
    print(f"MSD at t = {msd.lag[lag]:4.1f}: {msd.msd[lag]:9.3f} ± {msd.standard_error[lag]:.3f}")
bound = "" if fs.tau_alpha_reached else "≥ "
print(f"F_s over {len(fs.wave_vectors)} lattice vectors: τ_α {bound}{fs.tau_alpha:.1f}")
for b in (0, 4, 8, 15):
    print(f"C_vv(r = {cvv.r[b]:.2f}) = {cvv.C[b]:.4f} ± {cvv.standard_error[b]:.4f}")
print(f"speed distribution: peak at s = {speeds.s[np.argmax(speeds.density)]:.2f}, "
      f"{100 * speeds.beyond:.2f} % beyond s = 3")
