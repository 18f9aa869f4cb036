//! Gridded fields and pair correlations against independent values: the direct Fourier sum, a
//! synthetic Gaussian field's prescribed spectrum and its exact inverse transform, brute-force
//! pair and time averages, and the Rayleigh distribution.

use rand::{RngExt, SeedableRng};
use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64;
use swirl_analysis::{
    FieldSeries, GridCorrelation, GridStructure, Snapshot, SpeedDistribution, TrajectoryObservable,
    VelocityCorrelation, VelocityField, VelocityStructure, synthetic_field,
};
use swirl_geometry::{OpenPlane, PeriodicBox, Vec2};

fn random_field(
    nx: usize,
    ny: usize,
    spacing: [f64; 2],
    masked: usize,
    seed: u64,
) -> VelocityField {
    let mut rng = Pcg64::seed_from_u64(seed);
    let mut v: Vec<Vec2> = (0..nx * ny)
        .map(|_| Vec2::new(rng.random::<f64>() - 0.3, rng.random::<f64>() - 0.6))
        .collect();
    for _ in 0..masked {
        let k = rng.random_range(0..nx * ny);
        v[k] = Vec2::new(f64::NAN, 0.0);
    }
    VelocityField::new(nx, ny, spacing, Vec2::new(3.0, -2.0), v).unwrap()
}

#[test]
fn grid_fft_equals_the_direct_sum_with_masks() {
    for (nx, ny, masked) in [(12usize, 9usize, 0usize), (16, 10, 7), (7, 13, 20)] {
        let f = random_field(nx, ny, [1.5, 1.1], masked, nx as u64);
        let q_max = std::f64::consts::PI / 1.5;
        let mut fft = GridStructure::new(&f, q_max, false).unwrap();
        fft.accumulate(&f).unwrap();
        fft.accumulate(&f).unwrap();
        // The direct sum over the present vectors only, in the box the grid spans.
        let b = PeriodicBox::new(nx as f64 * 1.5, ny as f64 * 1.1).unwrap();
        let mut direct = VelocityStructure::new(b, q_max).unwrap();
        let (pos, vel): (Vec<Vec2>, Vec<Vec2>) = f
            .positions()
            .into_iter()
            .zip(f.velocity().iter().copied())
            .filter(|(_, v)| v.x.is_finite())
            .unzip();
        direct.accumulate(&Snapshot::new(&pos, &vel)).unwrap();
        direct.accumulate(&Snapshot::new(&pos, &vel)).unwrap();
        let (a, d) = (fft.result(2).unwrap(), direct.result(2).unwrap());
        assert_eq!(a.q, d.q);
        for (x, y) in a.mean.iter().zip(&d.mean) {
            assert!((x - y).abs() <= 1e-12 * y.abs().max(1e-3), "{x} vs {y}");
        }
        assert_eq!(fft.masked(), 2 * f.masked_count());
    }
    // Beyond Nyquist: an error.
    let f = random_field(8, 8, [1.0, 1.0], 0, 1);
    assert!(GridStructure::new(&f, 3.3, false).is_err());
}

/// Spectra of the synthetic-field tests: continuum-like longitudinal and transverse parts.
fn g_long(q: f64) -> f64 {
    0.5 / (1.0 + 9.0 * q * q)
}
fn g_trans(q: f64) -> f64 {
    0.5 / (1.0 + 2.0 * q * q)
}

#[test]
fn synthetic_field_reproduces_its_spectrum_and_correlation() {
    let (nx, ny, d) = (45usize, 39usize, 1.0);
    let frames: Vec<VelocityField> = (0..200)
        .map(|s| synthetic_field(nx, ny, [d, d], g_long, g_trans, s).unwrap())
        .collect();
    // G(q): every lattice vector's expectation is G(|q|), so a shell's is their mean.
    let q_max = 2.0;
    let mut g = GridStructure::new(&frames[0], q_max, false).unwrap();
    for f in &frames {
        g.accumulate(f).unwrap();
    }
    let r = g.result(20).unwrap();
    let lattice = g.lattice();
    let expected: Vec<f64> = lattice
        .vectors()
        .iter()
        .map(|q| g_long(q.norm()) + g_trans(q.norm()))
        .collect();
    for (s, want) in lattice.radial_average(&expected).into_iter().enumerate() {
        let z = (r.mean[s] - want) / r.standard_error[s];
        assert!(
            z.abs() < 3.0,
            "shell {s} (q = {}): {} vs {want}, z = {z}",
            r.q[s],
            r.mean[s]
        );
    }
    // C_vv(Δ) = N⁻¹ Σ_q G(q) cos(q·Δ) (q ≠ 0, odd grid: no Nyquist lines), binned with the
    // number of pairs at each lag inside the window.
    let n = (nx * ny) as f64;
    let exact = |dx: i64, dy: i64| {
        let mut c = 0.0;
        for iy in 0..ny as i64 {
            for ix in 0..nx as i64 {
                let m = if 2 * ix > nx as i64 {
                    ix - nx as i64
                } else {
                    ix
                };
                let k = if 2 * iy > ny as i64 {
                    iy - ny as i64
                } else {
                    iy
                };
                if m == 0 && k == 0 {
                    continue;
                }
                let q = Vec2::new(
                    std::f64::consts::TAU * m as f64 / (nx as f64 * d),
                    std::f64::consts::TAU * k as f64 / (ny as f64 * d),
                );
                let qn = q.norm();
                c += (g_long(qn) + g_trans(qn)) * (q.x * dx as f64 * d + q.y * dy as f64 * d).cos();
            }
        }
        c / n
    };
    let (r_max, width) = (8.0, 0.73);
    let mut c = GridCorrelation::new(&frames[0], r_max, width).unwrap();
    for f in &frames {
        c.accumulate(f).unwrap();
    }
    let res = c.result(20).unwrap();
    let bins = (r_max / width).ceil() as usize;
    let mut sum = vec![0.0; bins];
    let mut weight = vec![0.0; bins];
    for dy in -(ny as i64 - 1)..ny as i64 {
        for dx in -(nx as i64 - 1)..nx as i64 {
            let r = ((dx * dx + dy * dy) as f64).sqrt() * d;
            if r == 0.0 || r >= r_max {
                continue;
            }
            let w = ((nx as i64 - dx.abs()) * (ny as i64 - dy.abs())) as f64;
            let b = (r / width) as usize;
            sum[b] += w * exact(dx, dy);
            weight[b] += w;
        }
    }
    let mut checked = 0;
    for (k, &rr) in res.r.iter().enumerate() {
        let b = (rr / width) as usize;
        // A bin no grid pair falls in is written, empty: count 0 and no value.
        if weight[b] == 0.0 {
            assert!(res.pairs[k] == 0.0 && res.mean[k].is_nan(), "r = {rr}");
            continue;
        }
        assert!(res.pairs[k] > 0.0);
        let want = sum[b] / weight[b];
        let z = (res.mean[k] - want) / res.standard_error[k];
        assert!(
            z.abs() < 3.0,
            "r = {rr}: {} vs {want} (z = {z})",
            res.mean[k]
        );
        checked += 1;
    }
    assert!(checked >= 10);
    // ⟨|v|²⟩ = C(0).
    let msv = exact(0, 0);
    assert!((res.mean_square_velocity - msv).abs() < 0.02 * msv);
}

#[test]
fn pair_binning_equals_the_grid_estimator_and_brute_force() {
    // Non-periodic: the particle estimator in the open plane on the grid points equals the FFT
    // estimator exactly (same pairs, same bins).
    let f = random_field(14, 11, [1.0, 1.0], 0, 5);
    let (r_max, w) = (6.0, 0.73);
    let mut grid = GridCorrelation::new(&f, r_max, w).unwrap();
    let mut pairs = VelocityCorrelation::new(OpenPlane, r_max, w).unwrap();
    for _ in 0..2 {
        grid.accumulate(&f).unwrap();
        pairs
            .accumulate(&Snapshot::new(&f.positions(), f.velocity()))
            .unwrap();
    }
    let (a, b) = (grid.result(2).unwrap(), pairs.result(2).unwrap());
    assert_eq!(a.r, b.r);
    assert_eq!(a.pairs, b.pairs);
    for (x, y) in a.mean.iter().zip(&b.mean) {
        assert!(
            (x - y).abs() < 1e-12 * y.abs().max(1e-3) || (x.is_nan() && y.is_nan()),
            "{x} vs {y}"
        );
    }
    for (x, y) in a.normalised.iter().zip(&b.normalised) {
        assert!((x - y).abs() < 1e-12 * y.abs().max(1e-3) || (x.is_nan() && y.is_nan()));
    }
    // Periodic: against an O(N²) minimum-image pair average.
    let mut rng = Pcg64::seed_from_u64(9);
    let l = 12.0;
    let bx = PeriodicBox::square(l).unwrap();
    let pos: Vec<Vec2> = (0..300)
        .map(|_| Vec2::new(rng.random::<f64>() * l, rng.random::<f64>() * l))
        .collect();
    let vel: Vec<Vec2> = pos
        .iter()
        .map(|p| Vec2::new((p.x * 0.5).cos(), p.y.sin()))
        .collect();
    let mut c = VelocityCorrelation::new(bx, 5.0, 0.5).unwrap();
    c.accumulate(&Snapshot::new(&pos, &vel)).unwrap();
    c.accumulate(&Snapshot::new(&pos, &vel)).unwrap();
    let res = c.result(2).unwrap();
    use swirl_geometry::Domain;
    let mut sum = [0.0; 10];
    let mut cnt = [0.0; 10];
    for i in 0..pos.len() {
        for j in i + 1..pos.len() {
            let r = bx.displacement(pos[i], pos[j]).norm();
            if r < 5.0 {
                let b = (r / 0.5) as usize;
                sum[b] += vel[i].dot(&vel[j]);
                cnt[b] += 1.0;
            }
        }
    }
    assert_eq!(res.r.len(), 10, "every bin up to r_max");
    for (k, &rr) in res.r.iter().enumerate() {
        let b = (rr / 0.5) as usize;
        assert_eq!(
            res.pairs[k],
            2.0 * cnt[b],
            "two snapshots of the same pairs"
        );
        assert!((res.mean[k] - sum[b] / cnt[b]).abs() < 1e-12);
    }
    assert!(VelocityCorrelation::new(bx, 6.5, 0.5).is_err());
}

#[test]
fn masked_time_autocorrelation_equals_brute_force() {
    let mut frames = Vec::new();
    for t in 0..23 {
        frames.push(random_field(
            5,
            4,
            [1.0, 1.0],
            if t % 3 == 0 { 4 } else { 0 },
            100 + t,
        ));
    }
    let s = FieldSeries::new(frames.clone(), 0.5).unwrap();
    // 4 blocks of ⌈23/4⌉ = 6 origins: [0, 6), [6, 12), [12, 18), [18, 23).
    let c = s.velocity_autocorrelation(8, 4).unwrap();
    for l in 0..=8 {
        // Over the (point, origin) pairs where both vectors are present, per block of origins.
        let mut block = Vec::new();
        for b in 0..4 {
            let (mut sum, mut n) = (0.0, 0.0);
            for t in (6 * b..(6 * b + 6).min(23)).filter(|t| t + l < 23) {
                for k in 0..20 {
                    let (a, v) = (frames[t].velocity()[k], frames[t + l].velocity()[k]);
                    if a.x.is_finite() && v.x.is_finite() {
                        sum += a.dot(&v);
                        n += 1.0;
                    }
                }
            }
            if n > 0.0 {
                block.push((sum, n));
            }
        }
        let n: f64 = block.iter().map(|b| b.1).sum();
        let want = block.iter().map(|b| b.0).sum::<f64>() / n;
        assert!((c.value[l] - want).abs() < 1e-12, "lag {l}");
        let k = block.len() as f64;
        let var: f64 = block
            .iter()
            .map(|(s, m)| (m / n * (s / m - want)).powi(2))
            .sum();
        let se = (var * k / (k - 1.0)).sqrt();
        assert!(
            (c.standard_error[l] - se).abs() < 1e-12,
            "lag {l}: {} vs {se}",
            c.standard_error[l]
        );
        assert_eq!(c.blocks[l], block.len());
        assert!((c.lag[l] - 0.5 * l as f64).abs() < 1e-15);
    }
    // The largest lag must leave two blocks: 23 > 17 + 6 fails.
    assert!(s.velocity_autocorrelation(17, 4).is_err());
    assert!(s.velocity_autocorrelation(2, 1).is_err());
}

/// The block errors against the real scatter: 40 independent series of 240 fields correlated over
/// 5 frames in time (each frame `ρ·previous + √(1 − ρ²)·fresh`) and over ~4 grid spacings in
/// space. The spread of the lag-2 value over the series must match the block errors' typical
/// size; errors that took grid points and frames as independent are 10× too small.
#[test]
fn block_errors_of_correlated_fields_match_their_scatter() {
    let (frames, rho) = (240, (-1.0f64 / 5.0).exp());
    let (mut values, mut se2) = (Vec::new(), Vec::new());
    for seed in 0..40u64 {
        let mut fr: Vec<swirl_analysis::VelocityField> = Vec::new();
        for t in 0..frames {
            let f = swirl_analysis::synthetic_field(
                16,
                16,
                [1.0, 1.0],
                |q| 1.0 / (1.0 + 16.0 * q * q),
                |q| 1.0 / (1.0 + 16.0 * q * q),
                seed * 1000 + t as u64,
            )
            .unwrap();
            let v: Vec<Vec2> = match fr.last() {
                Some(p) => p
                    .velocity()
                    .iter()
                    .zip(f.velocity())
                    .map(|(a, b)| a * rho + b * (1.0 - rho * rho).sqrt())
                    .collect(),
                None => f.velocity().to_vec(),
            };
            fr.push(
                swirl_analysis::VelocityField::new(16, 16, [1.0, 1.0], Vec2::zeros(), v).unwrap(),
            );
        }
        let c = FieldSeries::new(fr, 1.0)
            .unwrap()
            .velocity_autocorrelation(4, 6)
            .unwrap();
        values.push(c.value[2]);
        se2.push(c.standard_error[2].powi(2));
    }
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let scatter = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    let typical = se2.iter().sum::<f64>() / n;
    // 40 series: the scatter's relative standard deviation is √(2/39) = 0.23; six blocks make
    // the errors' own estimate rough and biased low by the blocks' residual correlation.
    let ratio = (typical / scatter).sqrt();
    println!("SE / scatter = {ratio:.3}");
    assert!(
        (0.6..1.5).contains(&ratio),
        "block SE / true scatter = {ratio}"
    );
}

#[test]
fn speed_distribution_of_gaussian_velocities_is_rayleigh() {
    // 2-D Gaussian velocities: s = |v|/rms has p(s) = 2s e^{−s²}, so a bin [a, b) holds
    // e^{−a²} − e^{−b²}.
    let mut rng = Pcg64::seed_from_u64(2);
    let mut h = SpeedDistribution::new(30, 3.0).unwrap();
    for _ in 0..50 {
        let v: Vec<Vec2> = (0..2000)
            .map(|_| {
                Vec2::new(
                    StandardNormal.sample(&mut rng),
                    StandardNormal.sample(&mut rng),
                )
            })
            .collect();
        h.accumulate(&Snapshot::new(&[], &v)).unwrap();
    }
    let d = h.result().unwrap();
    let n = d.samples as f64;
    for (s, p) in d.s.iter().zip(&d.density) {
        let (a, b) = (s - 0.05, s + 0.05);
        let want = (-a * a).exp() - (-b * b).exp();
        let se = (want * (1.0 - want) / n).sqrt();
        // Per-snapshot rms normalisation shifts s by O(1/√2000): within 4 SE plus 1 %.
        assert!(
            (p * 0.1 - want).abs() < 4.0 * se + 0.01 * want,
            "s = {s}: {} vs {want}",
            p * 0.1
        );
    }
    assert!((d.beyond - (-9.0f64).exp()).abs() < 1e-4);
    assert!(
        h.accumulate(&Snapshot::new(&[], &[Vec2::zeros(); 3]))
            .is_err()
    );
}

#[test]
#[cfg_attr(
    not(feature = "rayon"),
    ignore = "serial build: run with --features rayon (cargo test --workspace has it)"
)]
fn pair_binning_gives_the_same_bits_on_one_thread_and_two() {
    let mut rng = Pcg64::seed_from_u64(12);
    let l = 60.0;
    let bx = PeriodicBox::square(l).unwrap();
    let pos: Vec<Vec2> = (0..2000)
        .map(|_| Vec2::new(rng.random::<f64>() * l, rng.random::<f64>() * l))
        .collect();
    let vel: Vec<Vec2> = (0..2000)
        .map(|_| Vec2::new(rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5))
        .collect();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut c = VelocityCorrelation::new(bx, 20.0, 0.5).unwrap();
            c.accumulate(&Snapshot::new(&pos, &vel)).unwrap();
            c.accumulate(&Snapshot::new(&pos, &vel)).unwrap();
            c.result(2).unwrap()
        })
    };
    let (a, b) = (run(1), run(2));
    assert!(!a.mean.is_empty());
    for (x, y) in a.mean.iter().zip(&b.mean) {
        assert_eq!(x.to_bits(), y.to_bits());
    }
}

/// PIV's view of cells against a brute-force count: every grid point's window, every cell
/// tested by its minimum-image offset.
#[test]
fn windows_over_cells_average_the_cells_inside_them() {
    let b = swirl_geometry::PeriodicBox::new(20.0, 13.0).unwrap();
    let view = swirl_analysis::PivView::new(b, 2.1, 0.5).unwrap();
    let [nx, ny] = view.shape();
    assert_eq!([nx, ny], [10, 6]);
    let d = view.spacing();
    assert!((d[0] - 2.0).abs() < 1e-15 && (d[1] - 13.0 / 6.0).abs() < 1e-15);
    let w = view.window();
    assert!((w - 2.0 * 13.0 / 6.0).abs() < 1e-14);
    let mut rng = Pcg64::seed_from_u64(9);
    // Unwrapped positions, some far outside the box.
    let pos: Vec<Vec2> = (0..300)
        .map(|_| Vec2::new(rng.random_range(-40.0..60.0), rng.random_range(-20.0..30.0)))
        .collect();
    let vel: Vec<Vec2> = (0..300)
        .map(|_| {
            Vec2::new(
                StandardNormal.sample(&mut rng),
                StandardNormal.sample(&mut rng),
            )
        })
        .collect();
    let f = view.sample(&pos, &vel).unwrap();
    for j in 0..ny {
        for i in 0..nx {
            let c = Vec2::new(i as f64 * d[0], j as f64 * d[1]);
            let (mut s, mut n) = (Vec2::zeros(), 0);
            for (r, v) in pos.iter().zip(&vel) {
                let dx = (r.x - c.x) - 20.0 * ((r.x - c.x) / 20.0).round();
                let dy = (r.y - c.y) - 13.0 * ((r.y - c.y) / 13.0).round();
                if (-w / 2.0..w / 2.0).contains(&dx) && (-w / 2.0..w / 2.0).contains(&dy) {
                    s += v;
                    n += 1;
                }
            }
            let got = f.velocity()[j * nx + i];
            if n == 0 {
                assert!(!f.is_valid(j * nx + i));
            } else {
                assert!((got - s / n as f64).norm() < 1e-13, "({i}, {j})");
            }
        }
    }
    assert!(
        swirl_analysis::PivView::new(b, 2.1, 0.9).is_err(),
        "windows wider than half the box"
    );
    assert!(
        swirl_analysis::PivView::new(b, 5.0, 0.5).is_err(),
        "fewer than 4 points"
    );
    assert!(view.sample(&pos, &vel[1..]).is_err());
}

/// Tracers in a uniform flow `(u, 0)` move `u t` exactly (bilinear and linear interpolation of a
/// constant), so `F_s(q, t)` is the mean over the 16 directions of `cos(q u t cos θ)` whichever
/// tracers remain; a masked column stops those that reach it.
#[test]
fn tracers_in_a_uniform_flow() {
    let (nx, ny, u) = (20, 6, 0.3);
    let frame = |masked_column: Option<usize>| {
        let v = (0..nx * ny)
            .map(|k| match masked_column {
                Some(c) if k % nx == c => Vec2::new(f64::NAN, f64::NAN),
                _ => Vec2::new(u, 0.0),
            })
            .collect();
        swirl_analysis::VelocityField::new(nx, ny, [1.0, 1.0], Vec2::zeros(), v).unwrap()
    };
    let s = FieldSeries::new(vec![frame(None); 30], 0.5).unwrap();
    let settings = swirl_analysis::TracerSettings {
        stride: 3,
        max_lag: 12,
        substeps: 4,
        blocks: 4,
    };
    let q = 2.0;
    let fs = swirl_analysis::tracer_self_intermediate(&s, q, settings).unwrap();
    for (l, f) in fs.value.iter().enumerate() {
        let d = u * 0.5 * l as f64;
        let want = (0..16)
            .map(|a| (q * d * (std::f64::consts::PI * a as f64 / 16.0).cos()).cos())
            .sum::<f64>()
            / 16.0;
        assert!((f - want).abs() < 1e-12, "lag {l}: {f} vs {want}");
    }
    assert_eq!(fs.value[0], 1.0);
    // A masked column at x = 10: tracers starting left of it stop before it, the rest run to
    // the grid's edge; F_s is the same law, on fewer tracers.
    let m = FieldSeries::new(vec![frame(Some(10)); 30], 0.5).unwrap();
    let fm = swirl_analysis::tracer_self_intermediate(&m, q, settings).unwrap();
    for (a, b) in fs.value.iter().zip(&fm.value) {
        assert!((a - b).abs() < 1e-12);
    }
    assert!(swirl_analysis::tracer_self_intermediate(&s, 0.0, settings).is_err());
    // Lags beyond the series are refused; a curve whose tracers all leave ends early.
    let long = swirl_analysis::TracerSettings {
        max_lag: 30,
        ..settings
    };
    assert!(swirl_analysis::tracer_self_intermediate(&s, q, long).is_err());
    let fast: Vec<Vec2> = vec![Vec2::new(4.0, 0.0); nx * ny];
    let f = swirl_analysis::VelocityField::new(nx, ny, [1.0, 1.0], Vec2::zeros(), fast).unwrap();
    let gone = FieldSeries::new(vec![f; 30], 0.5).unwrap();
    let ends = swirl_analysis::tracer_self_intermediate(&gone, q, settings).unwrap();
    // 2 grid spacings a frame on a grid 19 wide: no tracer is left after 9 frames.
    assert!(ends.value.len() <= 10, "{} lags", ends.value.len());
}

/// Tracers in a shear flow `v = (γ y, 0)`: bilinear interpolation and the midpoint rule are
/// exact for it, so each tracer moves `γ y0 t` along x; `F_s` against the direct average over
/// the tracers still inside the grid (`0 ≤ x < nx − 1`) at each lag (γ chosen so that no
/// tracer lands on the edge exactly, where rounding decides).
#[test]
fn tracers_in_a_shear_flow() {
    let (nx, ny, g, dt) = (16, 8, 0.0517, 0.5);
    let v = (0..nx * ny)
        .map(|k| Vec2::new(g * (k / nx) as f64, 0.0))
        .collect();
    let f = swirl_analysis::VelocityField::new(nx, ny, [1.0, 1.0], Vec2::zeros(), v).unwrap();
    let s = FieldSeries::new(vec![f; 40], dt).unwrap();
    let settings = swirl_analysis::TracerSettings {
        stride: 5,
        max_lag: 20,
        substeps: 3,
        blocks: 4,
    };
    let q = 1.3;
    let fs = swirl_analysis::tracer_self_intermediate(&s, q, settings).unwrap();
    let dirs: Vec<f64> = (0..16)
        .map(|a| (std::f64::consts::PI * a as f64 / 16.0).cos())
        .collect();
    for l in 0..=20usize {
        let (mut sum, mut n) = (0.0, 0.0);
        for _ in (0..39).step_by(5).filter(|o| o + l < 40) {
            // Start points: every grid point except the top row (y = ny − 1 is outside).
            for y0 in 0..ny - 1 {
                for x0 in 0..nx - 1 {
                    let dx = g * y0 as f64 * dt * l as f64;
                    if (x0 as f64 + dx) < (nx - 1) as f64 {
                        sum += dirs.iter().map(|c| (q * dx * c).cos()).sum::<f64>() / 16.0;
                        n += 1.0;
                    }
                }
            }
        }
        assert!(
            (fs.value[l] - sum / n).abs() < 1e-12,
            "lag {l}: {} vs {}",
            fs.value[l],
            sum / n
        );
    }
}

/// A model's covariance in C_vv's bins: `bin_lags(f)` is the average of `f(|lx|, |ly|)` over the
/// ordered pairs of grid points whose separation falls in each bin, counted pair by pair.
#[test]
fn binned_lags_are_the_average_over_the_bins_pairs() {
    let (nx, ny, d) = (7usize, 5usize, [1.0, 1.3]);
    let f = VelocityField::new(nx, ny, d, Vec2::zeros(), vec![Vec2::zeros(); nx * ny]).unwrap();
    let (r_max, width) = (3.0, 1.0);
    let g = GridCorrelation::new(&f, r_max, width).unwrap();
    let value = |lx: usize, ly: usize| 1.0 + 0.3 * lx as f64 - 0.11 * (ly * ly) as f64;
    let got = g.bin_lags(value);
    let bins = got.len();
    let (mut sums, mut counts) = (vec![0.0; bins], vec![0usize; bins]);
    for a in 0..nx * ny {
        for b in 0..nx * ny {
            let (lx, ly) = ((a % nx).abs_diff(b % nx), (a / nx).abs_diff(b / nx));
            let r = (lx as f64 * d[0]).hypot(ly as f64 * d[1]);
            if r > 0.0 && r < r_max {
                let k = ((r / width) as usize).min(bins - 1);
                sums[k] += value(lx, ly);
                counts[k] += 1;
            }
        }
    }
    for k in 0..bins {
        match counts[k] {
            0 => assert!(got[k].is_nan(), "bin {k}"),
            n => assert!((got[k] - sums[k] / n as f64).abs() < 1e-14, "bin {k}"),
        }
    }
    assert!(counts.iter().filter(|&&c| c > 0).count() >= 2);
}

/// A wave travelling at the field of view's lowest wave vector, `v_k(t) = (cos(q·r_k − ωt), 0)`
/// with `q = (2π/L_x, 0)`, has `a_q(t) = (N/2) e^{−iωt}` there (up to the origin's phase) and nothing at the other nine
/// lattice vectors (the grid's orthogonality), so its slowest modes' autocorrelation is exactly
/// `cos(ωl)`.
#[test]
fn slowest_mode_autocorrelation_of_a_travelling_wave_is_its_cosine() {
    let (nx, ny, dx, omega) = (16, 12, 0.5, 0.3);
    let q = std::f64::consts::TAU / (nx as f64 * dx);
    let frames: Vec<VelocityField> = (0..40)
        .map(|t| {
            let v = (0..nx * ny)
                .map(|k| {
                    let x = (k % nx) as f64 * dx;
                    Vec2::new((q * x - omega * t as f64).cos(), 0.0)
                })
                .collect();
            VelocityField::new(nx, ny, [dx, 0.7], Vec2::new(1.0, 2.0), v).unwrap()
        })
        .collect();
    let series = FieldSeries::new(frames, 1.0).unwrap();
    let rho = series.slowest_mode_autocorrelation(12).unwrap();
    for (l, r) in rho.iter().enumerate() {
        assert!((r - (omega * l as f64).cos()).abs() < 1e-12, "lag {l}: {r}");
    }
    assert!(series.slowest_mode_autocorrelation(40).is_err());
}
