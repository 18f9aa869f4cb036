//! swirl's task runner, reached as `cargo xtask <command>` (alias in `.cargo/config.toml`).
//!
//! * `cargo xtask validate [--quick | --full] [--only NAME] [--list]`: runs the named validation
//!   checks, prints a table, writes `target/validate/report.json` and `report.md`, and exits
//!   non-zero if any check fails.
//! * `cargo xtask bench [--quick | --numpy]`: error-against-run-time tables in `target/bench/`;
//!   `--numpy` times the dense eigendecomposition against numpy's `eigh`.
//! * `cargo xtask run SCENE.toml [--out DIR]`: runs a scene (see `scenes/`), with plots; the
//!   same code as the installed `swirl run` (`swirl::cli`).
//! * `cargo xtask inspect CONFIG --model soft|spv ...`: checks one configuration.

mod bench;
mod checks;
mod fuzz;
mod inspect;
mod reference;
mod report;
mod validate;

use std::process::ExitCode;

const USAGE: &str = "\
usage: cargo xtask <command> [options]

commands:
  validate [--quick | --full] [--only NAME] [--list]
      Run the validation checks (default set; --quick is the CI subset; --full adds paper-scale
      runs). --only NAME runs one check, --list prints the checks and exits.
      Writes target/validate/report.json and report.md; exits 1 if a check fails.
  bench [--quick | --numpy]
      Error against run time for each numerical knob; tables in target/bench/.
      --numpy: the dense eigendecomposition at N = 3183 against numpy's eigh (needs python3
      and numpy; minutes).
  run SCENE.toml [--out DIR] [--no-plots]
      Run a scene (scenes/ has the built-in ones): results.json, one CSV per observable and SVG
      plots beside their predictions, in DIR (default runs/NAME). Resumes from the checkpoint in
      DIR/.work if one is there. The same as `swirl run` (`cargo xtask run --help`).
  inspect CONFIG --model soft|spv [--box LX,LY] [model flags] [--minimise] [--modes]
      Energy, forces, tile areas/perimeters of one configuration (extended XYZ, SAMoS text or an
      `x y [size]` table), optionally minimised, with the Hessian spectrum and B, μ; JSON in
      target/inspect/. `cargo xtask inspect --help` lists the flags.
  fuzz [--cases N | --quick]
      Property-based fuzzing of every reader (scenes, configurations, PIV): counts panics and
      rejections that do not name the file; both must be 0. Report in target/fuzz/.
  help
      Print this message.";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("validate") => match validate::Options::parse(&args[1..]) {
            Ok(opts) => validate::run(&opts),
            Err(msg) => {
                eprintln!("error: {msg}\n\n{USAGE}");
                ExitCode::from(2)
            }
        },
        Some("bench") => bench::run(&args[1..]),
        // The user-facing commands live in the library (`swirl::cli`), shared with `swirl`.
        Some("run") => swirl::cli::main_from(["swirl".to_string()].into_iter().chain(args)),
        Some("inspect") => inspect::run(&args[1..]),
        Some("fuzz") => fuzz::run(&args[1..]),
        Some("help" | "--help" | "-h") => {
            println!("{USAGE}");
            ExitCode::SUCCESS
        }
        Some(other) => {
            eprintln!("error: unknown command '{other}'\n\n{USAGE}");
            ExitCode::from(2)
        }
        None => {
            eprintln!("{USAGE}");
            ExitCode::from(2)
        }
    }
}
