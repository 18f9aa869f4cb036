//! The `swirl` command (`swirl --help`): the same commands, defaults and output folders as
//! `cargo xtask`, from [`swirl::cli`].

fn main() -> std::process::ExitCode {
    swirl::cli::main_from(std::env::args_os())
}
