//! From PIV data to ξ_T: the paper's two-step fit (physics §6) on a PIV series — a CSV
//! `frame,x,y,vx,vy` with units in the header if one is given, else a synthetic series on the
//! experiment's grid (54 × 40 points, 16 µm, a frame every 10 min) made with ξ_T = 40 µm and
//! (B+μ)/μ = 4.3, frames correlated over 2.5 h.
//!
//! `cargo run --example piv_fit -- [SERIES.csv FRAME_INTERVAL_H]`

use swirl::analysis::{FieldSeries, GridStructure, VelocityField, read_piv_csv, synthetic_field};
use swirl::continuum::Cutoff;
use swirl::continuum::fits::{FitOptions, fit_correlation_length, fit_persistence_time};

/// 288 frames (48 h) of the synthetic series.
fn synthetic() -> Result<FieldSeries, Box<dyn std::error::Error>> {
    let (t2, ratio, dt) = (40.0f64 * 40.0, 4.3, 1.0 / 6.0);
    let rho = (-dt / 2.5f64).exp();
    let mut frames: Vec<VelocityField> = Vec::new();
    for k in 0..288 {
        let long = |q: f64| 0.5 / (1.0 + ratio * t2 * q * q);
        let f = synthetic_field(54, 40, [16.0, 16.0], long, |q| 0.5 / (1.0 + t2 * q * q), k)?;
        let f = match frames.last() {
            Some(prev) => {
                let v = prev.velocity().iter().zip(f.velocity());
                let v = v
                    .map(|(a, b)| a * rho + b * (1.0 - rho * rho).sqrt())
                    .collect();
                VelocityField::new(54, 40, f.spacing(), f.origin(), v)?
            }
            None => f,
        };
        frames.push(f);
    }
    Ok(FieldSeries::new(frames, dt)?)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let series = match (args.get(1), args.get(2)) {
        (Some(path), Some(dt)) => read_piv_csv(path.as_ref(), dt.parse()?, None)?.series,
        _ => synthetic()?,
    };
    let first = &series.frames()[0];
    let spacing = first.spacing()[0];
    // G(q) with each frame normalised by its rms, over the grid's Brillouin zone.
    let mut g = GridStructure::new(first, std::f64::consts::PI / spacing, true)?;
    for f in series.frames() {
        g.accumulate(f)?;
    }
    let shells = g.result(12)?;
    let opts = FitOptions {
        modulus_ratio: 4.3,
        cell_size: spacing,
        cutoff: Cutoff::ModeCount,
        ..FitOptions::default()
    };
    let xi = fit_correlation_length(&shells.q, &shells.mean, Some(&shells.standard_error), &opts)?;
    let auto = series.velocity_autocorrelation(series.frames().len() / 10, 12)?;
    let norm = auto.normalised();
    let t = fit_persistence_time(&auto.lag, &norm, None, xi.xi_transverse.value, &opts)?;
    let x = xi.xi_transverse;
    println!(
        "ξ_T = {:.2} ± {:.2} µm, v0/v̄ = {:.3}; τ = {:.3} ± {:.3} h, μ/ζ = {:.1} µm²/h",
        x.value,
        x.standard_error,
        xi.speed_ratio,
        t.persistence_time.value,
        t.persistence_time.standard_error,
        t.shear_over_friction
    );
    if args.len() < 3 {
        // The synthetic series: the fit's known −8 % normalisation bias (disk against square zone).
        assert!(
            (x.value / 40.0 - 1.0).abs() < 0.15,
            "ξ_T = {} for 40 put in",
            x.value
        );
    }
    Ok(())
}
