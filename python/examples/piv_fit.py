"""The experiment's fits on a PIV-like series made here in numpy: vectors on a 32 × 24 grid at
16 µm with the Ornstein–Zernike spectrum 1/(1 + ξ²q²), ξ = 40 µm, each correlated over 3 frames
of 15 min; the paper's fit and the windowed fits with their 95 % intervals."""

import math

import numpy as np

from swirl import experiment

ny, nx, frames, spacing, dt = 24, 32, 96, 16.0, 0.25
rng = np.random.default_rng(9)
qy = 2 * np.pi * np.fft.fftfreq(ny, spacing)[:, None]
qx = 2 * np.pi * np.fft.fftfreq(nx, spacing)[None, :]
filt = 1 / np.sqrt(1 + (qx**2 + qy**2) * 40.0**2)
a = math.exp(-1 / 3)
v = np.empty((frames, ny, nx, 2))
state = rng.normal(size=(ny, nx, 2))
for t in range(frames):
    state = a * state + math.sqrt(1 - a * a) * rng.normal(size=(ny, nx, 2))
    for c in range(2):
        v[t, :, :, c] = np.real(np.fft.ifft2(np.fft.fft2(state[:, :, c]) * filt)) * 10

r = experiment.fit(v, dt, spacing=(spacing, spacing), piv={"velocity": "instantaneous"},
                   fit={"modulus_ratio": 4.3})
length, time = r.units
b = r.blocks
print(f"{frames} frames in {b['blocks']} blocks of {b['frames_per_block']} "
      f"(correlation time {b['correlation_time']:.2f} frames)")
for name, e in {**{f"windowed {k}": e for k, e in r.windowed.items()},
                **{f"paper {k}": e for k, e in r.paper.items()}}.items():
    if e is None:
        print(f"{name}: not fitted")
    else:
        print(f"{name}: {e.value:.4g} ± {e.standard_error:.2g} (95 %: {e.low:.4g} – {e.high:.4g})")
for f in r.failures:
    print("failed:", f["step"], f["message"][:100])
print(f"lengths in {length}, times in {time}")
