//! The range checks every section of a scene uses: each names the file, the key, the value and
//! what is allowed.

use crate::error::SceneError;

/// Range checks, each naming its key.
pub(crate) struct Checker<'a> {
    pub(crate) file: &'a str,
}

impl Checker<'_> {
    pub(crate) fn fail(
        &self,
        key: &str,
        value: impl std::fmt::Display,
        allowed: &str,
    ) -> SceneError {
        SceneError::Value {
            file: self.file.to_string(),
            key: key.to_string(),
            value: value.to_string(),
            allowed: allowed.to_string(),
        }
    }

    pub(crate) fn positive(&self, key: &str, x: f64) -> Result<(), SceneError> {
        if x.is_finite() && x > 0.0 {
            Ok(())
        } else {
            Err(self.fail(key, x, "must be finite and > 0"))
        }
    }

    pub(crate) fn non_negative(&self, key: &str, x: f64) -> Result<(), SceneError> {
        if x.is_finite() && x >= 0.0 {
            Ok(())
        } else {
            Err(self.fail(key, x, "must be finite and ≥ 0"))
        }
    }

    /// `x` finite and within `bounds` (both ends included), or an error saying `allowed`.
    pub(crate) fn range(
        &self,
        key: &str,
        x: f64,
        bounds: std::ops::RangeInclusive<f64>,
        allowed: &str,
    ) -> Result<(), SceneError> {
        if x.is_finite() && bounds.contains(&x) {
            Ok(())
        } else {
            Err(self.fail(key, x, allowed))
        }
    }

    /// A scene's `name`, which names its output folder `runs/NAME`: one path component that
    /// is not hidden (at most 200 bytes; no `/`, `\\`, control character or leading `.`).
    pub(crate) fn file_name(&self, key: &str, name: &str) -> Result<(), SceneError> {
        let bad = name.is_empty()
            || name.len() > 200
            || name.starts_with('.')
            || name
                .chars()
                .any(|ch| ch == '/' || ch == '\\' || ch.is_control());
        if bad {
            return Err(self.fail(
                key,
                format!("{name:?}"),
                "must be a file name, which names the output folder runs/NAME: not empty, at \
                 most 200 bytes, no '/', '\\', control character or leading '.'",
            ));
        }
        Ok(())
    }

    pub(crate) fn forbid<T>(&self, key: &str, x: &Option<T>, why: &str) -> Result<(), SceneError> {
        match x {
            Some(_) => Err(self.fail(key, "(set)", why)),
            None => Ok(()),
        }
    }
}

/// A TOML error's message with every line cut to 200 characters: the parser quotes the line it
/// stopped in, which may be megabytes long.
pub fn syntax_message(e: &toml::de::Error) -> String {
    const WIDTH: usize = 200;
    e.to_string()
        .lines()
        .map(|l| match l.char_indices().nth(WIDTH) {
            Some((at, _)) => format!("{}… ({} more bytes)", &l[..at], l.len() - at),
            None => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n")
}
