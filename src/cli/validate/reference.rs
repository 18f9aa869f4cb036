//! The 20-digit continuum reference values (a copy of the continuum crate's test data, kept
//! beside this file so that the package builds on its own; a test holds the two copies equal),
//! as parameter sets and expected values.

use crate::cli::CliError;
use swirl_continuum::{ActiveNoise, Cutoff, Elastic};

const JSON: &str = include_str!("continuum.json");

fn num(v: &serde_json::Value) -> Result<f64, CliError> {
    v.as_str()
        .ok_or("reference number is not a string")?
        .parse()
        .map_err(|e| CliError::Result(format!("reference number: {e}")))
}

/// `(solid, t, ⟨v(t)·v(0)⟩)` for every velocity-autocorrelation reference value.
pub fn autocorrelation_cases() -> Result<Vec<(Elastic, f64, f64)>, CliError> {
    let root: serde_json::Value = serde_json::from_str(JSON)?;
    let mut out = Vec::new();
    for case in root["velocity_autocorrelation"]
        .as_array()
        .ok_or("no velocity_autocorrelation array")?
    {
        let noise = ActiveNoise::new(num(&case["zeta"])?, num(&case["v0"])?, num(&case["tau"])?)?;
        let p = Elastic::new(
            noise,
            num(&case["B"])?,
            num(&case["mu"])?,
            num(&case["a"])?,
            Cutoff::Value(num(&case["q_m"])?),
        )?;
        for v in case["values"].as_array().ok_or("no values")? {
            out.push((p, num(&v["t"])?, num(&v["value"])?));
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    /// This copy is the continuum crate's, byte for byte (when the workspace is there to compare).
    #[test]
    fn the_copy_is_the_continuum_crates() {
        let theirs = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/crates/continuum/tests/data/continuum.json"
        );
        match std::fs::read_to_string(theirs) {
            Ok(t) => assert_eq!(t, super::JSON),
            Err(_) => eprintln!("skipped: {theirs} is not here (a packaged crate)"),
        }
    }
}
