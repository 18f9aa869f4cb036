//! The integrator settings as the user reads them: per packing and τ, a table of every setting,
//! which setting reaches 1 % and 0.1 % fastest, the Pareto front, and one log–log picture per
//! observable of error against wall time per simulated time unit.

use crate::cli::CliError;
use std::path::Path;

use super::packing::{Compared, Setting};
use crate::cli::plot::{Figure, Legend, Mark, Point, Series, figure};

/// The error targets of the "fastest" table.
const TARGETS: [f64; 2] = [0.01, 0.001];

/// The two quantities the bench compares (not scene observables: a number each, per setting).
#[derive(Clone, Copy)]
enum Quantity {
    MeanSquareVelocity,
    LowestShell,
}

impl Quantity {
    const ALL: [Quantity; 2] = [Quantity::MeanSquareVelocity, Quantity::LowestShell];
    fn of(self, s: &Setting) -> &Compared {
        match self {
            Quantity::MeanSquareVelocity => &s.mean_square_velocity,
            Quantity::LowestShell => &s.lowest_shell,
        }
    }
    fn label(self) -> &'static str {
        match self {
            Quantity::MeanSquareVelocity => "<|v|²>",
            Quantity::LowestShell => "G(q_min)",
        }
    }
    fn file(self) -> &'static str {
        match self {
            Quantity::MeanSquareVelocity => "v2",
            Quantity::LowestShell => "gq",
        }
    }
}

/// The settings grouped by (packing, τ), in the order they were run.
fn groups(settings: &[Setting]) -> Vec<Vec<&Setting>> {
    let mut out: Vec<Vec<&Setting>> = Vec::new();
    for s in settings {
        match out.last_mut() {
            Some(g) if g[0].system == s.system && g[0].tau == s.tau => g.push(s),
            _ => out.push(vec![s]),
        }
    }
    out
}

/// The settings on the Pareto front of (cost, |bias|): none is both cheaper and more accurate.
/// Sorted by cost.
fn pareto<'a>(group: &[&'a Setting], obs: Quantity) -> Vec<&'a Setting> {
    let mut by_cost = group.to_vec();
    by_cost.sort_by(|a, b| a.seconds_per_time.total_cmp(&b.seconds_per_time));
    // From the cheapest: a setting is on the front when it is more accurate than every cheaper
    // one.
    let mut best = f64::INFINITY;
    by_cost
        .into_iter()
        .filter(|s| {
            let e = obs.of(s).bias().abs();
            let keep = e < best;
            best = best.min(e);
            keep
        })
        .collect()
}

/// The cheapest setting whose exact bias is at most `target`.
fn fastest<'a>(group: &[&'a Setting], obs: Quantity, target: f64) -> Option<&'a Setting> {
    group
        .iter()
        .copied()
        .filter(|s| obs.of(s).bias().abs() <= target)
        .min_by(|a, b| a.seconds_per_time.total_cmp(&b.seconds_per_time))
}

fn setting_name(s: &Setting) -> String {
    format!("{} dt = {}", s.scheme, short(s.dt))
}

/// A time step to three figures.
fn short(dt: f64) -> String {
    format!("{:.3}", dt)
        .trim_end_matches('0')
        .trim_end_matches('.')
        .to_string()
}

/// The Markdown: the fastest settings for every group first, then each group's full table.
pub(super) fn integrators(settings: &[Setting]) -> String {
    let mut md = String::from(
        "\n## Integrators on packings: error against run time\n\n\
         Linear regime (T_eff = 5e-5), ζ = 1. *Bias* is the scheme's exact chain against the \
         continuous-time mode sum of the relaxed packing (physics §7): what an infinitely \
         long run at that dt is off by, free of statistics. *Measured* is a run's value against \
         continuous time ± its block SE; *z* = (measured − chain)/SE checks the chain. Wall time \
         is per simulated time unit on one thread.\n\n\
         ### Which setting reaches the error fastest\n\n\
         | packing | τ | observable | ≤ 1 % | ≤ 0.1 % |\n|---|---|---|---|---|\n",
    );
    let groups = groups(settings);
    for g in &groups {
        for obs in Quantity::ALL {
            let cells: Vec<String> = TARGETS
                .iter()
                .map(|&t| {
                    fastest(g, obs, t).map_or("none of these".into(), |s| {
                        format!(
                            "{} ({:.2e} s, bias {:+.1e})",
                            setting_name(s),
                            s.seconds_per_time,
                            obs.of(s).bias()
                        )
                    })
                })
                .collect();
            md.push_str(&format!(
                "| {} (N = {}) | {} | {} | {} | {} |\n",
                g[0].system,
                g[0].cells,
                g[0].tau,
                obs.label(),
                cells[0],
                cells[1]
            ));
        }
    }
    for g in &groups {
        md.push_str(&group_table(g));
    }
    md
}

/// One group's table of every setting, and its Pareto front for `⟨|v|²⟩`.
fn group_table(g: &[&Setting]) -> String {
    let bound = g[0].dt / g[0].dt_over_bound;
    let mut md = format!(
        "\n### {} (N = {}), τ = {}: stability bound 2ζ/λ_max = {:.4}, {} time units per run\n\n\
         | scheme | dt | dt/bound | s per time unit | <|v|²> bias | measured | z | G(q_min) bias | measured | z |\n\
         |---|---|---|---|---|---|---|---|---|---|\n",
        g[0].system, g[0].cells, g[0].tau, bound, g[0].duration
    );
    for s in g {
        let col = |c: &Compared| {
            let (e, se) = c.error();
            format!("{:+.2e} | {e:+.2e} ± {se:.1e} | {:+.1}", c.bias(), c.z())
        };
        md.push_str(&format!(
            "| {} | {} | {:.3} | {:.3e} | {} | {} |\n",
            s.scheme,
            short(s.dt),
            s.dt_over_bound,
            s.seconds_per_time,
            col(&s.mean_square_velocity),
            col(&s.lowest_shell)
        ));
    }
    let front: Vec<String> = pareto(g, Quantity::MeanSquareVelocity)
        .iter()
        .map(|s| setting_name(s))
        .collect();
    md.push_str(&format!("\nPareto front (<|v|²>): {}.\n", front.join("; ")));
    md
}

/// One picture per group and observable; returns the file names.
pub(super) fn integrator_figures(
    settings: &[Setting],
    dir: &Path,
) -> Result<Vec<String>, CliError> {
    let mut names = Vec::new();
    for g in groups(settings) {
        for obs in Quantity::ALL {
            let name = format!(
                "integrator_{}_tau{}_{}.svg",
                g[0].system.replace(' ', "_"),
                g[0].tau,
                obs.file()
            );
            figure(&group_figure(&g, obs), &dir.join(&name))
                .map_err(|e| format!("plotting {name}: {e}"))?;
            names.push(name);
        }
    }
    Ok(names)
}

/// Exact bias per scheme (joined markers labelled by dt), the runs' errors with their SEs, and
/// the Pareto front.
fn group_figure(g: &[&Setting], obs: Quantity) -> Figure {
    let mut schemes: Vec<&str> = g.iter().map(|s| s.scheme).collect();
    schemes.dedup();
    let mut series = Vec::new();
    for (c, scheme) in schemes.iter().enumerate() {
        let of: Vec<&&Setting> = g.iter().filter(|s| s.scheme == *scheme).collect();
        let mark = if c == 0 {
            Mark::Circles
        } else {
            Mark::Triangles
        };
        series.push(Series {
            label: format!("{scheme}: |chain/continuous − 1| (exact)"),
            colour: c,
            mark,
            points: of
                .iter()
                .map(|s| {
                    let b = obs.of(s).bias().abs();
                    point(s.seconds_per_time, b, 0.0, format!("dt {}", short(s.dt)))
                })
                .collect(),
        });
        series.push(Series {
            label: format!("{scheme}: |run/continuous − 1| ± SE"),
            colour: c,
            mark: Mark::Bars,
            points: of
                .iter()
                .map(|s| {
                    let (e, se) = obs.of(s).error();
                    point(s.seconds_per_time, e.abs(), se, String::new())
                })
                .collect(),
        });
    }
    series.push(Series {
        label: "Pareto front (bias)".into(),
        colour: 0,
        mark: Mark::Front,
        points: pareto(g, obs)
            .iter()
            .map(|s| {
                point(
                    s.seconds_per_time,
                    obs.of(s).bias().abs(),
                    0.0,
                    String::new(),
                )
            })
            .collect(),
    });
    Figure {
        title: format!(
            "{} (N = {}), τ = {}: error of {} against run time",
            g[0].system,
            g[0].cells,
            g[0].tau,
            obs.label()
        ),
        x_label: "wall time per simulated time unit / s (one thread)".into(),
        y_label: format!("relative error of {} against continuous time", obs.label()),
        series,
        // Error falls with cost: the lower left is empty.
        legend: Legend::LowerLeft,
        linear_y: false,
        linear_x: false,
    }
}

fn point(x: f64, y: f64, se: f64, label: String) -> Point {
    Point::new(x, y, se).labelled(label)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn setting(scheme: &'static str, dt: f64, seconds: f64, bias: f64) -> Setting {
        let c = Compared {
            continuous: 1.0,
            chain: 1.0 + bias,
            measured: 1.0 + bias,
            standard_error: 0.1,
        };
        Setting {
            system: "s",
            cells: 10,
            tau: 20.0,
            scheme,
            dt,
            dt_over_bound: dt,
            seconds_per_time: seconds,
            duration: 100.0,
            mean_square_velocity: c,
            lowest_shell: c,
        }
    }

    /// Four settings where one (b) is dominated by a cheaper, more accurate one (c): the front
    /// is the other three by cost, and the fastest to 1 % is c, to 0.1 % d.
    #[test]
    fn the_front_and_the_fastest_settings() {
        let all = [
            setting("a", 0.5, 1.0, 0.2),
            setting("b", 0.2, 3.0, 0.05),
            setting("c", 0.1, 2.0, -0.004),
            setting("d", 0.01, 20.0, 1e-4),
        ];
        let group: Vec<&Setting> = all.iter().collect();
        let obs = Quantity::MeanSquareVelocity;
        let front: Vec<&str> = pareto(&group, obs).iter().map(|s| s.scheme).collect();
        assert_eq!(front, ["a", "c", "d"]);
        assert_eq!(fastest(&group, obs, 0.01).unwrap().scheme, "c");
        assert_eq!(fastest(&group, obs, 0.001).unwrap().scheme, "d");
        assert!(fastest(&group, obs, 1e-5).is_none());
    }
}
