//! The floats of `results.json` both ways. JSON has no NaN nor infinity: a NaN (a value that
//! could not be measured) is written as `null`, and an infinity (a thermal run's persistence
//! time) as the string `"inf"` or `"-inf"`, so that it reads back as the infinity it was, not
//! as a missing value. Reading accepts a number, `null` (NaN) or one of those strings; every
//! finite value comes back to the bit (`serde_json`'s `float_roundtrip`).

use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// One float as JSON writes it: a number, `null` for NaN, `"inf"`/`"-inf"` for an infinity.
#[derive(Serialize)]
#[serde(untagged)]
enum Json<'a> {
    Number(f64),
    Infinite(&'a str),
    Missing,
}

impl Json<'_> {
    fn of(x: f64) -> Self {
        match x {
            x if x.is_finite() => Json::Number(x),
            f64::INFINITY => Json::Infinite("inf"),
            f64::NEG_INFINITY => Json::Infinite("-inf"),
            _ => Json::Missing,
        }
    }

    fn value<E: serde::de::Error>(self) -> Result<f64, E> {
        match self {
            Json::Number(x) => Ok(x),
            Json::Infinite("inf") => Ok(f64::INFINITY),
            Json::Infinite("-inf") => Ok(f64::NEG_INFINITY),
            Json::Infinite(s) => Err(E::custom(format!(
                "`{s}` is not a number (a float is a number, null, \"inf\" or \"-inf\")"
            ))),
            Json::Missing => Ok(f64::NAN),
        }
    }
}

/// An owned float read from JSON (the strings of [`Json`] borrowed from a `String`).
#[derive(Deserialize)]
#[serde(untagged)]
enum Owned {
    Number(f64),
    Text(String),
    Missing(()),
}

impl Owned {
    fn value<E: serde::de::Error>(self) -> Result<f64, E> {
        match self {
            Owned::Number(x) => Ok(x),
            Owned::Text(s) => Json::Infinite(&s).value(),
            Owned::Missing(_) => Ok(f64::NAN),
        }
    }
}

/// An `f64` that may be non-finite.
pub(crate) mod f64 {
    use super::*;

    pub(crate) fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
        Json::of(*x).serialize(s)
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Owned::deserialize(d)?.value()
    }
}

/// A list of `f64` whose entries may be non-finite.
pub(crate) mod vec {
    use super::*;

    pub(crate) fn serialize<S: Serializer>(v: &[f64], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(v.iter().map(|&x| Json::of(x)))
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        let v = Vec::<Owned>::deserialize(d)?;
        v.into_iter().map(Owned::value).collect()
    }
}

/// Named columns `(header, values)` whose values may be non-finite.
pub(crate) mod columns {
    use super::*;

    pub(crate) fn serialize<S: Serializer>(
        v: &[(String, Vec<f64>)],
        s: S,
    ) -> Result<S::Ok, S::Error> {
        s.collect_seq(
            v.iter()
                .map(|(h, c)| (h, c.iter().map(|&x| Json::of(x)).collect::<Vec<_>>())),
        )
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(
        d: D,
    ) -> Result<Vec<(String, Vec<f64>)>, D::Error> {
        let v = Vec::<(String, Vec<Owned>)>::deserialize(d)?;
        v.into_iter()
            .map(|(h, c)| {
                Ok((
                    h,
                    c.into_iter().map(Owned::value).collect::<Result<_, _>>()?,
                ))
            })
            .collect()
    }
}

/// A pair `[a, b]` whose entries may be non-finite.
pub(crate) mod pair {
    use super::*;

    pub(crate) fn serialize<S: Serializer>(v: &[f64; 2], s: S) -> Result<S::Ok, S::Error> {
        [Json::of(v[0]), Json::of(v[1])].serialize(s)
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 2], D::Error> {
        let [a, b] = <[Owned; 2]>::deserialize(d)?;
        Ok([a.value()?, b.value()?])
    }
}

#[cfg(test)]
mod tests {
    #[derive(serde::Serialize, serde::Deserialize, PartialEq, Debug)]
    struct Row {
        #[serde(with = "super::vec")]
        v: Vec<f64>,
    }

    /// Each non-finite value written as JSON says it, and comes back as itself; a finite value
    /// comes back to the bit; an unknown string is an error naming it.
    #[test]
    fn infinities_and_nan_survive_json() {
        let row = Row {
            v: vec![f64::INFINITY, f64::NEG_INFINITY, f64::NAN, 0.1 + 0.2, -0.0],
        };
        let text = serde_json::to_string(&row).unwrap();
        assert_eq!(
            text,
            r#"{"v":["inf","-inf",null,0.30000000000000004,-0.0]}"#
        );
        let back: Row = serde_json::from_str(&text).unwrap();
        assert_eq!(back.v[0], f64::INFINITY);
        assert_eq!(back.v[1], f64::NEG_INFINITY);
        assert!(back.v[2].is_nan());
        assert_eq!(back.v[3].to_bits(), (0.1f64 + 0.2).to_bits());
        assert_eq!(back.v[4].to_bits(), (-0.0f64).to_bits());
        let err = serde_json::from_str::<Row>(r#"{"v":["infinity"]}"#).unwrap_err();
        assert!(
            err.to_string().contains("`infinity` is not a number"),
            "{err}"
        );
    }
}
