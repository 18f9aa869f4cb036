//! The crates' optional features: the result types with `serde` written and read back to the
//! same bits (serde_json with `float_roundtrip`), under the field names their docs give.

use swirl::analysis::{Relaxation, TimeCorrelation};
use swirl::continuum::fits::{Fit, StructureFit};
use swirl::modes::Moduli;

fn round_trip<T: serde::Serialize + serde::de::DeserializeOwned>(x: &T) -> (T, String) {
    let json = serde_json::to_string(x).unwrap();
    (serde_json::from_str(&json).unwrap(), json)
}

#[test]
fn result_types_round_trip_through_json() {
    let m = Moduli {
        bulk: 1.0 / 3.0,
        bulk_se: 1e-300,
        shear: 0.1 + 0.2,
        shear_se: f64::MIN_POSITIVE,
        shells: 7,
    };
    let (back, json) = round_trip(&m);
    assert_eq!(back, m);
    assert_eq!(back.bulk.to_bits(), m.bulk.to_bits());
    assert!(
        json.contains("\"shear_se\":") && json.contains("\"shells\":7"),
        "{json}"
    );
    let f = StructureFit {
        xi_transverse: Fit {
            value: std::f64::consts::PI,
            standard_error: 2.0f64.sqrt(),
            interval: [1e-17, 9.87654321e15],
            reduced_chi_squared: 1.0 - f64::EPSILON,
            points: 12,
        },
        speed_ratio: 4.3,
    };
    assert_eq!(round_trip(&f).0, f);
    let t = TimeCorrelation {
        lag: vec![0.0, 0.5],
        value: vec![1.0, 2.0 / 3.0],
        standard_error: vec![0.0, 1e-9],
        blocks: vec![10, 9],
        origins: vec![100, 99],
        cells: 3,
    };
    assert_eq!(round_trip(&t).0, t);
    let (r, json) = round_trip(&Relaxation::AtLeast(12.5));
    assert_eq!(
        (r, json.as_str()),
        (Relaxation::AtLeast(12.5), "{\"AtLeast\":12.5}")
    );
}
