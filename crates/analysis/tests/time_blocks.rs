//! The standard errors of the time correlations against the scatter they claim to predict, the
//! drift removal against a rigid translation, and the streamed (cell-by-cell) form against a
//! direct sum and the in-memory form.

use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use rand_pcg::Pcg64;
use swirl_analysis::*;
use swirl_geometry::{Domain, PeriodicBox, Vec2};

/// Cells in groups that share an Ornstein–Uhlenbeck velocity (3 times the rms of) each cell's own
/// OU velocity on top (correlation time 5 frames), as in a sheet where neighbours move together: the frames'
/// velocities and the unwrapped positions (`dt = 1`).
fn grouped_walk(
    seed: u64,
    cells: usize,
    group: usize,
    frames: usize,
) -> Vec<(Vec<Vec2>, Vec<Vec2>)> {
    let mut rng = Pcg64::seed_from_u64(seed);
    let unit = Normal::new(0.0, 1.0).unwrap();
    let rho = (-1.0f64 / 5.0).exp();
    let kick = (1.0 - rho * rho).sqrt();
    let mut gauss = |n: usize| -> Vec<Vec2> {
        (0..n)
            .map(|_| Vec2::new(unit.sample(&mut rng), unit.sample(&mut rng)))
            .collect()
    };
    let mut shared = gauss(cells / group);
    let mut own = gauss(cells);
    let mut r = vec![Vec2::zeros(); cells];
    let mut out = Vec::with_capacity(frames);
    for _ in 0..frames {
        let v: Vec<Vec2> = (0..cells)
            .map(|j| shared[j / group] * 3.0 + own[j])
            .collect();
        out.push((r.clone(), v.clone()));
        for (x, vj) in r.iter_mut().zip(&v) {
            *x += vj * 0.1;
        }
        let (ks, ko) = (gauss(shared.len()), gauss(cells));
        for (s, k) in shared.iter_mut().zip(ks) {
            *s = *s * rho + k * kick;
        }
        for (s, k) in own.iter_mut().zip(ko) {
            *s = *s * rho + k * kick;
        }
    }
    out
}

/// The three correlations of one window, in memory, and each cell's own values (for the planted
/// cells-as-independent error).
fn correlations(
    walk: &[(Vec<Vec2>, Vec<Vec2>)],
    lags: Lags,
) -> Vec<(TimeCorrelation, Vec<Vec<f64>>)> {
    let q = isotropic_wave_vectors(0.5, 4);
    let cells = walk[0].0.len();
    let mut acf = VelocityAutocorrelation::new();
    let mut disp = Displacements::new(None);
    for (r, v) in walk {
        acf.accumulate(&Snapshot::new(r, v)).unwrap();
        disp.accumulate(&Snapshot::new(r, v)).unwrap();
    }
    let all = [
        acf.result(lags).unwrap(),
        disp.mean_square_displacement(lags).unwrap(),
        disp.self_intermediate_scattering(&q, lags).unwrap(),
    ];
    // Per cell: the same estimators on one cell's series (paths with the drift removed).
    let t = walk.len();
    let per_cell: Vec<[Vec<f64>; 3]> = (0..cells)
        .map(|j| {
            let v: Vec<Vec2> = walk.iter().map(|f| f.1[j]).collect();
            let u0 = disp.unwrapped()[0][j];
            let p: Vec<Vec2> = (0..t)
                .map(|k| (disp.unwrapped()[k][j] - u0) - disp.drift()[k])
                .collect();
            let mut a = CellCorrelation::velocity_autocorrelation(t, lags).unwrap();
            let mut m = CellCorrelation::mean_square_displacement(t, lags).unwrap();
            let mut f = CellCorrelation::self_intermediate_scattering(&q, t, lags).unwrap();
            a.add_cell(&v).unwrap();
            m.add_cell(&p).unwrap();
            f.add_cell(&p).unwrap();
            [a, m, f].map(|c| c.result().unwrap().value)
        })
        .collect();
    all.into_iter()
        .enumerate()
        .map(|(k, c)| (c, per_cell.iter().map(|p| p[k].clone()).collect()))
        .collect()
}

/// The old error: the scatter of the per-cell values over cells taken as independent.
fn cells_as_independent(per_cell: &[Vec<f64>], l: usize) -> f64 {
    let n = per_cell.len() as f64;
    let m = per_cell.iter().map(|c| c[l]).sum::<f64>() / n;
    let var = per_cell.iter().map(|c| (c[l] - m).powi(2)).sum::<f64>() / (n - 1.0);
    (var / n).sqrt()
}

/// `sd(window means) / rms(reported SE)` and its own standard uncertainty
/// (`≈ 1/√(2(M − 1))` from the sd, plus the mean of `SE²` over `M` windows of `B − 1` dof each).
fn coverage(values: &[f64], errors: &[f64], dof: f64) -> (f64, f64) {
    let m = values.len() as f64;
    let mean = values.iter().sum::<f64>() / m;
    let sd = (values.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (m - 1.0)).sqrt();
    let rms = (errors.iter().map(|e| e * e).sum::<f64>() / m).sqrt();
    let sigma = (1.0 / (2.0 * (m - 1.0)) + 1.0 / (2.0 * dof * m)).sqrt();
    (sd / rms, sigma)
}

/// Over 120 independent windows (seeds) of 64 cells moving in groups of 8, the scatter of each
/// window's value equals the root-mean-square of its reported error, within 3.5 times the ratio's
/// own uncertainty (±0.23): for the autocorrelation, the MSD and F_s at lags well inside a block.
/// The cells-as-independent error of the first round fails the same test (by a factor ≈ 2).
#[test]
fn block_errors_cover_the_scatter_of_independent_windows() {
    let (windows, cells, frames) = (120, 64, 1000);
    let lags = Lags::new(10, 0.1).with_blocks(10);
    let runs: Vec<_> = (0..windows)
        .map(|w| correlations(&grouped_walk(100 + w, cells, 8, frames), lags))
        .collect();
    let names = ["autocorrelation", "MSD", "F_s"];
    for (k, name) in names.iter().enumerate() {
        for l in [1, 4, 10] {
            let values: Vec<f64> = runs.iter().map(|r| r[k].0.value[l]).collect();
            let blocks: Vec<f64> = runs.iter().map(|r| r[k].0.standard_error[l]).collect();
            let planted: Vec<f64> = runs
                .iter()
                .map(|r| cells_as_independent(&r[k].1, l))
                .collect();
            let (ratio, sigma) = coverage(&values, &blocks, 9.0);
            assert!(
                (ratio - 1.0).abs() < 3.5 * sigma,
                "{name} lag {l}: scatter/SE = {ratio:.3} ± {sigma:.3}"
            );
            let (bad, _) = coverage(&values, &planted, (cells - 1) as f64);
            eprintln!("{name} lag {l}: scatter/SE {ratio:.3} ± {sigma:.3}; planted {bad:.3}");
            assert!(
                (bad - 1.0).abs() > 3.5 * sigma,
                "{name} lag {l}: the planted error passes ({bad:.3})"
            );
            assert!(runs.iter().all(|r| r[k].0.blocks[l] == 10));
        }
    }
}

/// All cells moved by the same displacement d(t): with the drift removed the MSD is 0 and F_s is
/// 1 (up to the rounding of the positions); kept, they are the translation's own
/// `⟨|d(t0 + l) − d(t0)|²⟩` and `⟨cos q·(d(t0 + l) − d(t0))⟩`, summed here directly.
#[test]
fn a_rigid_translation_has_no_displacement_once_the_drift_is_removed() {
    let b = PeriodicBox::new(7.0, 5.0).unwrap();
    let start: Vec<Vec2> = (0..23)
        .map(|j| Vec2::new(0.3 * j as f64 % 7.0, (0.71 * j as f64) % 5.0))
        .collect();
    let frames = 80;
    let d: Vec<Vec2> = (0..frames)
        .map(|t| {
            let t = t as f64;
            Vec2::new(
                0.4 * t + 0.3 * (0.2 * t).sin(),
                -0.25 * t + 0.1 * (0.13 * t).cos(),
            )
        })
        .collect();
    let mut disp = Displacements::new(Some(b));
    for dt in &d {
        let wrapped: Vec<Vec2> = start.iter().map(|p| b.wrap(p + dt)).collect();
        disp.accumulate(&Snapshot::new(&wrapped, &[])).unwrap();
    }
    let q = wave_shell(&b, std::f64::consts::TAU, 2.0, 64).unwrap();
    let lags = Lags::new(20, 0.5).with_blocks(4);
    let msd = disp.mean_square_displacement(lags).unwrap();
    let fs = disp.self_intermediate_scattering(&q.vectors, lags).unwrap();
    for l in 0..=20 {
        assert!(msd.value[l] < 1e-24, "lag {l}: MSD {}", msd.value[l]);
        assert!(
            (fs.value[l] - 1.0).abs() < 1e-12,
            "lag {l}: F_s {}",
            fs.value[l]
        );
    }
    let kept = disp.keep_drift(true);
    let msd = kept.mean_square_displacement(lags).unwrap();
    let fs = kept.self_intermediate_scattering(&q.vectors, lags).unwrap();
    for l in 1..=20 {
        let pairs: Vec<Vec2> = (0..frames - l).map(|t| d[t + l] - d[t]).collect();
        let n = pairs.len() as f64;
        let want_msd = pairs.iter().map(|x| x.norm_squared()).sum::<f64>() / n;
        let want_fs = pairs
            .iter()
            .map(|x| q.vectors.iter().map(|k| k.dot(x).cos()).sum::<f64>())
            .sum::<f64>()
            / (n * q.vectors.len() as f64);
        assert!(
            (msd.value[l] - want_msd).abs() < 1e-12 * want_msd,
            "lag {l}"
        );
        assert!((fs.value[l] - want_fs).abs() < 1e-12, "lag {l}");
    }
}

/// The FFT block sums against the definition summed directly (`O(N T L)`), and the streamed
/// cell-by-cell form, in chunks of any size and on any number of threads, against the in-memory
/// form bit for bit.
#[test]
fn streamed_cells_equal_the_direct_sum_and_the_in_memory_form() {
    let (cells, frames) = (70, 150);
    let walk = grouped_walk(7, cells, 5, frames);
    let lags = Lags::new(30, 0.25).with_blocks(5);
    let mut acf = VelocityAutocorrelation::new();
    for (r, v) in &walk {
        acf.accumulate(&Snapshot::new(r, v)).unwrap();
    }
    let c = acf.result(lags).unwrap();
    for l in 0..=30 {
        let mut sum = 0.0;
        for t in 0..frames - l {
            for j in 0..cells {
                sum += walk[t + l].1[j].dot(&walk[t].1[j]);
            }
        }
        let want = sum / (cells * (frames - l)) as f64;
        assert!(
            (c.value[l] - want).abs() < 1e-13 * want.abs().max(1.0),
            "lag {l}"
        );
        assert_eq!(c.origins[l], frames - l);
    }
    let series: Vec<Vec2> = (0..cells)
        .flat_map(|j| walk.iter().map(move |f| f.1[j]))
        .collect();
    for (chunk, threads) in [(1, 1), (13, 2), (32, 1), (70, 3)] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let streamed = pool.install(|| {
            let mut s = CellCorrelation::velocity_autocorrelation(frames, lags).unwrap();
            for part in series.chunks(chunk * frames) {
                s.add_cells(part).unwrap();
            }
            s.result().unwrap()
        });
        assert_eq!(streamed, c, "chunks of {chunk} cells on {threads} threads");
    }
}

/// The lattice shell of F_s: every vector inside `q ± w/2`, none outside missed, thinned evenly.
#[test]
fn the_wave_shell_holds_the_lattice_vectors_of_its_annulus() {
    let b = PeriodicBox::new(20.0, 16.0).unwrap();
    let (q, w) = (std::f64::consts::TAU, 0.4);
    let all = wave_shell(&b, q, w, 10_000).unwrap();
    // Count by brute force over the half plane.
    let mut count = 0;
    for n in 0..=40 {
        for m in -40i32..=40 {
            if n == 0 && m <= 0 {
                continue;
            }
            let k = Vec2::new(
                std::f64::consts::TAU * m as f64 / 20.0,
                std::f64::consts::TAU * n as f64 / 16.0,
            );
            if k.norm() >= q - w / 2.0 && k.norm() < q + w / 2.0 {
                count += 1;
            }
        }
    }
    assert_eq!(all.in_shell, count);
    assert_eq!(all.vectors.len(), count);
    let thin = wave_shell(&b, q, w, 8).unwrap();
    assert_eq!((thin.vectors.len(), thin.in_shell), (8, count));
    assert!(thin.vectors.iter().all(|k| (k.norm() - q).abs() <= w / 2.0));
    // |q| = 6 lies between the lattice's moduli 5.994 and 6.007.
    assert!(wave_shell(&b, 6.0, 1e-3, 8).is_err(), "an empty shell");
    // A shell at |q| = 1000 of width 1000 in a 1000 × 1000 box would hold ~1e11 vectors:
    // refused, without building them.
    let big = PeriodicBox::square(1000.0).unwrap();
    assert!(wave_shell(&big, 1000.0, 1000.0, 8).is_err());
    // Far out (|q| = 200) the annulus alone is enumerated: ½·2π·200·w/((2π)²/(Lx·Ly)) vectors.
    let far = wave_shell(&b, 200.0, 0.4, 8).unwrap();
    let expected = std::f64::consts::PI * 200.0 * 0.4 * 20.0 * 16.0 / std::f64::consts::TAU.powi(2);
    assert!(
        (far.in_shell as f64 / expected - 1.0).abs() < 0.05,
        "{}",
        far.in_shell
    );
}
