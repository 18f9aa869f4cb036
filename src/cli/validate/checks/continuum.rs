//! Continuum checks: the identities of physics §5 and the 20-digit reference values.

use crate::cli::CliError;
use swirl_continuum::{
    ActiveNoise, Cutoff, Elastic, mean_square_velocity, quadrature, velocity_autocorrelation,
    velocity_correlation_regularised, velocity_structure,
};

use crate::cli::validate::{Check, Level, Outcome};

/// The soft-disk solid of the paper: ζ = v0 = a = 1, B = 1.684, μ = 0.51, q_m = 2π/a.
fn soft_disks(tau: f64) -> Result<Elastic, CliError> {
    let noise = ActiveNoise::new(1.0, 1.0, tau)?;
    Ok(Elastic::new(noise, 1.684, 0.51, 1.0, Cutoff::Paper)?)
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

fn autocorrelation_at_zero() -> Result<Outcome, CliError> {
    let mut worst: f64 = 0.0;
    for tau in [0.2, 2.0, 20.0, 200.0, 2000.0] {
        let p = soft_disks(tau)?;
        let c0 = velocity_autocorrelation(&p, 0.0)?;
        worst = worst.max(rel(c0.value, mean_square_velocity(&p)));
    }
    Ok(Outcome {
        measured: worst,
        reference: 0.0,
        tolerance: 1e-12,
        detail: "max_τ |<v(0)·v(0)> / <v²> − 1|, τ ∈ {0.2 … 2000}".into(),
    })
}

fn autocorrelation_integral() -> Result<Outcome, CliError> {
    let p = soft_disks(20.0)?;
    let mut breaks = vec![0.0];
    let mut t = 1e-4;
    while t < 1e15 {
        breaks.push(t);
        t *= 4.0;
    }
    let c = |t: f64| velocity_autocorrelation(&p, t).map_or(f64::NAN, |e| e.value);
    let abs = quadrature::integrate(|t| c(t).abs(), &breaks, 0.0, 1e-8, 4000)?;
    let signed = quadrature::integrate(c, &breaks, 1e-13 * abs.value, 0.0, 4000)?;
    Ok(Outcome {
        measured: signed.value / abs.value,
        reference: 0.0,
        tolerance: 1e-12,
        detail: format!(
            "∫_0^∞ <v(t)·v(0)> dt / ∫|…| dt, τ = 20 (∫|…| = {:.6e})",
            abs.value
        ),
    })
}

fn structure_factor_fast_limit() -> Result<Outcome, CliError> {
    let p = soft_disks(1e-18)?;
    let mut worst: f64 = 0.0;
    for q in [0.0, 0.5, 1.0, 2.0, 6.0] {
        worst = worst.max(rel(velocity_structure(&p, q)?, 1.0));
    }
    Ok(Outcome {
        measured: worst,
        reference: 0.0,
        tolerance: 1e-12,
        detail: "max_q |G(q)/v0² − 1| at τ = 1e-18".into(),
    })
}

fn regularised_origin() -> Result<Outcome, CliError> {
    let p = soft_disks(20.0)?;
    let c = velocity_correlation_regularised(&p, 0.0)?;
    Ok(Outcome {
        measured: rel(c.value, mean_square_velocity(&p)),
        reference: 0.0,
        tolerance: 1e-12,
        detail: "|C_reg(0)/<v²> − 1|, τ = 20".into(),
    })
}

fn reference_autocorrelation() -> Result<Outcome, CliError> {
    let mut worst: f64 = 0.0;
    let mut count = 0;
    for (p, t, want) in crate::cli::validate::reference::autocorrelation_cases()? {
        let got = velocity_autocorrelation(&p, t)?;
        worst = worst.max(rel(got.value, want));
        count += 1;
    }
    Ok(Outcome {
        measured: worst,
        reference: 0.0,
        tolerance: 1e-10,
        detail: format!("max relative error over {count} 20-digit reference values"),
    })
}

pub fn checks() -> Vec<Check> {
    vec![
        Check {
            name: "autocorrelation_t0_is_msv",
            level: Level::Quick,
            what: "<v(0)·v(0)> from the quadrature equals the <|v|²> formula",
            run: autocorrelation_at_zero,
        },
        Check {
            name: "autocorrelation_integral_zero",
            level: Level::Quick,
            what: "∫_0^∞ <v(t)·v(0)> dt = 0 (displacements bounded in a solid)",
            run: autocorrelation_integral,
        },
        Check {
            name: "structure_factor_tau_to_zero",
            level: Level::Quick,
            what: "G(q) → v0² as τ → 0",
            run: structure_factor_fast_limit,
        },
        Check {
            name: "regularised_cvv_origin",
            level: Level::Quick,
            what: "cut-off-regularised C_vv(0) equals <|v|²>",
            run: regularised_origin,
        },
        Check {
            name: "autocorrelation_reference",
            level: Level::Quick,
            what: "<v(t)·v(0)> against the arbitrary-precision reference",
            run: reference_autocorrelation,
        },
    ]
}
