//! The command line, shared by the installed `swirl` binary and `cargo xtask`: one typed struct
//! per command (clap derive), so `--help` is generated and both entry points run the same code
//! with the same defaults.
//!
//! ```
//! use clap::Parser;
//! let cli = swirl::cli::Cli::try_parse_from(["swirl", "run", "scene.toml", "--no-plots"]).unwrap();
//! let swirl::cli::Command::Run(run) = cli.command else { panic!("a run") };
//! assert_eq!(run.scene, std::path::PathBuf::from("scene.toml"));
//! assert!(run.no_plots && run.out.is_none());
//! ```

mod analyse;
mod bench;
mod calibrate;
mod error;
mod experiment;
mod experiment_args;
mod experiment_series;
mod inspect;
mod inspect_predict;
pub mod plot;
pub mod plot_map;
mod quiver;
pub mod report;
mod reproduce;
mod run;
mod simulate;
mod sweep;
mod sweep_plot;
mod validate;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

pub use analyse::AnalyseArgs;
pub use bench::BenchArgs;
pub use error::CliError;
pub use experiment_args::ExperimentArgs;
pub use inspect::{InspectArgs, InspectModel};
pub use reproduce::{ReproduceArgs, Scale};
pub use run::RunArgs;
pub use sweep::{SweepAction, SweepArgs, Where};
pub use validate::ValidateArgs;

/// `swirl`: mechanics of dense active matter and confluent cell sheets.
#[derive(Debug, Parser)]
#[command(
    name = "swirl",
    version,
    about = "Mechanics of dense active matter and confluent cell sheets: simulations, normal modes, continuum theory, PIV"
)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a scene (a simulation, or a PIV analysis when the file has a `[piv]` table).
    Run(RunArgs),
    /// Energy, forces, tiles, minimum, modes and moduli of one configuration file.
    Inspect(InspectArgs),
    /// A scene's observables of a trajectory from a file (GSD, extended XYZ, SAMoS frames).
    #[command(visible_alias = "analyze")]
    Analyse(AnalyseArgs),
    /// Run the validation checks: each measured number against an independent reference.
    Validate(ValidateArgs),
    /// Error against run time for each numerical knob.
    Bench(BenchArgs),
    /// Parameter sweeps: plan, run here, submit to Slurm, status, merge.
    Sweep(SweepArgs),
    /// Reproduce the paper's figures, with a report of its stated values beside swirl's.
    Reproduce(ReproduceArgs),
    /// The experiment workflow on PIV series: curves, the paper's and the windowed fits, a
    /// report.
    Experiment(ExperimentArgs),
}

/// The default output folder of a scene named `name`: `runs/NAME`, relative to the working
/// directory (the same for `swirl run` and `cargo xtask run`).
pub fn default_out(name: &str) -> PathBuf {
    report::output_root().join(name)
}

/// Parses `args` (the first is the program name) and runs the command. Usage errors exit with
/// 2 (clap's message), failed runs with 1.
pub fn main_from<I, T>(args: I) -> ExitCode
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    match cli.command {
        Command::Run(a) => run::run(&a),
        Command::Inspect(a) => inspect::run(&a),
        Command::Analyse(a) => analyse::run(&a),
        Command::Validate(a) => validate::run(&a),
        Command::Bench(a) => bench::run(&a),
        Command::Reproduce(a) => reproduce::run(&a),
        Command::Sweep(a) => sweep::run(&a),
        Command::Experiment(a) => experiment::run(&a),
    }
}
