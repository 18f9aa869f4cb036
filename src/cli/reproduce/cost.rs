//! What the chosen figures will cost, said before they start: per figure, the runs not yet
//! finished in the output folder, each priced from a short timed run of its own packing.

use crate::cli::CliError;
use std::collections::HashSet;
use std::path::Path;

use super::{Figure, Scale};
use crate::scene::step_cost;

/// Steps of each trial run (from the relaxed packing, nothing written).
const TRIAL_STEPS: u64 = 300;

/// A duration as a person reads it.
pub(super) fn human(seconds: f64) -> String {
    match seconds {
        s if s < 120.0 => format!("{s:.0} s"),
        s if s < 7200.0 => format!("{:.0} min", s / 60.0),
        s => format!("{:.1} h", s / 3600.0),
    }
}

/// Prints, for each figure, the runs it still has to do and their stepping cost on this
/// machine; runs shared between figures are priced once, under the first that needs them.
/// Returns the total (seconds).
pub(super) fn announce(chosen: &[&Figure], scale: Scale, runs_dir: &Path) -> Result<f64, CliError> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    // The per-step time of each model and step, measured once: (model and dt, seconds).
    let mut timed: Vec<(String, f64)> = Vec::new();
    let mut seen = HashSet::new();
    let mut total = 0.0;
    for f in chosen {
        let (mut seconds, mut runs, mut steps) = (0.0, 0, 0u64);
        for file in (f.scenes)(scale) {
            let scene = file.check("reproduce")?;
            let done = runs_dir.join(&scene.name).join("results.json");
            if !seen.insert(scene.name.clone()) || done.exists() {
                continue;
            }
            let key = format!(
                "{}|{}",
                serde_json::to_string(&scene.model)?,
                scene.dynamics.dt
            );
            let per_step = match timed.iter().find(|(k, _)| *k == key) {
                Some(&(_, s)) => s,
                None => {
                    let c = step_cost(&scene, TRIAL_STEPS)?;
                    eprintln!(
                        "reproduce: {} particles step in {:.0} µs ({} on {cores} cores)",
                        c.particles,
                        1e6 * c.seconds_per_step,
                        scene.name
                    );
                    timed.push((key, c.seconds_per_step));
                    c.seconds_per_step
                }
            };
            runs += 1;
            steps += scene.steps();
            seconds += scene.steps() as f64 * per_step;
        }
        if runs > 0 {
            eprintln!(
                "reproduce: {}: {runs} run(s) to do, {steps} steps, about {} of stepping",
                f.name,
                human(seconds)
            );
        }
        total += seconds;
    }
    eprintln!(
        "reproduce: expected cost {} of stepping on {cores} cores (packings, predictions and \
         analysis come on top; finished runs in {} are read back, not redone)",
        human(total),
        runs_dir.display()
    );
    Ok(total)
}
