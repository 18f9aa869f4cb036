//! `swirl sweep plan|run|run-one|submit|status|merge SPEC` (also `cargo xtask sweep …`): a
//! parameter sweep on this machine or as a Slurm job array, over the same code path.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use crate::sweep::{
    Manifest, RunOutcome, RunState, SweepError, SweepSpec, default_root, merge, plan, run_local,
    run_one, slurm, status,
};

/// `swirl sweep …`.
#[derive(Debug, clap::Args)]
pub struct SweepArgs {
    /// What to do.
    #[command(subcommand)]
    pub action: SweepAction,
}

/// The spec and the sweep's folder, shared by every action.
#[derive(Debug, Clone, clap::Args)]
pub struct Where {
    /// The sweep spec (TOML; `sweeps/` has the built-in ones).
    pub spec: PathBuf,
    /// The sweep's folder (default `runs/sweeps/NAME`).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// A sweep action.
#[derive(Debug, clap::Subcommand)]
pub enum SweepAction {
    /// Expand the spec into `manifest.json`: every run with its scene, hash, folder and cost.
    Plan {
        #[command(flatten)]
        at: Where,
        /// Steps of the timing trial per distinct model (0: no cost estimate).
        #[arg(long, default_value_t = 200)]
        trial: u64,
    },
    /// Run every run on this machine (resuming, skipping what is done, retrying failures).
    Run {
        #[command(flatten)]
        at: Where,
        /// Run locally (the only place `run` runs; `submit --slurm` goes to a cluster).
        #[arg(long, required = true)]
        local: bool,
        /// Runs at once.
        #[arg(short = 'j', long, default_value_t = 1)]
        jobs: usize,
    },
    /// Run one run of the manifest (what each Slurm array task runs).
    RunOne {
        #[command(flatten)]
        at: Where,
        /// Its manifest index.
        #[arg(long)]
        index: usize,
    },
    /// Submit the runs not yet done as a Slurm job array.
    Submit {
        #[command(flatten)]
        at: Where,
        /// Submit to Slurm (the only scheduler supported).
        #[arg(long, required = true)]
        slurm: bool,
        /// `--partition`.
        #[arg(long)]
        partition: Option<String>,
        /// `--time` (default: twice the longest run's estimate plus 10 minutes).
        #[arg(long)]
        time: Option<String>,
        /// At most M array tasks at once.
        #[arg(long, value_name = "M")]
        array_throttle: Option<usize>,
    },
    /// Say per run: done, running, pending, failed (with its error), missing.
    Status {
        #[command(flatten)]
        at: Where,
    },
    /// Gather the finished runs into runs.csv/json and merged.csv/json, and draw them.
    Merge {
        #[command(flatten)]
        at: Where,
    },
}

/// Runs `sweep`.
pub fn run(a: &SweepArgs) -> ExitCode {
    match act(&a.action) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn root(at: &Where, spec: &SweepSpec) -> PathBuf {
    at.out.clone().unwrap_or_else(|| default_root(&spec.name))
}

/// The manifest in the sweep's folder, planned (without timing) when there is none yet.
fn manifest(at: &Where) -> Result<Manifest, SweepError> {
    let spec = SweepSpec::read(&at.spec)?;
    let root = root(at, &spec);
    match Manifest::read(&root) {
        Ok(m) => Ok(m),
        Err(_) => {
            let m = plan(&spec, &root, 0)?;
            m.write()?;
            Ok(m)
        }
    }
}

fn note(text: &str) {
    eprintln!("{text}");
}

fn act(action: &SweepAction) -> Result<ExitCode, SweepError> {
    match action {
        SweepAction::Plan { at, trial } => plan_sweep(at, *trial),
        SweepAction::Run { at, jobs, .. } => {
            let m = manifest(at)?;
            Ok(summarise(&run_local(&m, *jobs, &note)?))
        }
        SweepAction::RunOne { at, index } => {
            let m = Manifest::read(&root(at, &SweepSpec::read(&at.spec)?))?;
            let o = run_one(&m, *index, &note)?;
            println!("run {index}: {o:?}");
            Ok(summarise(&[o]))
        }
        SweepAction::Submit {
            at,
            partition,
            time,
            array_throttle,
            ..
        } => submit(at, (partition.clone(), time.clone()), *array_throttle),
        SweepAction::Status { at } => show_status(at),
        SweepAction::Merge { at } => merge_sweep(at),
    }
}

fn plan_sweep(at: &Where, trial: u64) -> Result<ExitCode, SweepError> {
    let spec = SweepSpec::read(&at.spec)?;
    let m = plan(&spec, &root(at, &spec), trial)?;
    m.write()?;
    let cost = match trial {
        0 => "no cost estimate (--trial 0)".to_string(),
        _ => format!(
            "{:.3} core-hours estimated (longest {:.3} h)",
            m.core_hours(),
            m.entries.iter().map(|e| e.core_hours).fold(0.0, f64::max)
        ),
    };
    println!(
        "{}: {} runs, {cost}; manifest in {}",
        m.name,
        m.entries.len(),
        m.root.join("manifest.json").display()
    );
    Ok(ExitCode::SUCCESS)
}

/// Submits the runs not done; `(partition, time)` as Slurm takes them.
fn submit(
    at: &Where,
    (partition, time): (Option<String>, Option<String>),
    throttle: Option<usize>,
) -> Result<ExitCode, SweepError> {
    let m = manifest(at)?;
    let states = status(&m, &|_| None);
    let only: Vec<usize> = (0..m.entries.len())
        .filter(|&k| states[k] != RunState::Done)
        .collect();
    if only.is_empty() {
        println!("{}: every run is done; nothing to submit", m.name);
        return Ok(ExitCode::SUCCESS);
    }
    let s = slurm::Submit {
        exe: std::env::current_exe().map_err(|e| SweepError::io(Path::new("swirl"), e))?,
        spec: std::path::absolute(&at.spec).map_err(|e| SweepError::io(&at.spec, e))?,
        partition,
        time,
        throttle,
        only: only.clone(),
    };
    let id = slurm::submit(&m, &s)?;
    println!(
        "{}: {} array tasks submitted as job {id}",
        m.name,
        only.len()
    );
    Ok(ExitCode::SUCCESS)
}

fn show_status(at: &Where) -> Result<ExitCode, SweepError> {
    let m = manifest(at)?;
    let q = slurm::queue(&m);
    let states = status(&m, &|k| q.get(&k).cloned());
    for (e, s) in m.entries.iter().zip(&states) {
        println!("{:4}  {:8}  {}", e.index, s.word(), crate::sweep::label(e));
        match s {
            RunState::Failed(why) => println!("      {why}"),
            RunState::Interrupted => {
                println!(
                    "      resumes from its checkpoint: `sweep run` or `sweep submit` continues it"
                )
            }
            _ => {}
        }
    }
    let done = states.iter().filter(|s| **s == RunState::Done).count();
    println!("{}: {done} of {} done", m.name, states.len());
    Ok(ExitCode::SUCCESS)
}

fn merge_sweep(at: &Where) -> Result<ExitCode, SweepError> {
    let m = manifest(at)?;
    let q = slurm::queue(&m);
    let r = merge(&m, &status(&m, &|k| q.get(&k).cloned()))?;
    super::sweep_plot::draw(&m, &r).map_err(|e| SweepError::io(&m.root, e))?;
    if r.incomplete {
        println!(
            "{}: INCOMPLETE, {} runs not finished:",
            m.name,
            r.missing.len()
        );
        for (k, why) in &r.missing {
            println!("  run {k}: {why}");
        }
    }
    let merged = r.runs.len() - r.missing.len();
    println!("{}: {merged} runs merged into {}", m.name, m.root.display());
    Ok(ExitCode::SUCCESS)
}

/// Counts the outcomes; failure (exit 1) when any run failed.
fn summarise(outcomes: &[RunOutcome]) -> ExitCode {
    let count = |f: &dyn Fn(&RunOutcome) -> bool| outcomes.iter().filter(|o| f(o)).count();
    let failed = count(&|o| matches!(o, RunOutcome::Failed(_)));
    println!(
        "{} ran, {} already done, {} busy elsewhere, {failed} failed",
        count(&|o| matches!(o, RunOutcome::Done { .. })),
        count(&|o| *o == RunOutcome::Skipped),
        count(&|o| *o == RunOutcome::Busy),
    );
    if failed > 0 {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}
