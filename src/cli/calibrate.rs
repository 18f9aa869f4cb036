//! `swirl experiment --simulate`'s calibration by the matched soft disks (indirect inference,
//! issue #35 item 3, physics §6): the soft-disk simulation matched to the series' windowed
//! fits is seen through the series' own grid, windows and frame interval and fitted as the
//! series; its fitted-to-given ratios correct the series' ξ_T, τ and v0
//! ([`crate::scene::calibrate`]), and further rounds are given the corrected values until the
//! simulation reproduces the series' fits within its standard errors.

use std::path::Path;

use super::experiment_args::ExperimentArgs;
use super::simulate::{Simulated, run_matched};
use crate::cli::CliError;
use crate::scene::{
    Calibration, CalibrationRound, FailedRound, MatchedKind, Matching, PivResults, PivScene,
    Windowed, add_autocorrelation_model, calibrate, next_inputs, write_curves,
};

/// A series' calibration, or why it could not be made.
pub(super) enum Calibrated {
    /// Made (converged or not: [`Calibration::converged`]).
    Made(Box<Calibration>),
    /// Not made: which fit was missing.
    Missing(String),
}

/// The windowed ξ_T, τ and v0 of `r`, or the first one missing.
fn windowed(r: &PivResults) -> Result<Windowed<crate::scene::Estimate>, &'static str> {
    let w = r.windowed.as_ref().ok_or("the windowed ξ_T fit")?;
    Ok(Windowed {
        xi_transverse: w.xi_transverse,
        persistence_time: w.persistence_time.ok_or("the windowed τ fit")?,
        speed: w.self_propulsion_speed.ok_or("the windowed v0 fit")?,
    })
}

/// What the matching gave the simulation: `ξ_T = √(μτ/ζ)`, `τ`, `v0`.
fn inputs(m: &Matching) -> Option<Windowed<f64>> {
    let tau = m.persistence_time?;
    Some(Windowed {
        xi_transverse: (m.shear_over_friction? * tau).sqrt(),
        persistence_time: tau,
        speed: m.speed?,
    })
}

/// Calibrates the series by its matched soft disks (`first`, run with `m`), running further
/// rounds into `DIR/simulated/calibration-K/` up to `--calibration-rounds`. A round whose view
/// cannot be fitted (a ξ_T beyond what the field of view resolves) is followed by one given half
/// its ξ_T.
pub(super) fn calibrate_series(
    a: &ExperimentArgs,
    series: (&PivScene, &PivResults),
    (m, first): (&Matching, &Simulated),
    dir: &Path,
) -> Result<Calibrated, CliError> {
    let raw = match windowed(series.1) {
        Ok(raw) => raw,
        Err(what) => return Ok(Calibrated::Missing(format!("the series' {what} failed"))),
    };
    let Some(mut given) = inputs(m) else {
        return Ok(Calibrated::Missing(
            "the series' fits did not reach the matching".into(),
        ));
    };
    let (mut rounds, mut failed) = (Vec::new(), Vec::new());
    let mut sim = first.res.clone();
    for k in 1..=a.calibration_rounds as usize {
        if k > 1 {
            eprintln!(
                "  calibration round {k}: ξ_T = {:.4}, τ = {:.4}, v0 = {:.4}",
                given.xi_transverse, given.persistence_time, given.speed
            );
            let m = Matching {
                speed: Some(given.speed),
                persistence_time: Some(given.persistence_time),
                shear_over_friction: Some(given.shear_over_friction()),
                ..m.clone()
            };
            let sim_dir = dir.join("simulated").join(format!("calibration-{k}"));
            sim = run_matched((MatchedKind::SoftDisks, &m), series, &sim_dir)?.res;
        }
        match windowed(&sim) {
            Ok(fitted) => rounds.push(CalibrationRound {
                inputs: given,
                fitted,
            }),
            Err(what) => {
                let reason = format!("{what} failed");
                eprintln!("  calibration round {k}: {reason}; the next is given half its ξ_T");
                failed.push(FailedRound {
                    inputs: given,
                    reason,
                });
                given.xi_transverse *= 0.5;
                continue;
            }
        }
        if rounds.last().is_some_and(|r| r.reproduces(&raw)) {
            break;
        }
        given = next_inputs(&raw, &rounds).expect("a round was made");
    }
    let Some(c) = calibrate(raw, rounds, failed) else {
        return Ok(Calibrated::Missing(format!(
            "no round's PIV view could be fitted in {} rounds",
            a.calibration_rounds
        )));
    };
    let path = dir.join("calibration.json");
    let json = serde_json::to_string_pretty(&c).map_err(|e| format!("calibration.json: {e}"))?;
    super::report::write_atomic(&path, json.as_bytes()).map_err(|e| CliError::file(&path, e))?;
    Ok(Calibrated::Made(Box::new(c)))
}

/// Panel D with the windowed `τ` fit's model at the calibrated `ξ_T` and `τ` beside the raw
/// fit's (issue #35 item 7): the series' `results.json`, CSVs and (unless `!plots`) plots in
/// `dir` written again with it.
pub(super) fn draw_calibrated(
    res: &mut PivResults,
    c: &Calibration,
    dir: &Path,
    (stem, plots): (&str, bool),
) -> Result<(), CliError> {
    use super::experiment::sig;
    let (xi, tau) = (
        c.calibrated.xi_transverse.value,
        c.calibrated.persistence_time.value,
    );
    let (l, t) = (&res.units.length, &res.units.time);
    let label = format!(
        "calibrated windowed fit (ξ_T = {} {l}, τ = {} {t})",
        sig(xi, 4),
        sig(tau, 4)
    );
    let note = "calibrated windowed fit: the windowed τ fit's model at the calibrated ξ_T and τ \
                (calibration.json: the matched soft disks seen as the series)";
    add_autocorrelation_model(res, (&label, note), (xi, tau))?;
    let path = dir.join("results.json");
    let json = serde_json::to_string_pretty(&*res).map_err(|e| format!("results.json: {e}"))?;
    super::report::write_atomic(&path, json.as_bytes()).map_err(|e| CliError::file(&path, e))?;
    write_curves(&res.curves, dir)?;
    if plots {
        super::run::plot_piv(res, stem, dir)?;
    }
    Ok(())
}

/// The series' calibration in the report: the raw windowed fits, every round's inputs and
/// fits, and the calibrated values, side by side.
pub(super) fn calibration_table(s: &mut String, (stem, r): (&str, &PivResults), c: &Calibrated) {
    use super::experiment::{cell, sig};
    use std::fmt::Write as _;
    let _ = writeln!(s, "\n## {stem}: calibration by the matched soft disks\n");
    let c = match c {
        Calibrated::Made(c) => c,
        Calibrated::Missing(why) => {
            let _ = writeln!(s, "Not made: {why}.");
            return;
        }
    };
    let (l, t) = (&r.units.length, &r.units.time);
    let units = [l.to_string(), t.to_string(), format!("{l}/{t}")];
    let cells = |w: &Windowed<crate::scene::Estimate>| {
        let v = w.to_array();
        [0, 1, 2].map(|k| cell(Some(v[k]), &units[k]))
    };
    s.push_str(
        "Each round's soft disks were given ξ_T = √(μτ/ζ), τ and v0, seen through this series' \
         grid, windows and frame interval and fitted as the series; the calibrated value is the \
         last round's input times (the series' fit over the simulation's)^(1/p), its interval \
         the two log half-widths in quadrature over p (physics §6).\n\n\
         | | ξ_T | τ | v0 |\n|---|---|---|---|\n",
    );
    let [x, y, z] = cells(&c.raw);
    let _ = writeln!(s, "| the series (raw) | {x} | {y} | {z} |");
    for (k, round) in c.rounds.iter().enumerate() {
        let given = round.inputs.to_array().map(|v| sig(v, 4));
        let [x, y, z] = cells(&round.fitted);
        let _ = writeln!(
            s,
            "| round {}: given {} / {} / {}, found | {x} | {y} | {z} |",
            k + 1,
            given[0],
            given[1],
            given[2]
        );
    }
    for f in &c.failed {
        let given = f.inputs.to_array().map(|v| sig(v, 4));
        let _ = writeln!(
            s,
            "| given {} / {} / {}: {} (not used) | — | — | — |",
            given[0], given[1], given[2], f.reason
        );
    }
    let p = c.slopes.to_array().map(|p| sig(p, 3));
    let _ = writeln!(
        s,
        "| slope p of the last correction (physics §6) | {} | {} | {} |",
        p[0], p[1], p[2]
    );
    let [x, y, z] = cells(&c.calibrated);
    let _ = writeln!(s, "| **calibrated** | {x} | {y} | {z} |");
    let (fitted, made) = (c.rounds.len(), c.rounds.len() + c.failed.len());
    let _ = match c.converged {
        true => writeln!(
            s,
            "\nRound {made} reproduced the series' fits within its standard errors."
        ),
        false => writeln!(
            s,
            "\nAfter {made} rounds ({fitted} fitted) the simulation did not reproduce the series' \
             fits within its standard errors (`--calibration-rounds` for more): the calibrated \
             values are the last round's correction."
        ),
    };
}
