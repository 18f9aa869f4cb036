//! Simulation against normal modes (and the continuum theory, reported beside) through scenes:
//! soft disks and SPV (physics §3–§5), and the moduli computed two ways.
//!
//! The 3-standard-error checks of G(q) run in the linear regime (T_eff = 5·10⁻⁵), where the
//! harmonic mode prediction is exact up to statistics. At the paper's T_eff = 0.005 the simulated
//! G(q) lies a few per cent above the harmonic prediction (anharmonic contacts); `--full` runs
//! that comparison at the paper's scale, and it fails: with 3183 disks, τ = 20, 5·10⁴ time units
//! after a transient of 2500, G is 1.5 % above the exact Euler–Maruyama mode prediction at the
//! lowest shell and up to 4.6 % above it near q = 0.9 (|z| up to 19). The integrator's own
//! correction, included in that prediction, is only 0.01–0.65 % there.
//!
//! Where the harmonic regime ends (509 disks, τ = 20, 10⁴ time units, modes from the t = 2500
//! snapshot relaxed): at T_eff = 5·10⁻⁷ and 5·10⁻⁶ the simulated G/v0² agree to four digits
//! (linear response), and a run four times longer brings every shell within 1.8 SE and 0.4 % of
//! the modes. At T_eff = 2·10⁻⁴ only the shell already 2.3 % high in the linear runs (q = 0.34,
//! the same noise) moves, to 3.4 %; from 5·10⁻⁴ to the paper's 5·10⁻³ G lies 2–8 % above the
//! modes at nearly every shell (|z| up to 15). Inherent structures relaxed from snapshots at
//! t = 2500 … 12 500 (T_eff = 5·10⁻³) give predictions within 1–3 % of one another, all below the
//! simulation: the excess is not the choice of snapshot.

use crate::cli::CliError;
use crate::geometry::{PeriodicBox, QLattice, Vec2};
use crate::models::{BlockHessian, Potential, SoftDisks};
use crate::modes::{Chain, Drive, ModePredictor, Solver, moduli};
use crate::scene::{
    Dynamics, ModelFile, Observable, Prediction, Predictions, RunResults, SceneFile,
    StructureSettings, run_scene,
};

use crate::cli::report::output_root;
use crate::cli::validate::{Check, Level, Outcome};

fn run(file: SceneFile, name: &str) -> Result<RunResults, CliError> {
    let scene = file.check(name)?;
    // A comparison with a run that cannot be stationary would mean nothing: refused.
    if let Some(reason) = scene.stationarity().reason {
        return Err(format!("{name}: {reason}").into());
    }
    let out = output_root()
        .join("validate")
        .join("runs")
        .join(&scene.name);
    // A fresh run every time: no resuming from an earlier validation's checkpoint.
    let _ = std::fs::remove_dir_all(&out);
    Ok(run_scene(&scene, &out, &mut |_, _| {})?)
}

fn soft_disk_scene(tau: f64, t_eff: f64, side: f64, duration: f64) -> SceneFile {
    soft_disk_scene_after(tau, t_eff, side, (10.0 * tau).max(200.0), duration)
}

/// The soft-disk validation scene with an explicit `transient` (time units discarded; the modes
/// come from its last snapshot relaxed at v0 = 0).
fn soft_disk_scene_after(
    tau: f64,
    t_eff: f64,
    side: f64,
    transient: f64,
    duration: f64,
) -> SceneFile {
    let model = ModelFile::soft_disks(side, 1e-12);
    let dynamics = Dynamics {
        effective_temperature: Some(t_eff),
        transient,
        ..Dynamics::new(tau, duration)
    };
    let name = format!("validate-soft-disks-tau{tau}-T{t_eff}");
    let mut f = SceneFile::new(&name, 21, model, dynamics);
    f.observables.velocity_structure = Some(StructureSettings {
        q_max: 1.2,
        blocks: 20,
        ..StructureSettings::default()
    });
    f.predictions = Predictions {
        modes: true,
        continuum: true,
        ..Predictions::default()
    };
    f
}

/// Largest |z| = |G_sim − G_modes|/SE over the shells, with the continuum value at the lowest
/// shell in the detail.
fn g_against_modes(res: &RunResults, what: &str) -> Result<Outcome, CliError> {
    let g = res
        .curve(Observable::VelocityStructure)
        .ok_or("no G(q) in the run")?;
    let modes = g
        .prediction(Prediction::Modes)
        .ok_or("no mode prediction")?;
    let (mut worst, mut at) = (0.0_f64, 0);
    for (k, m) in modes.iter().enumerate() {
        let z = (g.y[k] - m) / g.se[k];
        if z.abs() > worst.abs() {
            (worst, at) = (z, k);
        }
    }
    let cont = g
        .prediction(Prediction::Continuum)
        .map_or(String::new(), |c| {
            format!(
                "; lowest shell q = {:.3}: simulated {:.4e}, modes {:.4e}, continuum {:.4e}",
                g.x[0], g.y[0], modes[0], c[0]
            )
        });
    Ok(Outcome {
        measured: worst.abs(),
        reference: 0.0,
        tolerance: 3.0,
        detail: format!(
            "{what}: max |z| over {} shells at q = {:.3} (z = {worst:.2}), {} snapshots{cont}",
            g.x.len(),
            g.x[at],
            res.snapshots
        ),
    })
}

fn soft_disks_tau(tau: f64) -> Result<Outcome, CliError> {
    let duration = (40.0 * tau).max(4000.0);
    let res = run(
        soft_disk_scene(tau, 5e-5, 30.0, duration),
        "soft-disks.toml",
    )?;
    g_against_modes(&res, &format!("286 soft disks, τ = {tau}, T_eff = 5e-5"))
}

fn soft_disks_tau2() -> Result<Outcome, CliError> {
    soft_disks_tau(2.0)
}

fn soft_disks_tau20() -> Result<Outcome, CliError> {
    soft_disks_tau(20.0)
}

fn soft_disks_tau200() -> Result<Outcome, CliError> {
    soft_disks_tau(200.0)
}

/// ⟨|v|²⟩ of the run against the exact Euler–Maruyama mode sum
/// `(v0²/2N) Σ_ν [1 + h(1 + sρ)/((2 − h)(1 − sρ)) − 2hρ/(1 − sρ)]`, `h = λ_ν dt/ζ`; the
/// continuum value against ξ_T/a with both cut-offs in the detail.
fn mean_square_velocity() -> Result<Outcome, CliError> {
    let tau = 20.0;
    let res = run(soft_disk_scene(tau, 5e-5, 30.0, 4000.0), "soft-disks.toml")?;
    let p = crate::dynamics::soft_disk_packing(30.0, 1.0, 0.3, 1.0, 21, 1e-12)?;
    let mut disks = SoftDisks::new(p.domain, p.radii.clone(), 1.0)?;
    let h = disks.hessian(&p.positions)?;
    let (dt, v0) = (0.01, res.speed);
    let n = p.positions.len() as f64;
    let drive = Drive::new(1.0, v0, tau)?;
    let exact = ModePredictor::new(drive, Chain::EulerMaruyama { dt }, Solver::Dense)
        .and_then(|m| m.mean_square_velocity(&h))?;
    let (b, mu) = res
        .moduli
        .map_or((f64::NAN, f64::NAN), |m| (m.bulk, m.shear));
    let a = (30.0f64 * 30.0 / n).sqrt();
    let xi_t = (mu * tau).sqrt();
    let cont = res
        .continuum_mean_square_velocity
        .map_or([f64::NAN; 2], |c| [c.paper_cutoff, c.mode_count_cutoff]);
    Ok(Outcome {
        measured: res.mean_square_velocity / (v0 * v0),
        reference: exact / (v0 * v0),
        tolerance: 3.0 * res.mean_square_velocity_se / (v0 * v0),
        detail: format!(
            "<|v|²>/v0², 286 disks, τ = 20, vs the mode sum; continuum at ξ_T/a = {:.2} \
             (B = {b:.3}, μ = {mu:.3}): {:.4} with q_m = 2π/a, {:.4} with 2√π/a",
            xi_t / a,
            cont[0] / (v0 * v0),
            cont[1] / (v0 * v0)
        ),
    })
}

/// Eigenvalues of D(q) computed from the dense 2N × 2N Hessian by a direct double sum, `λ/q²`
/// radially averaged and fitted like `moduli` (intercept against q²), and also as `λ = M q² + c q⁴`
/// by least squares in λ (other weights, same model).
fn dense_moduli(h: &BlockHessian, b: &PeriodicBox, pos: &[Vec2], q_fit: f64) -> [f64; 4] {
    let n = pos.len();
    let k = h.to_dense();
    let lattice = QLattice::new(b, q_fit).expect("valid q_fit");
    let (mut l, mut t) = (Vec::new(), Vec::new());
    for q in lattice.vectors() {
        let mut d = [[(0.0_f64, 0.0_f64); 2]; 2];
        let phase: Vec<(f64, f64)> = pos.iter().map(|r| (q.dot(r)).sin_cos()).collect();
        for j in 0..n {
            for m in 0..n {
                // e^{iq·(r_m − r_j)}
                let (sj, cj) = phase[j];
                let (sm, cm) = phase[m];
                let (re, im) = (cm * cj + sm * sj, sm * cj - cm * sj);
                for a in 0..2 {
                    for c in 0..2 {
                        let kv = k[(2 * j + a) * 2 * n + 2 * m + c];
                        d[a][c].0 += kv * re;
                        d[a][c].1 += kv * im;
                    }
                }
            }
        }
        // Hermitian 2×2: eigenvectors; longitudinal = larger projection on q̂.
        let (a, c) = (d[0][0].0 / n as f64, d[1][1].0 / n as f64);
        let (br, bi) = (d[0][1].0 / n as f64, d[0][1].1 / n as f64);
        let mean = 0.5 * (a + c);
        let disc = (0.25 * (a - c) * (a - c) + br * br + bi * bi).sqrt();
        let (l1, l2) = (mean + disc, mean - disc);
        // Eigenvector of l1: (b, l1 − a) (or (l1 − c, b̄)); projection on q̂ squared.
        let u = q / q.norm();
        let (vx, vy) = if (l1 - a).abs() + br.abs() + bi.abs() > 0.0 {
            ((br, bi), (l1 - a, 0.0))
        } else {
            ((1.0, 0.0), (0.0, 0.0))
        };
        let norm = vx.0 * vx.0 + vx.1 * vx.1 + vy.0 * vy.0 + vy.1 * vy.1;
        let proj = ((u.x * vx.0 + u.y * vy.0).powi(2) + (u.x * vx.1 + u.y * vy.1).powi(2)) / norm;
        let (ll, tt) = if proj >= 0.5 { (l1, l2) } else { (l2, l1) };
        l.push(ll / q.norm_squared());
        t.push(tt / q.norm_squared());
    }
    // Shell averages of λ/q², against the shells' mean q² (as `moduli` does).
    let (l, t) = (lattice.radial_average(&l), lattice.radial_average(&t));
    let q2: Vec<f64> = lattice.shells().iter().map(|s| s.q * s.q).collect();
    let fit = |yy: &[f64]| {
        // Intercept of λ/q² = M + c q².
        let y: Vec<f64> = yy.iter().zip(&q2).map(|(v, x)| v * x).collect();
        let (nn, sx, sy) = (
            q2.len() as f64,
            q2.iter().sum::<f64>(),
            yy.iter().sum::<f64>(),
        );
        let sxx = q2.iter().map(|x| x * x).sum::<f64>();
        let sxy = q2.iter().zip(yy).map(|(x, y)| x * y).sum::<f64>();
        let slope = (nn * sxy - sx * sy) / (nn * sxx - sx * sx);
        let intercept = (sy - slope * sx) / nn;
        // λ = M q² + c q⁴ by least squares on (q², q⁴).
        let (s22, s24, s44) = (
            q2.iter().map(|x| x * x).sum::<f64>(),
            q2.iter().map(|x| x.powi(3)).sum::<f64>(),
            q2.iter().map(|x| x.powi(4)).sum::<f64>(),
        );
        let (b2, b4) = (
            y.iter().zip(&q2).map(|(v, x)| v * x).sum::<f64>(),
            y.iter().zip(&q2).map(|(v, x)| v * x * x).sum::<f64>(),
        );
        let m = (b2 * s44 - b4 * s24) / (s22 * s44 - s24 * s24);
        (intercept, m)
    };
    let (li, lm) = fit(&l);
    let (ti, tm) = fit(&t);
    [li - ti, ti, lm - tm, tm]
}

/// B and μ of a 509-disk packing: the sparse D(q) of `moduli` against a direct dense double sum
/// (to 1e-9), with the two fits reported.
fn moduli_two_ways() -> Result<Outcome, CliError> {
    let p = crate::dynamics::soft_disk_packing(40.0, 1.0, 0.3, 1.0, 17, 1e-12)?;
    let mut disks = SoftDisks::new(p.domain, p.radii.clone(), 1.0)?;
    let h = disks.hessian(&p.positions)?;
    let m = moduli(&h, &p.domain, &p.positions, 1.5)?;
    let [bd, mud, b2, mu2] = dense_moduli(&h, &p.domain, &p.positions, 1.5);
    let paths = ((m.bulk - bd).abs() / m.bulk).max((m.shear - mud).abs() / m.shear);
    // The fit in λ weights the high-q shells more: its difference from the intercept fit is the
    // systematic uncertainty of the fit model (reported, not checked: it exceeds the statistical
    // standard errors of either fit).
    Ok(Outcome {
        measured: paths,
        reference: 0.0,
        tolerance: 1e-9,
        detail: format!(
            "relative difference of B, μ from the sparse D(q) and a dense double sum; \
             B = {:.4} ± {:.4}, μ = {:.4} ± {:.4} ({} shells, intercept of λ/q² vs q²); fit of \
             λ = M q² + c q⁴: B = {b2:.4}, μ = {mu2:.4}",
            m.bulk, m.bulk_se, m.shear, m.shear_se, m.shells
        ),
    })
}

/// Modes against the continuum at the lowest shell, where the continuum theory applies, to
/// first order in τ: both reduce to `(1 − G/v0²)/τ = (λ_L + λ_T)/2ζ` (for the modes exactly
/// `tr D(q)`), the continuum with the packing's own B and μ. Tolerance: 3× the change of the
/// continuum value when B and μ move by their fit standard errors. (At finite τ the two differ by
/// the spread of a plane wave over the modes; that is physics and is reported by the G(q)
/// checks, not tested here.)
fn continuum_low_q() -> Result<Outcome, CliError> {
    let p = crate::dynamics::soft_disk_packing(30.0, 1.0, 0.3, 1.0, 21, 1e-12)?;
    let mut disks = SoftDisks::new(p.domain, p.radii.clone(), 1.0)?;
    let h = disks.hessian(&p.positions)?;
    let lattice = QLattice::new(&p.domain, 0.5)?;
    let low = crate::compare::low_q_first_order(&h, &p.domain, &p.positions, &lattice, 1.5)?;
    let m = &low.moduli;
    Ok(Outcome {
        measured: low.modes,
        reference: low.continuum,
        tolerance: 3.0 * low.spread,
        detail: format!(
            "{} soft disks, lowest shell q = {:.3}: (1 − G/v0²)/τ as τ → 0, modes vs continuum \
             with B = {:.3} ± {:.3}, μ = {:.3} ± {:.3}",
            p.positions.len(),
            lattice.shells()[0].q,
            m.bulk,
            m.bulk_se,
            m.shear,
            m.shear_se
        ),
    })
}

/// SPV: simulated G(q) against the SPV's own normal modes (its exact Hessian), continuum with its
/// own moduli reported beside.
fn spv_against_modes() -> Result<Outcome, CliError> {
    let text = r#"
name = "validate-spv"
seed = 8
[model]
kind = "spv"
cells = 300
shape_index = 3.6
relax_tolerance = 1e-12
[dynamics]
effective_temperature = 5e-5
persistence_time = 20.0
transient = 200.0
duration = 4000.0
snapshot_interval = 1.0
[observables]
velocity_structure = { q_max = 1.2, blocks = 20 }
[predictions]
modes = true
continuum = true
"#;
    let file = SceneFile::from_toml(text, "spv.toml")?;
    let res = run(file, "spv.toml")?;
    let mut o = g_against_modes(&res, "300 SPV cells, p0 = 3.6, τ = 20, T_eff = 5e-5")?;
    if let Some(m) = res.moduli {
        let (b, mu) = (m.bulk, m.shear);
        o.detail
            .push_str(&format!("; SPV moduli B = {b:.3}, μ = {mu:.3}"));
    }
    Ok(o)
}

/// The paper-scale comparison (`--full`): 3183 disks at T_eff = 0.005, τ = 20, 5·10⁴ time units
/// after the paper's transient of 2500, whose last snapshot, relaxed, gives the modes.
fn paper_soft_disks() -> Result<Outcome, CliError> {
    let res = run(
        soft_disk_scene_after(20.0, 0.005, 100.0, 2500.0, 50_000.0),
        "paper.toml",
    )?;
    g_against_modes(&res, "3183 soft disks, τ = 20, T_eff = 0.005 (paper)")
}

/// The checks of this module.
pub fn checks() -> Vec<Check> {
    vec![
        Check {
            name: "soft_disks_g_vs_modes_tau20",
            level: Level::Quick,
            what: "simulated G(q) of 286 soft disks = mode prediction within 3 SE (τ = 20)",
            run: soft_disks_tau20,
        },
        Check {
            name: "soft_disks_g_vs_modes_tau2",
            level: Level::Default,
            what: "simulated G(q) of 286 soft disks = mode prediction within 3 SE (τ = 2)",
            run: soft_disks_tau2,
        },
        Check {
            name: "soft_disks_g_vs_modes_tau200",
            level: Level::Default,
            what: "simulated G(q) of 286 soft disks = mode prediction within 3 SE (τ = 200)",
            run: soft_disks_tau200,
        },
        Check {
            name: "soft_disks_mean_square_velocity",
            level: Level::Default,
            what: "<|v|²> of the run = exact Euler–Maruyama mode sum within 3 SE",
            run: mean_square_velocity,
        },
        Check {
            name: "soft_disks_modes_vs_continuum_low_q",
            level: Level::Quick,
            what: "modes = continuum (own B, μ) at the lowest shell to first order in τ, within 3× the moduli's fit error",
            run: continuum_low_q,
        },
        Check {
            name: "moduli_two_ways",
            level: Level::Quick,
            what: "B, μ: sparse vs dense D(q) agree to 1e-9 (two fits reported)",
            run: moduli_two_ways,
        },
        Check {
            name: "spv_g_vs_modes",
            level: Level::Default,
            what: "simulated G(q) of 300 SPV cells = their mode prediction within 3 SE",
            run: spv_against_modes,
        },
        Check {
            name: "paper_soft_disks_g_vs_modes",
            level: Level::Full,
            what: "paper scale: G(q) of 3183 soft disks at T_eff = 0.005 vs modes",
            run: paper_soft_disks,
        },
    ]
}

#[cfg(test)]
mod tests {
    /// The issue's case, τ = 10⁸ over 50 time units: 5·10⁻⁷ persistence times, refused before
    /// anything runs.
    #[test]
    fn a_run_that_cannot_be_stationary_is_refused() {
        let file = super::soft_disk_scene_after(1e8, 5e-4, 12.0, 0.0, 50.0);
        let e = super::run(file, "short.toml").unwrap_err().to_string();
        assert!(
            e.contains("not stationary") && e.contains("5.000e-7"),
            "{e}"
        );
        assert!(e.contains("dynamics.duration"), "{e}");
    }
}
