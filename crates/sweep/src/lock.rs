//! One copy of a run at a time: a lock file `.lock` in the run's folder holding the holder's
//! process id, host and Slurm job id (when it runs as a Slurm task), created exclusively; a lock
//! whose holder is gone — on this host no such process, on another host a Slurm job that `squeue`
//! no longer lists — is taken over, so a killed or requeued run never blocks its resumption.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::SweepError;

/// A held lock, released (its file removed) when dropped.
#[derive(Debug)]
pub(crate) struct RunLock {
    path: PathBuf,
}

fn host() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|h| h.trim().to_string())
        .unwrap_or_else(|_| "unknown".into())
}

/// Whether the Slurm job `id` is still listed by `squeue` (running, pending or completing);
/// without `squeue`, taken as alive.
fn slurm_job_alive(id: &str) -> bool {
    match std::process::Command::new("squeue")
        .args(["-h", "-j", id, "-o", "%T"])
        .output()
    {
        Ok(o) if o.status.success() => !String::from_utf8_lossy(&o.stdout).trim().is_empty(),
        // squeue refuses a job id it no longer knows: gone.
        Ok(_) => false,
        Err(_) => true,
    }
}

/// Whether the holder written in a lock file (`pid host [slurm-job]`) is alive: a process of
/// that id on this host (a zombie counts as gone); on another host, its Slurm job while
/// `squeue` lists it, or — with no job id to ask about — always.
fn holder_alive(text: &str) -> bool {
    let mut it = text.split_whitespace();
    let (Some(pid), Some(h)) = (it.next().and_then(|p| p.parse::<u32>().ok()), it.next()) else {
        return false; // unreadable: a holder killed while writing it
    };
    if h != host() {
        return it.next().is_none_or(slurm_job_alive);
    }
    match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
        // The state follows the command name in parentheses: Z is a zombie, X dead.
        Ok(stat) => !matches!(
            stat.rsplit(')')
                .next()
                .map(str::trim_start)
                .and_then(|s| s.chars().next()),
            Some('Z' | 'X')
        ),
        Err(_) => false,
    }
}

impl RunLock {
    /// Takes the lock of the run in `dir`: `None` when a live process holds it.
    pub(crate) fn acquire(dir: &Path) -> Result<Option<Self>, SweepError> {
        let path = dir.join(".lock");
        for _ in 0..3 {
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&path)
            {
                Ok(mut f) => {
                    let job = std::env::var("SLURM_JOB_ID").unwrap_or_default();
                    writeln!(f, "{} {} {job}", std::process::id(), host())
                        .map_err(|e| SweepError::io(&path, e))?;
                    return Ok(Some(Self { path }));
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let text = std::fs::read_to_string(&path).unwrap_or_default();
                    if holder_alive(&text) {
                        return Ok(None);
                    }
                    // A stale lock: moved aside under this process's name (so two takers cannot
                    // both remove a fresh one), then removed.
                    let aside = dir.join(format!(".lock.stale.{}", std::process::id()));
                    if std::fs::rename(&path, &aside).is_ok() {
                        let _ = std::fs::remove_file(&aside);
                    }
                }
                Err(e) => return Err(SweepError::io(&path, e)),
            }
        }
        Ok(None)
    }

    /// Whether a live process holds the lock of the run in `dir`.
    pub(crate) fn held(dir: &Path) -> bool {
        std::fs::read_to_string(dir.join(".lock")).is_ok_and(|t| holder_alive(&t))
    }
}

impl Drop for RunLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_dead_holder_does_not_keep_the_lock() {
        let d = std::env::temp_dir().join(format!("swirl-lock-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        let held = RunLock::acquire(&d).unwrap().expect("free");
        assert!(RunLock::held(&d));
        // This process holds it: a second taker is refused.
        assert!(RunLock::acquire(&d).unwrap().is_none());
        drop(held);
        assert!(!RunLock::held(&d));
        // A holder that has exited (a child reaped, so its pid is free) leaves a stale lock.
        let child = std::process::Command::new("true").spawn().unwrap();
        let pid = child.id();
        let mut child = child;
        child.wait().unwrap();
        std::fs::write(d.join(".lock"), format!("{pid} {}\n", host())).unwrap();
        assert!(!RunLock::held(&d));
        assert!(RunLock::acquire(&d).unwrap().is_some());
        // Another host's holder is taken as alive, unless its Slurm job is gone (a job id that
        // squeue does not know; without Slurm here, it cannot be asked and stays alive).
        std::fs::write(d.join(".lock"), "1 some-other-host\n").unwrap();
        assert!(RunLock::acquire(&d).unwrap().is_none());
        std::fs::write(d.join(".lock"), "1 some-other-host 999999999\n").unwrap();
        assert_eq!(RunLock::held(&d), !super::super::slurm::available());
        std::fs::remove_dir_all(&d).unwrap();
    }
}
