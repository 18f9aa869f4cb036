//! swirl's task runner, reached as `cargo xtask <command>` (alias in `.cargo/config.toml`).
//!
//! The user-facing commands (`run`, `inspect`, `validate`, `bench`) are the library's
//! (`swirl::cli`, the same code as the installed `swirl`): `cargo xtask validate` is
//! `swirl validate`, with the same flags, defaults and output folders (`runs/…`). Only the
//! developer's task lives here:
//!
//! * `cargo xtask fuzz [--cases N | --quick]`: property-based fuzzing of every reader (scenes,
//!   configurations, PIV); counts panics and rejections that do not name the file, both must be
//!   0; report in `target/fuzz/`.
//! * `cargo xtask criterion [--baseline FILE] [--write-baseline]`: every criterion benchmark
//!   briefly; medians with the core count in `target/ci/criterion.md`, ratios against
//!   `.ci/criterion-baseline.json`, a flag on any more than 1.5× slower.

mod criterion;
mod fuzz;
mod fuzz_case;
mod fuzz_gsd;
mod fuzz_more;
mod report;

use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("fuzz") => fuzz::run(&args[1..]),
        Some("criterion") => criterion::run(&args[1..]),
        Some("help" | "--help" | "-h") | None => {
            // The library's help, with the developer's task beside it.
            let code = swirl::cli::main_from(["cargo xtask", "--help"]);
            println!(
                "\nDeveloper tasks (xtask only):\n  fuzz [--cases N | --quick]  \
                 fuzz every reader; report in target/fuzz/\n  criterion [--baseline FILE] \
                 [--write-baseline]  every criterion benchmark briefly, ratios against \
                 .ci/criterion-baseline.json"
            );
            if args.is_empty() {
                ExitCode::from(2)
            } else {
                code
            }
        }
        Some(_) => swirl::cli::main_from(["cargo xtask".to_string()].into_iter().chain(args)),
    }
}
