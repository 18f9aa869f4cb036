"""Times numpy.linalg.eigh (eigenvalues and eigenvectors) on a dense symmetric matrix written by
`cargo xtask bench --numpy`: little-endian f64, row-major, m x m. Prints one line,
`seconds lambda_min lambda_max`, the median of the repeats. Run with one BLAS thread to compare
with faer's sequential path."""
import sys, time
import numpy as np

path, m, repeats = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
a = np.fromfile(path, dtype="<f8").reshape(m, m)
times = []
for _ in range(repeats):
    t = time.perf_counter()
    w, v = np.linalg.eigh(a)
    times.append(time.perf_counter() - t)
times.sort()
print(f"{times[len(times) // 2]:.3f} {w[0]:.17e} {w[-1]:.17e}")
