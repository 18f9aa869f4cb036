//! The windowed G(q) fit against fields that went through PIV's windows in real space: Gaussian
//! fields with a known ξ_T on a fine grid, averaged over square windows of side 2Δ centred on a
//! grid of spacing Δ (uniform weights, 50 % overlap, as a PIV cross-correlation without a window
//! function averages), then fitted with the model `A Σ_K |W(q+K)|² S(|q+K|) + N`.

use swirl::scene::{PivScene, analyse_piv_series};
use swirl_analysis::{FieldSeries, GridStructure, Units, VelocityField, synthetic_field};
use swirl_continuum::window::{Sampling, ShellData, Window, WindowedSetup, fit_windowed_structure};
use swirl_geometry::Vec2;

/// Fine points per grid spacing.
const FINE: usize = 8;

/// A coarse `n × n` PIV field of spacing 1 from a fine field of spacing 1/FINE: each vector is
/// the mean of the `2·FINE × 2·FINE` fine vectors of its window (periodic).
fn windowed(fine: &VelocityField, n: usize) -> VelocityField {
    windowed_by(fine.velocity(), n, FINE)
}

/// [`windowed`] for `fine` vectors with `per` fine points per grid spacing.
fn windowed_by(v: &[Vec2], n: usize, per: usize) -> VelocityField {
    let nf = n * per;
    let mut out = Vec::with_capacity(n * n);
    for j in 0..n {
        for i in 0..n {
            let mut sum = Vec2::zeros();
            for dy in 0..2 * per {
                for dx in 0..2 * per {
                    let x = (i * per + nf + dx - per) % nf;
                    let y = (j * per + nf + dy - per) % nf;
                    sum += v[y * nf + x];
                }
            }
            out.push(sum / (4 * per * per) as f64);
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

// Intervals that cover (#35): over 40 windowed series at each of 100, 300 and 1000 frames, the
// PIV scene's nominal 95 % intervals of `ξ_T` and `v0`, with blocks chosen from the data, should
// hold the truth in at least 90 %. The series: the continuum's spectra on a fine grid
// (`ξ_T = 2`, `(B+μ)/μ = 4.3`, `v0 = 1` per fine cell), each frame an autoregression of the last
// with correlation time 15 frames, averaged over windows of side 2 (50 % overlap) on a 32 × 32
// grid of spacing 1.

/// Fine points per grid spacing, and coarse points per side, of the coverage series.
const FINE_COVER: usize = 4;
const N_COVER: usize = 32;
const COVER_XI: f64 = 2.0;
const COVER_RATIO: f64 = 4.3;
/// Correlation time of successive frames (frames).
const T_C: f64 = 15.0;

/// `frames` windowed frames of the seed's stream, 1 time unit apart.
fn correlated_series(frames: usize, seed: u64) -> FieldSeries {
    let nf = N_COVER * FINE_COVER;
    let rho = (-1.0 / T_C).exp();
    let fresh = (1.0 - rho * rho).sqrt();
    let mut fine: Vec<Vec2> = Vec::new();
    let mut out = Vec::with_capacity(frames);
    for f in 0..frames {
        let new = synthetic_field(
            nf,
            nf,
            [1.0 / FINE_COVER as f64; 2],
            |q| 0.5 / (1.0 + COVER_RATIO * COVER_XI * COVER_XI * q * q),
            |q| 0.5 / (1.0 + COVER_XI * COVER_XI * q * q),
            seed * 100_000 + f as u64,
        )
        .unwrap();
        if fine.is_empty() {
            fine = new.velocity().to_vec();
        } else {
            for (a, b) in fine.iter_mut().zip(new.velocity()) {
                *a = *a * rho + b * fresh;
            }
        }
        out.push(windowed_by(&fine, N_COVER, FINE_COVER));
    }
    FieldSeries::new(out, 1.0).unwrap()
}

/// The scene that fits them: the window's side, the ratio, the area per fine cell; blocks from
/// the data; the vectors as generated (instantaneous).
fn cover_scene() -> PivScene {
    let text = format!(
        "name = \"cover\"\n[piv]\ncsv = \"in-memory.csv\"\nframe_interval = 1.0\n\
         velocity = \"instantaneous\"\n[fit]\nwindow = 2.0\nmodulus_ratio = {COVER_RATIO}\n\
         cell_area = {}\n",
        1.0 / (FINE_COVER * FINE_COVER) as f64
    );
    PivScene::from_toml(&text, "cover.toml").unwrap()
}

/// `(ξ_T intervals holding 2, v0 intervals holding 1, series too short)` over `count` series
/// of `frames` frames.
fn coverage(frames: usize, count: u64) -> (usize, usize, usize) {
    let units = Units::new("µm", "h");
    let (mut xi, mut v0, mut short) = (0, 0, 0);
    for seed in 0..count {
        let s = correlated_series(frames, 1 + seed + 1000 * frames as u64);
        let r = analyse_piv_series(&cover_scene(), &s, &units).unwrap();
        let w = r.windowed.expect("the windowed G(q) fit");
        let v = w.self_propulsion_speed.expect("v0 (cell_area given)");
        xi += usize::from(w.xi_transverse.covers(COVER_XI));
        v0 += usize::from(v.covers(1.0));
        short += usize::from(r.blocks.too_short.is_some());
        println!(
            "{frames} frames, seed {seed}: {} blocks (t_c {:.1}), ξ_T {:.3} [{:.3}, {:.3}], \
             v0 {:.4} [{:.4}, {:.4}]",
            r.blocks.blocks,
            r.blocks.correlation_time.unwrap_or(f64::NAN),
            w.xi_transverse.value,
            w.xi_transverse.interval[0],
            w.xi_transverse.interval[1],
            v.value,
            v.interval[0],
            v.interval[1]
        );
    }
    (xi, v0, short)
}

/// Holds the truth in at least 90 % of the `ξ_T` and of the `v0` intervals of `count` series
/// of `frames` frames.
fn assert_covers(frames: usize, count: u64) {
    let (xi, v0, short) = coverage(frames, count);
    println!("{frames} frames: ξ_T {xi}/{count}, v0 {v0}/{count}, {short} said too short");
    let need = (9 * count).div_ceil(10) as usize;
    assert!(
        xi >= need,
        "{frames} frames: {xi} of {count} ξ_T intervals hold {COVER_XI}"
    );
    assert!(
        v0 >= need,
        "{frames} frames: {v0} of {count} v0 intervals hold 1"
    );
}

/// At 300 frames (20 correlation times, 5 to 7 blocks chosen from the data): 39 and 38 of 40
/// (ξ_T, v0). Before the windowed fit took `G(q)` over the series' mean square and pooled its
/// weights (physics §6, "What PIV measures"), 36 and 34: each frame over its own mean square
/// left ξ_T 1.8 % low, and weights from each shell's own block SE hid part of the scatter from
/// the jackknife (its SE 1.23× below the scatter over series of independent frames, 1.11× with
/// pooled weights, within the 11 % that 40 series resolve).
#[test]
fn windowed_intervals_from_blocks_chosen_by_the_data_cover_the_truth() {
    assert_covers(300, 40);
}

/// The same at 100 frames over 40 series (two blocks, every series said too short, so the
/// intervals are Student's t with one degree of freedom) and at 1000 frames over 80 (10
/// blocks): 40 series resolve a 95 % coverage only to ±3.4 % (binomial), and at 1000 frames
/// the first 40 hold ξ_T in 35 (the jackknife's SE 1.32× below their scatter) and the next 40
/// in 40 (0.81×). About 40 minutes on one core, so run with `--ignored`. Measured: 100 frames
/// ξ_T 39/40, v0 36/40 (before: 35, 35); 1000 frames 75/80 and 75/80 (the SE 1.08× and 1.07×
/// below the scatter).
#[test]
#[ignore = "about 40 minutes on one core: run with --ignored"]
fn windowed_intervals_cover_the_truth_at_100_and_1000_frames() {
    assert_covers(100, 40);
    assert_covers(1000, 80);
}
