//! Where a soft-disk time step goes, phase by phase, at the paper's N = 3183 (φ = 1,
//! T_eff = 0.005, τ = 20, dt = 0.01, one thread): the forces (pair loop with the neighbour
//! list's displacement check), the neighbour list's rebuilds (amortised over the steps between
//! them), the rotational noise, and the rest of the integration (headings, position update,
//! checks), each timed on its own from the public calls, as µs per step and ns per particle-step.

use crate::cli::CliError;
use std::time::Instant;

use rand_distr::{Distribution, StandardNormal};

use crate::dynamics::noise::{CHUNK, Purpose, stream};
use crate::dynamics::{Drive, Integrator, Scheme, State, soft_disk_packing};
use crate::geometry::NeighbourList;
use crate::models::{Free, Potential, SKIN_FRACTION, SoftDisks, Vec2};

/// One phase: its name and its median time per step (seconds).
struct Phase {
    name: &'static str,
    seconds: f64,
}

/// Median over `repeats` of the time per call of `f` (`calls` calls per timing).
fn per_call(
    mut f: impl FnMut() -> Result<(), CliError>,
    calls: usize,
    repeats: usize,
) -> Result<f64, CliError> {
    let mut times = Vec::with_capacity(repeats);
    for _ in 0..repeats {
        let t0 = Instant::now();
        for _ in 0..calls {
            f()?;
        }
        times.push(t0.elapsed().as_secs_f64() / calls as f64);
    }
    times.sort_unstable_by(f64::total_cmp);
    Ok(times[times.len() / 2])
}

/// The Markdown section: the table and the ns per particle-step of the whole step.
pub(super) fn soft_disks(quick: bool) -> Result<String, CliError> {
    let side = if quick { 40.0 } else { 100.0 };
    let p = soft_disk_packing(side, 1.0, 0.3, 1.0, 1, 1e-8)?;
    let n = p.radii.len();
    let drive = Drive::from_effective_temperature(1.0, 0.005, 20.0)?;
    let mut disks = SoftDisks::new(p.domain, p.radii.clone(), 1.0)?;
    let mut integ = Integrator::new(drive, 0.01, Scheme::EulerMaruyama, 1)?;
    let mut state = State::new(p.positions.clone(), 1)?;
    let (calls, repeats) = if quick { (50, 5) } else { (1000, 9) };
    // Past the start, so the list has been rebuilt on moving disks.
    for _ in 0..2000 {
        integ.step(&mut state, &mut disks)?;
    }
    let builds0 = disks.list_builds();
    let step = per_call(|| Ok(integ.step(&mut state, &mut disks)?), calls, repeats)?;
    let stepped = (calls * repeats) as f64;
    let rebuild_share = (disks.list_builds() - builds0) as f64 / stepped;
    let mut f = vec![Vec2::zeros(); n];
    let forces = per_call(
        || {
            disks
                .forces_only(&state.positions, &mut f)
                .map_err(CliError::from)
        },
        calls,
        repeats,
    )?;
    let max = p.radii.iter().cloned().fold(0.0, f64::max);
    let mut list = NeighbourList::new(2.0 * max, SKIN_FRACTION)?;
    let rebuild = per_call(
        || Ok(list.rebuild(&p.domain, &state.positions)?),
        calls.div_ceil(10),
        repeats,
    )?;
    let noise = per_call(
        || {
            rotational_noise(n, state.step);
            Ok(())
        },
        calls,
        repeats,
    )?;
    let mut free = Free::new(n)?;
    let mut free_state = state.clone();
    let free_step = per_call(
        || Ok(integ.step(&mut free_state, &mut free)?),
        calls,
        repeats,
    )?;
    let amortised = rebuild * rebuild_share;
    let phases = [
        Phase {
            name: "forces: pair loop and the list's displacement check",
            seconds: forces,
        },
        Phase {
            name: "neighbour list rebuilds (amortised)",
            seconds: amortised,
        },
        Phase {
            name: "rotational noise (normals from the Pcg64 streams)",
            seconds: noise,
        },
        Phase {
            name: "integration: headings, position and angle update, checks",
            seconds: free_step - noise,
        },
    ];
    let every = (rebuild_share > 0.0).then(|| 1.0 / rebuild_share);
    Ok(render(n, step, &phases, (rebuild, every)))
}

/// The normals of one step's angle update, drawn as the integrator draws them.
fn rotational_noise(n: usize, step: u64) {
    let mut sum = 0.0;
    for c in 0..n.div_ceil(CHUNK) {
        let mut rng = stream(1, Purpose::Rotation, step, c as u64);
        for _ in 0..CHUNK.min(n - c * CHUNK) {
            let xi: f64 = StandardNormal.sample(&mut rng);
            sum += xi;
        }
    }
    std::hint::black_box(sum);
}

/// The table, the unaccounted rest (step less the phases), and the rebuild's own cost.
fn render(n: usize, step: f64, phases: &[Phase], (rebuild, every): (f64, Option<f64>)) -> String {
    let how_often = every.map_or("none fell in the timed steps".to_string(), |k| {
        format!("once every {k:.0} steps")
    });
    let mut md = format!(
        "\n## Where a soft-disk step goes (N = {n}, one thread)\n\nEuler–Maruyama at φ = 1, T_eff = 0.005, τ = 20, dt = 0.01: {:.1} µs per step, **{:.1} ns per particle-step**. Each phase timed on its own (medians); a rebuild costs {:.0} µs, {how_often}.\n\n| phase | µs / step | ns / particle-step | share |\n|---|---|---|---|\n",
        1e6 * step,
        1e9 * step / n as f64,
        1e6 * rebuild,
    );
    let mut accounted = 0.0;
    for p in phases {
        accounted += p.seconds;
        md.push_str(&row(p.name, p.seconds, step, n));
    }
    md.push_str(&row(
        "rest (the step less the phases)",
        step - accounted,
        step,
        n,
    ));
    md
}

fn row(name: &str, seconds: f64, step: f64, n: usize) -> String {
    format!(
        "| {name} | {:.1} | {:.1} | {:.0} % |\n",
        1e6 * seconds,
        1e9 * seconds / n as f64,
        100.0 * seconds / step
    )
}
