//! The error of every text reader: the file, the line and what is wrong.

/// A malformed file (a configuration, a trajectory, a frame): the file, the line and what is
/// wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}{}: {what}", at_line(*.line))]
pub struct ConfigError {
    /// The file.
    pub file: String,
    /// The line (1-based; 0 for the file as a whole).
    pub line: usize,
    /// What is wrong and how to fix it.
    pub what: String,
}

/// `, line N`, or nothing for the file as a whole (line 0: a binary file has no lines).
fn at_line(line: usize) -> String {
    match line {
        0 => String::new(),
        n => format!(", line {n}"),
    }
}

/// A [`ConfigError`] at `line` of `file`.
pub(crate) fn err(file: &str, line: usize, what: impl Into<String>) -> ConfigError {
    ConfigError {
        file: file.to_string(),
        line,
        what: what.into(),
    }
}

/// The number `tok` on `line` (finite, at most 1e15 in magnitude), named `what` in an error.
pub(crate) fn num(tok: &str, file: &str, line: usize, what: &str) -> Result<f64, ConfigError> {
    let x: f64 = tok
        .parse()
        .map_err(|_| err(file, line, format!("{what}: '{tok}' is not a number")))?;
    if !x.is_finite() || x.abs() > 1e15 {
        return Err(err(
            file,
            line,
            format!("{what} = {tok} is not finite (or beyond 1e15)"),
        ));
    }
    Ok(x)
}
