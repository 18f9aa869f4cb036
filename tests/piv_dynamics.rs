//! The τ fit through PIV windows against fields with the continuum's own dynamics: every
//! Fourier mode of a fine grid follows the linear active elastic equations
//! `ζ u̇ = −M q² u + ζ v0 n`, `τ ṅ = −n + noise` (longitudinal `M = B + μ`, transverse `M = μ`),
//! sampled exactly at the frame times (the pair `(u, n)` is a first-order autoregression with
//! `x_{k+1} = A x_k + ε`, `A = e^{DΔt}` and `Cov ε = Σ − AΣAᵀ`). Its velocity
//! `v = −Mq²u/ζ + v0 n`, kept on the disk `|q| ≤ q_m` and multiplied by a top-hat window's
//! `W(q) = sinc(q_x w/2) sinc(q_y w/2)`, is read at the PIV grid points: the field of the model
//! exactly, aliases included; or, as PIV measures it, the displacement to the next frame over
//! the interval, `(u(t + Δ) − u(t))/Δ`, from the same exact states. The fit's model is the
//! continuum's quadrature weighted by the window's angular mean power (for displacements, each
//! mode's exponentials averaged over the interval in closed form): an independent path to the
//! same numbers. (Averaging a field on
//! a 4× finer grid over windows in real space instead gives τ 22 % low: the discrete window
//! passes twice sinc²'s power near the fine grid's Nyquist, where the velocity still holds much
//! of its variance, so τ is sensitive to the cell-scale content of a field.)

use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64;
use rustfft::FftPlanner;
use rustfft::num_complex::Complex64;
use swirl_analysis::{FieldSeries, VelocityField};
use swirl_continuum::fits::{FitOptions, jackknife};
use swirl_continuum::window::{Window, fit_windowed_persistence_time};
use swirl_continuum::{Cutoff, FrameVelocity};
use swirl_geometry::Vec2;

/// Fine points per PIV grid spacing; the coarse grid is `N × N` of spacing 1.
const FINE: usize = 2;
const N: usize = 64;
/// The modes kept: `|q| ≤ 2π`, the fine grid's Nyquist (the cut-off `2π/a` with `a = 1`).
const Q_MAX: f64 = FINE as f64 * std::f64::consts::PI;

/// 2-D FFT (unnormalised) of an `n × n` row-major array, by rows then columns.
fn fft2(planner: &mut FftPlanner<f64>, a: &mut [Complex64], n: usize, inverse: bool) {
    let f = if inverse {
        planner.plan_fft_inverse(n)
    } else {
        planner.plan_fft_forward(n)
    };
    for row in a.chunks_mut(n) {
        f.process(row);
    }
    let mut col = vec![Complex64::new(0.0, 0.0); n];
    for x in 0..n {
        for y in 0..n {
            col[y] = a[y * n + x];
        }
        f.process(&mut col);
        for y in 0..n {
            a[y * n + x] = col[y];
        }
    }
}

/// The wave vector of FFT bin `(ix, iy)` of an `n × n` grid of spacing `delta`, with signed
/// indices.
fn wave_vector(ix: usize, iy: usize, n: usize, delta: f64) -> Vec2 {
    let m = |i: usize| {
        if 2 * i > n {
            i as f64 - n as f64
        } else {
            i as f64
        }
    };
    Vec2::new(m(ix), m(iy)) * (std::f64::consts::TAU / (n as f64 * delta))
}

/// One branch of one mode: the frame map `A`, the Cholesky factors of the innovation and of
/// the stationary covariance (unit variance of `n`).
#[derive(Clone, Copy)]
struct Branch {
    a: [f64; 3],
    q: [f64; 3],
    s: [f64; 3],
    gamma: f64,
}

fn chol([a, b, d]: [f64; 3]) -> [f64; 3] {
    let l11 = a.max(0.0).sqrt();
    let l21 = if l11 > 0.0 { b / l11 } else { 0.0 };
    [l11, l21, (d - l21 * l21).max(0.0).sqrt()]
}

impl Branch {
    fn new(gamma: f64, tau: f64, v0: f64, dt: f64) -> Self {
        let c = 1.0 / tau;
        let (e_g, e_c) = ((-gamma * dt).exp(), (-c * dt).exp());
        // v0 (e^{−cΔ} − e^{−γΔ})/(γ − c), stable as γ → c.
        let x = (gamma - c) * dt;
        let ratio = if x.abs() < 1e-12 {
            1.0
        } else {
            -(-x).exp_m1() / x
        };
        let a12 = v0 * e_c * dt * ratio;
        let (suu, sun, snn) = (v0 * v0 / (gamma * (gamma + c)), v0 / (gamma + c), 1.0);
        // Σ − AΣAᵀ with A = [[e_g, a12], [0, e_c]].
        let asa_uu = e_g * e_g * suu + 2.0 * e_g * a12 * sun + a12 * a12 * snn;
        let asa_un = e_g * e_c * sun + a12 * e_c * snn;
        let asa_nn = e_c * e_c * snn;
        Self {
            a: [e_g, a12, e_c],
            q: chol([suu - asa_uu, sun - asa_un, snn - asa_nn]),
            s: chol([suu, sun, snn]),
            gamma,
        }
    }
}

/// What a frame's vectors are: the velocity `v = u̇` at the frame's instant, or the
/// displacement to the next frame over the interval, `(u(t + Δ) − u(t))/Δ` (PIV's).
#[derive(Clone, Copy, PartialEq)]
enum Vectors {
    Instantaneous,
    Displacement,
}

/// `frames` PIV fields `dt` apart of the continuum with `(B+μ, μ)`, `ζ = 1`, persistence `tau`,
/// seen through windows of side 2 (50 % overlap) and read at the grid points, as `vectors`.
fn series(
    moduli: [f64; 2],
    (tau, dt): (f64, f64),
    frames: usize,
    seed: u64,
    vectors: Vectors,
) -> FieldSeries {
    let n = N * FINE;
    let delta = 1.0 / FINE as f64;
    let mut rng = Pcg64::seed_from_u64(seed);
    let mut planner = FftPlanner::new();
    let modes: Vec<Option<(Vec2, [Branch; 2])>> = (0..n * n)
        .map(|k| {
            let (ix, iy) = (k % n, k / n);
            if (ix == 0 && iy == 0) || 2 * ix == n || 2 * iy == n {
                return None;
            }
            let q = wave_vector(ix, iy, n, delta);
            let b = moduli.map(|mm| Branch::new(mm * q.norm_squared(), tau, 1.0, dt));
            Some((q / q.norm(), b))
        })
        .collect();
    // The window's W(q) on the disk |q| ≤ q_m (the fine grid's Nyquist), 0 beyond.
    let window = Window::from_overlap([1.0, 1.0], 0.5).unwrap();
    let weight: Vec<f64> = (0..n * n)
        .map(|k| {
            let (ix, iy) = (k % n, k / n);
            let q = wave_vector(ix, iy, n, delta);
            if q.norm() <= Q_MAX {
                window.transfer([q.x, q.y])
            } else {
                0.0
            }
        })
        .collect();
    // White vector noise projected on q̂ and q̂⊥, per mode: (L, T).
    let white = |rng: &mut Pcg64, planner: &mut FftPlanner<f64>| -> Vec<[Complex64; 2]> {
        let mut wx: Vec<Complex64> = (0..n * n)
            .map(|_| Complex64::new(StandardNormal.sample(rng), 0.0))
            .collect();
        let mut wy: Vec<Complex64> = (0..n * n)
            .map(|_| Complex64::new(StandardNormal.sample(rng), 0.0))
            .collect();
        fft2(planner, &mut wx, n, false);
        fft2(planner, &mut wy, n, false);
        modes
            .iter()
            .enumerate()
            .map(|(k, m)| match m {
                Some((u, _)) => [wx[k] * u.x + wy[k] * u.y, -wx[k] * u.y + wy[k] * u.x],
                None => [Complex64::new(0.0, 0.0); 2],
            })
            .collect()
    };
    // State (u, n) per mode and branch, from the stationary law.
    let (z1, z2) = (white(&mut rng, &mut planner), white(&mut rng, &mut planner));
    let mut state: Vec<[[Complex64; 2]; 2]> = modes
        .iter()
        .enumerate()
        .map(|(k, m)| match m {
            Some((_, b)) => std::array::from_fn(|j| {
                let s = b[j].s;
                [z1[k][j] * s[0], z1[k][j] * s[1] + z2[k][j] * s[2]]
            }),
            None => [[Complex64::new(0.0, 0.0); 2]; 2],
        })
        .collect();
    let mut out = Vec::with_capacity(frames);
    // A displacement needs the state one interval on: one state more than frames.
    let states = frames + usize::from(vectors == Vectors::Displacement);
    let mut previous = state.clone();
    for f in 0..states {
        if f > 0 {
            previous.clone_from(&state);
            let (e1, e2) = (white(&mut rng, &mut planner), white(&mut rng, &mut planner));
            for (k, m) in modes.iter().enumerate() {
                let Some((_, b)) = m else { continue };
                for j in 0..2 {
                    let ([a11, a12, a22], q) = (b[j].a, b[j].q);
                    let [u, nn] = state[k][j];
                    state[k][j] = [
                        u * a11 + nn * a12 + e1[k][j] * q[0],
                        nn * a22 + e1[k][j] * q[1] + e2[k][j] * q[2],
                    ];
                }
            }
        }
        if vectors == Vectors::Displacement && f == 0 {
            continue;
        }
        // v = −γ u + v0 n per branch (or (u − u_previous)/Δ), back on the grid.
        let (mut vx, mut vy) = (
            vec![Complex64::new(0.0, 0.0); n * n],
            vec![Complex64::new(0.0, 0.0); n * n],
        );
        for (k, m) in modes.iter().enumerate() {
            let Some((u, b)) = m else { continue };
            let v: [Complex64; 2] = std::array::from_fn(|j| match vectors {
                Vectors::Instantaneous => -state[k][j][0] * b[j].gamma + state[k][j][1],
                Vectors::Displacement => (state[k][j][0] - previous[k][j][0]) / dt,
            });
            vx[k] = v[0] * u.x - v[1] * u.y;
            vy[k] = v[0] * u.y + v[1] * u.x;
        }
        for (k, w) in weight.iter().enumerate() {
            vx[k] *= w;
            vy[k] *= w;
        }
        fft2(&mut planner, &mut vx, n, true);
        fft2(&mut planner, &mut vy, n, true);
        let at = |k: usize| {
            let k = (k / N) * FINE * n + (k % N) * FINE;
            Vec2::new(vx[k].re, vy[k].re)
        };
        let v = (0..N * N).map(at).collect();
        out.push(VelocityField::new(N, N, [1.0, 1.0], Vec2::zeros(), v).unwrap());
    }
    FieldSeries::new(out, dt).unwrap()
}

/// The windowed τ fit of one series at the true `ξ_T`, its interval from the jackknife over
/// `blocks` blocks of time origins, lags to `max_lag` frames.
fn fit_tau(
    s: &FieldSeries,
    (xi, opts): (f64, &FitOptions),
    (blocks, max_lag): (usize, usize),
) -> swirl_continuum::fits::Fit {
    let window = Window::from_overlap([1.0, 1.0], 0.5).unwrap();
    let auto = s.velocity_autocorrelation(max_lag, blocks).unwrap();
    let sigma: Vec<f64> = auto
        .standard_error
        .iter()
        .map(|e| (e / auto.value[0]).max(1e-12))
        .collect();
    let fit_of = |norm: &[f64]| {
        fit_windowed_persistence_time((&auto.lag, norm, Some(&sigma)), xi, opts, &window)
            .unwrap()
            .persistence_time
    };
    let fit = fit_of(&auto.normalised());
    let samples: Vec<f64> = s
        .autocorrelation_leave_one_block_out(max_lag, blocks)
        .unwrap()
        .iter()
        .map(|c| fit_of(&c.iter().map(|v| v / c[0]).collect::<Vec<f64>>()).value)
        .collect();
    jackknife(&fit, &samples, 0.95).unwrap()
}

// μ = 1, (B+μ)/μ = 3.585 (the paper's soft disks), τ = 4, ζ = 1: ξ_T = 2 grid spacings, in a
// periodic box of 64: the continuum's integral over q stands for the box's modes to about 1 %
// of C(t)/C(0) (in a box of 32 with ξ_T = 4.5, few modes lie below 1/ξ_L and the integral's
// slow part is 4× the lattice's). Frames every τ/4, lags to 6τ, blocks of 12τ.
const TAU: f64 = 4.0;
const RATIO: f64 = 3.585;
const DT: f64 = 1.0;
const FRAMES: usize = 400;
const BLOCKS: usize = 8;
const MAX_LAG: usize = 25;
const SEEDS: u64 = 20;

/// The fit's options: the modes end at `q_m = 2π/a = 2π` (`a = 1`, the paper's cut-off), and
/// the vectors are taken as `velocity`.
fn options(velocity: FrameVelocity) -> FitOptions {
    FitOptions {
        modulus_ratio: RATIO,
        cell_size: 2.0 / FINE as f64,
        cutoff: Cutoff::Paper,
        velocity,
        ..FitOptions::default()
    }
}

/// `(intervals holding τ, mean τ)` over the `seeds`, each series made as `vectors` and fitted
/// taking them as `velocity`.
fn coverage(vectors: Vectors, velocity: FrameVelocity, seeds: std::ops::Range<u64>) -> (u64, f64) {
    let xi = f64::sqrt(TAU);
    let (mut covered, mut sum) = (0, 0.0);
    let n = seeds.end - seeds.start;
    for seed in seeds {
        let s = series([RATIO, 1.0], (TAU, DT), FRAMES, seed, vectors);
        let t = fit_tau(&s, (xi, &options(velocity)), (BLOCKS, MAX_LAG));
        covered += u64::from(t.interval[0] <= TAU && TAU <= t.interval[1]);
        sum += t.value;
        println!(
            "seed {seed}: τ = {:.3} ± {:.3} [{:.3}, {:.3}]",
            t.value, t.standard_error, t.interval[0], t.interval[1]
        );
    }
    (covered, sum / n as f64)
}

#[test]
fn the_windowed_tau_fit_covers_the_persistence_time_of_continuum_dynamics() {
    let (covered, mean) = coverage(
        Vectors::Instantaneous,
        FrameVelocity::Instantaneous,
        77..77 + SEEDS,
    );
    println!("covered {covered}/{SEEDS}, mean τ = {mean:.3}");
    // 20 intervals at 95 %: 16 or more hold the truth with probability 0.984.
    assert!(
        covered >= 16,
        "{covered} of {SEEDS} intervals hold τ = {TAU}"
    );
}

#[test]
fn displacement_vectors_need_the_model_averaged_over_the_frame_interval() {
    // The same continuum, its vectors displacements over one frame interval (PIV's): the model
    // averaged over the interval covers τ; the instantaneous model on the same fields does not.
    let averaged = FrameVelocity::Displacement { interval: DT };
    let (covered, mean) = coverage(Vectors::Displacement, averaged, 177..177 + SEEDS);
    println!("averaged model: covered {covered}/{SEEDS}, mean τ = {mean:.3}");
    assert!(
        covered >= 16,
        "{covered} of {SEEDS} intervals hold τ = {TAU}"
    );
    // Six of the same series suffice to show the bias (+21 % over 20 in the first sitting).
    let (covered, mean) = coverage(
        Vectors::Displacement,
        FrameVelocity::Instantaneous,
        177..183,
    );
    println!("instantaneous model: covered {covered}/6, mean τ = {mean:.3}");
    assert!(
        covered <= 1 && mean > 1.1 * TAU,
        "the instantaneous model on displacement fields: {covered} of 6 hold τ, mean τ {mean}"
    );
}

// Item 1 of the experiment issue for τ: the scene's whole pipeline (the windowed ξ_T, then τ at
// it, blocks chosen from the data, the default lags: a tenth of the frames) on continuum
// dynamics whose persistence is 15 frames, as a user's series would be fitted.
const COVER_TAU: f64 = 15.0;
/// `μ/ζ` that makes `ξ_T = √(μτ/ζ) = 1` (and `ξ_L = 1.9`), so that the periodic box of 64
/// holds the continuum's slow modes: its lowest wave number has `q ξ_T = 0.098`. At `ξ_T = 2`
/// the box's missing slow modes biased the fitted τ 2.9 % low at 300 frames over 40 series
/// (0.83 of their scatter; a box of 128, −0.85 % over 20); at `ξ_T = 1`, −1.2 %.
const COVER_MU: f64 = 1.0 / COVER_TAU;
/// The truth `ξ_T = √(μτ/ζ)`.
const COVER_XI: f64 = 1.0;

/// The scene that fits them: windows of side 2, the continuum's ratio, the paper's cut-off at
/// `a = 1`, blocks from the data.
fn cover_scene() -> swirl::scene::PivScene {
    let text = format!(
        "name = \"cover-tau\"\n[piv]\ncsv = \"in-memory.csv\"\nframe_interval = {DT}\n\
         velocity = \"instantaneous\"\n[fit]\nwindow = 2.0\nmodulus_ratio = {RATIO}\n\
         cell_size = 1.0\n"
    );
    swirl::scene::PivScene::from_toml(&text, "cover-tau.toml").unwrap()
}

/// `(ξ_T intervals holding the truth, τ intervals holding it, series said too short)` over
/// `count` series of `frames` frames.
fn scene_coverage(frames: usize, count: u64) -> (usize, usize, usize) {
    let units = swirl::analysis::Units::new("µm", "h");
    let (mut xi, mut tau, mut short) = (0, 0, 0);
    for seed in 0..count {
        let moduli = [RATIO * COVER_MU, COVER_MU];
        let s = series(
            moduli,
            (COVER_TAU, DT),
            frames,
            5000 + seed,
            Vectors::Instantaneous,
        );
        let r = swirl::scene::analyse_piv_series(&cover_scene(), &s, &units).unwrap();
        let w = r.windowed.expect("the windowed G(q) fit");
        let t = w.persistence_time.expect("the windowed τ fit");
        xi += usize::from(w.xi_transverse.covers(COVER_XI));
        tau += usize::from(t.covers(COVER_TAU));
        short += usize::from(r.blocks.too_short.is_some());
        println!(
            "{frames} frames, seed {seed}: {} blocks (slowest modes' time {:.1}), ξ_T {:.3} \
             [{:.3}, {:.3}], τ {:.3} [{:.3}, {:.3}]",
            r.blocks.blocks,
            r.blocks.slowest_mode_time.unwrap_or(f64::NAN),
            w.xi_transverse.value,
            w.xi_transverse.interval[0],
            w.xi_transverse.interval[1],
            t.value,
            t.interval[0],
            t.interval[1]
        );
    }
    (xi, tau, short)
}

/// At least 90 % of the nominal 95 % intervals of ξ_T and of τ hold the truth over 40 series
/// of `frames` frames.
fn assert_scene_covers(frames: usize) {
    let (xi, tau, short) = scene_coverage(frames, 40);
    println!("{frames} frames: ξ_T {xi}/40, τ {tau}/40, {short} said too short");
    assert!(
        xi >= 36,
        "{frames} frames: {xi} of 40 ξ_T intervals hold {COVER_XI}"
    );
    assert!(
        tau >= 36,
        "{frames} frames: {tau} of 40 τ intervals hold {COVER_TAU}"
    );
}

/// Item 1's requirement for τ (and ξ_T) at 100 and 300 frames: the blocks now span three
/// correlation times of the field's slowest modes (about τ), not of the whole field (about 3
/// frames, its fast modes): 39 and 39 of 40 at 100 frames (two blocks of 50, 32 of the 40
/// series said too short), 36 and 36 at 300 (7 to 9 blocks). Blocks from the whole field's time gave τ 32 and 33 of 40 (its jackknife SE
/// 0.66 of the scatter at 100 frames, blocks of 10 frames), the τ fit's residual bias (−1.2 %
/// at 300 frames, 0.4 of the scatter) takes the rest.
#[test]
fn the_scenes_intervals_cover_the_persistence_time_at_100_and_300_frames() {
    assert_scene_covers(100);
    assert_scene_covers(300);
}

/// The same at 1000 frames (10 blocks of 100 frames, set by the longest lag): measured 39 and
/// 39 of 40 (the jackknife SE 0.99 and 1.1 of the scatter). About 9 minutes on one core.
#[test]
#[ignore = "about 9 minutes on one core: run with --ignored"]
fn the_scenes_intervals_cover_the_persistence_time_at_1000_frames() {
    assert_scene_covers(1000);
}

/// A model added to panel D at the windowed fit's own `(ξ_T, τ)` is that fit's curve bit for bit
/// (the lags, windows, frame sampling and cut-off rebuilt from the results alone are the fit's),
/// and at a longer `τ` it decays more slowly; the label and note are the ones given.
#[test]
fn a_model_added_to_panel_d_at_the_fits_own_values_is_its_curve() {
    let units = swirl::analysis::Units::new("µm", "h");
    let moduli = [RATIO * COVER_MU, COVER_MU];
    let s = series(moduli, (COVER_TAU, DT), 100, 5000, Vectors::Instantaneous);
    for velocity in ["instantaneous", "displacement"] {
        let text = format!(
            "name = \"panel-d\"\n[piv]\ncsv = \"in-memory.csv\"\nframe_interval = {DT}\n\
             velocity = \"{velocity}\"\n[fit]\nwindow = 2.0\nmodulus_ratio = {RATIO}\n\
             cell_size = 1.0\n"
        );
        let scene = swirl::scene::PivScene::from_toml(&text, "panel-d.toml").unwrap();
        let mut r = swirl::scene::analyse_piv_series(&scene, &s, &units).unwrap();
        let w = r.windowed.clone().expect("the windowed G(q) fit");
        let tau = w.persistence_time.expect("the windowed τ fit").value;
        let xi = w.xi_transverse.value;
        let same = ("at the fit's values", "the note");
        swirl::scene::add_autocorrelation_model(&mut r, same, (xi, tau)).unwrap();
        swirl::scene::add_autocorrelation_model(&mut r, ("slower", "n2"), (xi, 2.0 * tau)).unwrap();
        let auto = r
            .curves
            .iter()
            .find(|c| {
                c.name.observable() == Some(swirl::scene::Observable::VelocityAutocorrelation)
            })
            .unwrap();
        let by = |label: &str| {
            &auto
                .predictions
                .iter()
                .find(|p| p.label == label)
                .unwrap_or_else(|| panic!("{velocity}: no {label:?} curve"))
                .values
        };
        let own = by("windowed fit");
        assert!(
            own.iter()
                .zip(by(same.0))
                .all(|(a, b)| a.to_bits() == b.to_bits()),
            "{velocity}"
        );
        let slower = by("slower");
        assert!(
            own.iter().zip(slower).skip(1).all(|(a, b)| b > a),
            "{velocity}: {own:?} {slower:?}"
        );
        assert!(auto.notes.iter().any(|n| n == "the note"));
    }
}
