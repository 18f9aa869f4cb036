//! The 20-digit continuum reference values (a copy of `shared/reference/continuum.json` kept in
//! the continuum crate's test data), as parameter sets and expected values.

use swirl_continuum::{ActiveNoise, Cutoff, Elastic};

const JSON: &str = include_str!("../../../crates/continuum/tests/data/continuum.json");

fn num(v: &serde_json::Value) -> Result<f64, String> {
    v.as_str()
        .ok_or("reference number is not a string")?
        .parse()
        .map_err(|e| format!("reference number: {e}"))
}

/// `(solid, t, ⟨v(t)·v(0)⟩)` for every velocity-autocorrelation reference value.
pub fn autocorrelation_cases() -> Result<Vec<(Elastic, f64, f64)>, String> {
    let root: serde_json::Value = serde_json::from_str(JSON).map_err(|e| e.to_string())?;
    let mut out = Vec::new();
    for case in root["velocity_autocorrelation"]
        .as_array()
        .ok_or("no velocity_autocorrelation array")?
    {
        let noise = ActiveNoise::new(num(&case["zeta"])?, num(&case["v0"])?, num(&case["tau"])?)
            .map_err(|e| e.to_string())?;
        let p = Elastic::new(
            noise,
            num(&case["B"])?,
            num(&case["mu"])?,
            num(&case["a"])?,
            Cutoff::Value(num(&case["q_m"])?),
        )
        .map_err(|e| e.to_string())?;
        for v in case["values"].as_array().ok_or("no values")? {
            out.push((p, num(&v["t"])?, num(&v["value"])?));
        }
    }
    Ok(out)
}
