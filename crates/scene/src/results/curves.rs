//! The curves a run writes as CSV and plots, named by their observable, with the predictions
//! drawn beside them.

use serde::{Deserialize, Serialize};

/// A measured curve with its standard errors and the predictions drawn beside it.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Curve {
    /// What the curve is, its key: one of the [`Observable`]s, or another named curve. Its
    /// name is the CSV's file stem and the plot's title (`velocity_structure`).
    pub name: CurveName,
    /// Axis labels with units.
    pub x_label: String,
    /// Axis labels with units.
    pub y_label: String,
    /// Abscissae.
    #[serde(with = "crate::nonfinite::vec")]
    pub x: Vec<f64>,
    /// Measured values.
    #[serde(with = "crate::nonfinite::vec")]
    pub y: Vec<f64>,
    /// Their standard errors (zero where not estimated, NaN where they cannot be).
    #[serde(with = "crate::nonfinite::vec")]
    pub se: Vec<f64>,
    /// Further measured columns `(header, values at x)`, e.g. counts and normalised forms.
    #[serde(with = "crate::nonfinite::columns")]
    pub columns: Vec<(String, Vec<f64>)>,
    /// What each column means and its units, and how it was measured: the CSV's `# ` header
    /// lines.
    pub notes: Vec<String>,
    /// Logarithmic `[x, y]` axes for the plot, as the field draws the curve (G(q) and the MSD
    /// log–log, the time correlations against log t); values ≤ 0 are left off a log axis.
    pub log_axes: [bool; 2],
    /// The predictions drawn beside the measured values.
    pub predictions: Vec<PredictedCurve>,
}

/// A prediction drawn beside a curve: which one it is (one of the scene's [`Prediction`]s, or
/// none for a fit's curve), its label (the CSV header and the legend, with its inputs, e.g.
/// `continuum (q_m = 2π/a; B = 2.581, μ = 0.993 from D(q))`) and its values at the curve's `x`.
/// Written in `results.json` as `[label, values]`; read back, a label that is a
/// [`Prediction::label`], alone or followed by its inputs in parentheses, is that prediction.
#[derive(Debug, Clone, PartialEq)]
pub struct PredictedCurve {
    /// Which prediction it is, if one of the scene's.
    pub kind: Option<Prediction>,
    /// The label.
    pub label: String,
    /// The values at the curve's `x`.
    pub values: Vec<f64>,
}

impl PredictedCurve {
    /// `kind`'s values, labelled with its [`Prediction::label`] and, if not empty, its
    /// `inputs` in parentheses.
    pub fn of(kind: Prediction, inputs: &str, values: Vec<f64>) -> Self {
        let label = match inputs {
            "" => kind.label().to_string(),
            _ => format!("{} ({inputs})", kind.label()),
        };
        Self {
            kind: Some(kind),
            label,
            values,
        }
    }

    /// A curve that is none of the scene's predictions (a fit, a reference line).
    pub fn other(label: impl Into<String>, values: Vec<f64>) -> Self {
        Self {
            kind: None,
            label: label.into(),
            values,
        }
    }
}

impl Serialize for PredictedCurve {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        (&self.label, &self.values).serialize(s)
    }
}

impl<'de> Deserialize<'de> for PredictedCurve {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let (label, values) = <(String, Vec<Option<f64>>)>::deserialize(d)?;
        let kind = [Prediction::Modes, Prediction::Continuum]
            .into_iter()
            .find(|p| {
                let l = p.label();
                label == l || label.strip_prefix(l).is_some_and(|r| r.starts_with(" ("))
            });
        Ok(Self {
            kind,
            label,
            values: values.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect(),
        })
    }
}

impl Curve {
    /// The values of `prediction` at `x`, if the curve carries it.
    pub fn prediction(&self, prediction: Prediction) -> Option<&[f64]> {
        self.predictions
            .iter()
            .find(|p| p.kind == Some(prediction))
            .map(|p| p.values.as_slice())
    }
}

/// What a curve is: one of the [`Observable`]s (wherever it was measured: a scene's run, a
/// trajectory's analysis, a PIV series), or another curve named by its file stem (a PIV
/// series' mean speed, a D(q) panel). Written in `results.json` as its name; a name that is an
/// [`Observable::name`] is that observable.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum CurveName {
    /// One of the observables.
    Observable(Observable),
    /// Any other curve, by its file stem.
    Other(String),
}

impl CurveName {
    /// The name: the CSV's file stem and the plot's title.
    pub fn as_str(&self) -> &str {
        match self {
            Self::Observable(o) => o.name(),
            Self::Other(s) => s,
        }
    }

    /// The observable the curve is, if it is one.
    pub fn observable(&self) -> Option<Observable> {
        match self {
            Self::Observable(o) => Some(*o),
            Self::Other(_) => None,
        }
    }
}

impl Default for CurveName {
    fn default() -> Self {
        Self::Other(String::new())
    }
}

impl From<Observable> for CurveName {
    fn from(o: Observable) -> Self {
        Self::Observable(o)
    }
}

impl From<&str> for CurveName {
    /// The observable named `name` ([`Observable::name`]), else another curve.
    fn from(name: &str) -> Self {
        match Observable::ALL.into_iter().find(|o| o.name() == name) {
            Some(o) => Self::Observable(o),
            None => Self::Other(name.to_string()),
        }
    }
}

impl From<String> for CurveName {
    fn from(name: String) -> Self {
        Self::from(name.as_str())
    }
}

impl std::fmt::Display for CurveName {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl Serialize for CurveName {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.as_str())
    }
}

impl<'de> Deserialize<'de> for CurveName {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Ok(Self::from(String::deserialize(d)?))
    }
}

/// The trajectory observables a scene can ask for, each one curve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Observable {
    /// `G(q)`, radially averaged over the q-lattice's shells.
    VelocityStructure,
    /// `C_vv(r)`.
    VelocityCorrelation,
    /// `⟨v(t)·v(0)⟩`.
    VelocityAutocorrelation,
    /// `F_s(q, t)`.
    SelfIntermediateScattering,
    /// `⟨|Δr(t)|²⟩`.
    MeanSquareDisplacement,
    /// The distribution of `|v|/√⟨|v|²⟩`.
    SpeedDistribution,
}

impl Observable {
    /// Every observable, in the order scenes and the command line list them.
    pub const ALL: [Observable; 6] = [
        Self::VelocityStructure,
        Self::VelocityCorrelation,
        Self::VelocityAutocorrelation,
        Self::SelfIntermediateScattering,
        Self::MeanSquareDisplacement,
        Self::SpeedDistribution,
    ];

    /// The short name the command line uses (`swirl analyse --observables gq,cvv,…`).
    pub fn short_name(self) -> &'static str {
        match self {
            Self::VelocityStructure => "gq",
            Self::VelocityCorrelation => "cvv",
            Self::VelocityAutocorrelation => "autocorr",
            Self::SelfIntermediateScattering => "fs",
            Self::MeanSquareDisplacement => "msd",
            Self::SpeedDistribution => "speed",
        }
    }

    /// The observable of a short name ([`Observable::short_name`]) or of a scene key
    /// ([`Observable::name`]).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL
            .into_iter()
            .find(|o| o.short_name() == name || o.name() == name)
    }

    /// The scene key, the CSV file stem and the curve's name.
    pub fn name(self) -> &'static str {
        match self {
            Self::VelocityStructure => "velocity_structure",
            Self::VelocityCorrelation => "velocity_correlation",
            Self::VelocityAutocorrelation => "velocity_autocorrelation",
            Self::SelfIntermediateScattering => "self_intermediate_scattering",
            Self::MeanSquareDisplacement => "mean_square_displacement",
            Self::SpeedDistribution => "speed_distribution",
        }
    }
}

/// The predictions a scene draws beside its curves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Prediction {
    /// The normal-mode prediction (`G(q)`), for the chain the run integrates.
    Modes,
    /// The continuum theory with the packing's own `B`, `μ` and the paper's cut-off `2π/a`.
    Continuum,
}

impl Prediction {
    /// The label in CSV headers, plot legends and `results.json`.
    pub fn label(self) -> &'static str {
        match self {
            Self::Modes => "modes",
            Self::Continuum => "continuum",
        }
    }
}
