//! The validation harness: a list of named checks, each comparing a measured number with an
//! independent reference within a stated tolerance.

use crate::cli::CliError;
use std::process::ExitCode;
use std::time::Instant;

use serde::Serialize;

mod checks;
pub(crate) mod reference;

use crate::cli::report::{output_root, write_atomic};

/// Which checks a run selects.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Level {
    /// Fast subset, run by CI (≤ 3 minutes on 2 cores).
    Quick,
    /// The default set (≤ 10 minutes on 2 cores).
    Default,
    /// Paper-scale runs (hours).
    Full,
}

/// What a check measured.
pub struct Outcome {
    /// The measured value.
    pub measured: f64,
    /// The independent reference value.
    pub reference: f64,
    /// Allowed |measured − reference|.
    pub tolerance: f64,
    /// Units and context, printed beside the numbers.
    pub detail: String,
}

/// One named check.
pub struct Check {
    /// Unique name, used by `--only`.
    pub name: &'static str,
    /// The smallest level that includes it.
    pub level: Level,
    /// What it verifies, in one line.
    pub what: &'static str,
    /// Runs it; an `Err` is a failure with its message.
    pub run: fn() -> Result<Outcome, CliError>,
}

#[derive(Serialize)]
struct Row {
    name: &'static str,
    what: &'static str,
    measured: f64,
    reference: f64,
    tolerance: f64,
    passed: bool,
    seconds: f64,
    detail: String,
}

/// `swirl validate [--quick | --full] [--only NAME] [--list]`: the validation checks, each a
/// measured number against an independent reference; a table on stdout and
/// `runs/validate/report.{json,md}`; exit code 1 if any check fails.
#[derive(Debug, Default, clap::Args)]
pub struct ValidateArgs {
    /// Only the fast subset that CI runs (minutes on 2 cores).
    #[arg(long, conflicts_with = "full")]
    pub quick: bool,
    /// Add the paper-scale runs (hours).
    #[arg(long)]
    pub full: bool,
    /// Run the one check of this name (see --list).
    #[arg(long, value_name = "NAME")]
    pub only: Option<String>,
    /// List the checks with their level and exit.
    #[arg(long)]
    pub list: bool,
}

impl ValidateArgs {
    fn level(&self) -> Level {
        match (self.quick, self.full) {
            (true, _) => Level::Quick,
            (_, true) => Level::Full,
            _ => Level::Default,
        }
    }
}

/// Runs the selected checks, prints the table, writes the report; exit code 1 on any failure.
pub fn run(opts: &ValidateArgs) -> ExitCode {
    let all = checks::all();
    if opts.list {
        for c in &all {
            println!("{:<34} {:<8} {}", c.name, format!("{:?}", c.level), c.what);
        }
        return ExitCode::SUCCESS;
    }
    let selected: Vec<&Check> = match &opts.only {
        Some(name) => match all.iter().find(|c| c.name == name) {
            Some(c) => vec![c],
            None => {
                eprintln!("error: no check named '{name}'; `swirl validate --list` shows them");
                return ExitCode::from(2);
            }
        },
        None => all.iter().filter(|c| c.level <= opts.level()).collect(),
    };
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    println!(
        "swirl validate: {} checks ({:?} level), {cores} cores\n",
        selected.len(),
        opts.level()
    );
    println!(
        "{:<34} {:>14} {:>14} {:>10} {:>6} {:>8}",
        "check", "measured", "reference", "tolerance", "pass", "time/s"
    );
    let started = Instant::now();
    let mut rows = Vec::new();
    for c in selected {
        let row = run_one(c);
        println!(
            "{:<34} {:>14.6e} {:>14.6e} {:>10.2e} {:>6} {:>8.3}   {}",
            row.name,
            row.measured,
            row.reference,
            row.tolerance,
            if row.passed { "ok" } else { "FAIL" },
            row.seconds,
            row.detail
        );
        rows.push(row);
    }
    let failures = rows.iter().filter(|r| !r.passed).count();
    let total = started.elapsed().as_secs_f64();
    println!(
        "\n{} passed, {} failed ({total:.1} s)",
        rows.len() - failures,
        failures
    );
    if let Err(e) = write_reports(&rows, opts.level(), cores, total) {
        eprintln!("error: could not write the report: {e}");
        return ExitCode::from(1);
    }
    if failures > 0 {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}

/// Runs one check; an error or a panic is a failed row with the message.
fn run_one(c: &Check) -> Row {
    let t0 = Instant::now();
    let result = std::panic::catch_unwind(c.run);
    let seconds = t0.elapsed().as_secs_f64();
    match result {
        Ok(Ok(o)) => Row {
            name: c.name,
            what: c.what,
            passed: (o.measured - o.reference).abs() <= o.tolerance,
            measured: o.measured,
            reference: o.reference,
            tolerance: o.tolerance,
            seconds,
            detail: o.detail,
        },
        Ok(Err(msg)) => failed(c, seconds, msg.to_string()),
        Err(_) => failed(c, seconds, "panicked (see message above)".into()),
    }
}

fn failed(c: &Check, seconds: f64, msg: String) -> Row {
    Row {
        name: c.name,
        what: c.what,
        measured: f64::NAN,
        reference: f64::NAN,
        tolerance: f64::NAN,
        passed: false,
        seconds,
        detail: format!("error: {msg}"),
    }
}

fn write_reports(rows: &[Row], level: Level, cores: usize, total: f64) -> std::io::Result<()> {
    let dir = output_root().join("validate");
    #[derive(Serialize)]
    struct Report<'a> {
        level: Level,
        cores: usize,
        total_seconds: f64,
        checks: &'a [Row],
    }
    let json = serde_json::to_string_pretty(&Report {
        level,
        cores,
        total_seconds: total,
        checks: rows,
    })
    .map_err(std::io::Error::other)?;
    write_atomic(&dir.join("report.json"), json.as_bytes())?;
    let mut md = format!(
        "# swirl validation report\n\nLevel {level:?}, {cores} cores, {total:.1} s in total.\n\n\
         | check | measured | reference | tolerance | pass | time/s | detail |\n\
         |---|---|---|---|---|---|---|\n"
    );
    for r in rows {
        md.push_str(&format!(
            "| {} | {:.6e} | {:.6e} | {:.2e} | {} | {:.3} | {} |\n",
            r.name,
            r.measured,
            r.reference,
            r.tolerance,
            if r.passed { "ok" } else { "**FAIL**" },
            r.seconds,
            r.detail.replace('|', "\\|")
        ));
    }
    write_atomic(&dir.join("report.md"), md.as_bytes())?;
    println!("report: {}", dir.join("report.md").display());
    Ok(())
}
