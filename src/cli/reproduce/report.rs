//! The report of `swirl reproduce`: for every value or claim the paper states, the paper's value
//! (a constant with its citation) or the prediction it is set against, swirl's value with its
//! standard error, and a verdict computed from them — never typed in.

use serde::Serialize;

/// The paper.
pub(crate) const PAPER: &str =
    "Henkes, Kostanjevec, Collinson, Sknepnek, Bertin, Nat. Commun. 11, 1405 (2020)";

/// A value the paper states, with where it says so.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub(crate) struct Stated {
    pub value: f64,
    pub standard_error: f64,
    pub source: &'static str,
}

/// The soft disks' bulk modulus (per cell, force·length), φ = 1, 30 % polydispersity.
pub(crate) const PAPER_BULK: Stated = Stated {
    value: 1.684,
    standard_error: 0.008,
    source: "soft disks, φ = 1, 30 % polydispersity",
};
/// The soft disks' shear modulus (per cell, force·length).
pub(crate) const PAPER_SHEAR: Stated = Stated {
    value: 0.510,
    standard_error: 0.004,
    source: "soft disks, φ = 1, 30 % polydispersity",
};
/// The modulus ratio the paper fits its experiments with.
pub(crate) const PAPER_RATIO: Stated = Stated {
    value: 4.3,
    standard_error: 0.0,
    source: "the ratio its experimental fits use",
};

/// The experiment's transverse correlation length (µm), from the G(q) fit with (B+μ)/μ = 4.3.
pub(crate) const PAPER_XI_T: Stated = Stated {
    value: 100.0,
    standard_error: 0.0,
    source: "ξ_T ≈ 100 µm for the MDCK monolayer (G(q) fit, (B+μ)/μ = 4.3)",
};
/// The experiment's ratio of self-propulsion speed to measured rms speed.
pub(crate) const PAPER_SPEED_RATIO: Stated = Stated {
    value: 10.0,
    standard_error: 0.0,
    source: "v0/v̄ ≈ 10 for the MDCK monolayer",
};
/// The persistence time of the model runs matched to the experiment (h).
pub(crate) const PAPER_TAU: Stated = Stated {
    value: 2.5,
    standard_error: 0.0,
    source: "matched model τ ≈ 2.5 h (ν = 0.8 /h)",
};

/// How far apart two values may be and still agree.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum Tolerance {
    /// Statistical: `|a − b| ≤ k sqrt(se_a² + se_b²)`.
    Sigmas(f64),
    /// A model's accuracy, not statistics: `|a/b − 1| ≤ r`.
    Relative(f64),
    /// A count of exceptions to a qualitative claim: `a ≤ k`.
    AtMost(f64),
}

/// The verdict of one row.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum Verdict {
    Agrees,
    Differs,
    NotComparable,
}

impl Verdict {
    fn word(self) -> &'static str {
        match self {
            Verdict::Agrees => "agrees",
            Verdict::Differs => "differs",
            Verdict::NotComparable => "not comparable",
        }
    }
}

/// A value with its standard error; or a count `value` of `of` cases.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub(crate) struct Value {
    pub value: f64,
    pub standard_error: f64,
    /// For a count: of how many cases (printed "k of n").
    #[serde(skip_serializing_if = "Option::is_none")]
    pub of: Option<usize>,
}

impl Value {
    pub(crate) fn new(value: f64, standard_error: f64) -> Self {
        Self {
            value,
            standard_error,
            of: None,
        }
    }

    /// `k` of `n` cases, exact.
    pub(crate) fn count(k: usize, n: usize) -> Self {
        Self {
            value: k as f64,
            standard_error: 0.0,
            of: Some(n),
        }
    }
}

/// One row: `swirl` against `reference` (the paper's value or a prediction), the tolerance, the
/// verdict, and, where they differ, the measured reason.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct Row {
    pub claim: String,
    pub reference: Value,
    /// Where the reference comes from (the paper, with its statement; or which prediction).
    pub reference_source: String,
    pub swirl: Option<Value>,
    pub tolerance: Tolerance,
    pub verdict: Verdict,
    /// Why they differ, measured (empty when they agree).
    pub reason: String,
}

/// The verdict of `swirl` against `reference` under `tolerance`; no value, or a non-finite one,
/// is not comparable. Under a model tolerance `r` the statistics must be able to decide: the
/// relative difference `d` and its standard error `s` agree when `|d| ≤ r` and `3s ≤ r`, differ
/// when `|d| − 3s > r`, and are not comparable otherwise (the run is too short to tell).
pub(crate) fn verdict(swirl: Option<Value>, reference: Value, tolerance: Tolerance) -> Verdict {
    let Some(s) = swirl.filter(|s| s.value.is_finite() && reference.value.is_finite()) else {
        return Verdict::NotComparable;
    };
    match tolerance {
        Tolerance::Sigmas(k) => {
            let se = (s.standard_error.powi(2) + reference.standard_error.powi(2)).sqrt();
            match (s.value - reference.value).abs() <= k * se {
                true => Verdict::Agrees,
                false => Verdict::Differs,
            }
        }
        Tolerance::AtMost(k) => match s.value <= k {
            true => Verdict::Agrees,
            false => Verdict::Differs,
        },
        Tolerance::Relative(r) => {
            let d = (s.value / reference.value - 1.0).abs();
            let se = relative_se(s, reference);
            if d <= r && 3.0 * se <= r {
                Verdict::Agrees
            } else if d - 3.0 * se > r {
                Verdict::Differs
            } else {
                Verdict::NotComparable
            }
        }
    }
}

/// The standard error of `swirl/reference`, relative (independent errors).
fn relative_se(s: Value, reference: Value) -> f64 {
    ((s.standard_error / s.value).powi(2) + (reference.standard_error / reference.value).powi(2))
        .sqrt()
        * (s.value / reference.value).abs()
}

impl Row {
    /// A row with its verdict computed; `reason` is kept only when they differ.
    pub(crate) fn new(
        claim: impl Into<String>,
        (reference, reference_source): (Value, impl Into<String>),
        swirl: Option<Value>,
        tolerance: Tolerance,
        reason: impl Into<String>,
    ) -> Self {
        let verdict = verdict(swirl, reference, tolerance);
        let reason = match (verdict, swirl, tolerance) {
            (Verdict::Agrees, _, _) => String::new(),
            (Verdict::NotComparable, Some(s), Tolerance::Relative(r)) => format!(
                "the statistics cannot decide: {:+.1} % ± {:.1} % (SE) against a {:.0} % tolerance; a longer run can",
                100.0 * (s.value / reference.value - 1.0),
                100.0 * relative_se(s, reference),
                100.0 * r
            ),
            (Verdict::NotComparable, _, _) => "no finite value to compare".into(),
            (Verdict::Differs, _, _) => reason.into(),
        };
        Self {
            claim: claim.into(),
            reference,
            reference_source: reference_source.into(),
            swirl,
            tolerance,
            verdict,
            reason,
        }
    }

    /// A row against one of the paper's stated values.
    pub(crate) fn paper(
        claim: impl Into<String>,
        stated: Stated,
        swirl: Option<Value>,
        tolerance: Tolerance,
        reason: impl Into<String>,
    ) -> Self {
        let reference = Value::new(stated.value, stated.standard_error);
        let source = format!("the paper: {}", stated.source);
        Self::new(claim, (reference, source), swirl, tolerance, reason)
    }
}

/// One figure's part of the report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct Section {
    pub figure: &'static str,
    pub title: &'static str,
    /// What was run (sizes, durations), in a sentence or two.
    pub protocol: String,
    pub rows: Vec<Row>,
    /// The panels written (SVG and CSV file names).
    pub files: Vec<String>,
    /// Further findings, measured, one per line.
    pub notes: Vec<String>,
}

fn value(v: &Option<Value>) -> String {
    v.map_or("—".into(), value_text)
}

/// A row's value as [`crate::cli::report::value_with_error`] writes it.
pub(crate) fn value_text(v: Value) -> String {
    match v.of {
        Some(n) => format!("{} of {n}", v.value),
        None => crate::cli::report::value_with_error(v.value, v.standard_error),
    }
}

fn tolerance(t: Tolerance) -> String {
    match t {
        Tolerance::Sigmas(k) => format!("{k} SE"),
        Tolerance::Relative(r) => format!("{:.0} % (model)", 100.0 * r),
        Tolerance::AtMost(k) => format!("at most {k}"),
    }
}

/// The Markdown of one section.
pub(crate) fn markdown(s: &Section) -> String {
    let mut md = format!(
        "\n## {} — {}\n\n{}\n\n| claim | reference | swirl | tolerance | verdict | reason |\n|---|---|---|---|---|---|\n",
        s.figure, s.title, s.protocol
    );
    for r in &s.rows {
        md.push_str(&format!(
            "| {} | {} ({}) | {} | {} | **{}** | {} |\n",
            r.claim,
            value(&Some(r.reference)),
            r.reference_source,
            value(&r.swirl),
            tolerance(r.tolerance),
            r.verdict.word(),
            r.reason
        ));
    }
    for n in &s.notes {
        md.push_str(&format!("\n- {n}"));
    }
    if !s.files.is_empty() {
        md.push_str(&format!("\n\nPanels: {}.\n", s.files.join(", ")));
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Values written by hand the way a paper prints them: the SE to two significant digits,
    /// the value to the same decimal, no `± 0.0000` for an exact value, and an SE that
    /// could not be estimated said as unknown.
    #[test]
    fn values_print_with_their_errors_to_two_significant_digits() {
        let t = |v, se| value_text(Value::new(v, se));
        assert_eq!(t(0.0579, 0.0013), "0.0579 ± 0.0013");
        assert_eq!(t(0.989, 0.004), "0.9890 ± 0.0040");
        assert_eq!(t(3.6031, 0.01), "3.603 ± 0.010");
        assert_eq!(t(0.0556, 0.0), "0.05560");
        assert_eq!(t(2.5, 0.0), "2.500");
        assert_eq!(t(5.63e-6, 1.0e-8), "(5.630 ± 0.010)e-6");
        assert_eq!(t(3.957e-5, 0.0), "3.957e-5");
        assert_eq!(t(1234.6, 56.0), "1235 ± 56");
        assert_eq!(t(0.0, 0.0), "0.000");
        assert_eq!(t(0.0579, f64::NAN), "0.05790 (SE unknown)");
        assert_eq!(t(5.63e-6, f64::INFINITY), "5.630e-6 (SE unknown)");
        assert_eq!(value_text(Value::count(0, 24)), "0 of 24");
        assert_eq!(value_text(Value::count(11, 25)), "11 of 25");
    }

    /// A prediction that agrees, and the same prediction with a planted 5 % error: the verdict
    /// changes under a model tolerance of 2 % and under a 3-SE statistical one.
    #[test]
    fn a_planted_five_percent_error_changes_the_verdict() {
        // Statistical: against the paper's μ = 0.510 ± 0.004 within 3 SE, then 5 % off.
        let reference = Value::new(0.510, 0.004);
        let good = Some(Value::new(0.512, 0.003));
        let planted = Some(Value::new(0.512 * 1.05, 0.003));
        let tol = Tolerance::Sigmas(3.0);
        assert_eq!(verdict(good, reference, tol), Verdict::Agrees);
        assert_eq!(verdict(planted, reference, tol), Verdict::Differs);
        // A model tolerance of 2 % against an exact prediction, measured to ±0.2 %.
        let (exact, tol) = (Value::new(1.0, 0.0), Tolerance::Relative(0.02));
        let good_model = Some(Value::new(1.004, 0.002));
        let planted_model = Some(Value::new(1.004 * 1.05, 0.002));
        assert_eq!(verdict(good_model, exact, tol), Verdict::Agrees);
        assert_eq!(verdict(planted_model, exact, tol), Verdict::Differs);
        assert_eq!(
            verdict(None, reference, Tolerance::Sigmas(3.0)),
            Verdict::NotComparable
        );
        // A 5 % deviation measured to ±4 % cannot be judged against a 10 % model tolerance; to
        // ±1 % it agrees; 25 % ± 3 % differs.
        let tol = Tolerance::Relative(0.10);
        let at =
            |d: f64, se: f64| verdict(Some(Value::new(1.0 + d, se)), Value::new(1.0, 0.0), tol);
        assert_eq!(at(0.05, 0.04), Verdict::NotComparable);
        assert_eq!(at(0.05, 0.01), Verdict::Agrees);
        assert_eq!(at(0.25, 0.03), Verdict::Differs);
        let row = Row::paper("μ", PAPER_SHEAR, planted, Tolerance::Sigmas(3.0), "planted");
        assert_eq!(
            (row.verdict, row.reason.as_str()),
            (Verdict::Differs, "planted")
        );
        let row = Row::paper("μ", PAPER_SHEAR, good, Tolerance::Sigmas(3.0), "unused");
        assert_eq!((row.verdict, row.reason.as_str()), (Verdict::Agrees, ""));
    }
}
