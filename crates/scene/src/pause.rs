//! Test-only pause points: with `SWIRL_PAUSE_AT` set, a run stops at one named moment, says so on
//! stderr (`swirl: paused at MOMENT`) and waits there forever, so that a test can kill it at that
//! exact moment however fast the machine is. Unset (the normal case) it costs one load per step.
//!
//! Moments (`SWIRL_PAUSE_AT=…`):
//! - `step:N`: step `N` integrated, before its snapshot is stored or its checkpoint written;
//! - `checkpoint:N`: the checkpoint of step `N` written (and the snapshots before it synced);
//! - `write:NAME`: the temporary of the output file `NAME` written and synced, not yet renamed;
//! - `finished`: every output written, before the run returns.
//!
//! Hand-written rather than the `fail` crate: its actions unwind or return (a kill must not run
//! destructors, which would flush buffered snapshots), and its compile-time feature cannot be
//! switched on for the binary that an integration test runs.

use std::sync::OnceLock;

/// The environment variable naming the moment.
pub(crate) const VAR: &str = "SWIRL_PAUSE_AT";

#[derive(Debug, PartialEq)]
enum Moment {
    Step(u64),
    Checkpoint(u64),
    Write(String),
    Finished,
}

fn parse(text: &str) -> Option<Moment> {
    let (kind, arg) = text.split_once(':').unwrap_or((text, ""));
    match kind {
        "step" => arg.parse().ok().map(Moment::Step),
        "checkpoint" => arg.parse().ok().map(Moment::Checkpoint),
        "write" if !arg.is_empty() => Some(Moment::Write(arg.to_string())),
        "finished" if arg.is_empty() => Some(Moment::Finished),
        _ => None,
    }
}

fn moment() -> Option<&'static Moment> {
    static AT: OnceLock<Option<Moment>> = OnceLock::new();
    AT.get_or_init(|| {
        let text = std::env::var(VAR).ok()?;
        let m = parse(&text);
        if m.is_none() {
            eprintln!(
                "swirl: ignoring {VAR}={text:?} (expected step:N, checkpoint:N, write:NAME or finished)"
            );
        }
        m
    })
    .as_ref()
}

fn hold(what: &str) -> ! {
    eprintln!("swirl: paused at {what}");
    loop {
        std::thread::park();
    }
}

/// An observer for the run loop that pauses once step `N` is integrated, before the other
/// observers see it (list it first); `None` unless the moment is a step.
pub(crate) fn step_observer() -> Option<StepPause> {
    match moment() {
        Some(&Moment::Step(n)) if n > 0 => Some(StepPause(n)),
        _ => None,
    }
}

/// See [`step_observer`].
pub(crate) struct StepPause(u64);

impl swirl_dynamics::Observer for StepPause {
    fn every(&self) -> u64 {
        self.0
    }
    fn wants_velocities(&self) -> bool {
        false
    }
    fn observe(&mut self, frame: &swirl_dynamics::Frame<'_>) -> Result<(), swirl_dynamics::Error> {
        if frame.step == self.0 {
            hold(&format!("step:{}", self.0));
        }
        Ok(())
    }
}

/// Pauses if the moment is the checkpoint of step `s` written.
pub(crate) fn at_checkpoint(s: u64) {
    if moment() == Some(&Moment::Checkpoint(s)) {
        hold(&format!("checkpoint:{s}"));
    }
}

/// Pauses if the moment is the temporary of `path`'s file written.
pub(crate) fn at_write(path: &std::path::Path) {
    if let Some(Moment::Write(name)) = moment()
        && path.file_name().is_some_and(|f| f == name.as_str())
    {
        hold(&format!("write:{name}"));
    }
}

/// Pauses if the moment is the run finished.
pub(crate) fn at_finish() {
    if moment() == Some(&Moment::Finished) {
        hold("finished");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moments_parse_and_bad_ones_do_not() {
        assert_eq!(parse("step:17"), Some(Moment::Step(17)));
        assert_eq!(parse("checkpoint:2000"), Some(Moment::Checkpoint(2000)));
        assert_eq!(
            parse("write:results.json"),
            Some(Moment::Write("results.json".into()))
        );
        assert_eq!(parse("finished"), Some(Moment::Finished));
        for bad in [
            "",
            "step",
            "step:",
            "step:-1",
            "write:",
            "finished:1",
            "stop:3",
        ] {
            assert_eq!(parse(bad), None, "{bad:?}");
        }
    }
}
