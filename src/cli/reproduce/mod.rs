//! `swirl reproduce [--list] [FIGURE…] [--scale quick|paper] [--out DIR]` (also
//! `cargo xtask reproduce`): the paper's figures, figure by figure, each as SVG and CSV panels
//! and a section of `REPORT.md` / `report.json` that sets every value the paper states beside
//! swirl's, with a computed verdict.

mod cost;
mod fig2;
mod fig3a;
mod fig3b;
mod fig3c;
mod fig3d;
mod fig4;
mod moduli;
mod report;
mod verify;

use crate::cli::CliError;
use crate::scene::SceneFile;
use std::path::PathBuf;
use std::process::ExitCode;

use crate::cli::plot;
use crate::cli::report::{output_root, write_atomic};
use report::Section;

/// How large the runs are.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Scale {
    /// Small N and short runs with the paper's protocol: minutes per figure on 2 cores.
    #[default]
    Quick,
    /// The paper's N, durations and snapshot counts (hours).
    Paper,
}

impl Scale {
    fn describe(self) -> &'static str {
        match self {
            Scale::Quick => "--scale quick: reduced N and durations, the paper's protocol",
            Scale::Paper => "--scale paper: the paper's N, durations and snapshot counts",
        }
    }
}

/// `swirl reproduce`: the paper's figures and a report of its stated values beside swirl's.
#[derive(Debug, Default, clap::Args)]
pub struct ReproduceArgs {
    /// The figures to run (see --list); all that exist when none is given.
    pub figures: Vec<String>,
    /// List the paper's figures and which of them run, then exit.
    #[arg(long)]
    pub list: bool,
    /// Run sizes.
    #[arg(long, value_enum, default_value_t = Scale::Quick)]
    pub scale: Scale,
    /// Output folder (default `runs/reproduce`).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// fig4's PIV series: a PIV scene (TOML with a `[piv]` table naming the file, its frame
    /// interval and units); the built-in synthetic series when not given.
    #[arg(long, value_name = "SCENE")]
    pub piv: Option<PathBuf>,
    /// Derive a committed reproduction (`docs/reproduction`) again from its committed runs and
    /// fail on any difference, missing run or missing provenance field (nothing is stepped;
    /// si-moduli is recomputed at paper scale).
    #[arg(long, value_name = "DIR", conflicts_with_all = ["figures", "list", "out", "piv"])]
    pub verify: Option<PathBuf>,
}

/// What runs one figure: its section of the report, its panels written by the [`Writer`].
type FigureFn = fn(Scale, &Writer) -> Result<Section, CliError>;
/// The scenes a figure runs at a scale, for the cost said before it starts.
type ScenesFn = fn(Scale) -> Vec<SceneFile>;

/// A figure that runs no scene of its own.
fn no_scenes(_: Scale) -> Vec<SceneFile> {
    Vec::new()
}

/// One figure of the paper.
struct Figure {
    name: &'static str,
    what: &'static str,
    /// `None`: listed so the whole paper shows, not yet reproduced (the string says by which
    /// issue it will be).
    run: Result<FigureFn, &'static str>,
    scenes: ScenesFn,
}

fn figures() -> Vec<Figure> {
    vec![
        Figure {
            name: "fig2",
            what: "τ_α map over (T_eff, τ): the glassy phase diagram",
            run: Ok(fig2::run),
            scenes: no_scenes,
        },
        Figure {
            name: "fig3a",
            what: "soft disks, T_eff = 0.005, τ = 0.2…2000: G(q)/v0², simulation vs modes vs continuum",
            run: Ok(fig3a::run),
            scenes: fig3a::scenes,
        },
        Figure {
            name: "fig3b",
            what: "τ = 20, T_eff scanned: where the harmonic theory ends",
            run: Ok(fig3b::run),
            scenes: fig3b::scenes,
        },
        Figure {
            name: "fig3c",
            what: "the SPV sheet (open, p0 = 3.6 and 3.50) beside periodic SPV",
            run: Ok(fig3c::run),
            scenes: fig3c::scenes,
        },
        Figure {
            name: "fig3d",
            what: "<v²>/v0² against ξ_T/a for every run of 3a–3c",
            run: Ok(fig3d::run),
            scenes: fig3d::scenes,
        },
        Figure {
            name: "si-moduli",
            what: "B and μ by every route: D(q) three ways and a homogeneous strain",
            run: Ok(moduli::run),
            scenes: no_scenes,
        },
        Figure {
            name: "fig4",
            what: "the experiment: PIV fits with the paper's and swirl's modulus ratio",
            run: Ok(fig4::run),
            scenes: no_scenes,
        },
    ]
}

/// Where a figure writes its panels.
pub(crate) struct Writer {
    dir: PathBuf,
    /// Where the runs are (`DIR/runs`, or the committed runs under `--verify`): a finished run
    /// is read back from `RUNS/NAME/results.json`, any other is run there.
    runs: PathBuf,
    /// Only finished runs are read, none is stepped (`--verify`): a missing one is an error.
    read_only: bool,
    /// fig4's PIV scene, if the user gave one.
    piv: Option<PathBuf>,
}

impl Writer {
    /// `curve` as `NAME.csv` and `NAME.svg`; returns the file names.
    fn curve(&self, curve: &crate::scene::Curve, title: &str) -> Result<Vec<String>, CliError> {
        crate::scene::write_curves(std::slice::from_ref(curve), &self.dir)?;
        let svg = format!("{}.svg", curve.name);
        plot::curve(curve, title, &self.dir.join(&svg))?;
        Ok(vec![format!("{}.csv", curve.name), svg])
    }

    /// A log–log figure as `NAME.svg`.
    fn figure(&self, fig: &plot::Figure, name: &str) -> Result<String, CliError> {
        let svg = format!("{name}.svg");
        plot::figure(fig, &self.dir.join(&svg))?;
        Ok(svg)
    }

    /// A text file.
    fn text(&self, name: &str, text: &str) -> Result<String, CliError> {
        let path = self.dir.join(name);
        write_atomic(&path, text.as_bytes()).map_err(|e| CliError::file(&path, e))?;
        Ok(name.to_string())
    }
}

/// Runs the chosen figures and writes the report; exit code 1 if a figure fails, 2 on a usage
/// error.
pub fn run(args: &ReproduceArgs) -> ExitCode {
    let all = figures();
    if args.list {
        for f in &all {
            let state = f
                .run
                .err()
                .map_or("runs".to_string(), |why| format!("listed: {why}"));
            println!("{:<10} {} [{state}]", f.name, f.what);
        }
        return ExitCode::SUCCESS;
    }
    if let Some(dir) = &args.verify {
        return verify::run(dir, &all);
    }
    for name in &args.figures {
        if !all.iter().any(|f| f.name == name) {
            eprintln!("error: no figure named `{name}`; `swirl reproduce --list` shows them");
            return ExitCode::from(2);
        }
    }
    let chosen: Vec<&Figure> = all
        .iter()
        .filter(|f| {
            args.figures.is_empty() && f.run.is_ok() || args.figures.iter().any(|n| n == f.name)
        })
        .collect();
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| output_root().join("reproduce"));
    let w = Writer {
        runs: dir.join("runs"),
        dir,
        read_only: false,
        piv: args.piv.clone(),
    };
    match reproduce(&chosen, args.scale, &w) {
        Ok(0) => ExitCode::SUCCESS,
        Ok(_) => ExitCode::from(1),
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

/// Each figure in turn (a failure is reported and the others still run); the report. Returns
/// how many failed.
fn reproduce(chosen: &[&Figure], scale: Scale, w: &Writer) -> Result<usize, CliError> {
    let dir = &w.dir;
    std::fs::create_dir_all(dir).map_err(|e| CliError::file(dir, e))?;
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut md = format!(
        "# swirl reproduce: {}\n\nMachine: {cores} core{} available. {}. Each row sets a value the paper states \
         (or a prediction) beside swirl's, with a computed verdict.\n",
        report::PAPER,
        if cores == 1 { "" } else { "s" },
        scale.describe()
    );
    if !w.read_only {
        cost::announce(chosen, scale, &w.runs)?;
    }
    let (mut sections, mut failed) = (Vec::new(), 0);
    for f in chosen {
        eprintln!("reproduce: {} ({})…", f.name, f.what);
        let t0 = std::time::Instant::now();
        let result = match f.run {
            Ok(run) => run(scale, w),
            Err(why) => Err(format!("not reproduced yet: {why}").into()),
        };
        match result {
            Ok(s) => {
                md.push_str(&report::markdown(&s));
                sections.push(s);
            }
            Err(e) => {
                failed += 1;
                eprintln!("reproduce: {}: {e}", f.name);
                md.push_str(&format!("\n## {} — failed\n\n{e}\n", f.name));
            }
        }
        eprintln!(
            "reproduce: {} done in {:.1} s",
            f.name,
            t0.elapsed().as_secs_f64()
        );
    }
    print!("{md}");
    let json = serde_json::json!({ "cores": cores, "scale": scale, "sections": sections });
    w.text("REPORT.md", &md)?;
    w.text("report.json", &serde_json::to_string_pretty(&json)?)?;
    eprintln!("reproduce: report in {}", dir.join("REPORT.md").display());
    Ok(failed)
}
