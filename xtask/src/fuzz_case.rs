//! What every fuzzing run shares: a reader under test and the row of counts it reports.

use serde::Serialize;

/// One reader: its name, a valid file, the file name it is given, and the call.
pub(crate) struct Reader {
    pub(crate) name: &'static str,
    pub(crate) valid: &'static str,
    pub(crate) file: &'static str,
    pub(crate) read: fn(&str, &str) -> Result<(), String>,
}

#[derive(Serialize)]
pub(crate) struct Row {
    pub(crate) reader: &'static str,
    pub(crate) cases: u64,
    pub(crate) accepted: u64,
    pub(crate) rejected: u64,
    pub(crate) panics: u64,
    pub(crate) unnamed_rejections: u64,
    pub(crate) example_panic: Option<String>,
    pub(crate) example_unnamed: Option<String>,
}

impl Row {
    pub(crate) fn new(reader: &'static str) -> Self {
        Self {
            reader,
            cases: 0,
            accepted: 0,
            rejected: 0,
            panics: 0,
            unnamed_rejections: 0,
            example_panic: None,
            example_unnamed: None,
        }
    }
}
