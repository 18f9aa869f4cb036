//! The flags of `swirl experiment`.

use crate::cli::CliError;
use std::path::PathBuf;

use crate::scene::{DEFAULT_MODULUS_RATIO, MatchedKind, PivFormat, PivVelocity};

/// `swirl experiment PIV.csv… --frame-interval T`: each series' curves and fits in
/// `OUT/STEM/`, and `OUT/report.md` (default `OUT = runs/experiment`).
#[derive(Debug, clap::Args)]
#[command(
    after_help = "Exit codes: 0 when every series' windowed fits (ξ_T, τ, and v0 with \
--cell-area) were made; 1 when one of them failed (named in the report; the measured curves are \
written all the same); 2 for bad input (a file, a flag or a value out of range), before \
anything is written. The paper's single-parameter reference fit failing is reported, never an \
error."
)]
pub struct ExperimentArgs {
    /// PIV series, one per experiment: a CSV file (`frame,x,y,vx,vy`, units in the header as
    /// `x [µm]`, `vx [µm/h]`), or a folder of one file per frame written by `--format`.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Time between frames, in the series' time unit (the paper's: 1/6 h).
    #[arg(long, visible_alias = "frame", value_name = "T")]
    pub frame_interval: f64,
    /// The program that wrote the folders of per-frame files: imagej, pivlab or openpiv.
    #[arg(long, value_parser = format_name, value_name = "PROGRAM")]
    pub format: Option<PivFormat>,
    /// Length of one pixel (µm unless --length-unit says otherwise), for ImageJ and OpenPIV
    /// frames, which are in pixels and pixels per frame.
    #[arg(long, visible_alias = "pixel", value_name = "L")]
    pub pixel_size: Option<f64>,
    /// Length unit of pixel-based frames and of CSVs without units in their header (default µm).
    #[arg(long, value_name = "UNIT")]
    pub length_unit: Option<String>,
    /// Time unit of the frame interval for pixel-based frames and unit-less CSVs (default h).
    #[arg(long, value_name = "UNIT")]
    pub time_unit: Option<String>,
    /// `(B+μ)/μ` held in the fits (the paper's soft-disk value 4.3).
    #[arg(long, default_value_t = DEFAULT_MODULUS_RATIO, value_name = "R")]
    pub modulus_ratio: f64,
    /// Side of the PIV interrogation window (length; default: from the overlap and the grid).
    #[arg(long, value_name = "W", conflicts_with = "overlap")]
    pub window: Option<f64>,
    /// Overlap of neighbouring windows (default 0.5).
    #[arg(long, value_name = "F")]
    pub overlap: Option<f64>,
    /// Largest |q| of the windowed fit (1/length; default where the window's |W|² is ½).
    #[arg(long, value_name = "Q")]
    pub q_max: Option<f64>,
    /// Cell size `a` of the paper's fit's cut-off 2π/a (length; default the grid spacing with
    /// the mode-count cut-off).
    #[arg(long, value_name = "A")]
    pub cell_size: Option<f64>,
    /// Area per cell (length², e.g. 380 µm²): the windowed fit's amplitude then gives v0.
    #[arg(long, value_name = "A")]
    pub cell_area: Option<f64>,
    /// What the vectors are: displacement (over one frame interval, divided by it: what PIV
    /// measures) or instantaneous (velocities at the frame's instant, as a simulation writes
    /// them). The windowed τ fit averages its model over the interval for displacements.
    #[arg(long, value_parser = velocity_name, default_value = "displacement", value_name = "KIND")]
    pub velocity: PivVelocity,
    /// Blocks of frames for the standard errors and the jackknife (default: from the data,
    /// each block at least three of the field's correlation times and the longest lag long,
    /// 2 to 40 blocks; a series too short for 2 such blocks is said to be).
    #[arg(long, value_name = "B")]
    pub blocks: Option<usize>,
    /// A simulation scene whose relaxed packing's moduli give a second `(B+μ)/μ`: every fit is
    /// then reported at both ratios (that one's in `OUT/STEM/moduli-from/`).
    #[arg(long, value_name = "SCENE")]
    pub moduli_from: Option<PathBuf>,
    /// Run the matched simulations (soft disks, dividing soft disks, SPV sheet) in each
    /// series' fitted units (needs --cell-area), each a periodic sheet of 2 × 2 fields of view
    /// seen through the first through the series' PIV grid, windows and frame interval, draw
    /// their B, D, E, G over the series' (`STEM/plots/matched_*.svg`), and calibrate the series'
    /// ξ_T, τ and v0 by the soft disks (`--calibration-rounds`). Minutes per series.
    #[arg(long)]
    pub simulate: bool,
    /// Which matched simulations `--simulate` runs: soft-disks, dividing, spv, comma-separated
    /// (default all three; the calibration is the soft disks').
    #[arg(long, value_name = "KINDS", value_delimiter = ',', value_parser = kind_name,
          requires = "simulate")]
    pub matched: Option<Vec<MatchedKind>>,
    /// Simulated time seen through PIV, after the transient (time unit; default the series'
    /// duration; for displacements one frame interval more is run, as the last frame pairs
    /// with the next).
    #[arg(long, value_name = "T", requires = "simulate")]
    pub simulate_duration: Option<f64>,
    /// Rounds of the calibration by the matched soft disks (indirect inference): the first is
    /// the `--simulate` run; each next one is given the inputs that the last one's bias says
    /// reproduce the series' fits, until they do within its standard errors. 0: no calibration.
    #[arg(long, value_name = "N", default_value_t = DEFAULT_CALIBRATION_ROUNDS,
          value_parser = clap::value_parser!(u32).range(0..=10), requires = "simulate")]
    pub calibration_rounds: u32,
    /// Output folder.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Write no SVG plots.
    #[arg(long)]
    pub no_plots: bool,
}

/// `--calibration-rounds` unless given: the first run and at most two corrections.
pub const DEFAULT_CALIBRATION_ROUNDS: u32 = 3;

/// `--matched`'s values.
fn kind_name(s: &str) -> Result<MatchedKind, CliError> {
    MatchedKind::ALL
        .into_iter()
        .find(|k| k.name() == s.trim().to_lowercase())
        .ok_or_else(|| CliError::Result(format!("'{s}' is not one of soft-disks, dividing, spv")))
}

/// `--format`'s value.
fn format_name(s: &str) -> Result<PivFormat, CliError> {
    [PivFormat::Imagej, PivFormat::Pivlab, PivFormat::Openpiv]
        .into_iter()
        .find(|f| f.name() == s.to_lowercase())
        .ok_or_else(|| CliError::Result(format!("'{s}' is not one of imagej, pivlab, openpiv")))
}

/// `--velocity`'s value.
fn velocity_name(s: &str) -> Result<PivVelocity, CliError> {
    [PivVelocity::Displacement, PivVelocity::Instantaneous]
        .into_iter()
        .find(|v| v.name() == s.to_lowercase())
        .ok_or_else(|| CliError::Result(format!("'{s}' is not one of displacement, instantaneous")))
}
