//! The `[observables]` section of a scene: what to measure, each lag and block count checked
//! against the run's duration and snapshots.

use crate::checker::Checker;
use crate::error::SceneError;
use crate::schema::{Dynamics, LagSettings, Observables, ShortLags};

pub(crate) fn observables(c: &Checker, o: &Observables, d: &Dynamics) -> Result<(), SceneError> {
    let snapshots = (d.duration / d.snapshot_interval).floor();
    let need_blocks = |key: &str, blocks: usize| {
        if blocks < 2 || blocks as f64 > snapshots {
            Err(c.fail(
                key,
                blocks,
                &format!("must be in [2, number of snapshots = {snapshots}]"),
            ))
        } else {
            Ok(())
        }
    };
    if let Some(s) = &o.velocity_structure {
        let key = "observables.velocity_structure.q_max";
        c.range(key, s.q_max, 1e-6..=100.0, "must be in (0, 100]")?;
        need_blocks("observables.velocity_structure.blocks", s.blocks)?;
    }
    if let Some(s) = &o.velocity_correlation {
        c.positive("observables.velocity_correlation.r_max", s.r_max)?;
        c.positive("observables.velocity_correlation.bin_width", s.bin_width)?;
        if s.r_max / s.bin_width > 1e5 {
            return Err(c.fail(
                "observables.velocity_correlation.bin_width",
                s.bin_width,
                "gives more than 10^5 bins",
            ));
        }
        need_blocks("observables.velocity_correlation.blocks", s.blocks)?;
    }
    time_correlations(c, o, d)?;
    if let Some(h) = &o.speed_distribution {
        if !(1..=100_000).contains(&h.bins) {
            return Err(c.fail(
                "observables.speed_distribution.bins",
                h.bins,
                "must be in [1, 100000]",
            ));
        }
        let key = "observables.speed_distribution.s_max";
        c.range(key, h.s_max, 1e-3..=1e3, "must be in [0.001, 1000]")?;
    }
    if let Some(t) = &o.trajectory
        && t.every == 0
    {
        return Err(c.fail("observables.trajectory.every", 0, "must be at least 1"));
    }
    Ok(())
}

pub(crate) fn time_correlations(
    c: &Checker,
    o: &Observables,
    d: &Dynamics,
) -> Result<(), SceneError> {
    for (key, s) in [
        ("velocity_autocorrelation", &o.velocity_autocorrelation),
        (
            "self_intermediate_scattering",
            &o.self_intermediate_scattering,
        ),
        ("mean_square_displacement", &o.mean_square_displacement),
    ] {
        let Some(s) = s else { continue };
        if let Some(l) = s.max_lag {
            c.range(
                &format!("observables.{key}.max_lag"),
                l,
                d.snapshot_interval..=d.duration - d.snapshot_interval,
                "must be between one snapshot interval and the duration less one interval",
            )?;
        }
        lag_blocks(c, key, s, d)?;
        only_for(c, key, "remove_drift", s.remove_drift.is_some(), FS_MSD)?;
        only_for(c, key, "q", s.q.is_some(), FS)?;
        only_for(c, key, "shell_width", s.shell_width.is_some(), FS)?;
        only_for(c, key, "max_vectors", s.max_vectors.is_some(), FS)?;
        if let Some(q) = s.q {
            let key = format!("observables.{key}.q");
            c.range(&key, q, 1e-6..=1e3, "must be in (0, 1000]")?;
        }
        if let Some(w) = s.shell_width {
            let key = format!("observables.{key}.shell_width");
            c.range(&key, w, 1e-9..=1e3, "must be in (0, 1000]")?;
        }
        if s.max_vectors == Some(0) {
            let key = format!("observables.{key}.max_vectors");
            return Err(c.fail(&key, 0, "must be at least 1"));
        }
        only_for(c, key, "short_lags", s.short_lags.is_some(), FS)?;
        if let Some(l) = &s.short_lags {
            short_lags(c, l, d)?;
        }
    }
    Ok(())
}

/// The first short lag at least one time step and below the snapshot interval; 1 to 100 lags
/// per decade.
fn short_lags(c: &Checker, l: &ShortLags, d: &Dynamics) -> Result<(), SceneError> {
    let key = "observables.self_intermediate_scattering.short_lags";
    if !(1..=100).contains(&l.per_decade) {
        return Err(c.fail(
            &format!("{key}.per_decade"),
            l.per_decade,
            "must be in [1, 100]",
        ));
    }
    c.range(
        &format!("{key}.first"),
        l.first,
        d.dt..=d.snapshot_interval,
        "must be at least one time step (dynamics.dt) and below the snapshot interval",
    )?;
    if l.steps(d).is_empty() {
        return Err(c.fail(
            &format!("{key}.first"),
            l.first,
            "leaves no whole-step lag below the snapshot interval",
        ));
    }
    Ok(())
}

pub(crate) const FS: &[&str] = &["self_intermediate_scattering"];

pub(crate) const FS_MSD: &[&str] = &["self_intermediate_scattering", "mean_square_displacement"];

/// A key that applies to some time correlations only.
pub(crate) fn only_for(
    c: &Checker,
    key: &str,
    name: &str,
    given: bool,
    allowed: &[&str],
) -> Result<(), SceneError> {
    if given && !allowed.contains(&key) {
        return Err(c.fail(
            &format!("observables.{key}.{name}"),
            "(set)",
            &format!("applies to {} only", allowed.join(" and ")),
        ));
    }
    Ok(())
}

/// At least two blocks, and the largest lag leaves two blocks of time origins:
/// `snapshots > lag + ⌈snapshots/blocks⌉`.
pub(crate) fn lag_blocks(
    c: &Checker,
    key: &str,
    s: &LagSettings,
    d: &Dynamics,
) -> Result<(), SceneError> {
    let blocks = s.blocks.unwrap_or(LagSettings::BLOCKS);
    let name = format!("observables.{key}.blocks");
    if blocks < 2 {
        return Err(c.fail(&name, blocks, "must be at least 2"));
    }
    let frames = (d.duration / d.snapshot_interval).floor() as usize;
    let lag = s.lag_snapshots(d);
    if frames <= lag + frames.div_ceil(blocks) {
        return Err(c.fail(
            &name,
            blocks,
            &format!(
                "leaves fewer than two blocks of time origins at the largest lag ({lag} of {frames} snapshots): raise blocks, lower max_lag or run longer"
            ),
        ));
    }
    Ok(())
}
