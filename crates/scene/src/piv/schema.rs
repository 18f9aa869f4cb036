//! A PIV scene as its file says it: the source of the fields, the fit's settings, the units.

use serde::{Deserialize, Serialize};

/// A synthetic field: continuum-shaped spectra `G_L ∝ 1/(1 + ξ_L²q²)`, `G_T ∝ 1/(1 + ξ_T²q²)` with
/// `ξ_L² = r ξ_T²`, independent frames.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Synthetic {
    /// Grid points along x.
    pub nx: usize,
    /// Grid points along y.
    pub ny: usize,
    /// Grid spacing (length unit).
    pub spacing: f64,
    /// Number of frames.
    pub frames: usize,
    /// Transverse correlation length `ξ_T` put in (length unit).
    pub xi_transverse: f64,
    /// Correlation time of successive frames (time unit): each frame is
    /// `ρ·previous + √(1 − ρ²)·fresh`, `ρ = e^{−Δt/t_c}`, which keeps G(q) and makes the
    /// autocorrelation `e^{−t/t_c}`. Default: independent frames.
    pub correlation_time: Option<f64>,
    /// The `(B+μ)/μ` the field is generated with (default: the fit's `modulus_ratio`), so that
    /// fits with other ratios can be run on the same frames.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub modulus_ratio: Option<f64>,
}

/// Where the fields come from, and their units.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PivSource {
    /// A generated field (give this, `csv` or `frames`).
    pub synthetic: Option<Synthetic>,
    /// A CSV file `frame,x,y,vx,vy` (relative to the scene file).
    pub csv: Option<String>,
    /// A folder of one file per frame (relative to the scene file), written by `format`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frames: Option<String>,
    /// The program that wrote `frames`: `imagej`, `pivlab` or `openpiv`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub format: Option<PivFormat>,
    /// Length of one pixel in the length unit (ImageJ and OpenPIV frames, which are in pixels
    /// and pixels per frame).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pixel_size: Option<f64>,
    /// Time between frames.
    pub frame_interval: f64,
    /// Length unit. A CSV whose header names its units (`x [µm]`, `vx [µm/h]`) is read in
    /// those; a unit given here must then agree with the header's. Without either, µm.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length_unit: Option<String>,
    /// Time unit, likewise (default h).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_unit: Option<String>,
    /// What a frame's vectors are (default: `displacement` for measured fields, as PIV measures
    /// them; `instantaneous` for a synthetic field, as it is generated). See [`PivVelocity`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity: Option<PivVelocity>,
}

/// What a frame's vectors are, which the autocorrelation model of the windowed τ fit follows
/// (physics §6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum PivVelocity {
    /// Displacements over one frame interval divided by it (PIV's, from the images at `t` and
    /// `t + Δ`): the model averages each mode's autocorrelation over the interval.
    Displacement,
    /// Instantaneous velocities (a simulation's, or a synthetic field's).
    Instantaneous,
}

impl PivVelocity {
    /// The name a scene file and `--velocity` use.
    pub fn name(self) -> &'static str {
        match self {
            Self::Displacement => "displacement",
            Self::Instantaneous => "instantaneous",
        }
    }
}

impl PivSource {
    /// The frames' velocity: as given, else instantaneous for a synthetic field and
    /// displacement for measured ones.
    pub fn velocity(&self) -> PivVelocity {
        self.velocity.unwrap_or(match self.synthetic {
            Some(_) => PivVelocity::Instantaneous,
            None => PivVelocity::Displacement,
        })
    }

    /// [`Self::velocity`] as the continuum's [`swirl_continuum::FrameVelocity`] over this
    /// source's frame interval.
    pub fn frame_velocity(&self) -> swirl_continuum::FrameVelocity {
        match self.velocity() {
            PivVelocity::Instantaneous => swirl_continuum::FrameVelocity::Instantaneous,
            PivVelocity::Displacement => swirl_continuum::FrameVelocity::Displacement {
                interval: self.frame_interval,
            },
        }
    }
}

/// Fit settings.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PivFit {
    /// `(B+μ)/μ` held fixed (default [`DEFAULT_MODULUS_RATIO`], the paper's).
    #[serde(default = "ratio")]
    pub modulus_ratio: f64,
    /// Microscopic length `a` (default: the grid spacing, with the mode-count cut-off `2√π/a`).
    pub cell_size: Option<f64>,
    /// Largest lag of the autocorrelation fit, in frames (default a tenth of the frames).
    pub max_lag: Option<usize>,
    /// Blocks of frames for the standard errors and the jackknife (default: from the data,
    /// each block at least three of the field's correlation times and the longest lag long; see
    /// [`crate::BlockChoice`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub blocks: Option<usize>,
    /// Side of the PIV interrogation window (length unit; default: from `overlap` and the grid
    /// for a CSV source, none — vectors sampled at the grid points — for a synthetic one).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub window: Option<f64>,
    /// Fraction by which neighbouring windows overlap (default [`DEFAULT_OVERLAP`]): the
    /// window's side is `spacing/(1 − overlap)` unless `window` is given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub overlap: Option<f64>,
    /// Largest |q| of the windowed fit (1/length; default where the window's |W|² falls to ½).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub q_max: Option<f64>,
    /// Area per cell (length², e.g. 380 µm²): with it, the windowed fit's amplitude gives v0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cell_area: Option<f64>,
}

/// `(B+μ)/μ` held in the fits when a scene or the command line gives none: the paper's
/// soft-disk value.
pub const DEFAULT_MODULUS_RATIO: f64 = 4.3;

/// Overlap of neighbouring PIV windows when none is given (window side = spacing/(1 − overlap)),
/// the usual 50 % of PIV software.
pub const DEFAULT_OVERLAP: f64 = 0.5;

fn ratio() -> f64 {
    DEFAULT_MODULUS_RATIO
}

/// A PIV scene.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PivScene {
    /// Name.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Seed of the synthetic generator.
    #[serde(default)]
    pub seed: u64,
    /// The data.
    pub piv: PivSource,
    /// The fit.
    pub fit: PivFit,
}

/// The program that wrote a folder of per-frame PIV files.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum PivFormat {
    /// ImageJ's iterative PIV plugin: `x y ux uy …` in pixels and pixels per frame; needs
    /// `pixel_size`.
    Imagej,
    /// PIVlab's ASCII export with its header (`x [m]`, `u [m/s]`): units converted from the
    /// header's.
    Pivlab,
    /// OpenPIV's `tools.save` output (`# x y u v flags mask`), read as pixels and pixels per
    /// frame (its default `dt = 1`); needs `pixel_size`.
    Openpiv,
}

impl PivFormat {
    /// The name a scene file and `--format` use.
    pub fn name(self) -> &'static str {
        match self {
            Self::Imagej => "imagej",
            Self::Pivlab => "pivlab",
            Self::Openpiv => "openpiv",
        }
    }
}
