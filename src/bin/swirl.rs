//! The `swirl` command: `swirl run SCENE.toml [--out DIR]` runs a scene (the same runner as
//! `cargo xtask run`, without plots or a progress bar; progress goes to stderr as percentages).

use std::path::PathBuf;
use std::process::ExitCode;

use swirl::scene::{Scene, run_scene};

const USAGE: &str = "usage: swirl run SCENE.toml [--out DIR]";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) != Some("run") {
        eprintln!("{USAGE}");
        return ExitCode::from(2);
    }
    let (mut scene, mut out) = (None, None);
    let mut it = args[1..].iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--out" => out = it.next().map(PathBuf::from),
            s if s.starts_with("--") => {
                eprintln!("error: unknown option '{s}'\n{USAGE}");
                return ExitCode::from(2);
            }
            s => scene = Some(PathBuf::from(s)),
        }
    }
    let Some(path) = scene else {
        eprintln!("error: no scene file\n{USAGE}");
        return ExitCode::from(2);
    };
    let scene = match Scene::read(&path) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let out = out.unwrap_or_else(|| PathBuf::from("runs").join(&scene.name));
    let mut last = u64::MAX;
    match run_scene(&scene, &out, &mut |done, total| {
        let pct = 100 * done / total.max(1);
        if pct != last && pct.is_multiple_of(10) {
            eprintln!("{}: {pct}%", scene.name);
            last = pct;
        }
    }) {
        Ok(r) => {
            println!(
                "{}: {} snapshots{}; outputs in {}",
                scene.name,
                r.snapshots,
                r.resumed_from_step
                    .map_or(String::new(), |s| format!(" (resumed from step {s})")),
                out.display()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
