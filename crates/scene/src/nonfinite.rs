//! Reading back the floats of `results.json`: JSON has no NaN nor infinity, so `serde_json`
//! writes a non-finite `f64` as `null`; these read `null` back as NaN (an infinity, such as a
//! thermal run's persistence times, comes back as NaN too; every finite value comes back to the
//! bit, `serde_json`'s `float_roundtrip`).

use serde::{Deserialize, Deserializer};

/// An `f64` that may be `null` (read as NaN).
pub(crate) fn f64<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// A list of `f64` whose entries may be `null`.
pub(crate) fn vec<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    let v = Vec::<Option<f64>>::deserialize(d)?;
    Ok(v.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect())
}

/// Named columns `(header, values)` whose values may be `null`.
pub(crate) fn columns<'de, D: Deserializer<'de>>(
    d: D,
) -> Result<Vec<(String, Vec<f64>)>, D::Error> {
    let v = Vec::<(String, Vec<Option<f64>>)>::deserialize(d)?;
    Ok(v.into_iter()
        .map(|(h, c)| (h, c.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect()))
        .collect())
}

/// A pair `[a, b]` whose entries may be `null`.
pub(crate) fn pair<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 2], D::Error> {
    let [a, b] = <[Option<f64>; 2]>::deserialize(d)?;
    Ok([a.unwrap_or(f64::NAN), b.unwrap_or(f64::NAN)])
}
