//! The windowed G(q) fit against fields that went through PIV's windows in real space: Gaussian
//! fields with a known ξ_T on a fine grid, averaged over square windows of side 2Δ centred on a
//! grid of spacing Δ (uniform weights, 50 % overlap, as a PIV cross-correlation without a window
//! function averages), then fitted with the model `A Σ_K |W(q+K)|² S(|q+K|) + N`.

use swirl_analysis::{GridStructure, VelocityField, synthetic_field};
use swirl_continuum::window::{Sampling, ShellData, Window, WindowedSetup, fit_windowed_structure};
use swirl_geometry::Vec2;

/// Fine points per grid spacing.
const FINE: usize = 8;

/// A coarse `n × n` PIV field of spacing 1 from a fine field of spacing 1/FINE: each vector is
/// the mean of the `2·FINE × 2·FINE` fine vectors of its window (periodic).
fn windowed(fine: &VelocityField, n: usize) -> VelocityField {
    let (nf, _) = fine.shape();
    let v = fine.velocity();
    let mut out = Vec::with_capacity(n * n);
    for j in 0..n {
        for i in 0..n {
            let mut sum = Vec2::zeros();
            for dy in 0..2 * FINE {
                for dx in 0..2 * FINE {
                    let x = (i * FINE + nf + dx - FINE) % nf;
                    let y = (j * FINE + nf + dy - FINE) % nf;
                    sum += v[y * nf + x];
                }
            }
            out.push(sum / (4 * FINE * FINE) as f64);
        }
    }
    VelocityField::new(n, n, [1.0, 1.0], Vec2::zeros(), out).unwrap()
}

/// `G(q)` of `frames` windowed fields of the seed's stream, each frame normalised by its rms,
/// and the frames' mean square speed.
fn measured(xi: f64, ratio: f64, seed: u64, frames: usize, n: usize) -> (GridStructure, f64) {
    let fine_spacing = 1.0 / FINE as f64;
    let (t2, l2) = (xi * xi, ratio * xi * xi);
    let mut g: Option<GridStructure> = None;
    let mut ms = 0.0;
    for f in 0..frames {
        let fine = synthetic_field(
            n * FINE,
            n * FINE,
            [fine_spacing; 2],
            |q| 0.5 / (1.0 + l2 * q * q),
            |q| 0.5 / (1.0 + t2 * q * q),
            seed * 1000 + f as u64,
        )
        .unwrap();
        let coarse = windowed(&fine, n);
        ms += coarse.mean_square() / frames as f64;
        let g = g.get_or_insert_with(|| {
            GridStructure::new(&coarse, std::f64::consts::PI, true).unwrap()
        });
        g.accumulate(&coarse).unwrap();
    }
    (g.unwrap(), ms)
}

#[test]
fn the_windowed_fit_covers_the_true_correlation_length() {
    let (xi, ratio, n, frames, seeds) = (2.0, 4.3, 32, 8, 40);
    let setup = WindowedSetup {
        sampling: Sampling::Windows(Window::from_overlap([1.0, 1.0], 0.5).unwrap()),
        spacing: [1.0, 1.0],
        modulus_ratio: ratio,
        q_max: None,
        confidence: 0.95,
    };
    let like =
        VelocityField::new(n, n, [1.0, 1.0], Vec2::zeros(), vec![Vec2::zeros(); n * n]).unwrap();
    let vectors = GridStructure::new(&like, std::f64::consts::PI, true)
        .unwrap()
        .lattice()
        .vectors_by_shell();
    let (mut covered, mut covered_jk) = (0, 0);
    let (mut values, mut speeds) = (Vec::new(), Vec::new());
    for seed in 0..seeds {
        let (gs, ms) = measured(xi, ratio, seed, frames, n);
        let m = gs.result(frames).unwrap();
        let data = ShellData {
            vectors: &vectors,
            g: &m.mean,
            sigma: &m.standard_error,
        };
        let fit = fit_windowed_structure(data, &setup).unwrap();
        let x = fit.xi_transverse;
        if x.interval[0] <= xi && xi <= x.interval[1] {
            covered += 1;
        }
        // The jackknife over the frames (blocks of one frame).
        let samples: Vec<f64> = gs
            .leave_one_block_out(frames)
            .unwrap()
            .iter()
            .map(|g| {
                let d = ShellData {
                    vectors: &vectors,
                    g,
                    sigma: &m.standard_error,
                };
                fit_windowed_structure(d, &setup)
                    .unwrap()
                    .xi_transverse
                    .value
            })
            .collect();
        let jk = swirl_continuum::fits::jackknife(&x, &samples, 0.95).unwrap();
        covered_jk += usize::from(jk.interval[0] <= xi && xi <= jk.interval[1]);
        values.push(x.value);
        // The fine field has G = v0² S per fine point with v0 = 1: one "cell" of area
        // (1/FINE)² per point, so v0² = A Δx Δy / a_c² · ⟨|v|²⟩ on the grid.
        speeds.push((fit.amplitude.value * (FINE * FINE) as f64 * ms).sqrt());
        println!(
            "seed {seed}: ξ_T = {:.3} ± {:.3} [{:.3}, {:.3}], χ²_red {:.2}, A {:.4}, N {:.4}",
            x.value,
            x.standard_error,
            x.interval[0],
            x.interval[1],
            x.reduced_chi_squared,
            fit.amplitude.value,
            fit.floor.value
        );
    }
    let mean = values.iter().sum::<f64>() / values.len() as f64;
    println!("covered {covered}/{seeds} (jackknife {covered_jk}/{seeds}), mean ξ_T {mean:.4}");
    assert!(
        covered >= 34,
        "{covered} of {seeds} intervals hold ξ_T = {xi}"
    );
    assert!(
        covered_jk >= 34,
        "{covered_jk} of {seeds} jackknife intervals hold ξ_T = {xi}"
    );
    let n = speeds.len() as f64;
    let v0 = speeds.iter().sum::<f64>() / n;
    let sd = (speeds.iter().map(|v| (v - v0).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    println!(
        "v0 from the amplitude: {v0:.4} ± {:.4} (sd {sd:.3})",
        sd / n.sqrt()
    );
    assert!(
        (v0 - 1.0).abs() < 3.0 * sd / n.sqrt(),
        "v0 = {v0} ± {} for 1",
        sd / n.sqrt()
    );
}

/// swirl's synthetic fields (spectra on the grid's own lattice, independent frames): the fit
/// with `Sampling::Lattice` covers the ξ_T put in.
#[test]
fn the_lattice_fit_covers_the_synthetic_fields_correlation_length() {
    let (xi, ratio, n, frames, seeds) = (3.0, 4.3, 32, 8, 40);
    let setup = WindowedSetup {
        sampling: Sampling::Lattice,
        spacing: [1.0, 1.0],
        modulus_ratio: ratio,
        q_max: None,
        confidence: 0.95,
    };
    let like =
        VelocityField::new(n, n, [1.0, 1.0], Vec2::zeros(), vec![Vec2::zeros(); n * n]).unwrap();
    let g0 = GridStructure::new(&like, std::f64::consts::PI, true).unwrap();
    let vectors = g0.lattice().vectors_by_shell();
    let (t2, l2) = (xi * xi, ratio * xi * xi);
    let mut covered = 0;
    for seed in 0..seeds {
        let mut g = g0.clone();
        for f in 0..frames {
            let field = synthetic_field(
                n,
                n,
                [1.0; 2],
                |q| 0.5 / (1.0 + l2 * q * q),
                |q| 0.5 / (1.0 + t2 * q * q),
                seed * 1000 + f as u64,
            )
            .unwrap();
            g.accumulate(&field).unwrap();
        }
        let m = g.result(frames).unwrap();
        let data = ShellData {
            vectors: &vectors,
            g: &m.mean,
            sigma: &m.standard_error,
        };
        let x = fit_windowed_structure(data, &setup).unwrap().xi_transverse;
        covered += usize::from(x.interval[0] <= xi && xi <= x.interval[1]);
    }
    println!("covered {covered}/{seeds}");
    assert!(
        covered >= 34,
        "{covered} of {seeds} intervals hold ξ_T = {xi}"
    );
}

/// Panel C under the window: the real-space `C_vv(r)/C_vv(0)` that the window model gives with
/// the fields' true parameters (ξ_T = 2, no floor), against the `C_vv(r)/⟨|v|²⟩` measured on
/// the windowed fields by the scene (an estimator that never sees the model), within 3
/// standard errors where the signal is (r < 10). The fields are cut from a
/// periodic field 4 times larger, so that, like a microscope's field of view, they are not
/// periodic; the scene's own windowed-fit curve is the same function at the fitted values.
#[test]
fn the_window_model_predicts_the_measured_real_space_correlation() {
    use swirl_continuum::window::{WindowedModel, windowed_correlation};
    let (xi, ratio, n, frames) = (2.0, 4.3, 32usize, 48usize);
    let fine_spacing = 1.0 / FINE as f64;
    let mut csv = String::from("frame,x [µm],y [µm],vx [µm/h],vy [µm/h]\n");
    for f in 0..frames {
        let fine = synthetic_field(
            4 * n * FINE,
            4 * n * FINE,
            [fine_spacing; 2],
            |q| 0.5 / (1.0 + ratio * xi * xi * q * q),
            |q| 0.5 / (1.0 + xi * xi * q * q),
            78_000 + f as u64,
        )
        .unwrap();
        let coarse = windowed(&fine, 4 * n);
        for (r, u) in coarse.positions().iter().zip(coarse.velocity()) {
            if r.x < n as f64 && r.y < n as f64 {
                csv.push_str(&format!("{f},{:?},{:?},{:?},{:?}\n", r.x, r.y, u.x, u.y));
            }
        }
    }
    let dir = std::env::temp_dir().join(format!("swirl-cvv-window-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("s.csv"), csv).unwrap();
    let text = "name = \"s\"\n[piv]\ncsv = \"s.csv\"\nframe_interval = 1.0\n[fit]\nblocks = 8\nwindow = 2.0\nmodulus_ratio = 4.3\n";
    let scene = swirl::scene::PivScene::from_toml(text, "s.toml").unwrap();
    let res = swirl::scene::run_piv_scene(&scene, &dir, &dir.join("out")).unwrap();
    let c = res
        .curves
        .iter()
        .find(|c| c.name == swirl::scene::Observable::VelocityCorrelation.into())
        .unwrap();
    let setup = WindowedSetup {
        sampling: Sampling::Windows(Window::new([2.0, 2.0]).unwrap()),
        spacing: [1.0, 1.0],
        modulus_ratio: ratio,
        q_max: None,
        confidence: 0.95,
    };
    // The amplitude cancels in C(r)/C(0).
    let truth = WindowedModel {
        xi_transverse: xi,
        amplitude: 1.0,
        floor: 0.0,
    };
    // C(r)/C(0) in bins of width 1 up to r = 16, each lag weighted by its unmasked pairs (both
    // signs).
    let binned = |model: &WindowedModel| {
        let lags = windowed_correlation(&setup, model, [n, n]).unwrap();
        let (mut sums, mut weights) = (vec![0.0; 16], vec![0.0; 16]);
        for ly in 0..n {
            for lx in 0..n {
                let r = (lx as f64).hypot(ly as f64);
                if r == 0.0 || r >= 16.0 {
                    continue;
                }
                let w = [lx, ly].map(|l| if l == 0 { 1.0 } else { 2.0 });
                let w = w[0] * w[1] * ((n - lx) * (n - ly)) as f64;
                sums[r as usize] += w * lags[ly * n + lx] / lags[0];
                weights[r as usize] += w;
            }
        }
        let out: Vec<f64> = sums.iter().zip(&weights).map(|(s, w)| s / w).collect();
        out
    };
    let expected = binned(&truth);
    // The scene's curve is the same function at the fitted values.
    let w = res.windowed.as_ref().unwrap();
    let fitted = WindowedModel {
        xi_transverse: w.xi_transverse.value,
        amplitude: w.amplitude[0],
        floor: w.floor[0],
    };
    let scene_curve = &c
        .predictions
        .iter()
        .find(|p| p.label == "windowed fit")
        .unwrap()
        .values;
    for (k, v) in binned(&fitted).iter().enumerate().skip(1) {
        assert!(
            (v - scene_curve[k]).abs() < 1e-12,
            "bin {k}: {v} vs {}",
            scene_curve[k]
        );
    }
    let mut checked = 0;
    // Each frame is normalised by its own ⟨|v|²⟩: the model by its C(0).
    for (k, &model) in expected.iter().enumerate().take(10).skip(1) {
        let z = (model - c.y[k]) / c.se[k];
        println!(
            "r = {:.1}: measured {:.4} ± {:.4}, model {model:.4} (z = {z:.2})",
            c.x[k], c.y[k], c.se[k]
        );
        assert!(z.abs() < 3.0, "r = {}: z = {z}", c.x[k]);
        checked += 1;
    }
    assert_eq!(checked, 9);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// v0 from the scene's windowed amplitude, with its jackknife interval (each block's refit moves
/// `A` with its `ξ_T`): the fields of the coverage test above, one fine point per "cell" of
/// area (1/8)² with v0 = 1, through the whole PIV scene; the intervals hold 1 in at least 34 of
/// 40 series (95 % intervals: 38 expected, 34 is 2.2 binomial SD below).
#[test]
fn the_scenes_v0_interval_covers_the_true_speed() {
    let (xi, ratio, n, frames, seeds) = (2.0, 4.3, 32usize, 8usize, 40u64);
    let dir = std::env::temp_dir().join(format!("swirl-v0-cover-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut covered = 0;
    for seed in 0..seeds {
        let mut csv = String::from("frame,x [µm],y [µm],vx [µm/h],vy [µm/h]\n");
        for f in 0..frames {
            let fine = synthetic_field(
                n * FINE,
                n * FINE,
                [1.0 / FINE as f64; 2],
                |q| 0.5 / (1.0 + ratio * xi * xi * q * q),
                |q| 0.5 / (1.0 + xi * xi * q * q),
                seed * 1000 + f as u64,
            )
            .unwrap();
            let coarse = windowed(&fine, n);
            for (r, u) in coarse.positions().iter().zip(coarse.velocity()) {
                csv.push_str(&format!("{f},{:?},{:?},{:?},{:?}\n", r.x, r.y, u.x, u.y));
            }
        }
        std::fs::write(dir.join("s.csv"), csv).unwrap();
        let text = format!(
            "name = \"s\"\n[piv]\ncsv = \"s.csv\"\nframe_interval = 1.0\n[fit]\nblocks = {frames}\n\
             window = 2.0\nmodulus_ratio = {ratio}\ncell_area = {}\n",
            1.0 / (FINE * FINE) as f64
        );
        let scene = swirl::scene::PivScene::from_toml(&text, "s.toml").unwrap();
        let res = swirl::scene::run_piv_scene(&scene, &dir, &dir.join("out")).unwrap();
        let v = res.windowed.unwrap().self_propulsion_speed.unwrap();
        let (v0, se, [lo, hi]) = (v.value, v.standard_error, v.interval);
        println!("seed {seed}: v0 = {v0:.4} ± {se:.4} [{lo:.4}, {hi:.4}]");
        covered += usize::from(lo <= 1.0 && 1.0 <= hi);
    }
    println!("covered {covered}/{seeds}");
    assert!(covered >= 34, "{covered} of {seeds} v0 intervals hold 1");
    std::fs::remove_dir_all(&dir).unwrap();
}
