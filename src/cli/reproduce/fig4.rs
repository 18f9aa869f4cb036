//! `fig4`: the experiment. From a PIV series (`--piv SCENE`, a PIV scene naming the file, its
//! frame interval and units; the built-in synthetic series shaped like the experiment when none
//! is given), the paper's two-step fit (physics §6): ξ_T from the normalised G(q), then τ and
//! μ/ζ from the autocorrelation, with C_vv(r) set against the continuum at the fit and the
//! implied v0/v̄. Each once with the paper's (B+μ)/μ = 4.3 and once with the ratio swirl measures
//! on the paper's soft disks (si-moduli's route (1)), so the report shows what the ratio does.

use crate::cli::CliError;
use std::path::Path;

use super::moduli::disks_ratio;
use super::report::{
    PAPER_RATIO, PAPER_SPEED_RATIO, PAPER_TAU, PAPER_XI_T, Row, Section, Stated, Tolerance, Value,
};
use super::{Scale, Writer};
use crate::cli::plot::{Figure, Legend, Mark, Point, Series};
use crate::scene::{Curve, Estimate, PaperFits, PivResults, PivScene, run_piv_scene};

/// The built-in series: the synthetic field of `scenes/piv-fit-synthetic.toml`.
const SYNTHETIC: &str = include_str!("../../../scenes/piv-fit-synthetic.toml");
/// The paper states ξ_T, v0/v̄ and τ as approximate (≈): a model tolerance of 20 %.
const APPROXIMATE: f64 = 0.20;
/// The synthetic fit's known bias: it normalises by the continuum ⟨|v|²⟩ over a disk, the data
/// by the grid's square zone (−8 % measured on this series): a model tolerance of 10 %.
const NORMALISATION: f64 = 0.10;

/// The PIV scene: the user's, or the built-in synthetic one with its generating ratio fixed at
/// the paper's 4.3 (so that both fits see the same frames).
fn piv_scene(piv: Option<&Path>) -> Result<(PivScene, std::path::PathBuf), CliError> {
    let Some(path) = piv else {
        let mut s = PivScene::from_toml(SYNTHETIC, "piv-fit-synthetic.toml")?;
        if let Some(g) = &mut s.piv.synthetic {
            g.modulus_ratio = Some(PAPER_RATIO.value);
        }
        return Ok((s, std::path::PathBuf::from(".")));
    };
    let text = std::fs::read_to_string(path).map_err(|e| CliError::file(path, e))?;
    let s = PivScene::from_toml(&text, &path.display().to_string())?;
    let base = path.parent().unwrap_or(Path::new(".")).to_path_buf();
    Ok((s, base))
}

/// One fit of the series at one modulus ratio.
struct Fitted {
    ratio: f64,
    label: String,
    res: PivResults,
    fits: PaperFits,
}

fn value(x: Estimate) -> Value {
    Value::new(x.value, x.standard_error)
}

/// The rows of one fit: against the paper's experimental values when the series is the
/// experiment's (ξ_T and τ only when the series is in µm and h, the paper's units; otherwise not
/// comparable), against what the synthetic series was made with otherwise.
fn rows(f: &Fitted, synthetic: Option<f64>) -> Vec<Row> {
    let r = &f.fits;
    let claim = |what: &str| format!("{what}, fitted with {}", f.label);
    let Some(xi_in) = synthetic else {
        let approx = Tolerance::Relative(APPROXIMATE);
        let paper = |s: &Stated| (Value::new(s.value, 0.0), s.source);
        // The paper's values are in µm and h: a series in other units is not compared.
        let (length, time) = (&f.res.units.length, &f.res.units.time);
        let in_um = ["µm", "μm", "um"].contains(&length.as_str());
        let in_h = time == "h";
        let unit = |ok: bool, v: Value| ok.then_some(v);
        return vec![
            Row::new(
                claim(&format!("ξ_T ({length})")),
                paper(&PAPER_XI_T),
                unit(in_um, value(r.xi_transverse)),
                approx,
                "the series' G(q) gives another correlation length",
            ),
            Row::new(
                claim("v0/v̄"),
                paper(&PAPER_SPEED_RATIO),
                Some(Value::new(r.speed_ratio, 0.0)),
                approx,
                "the implied v0/v̄ follows ξ_T and the ratio",
            ),
            Row::new(
                claim(&format!("τ ({time})")),
                paper(&PAPER_TAU),
                unit(in_h, value(r.persistence_time)),
                approx,
                "the autocorrelation's decay gives another τ",
            ),
        ];
    };
    vec![Row::new(
        claim("ξ_T of the synthetic series"),
        (
            Value::new(xi_in, 0.0),
            "the ξ_T the series was generated with",
        ),
        Some(value(r.xi_transverse)),
        Tolerance::Relative(NORMALISATION),
        format!(
            "{:+.1} %: the fit's ratio is not the series' {}",
            100.0 * (r.xi_transverse.value / xi_in - 1.0),
            PAPER_RATIO.value
        ),
    )]
}

/// The curve named `name` of a fit.
fn curve<'a>(f: &'a Fitted, name: &str) -> Result<&'a Curve, CliError> {
    f.res
        .curves
        .iter()
        .find(|c| c.name == crate::scene::CurveName::from(name))
        .ok_or_else(|| CliError::Result(format!("the PIV fit has no {name}")))
}

/// One panel: the measured curve (points with SE bars; positive x only, for the log axis) and
/// each fit's prediction as a line.
fn panel(fits: &[Fitted], name: &str, title: &str, linear_y: bool) -> Result<Figure, CliError> {
    let first = curve(&fits[0], name)?;
    let points = |y: &dyn Fn(usize) -> (f64, f64)| Point::along(&first.x, y);
    let mut series = vec![Series {
        label: "measured".into(),
        colour: 6,
        mark: Mark::Bars,
        points: points(&|k| (first.y[k], first.se[k])),
    }];
    for (c, f) in fits.iter().enumerate() {
        let line = curve(f, name)?
            .predictions
            .first()
            .map(|p| p.values.clone());
        let line = line.ok_or_else(|| format!("{name} has no fit"))?;
        series.push(Series {
            label: format!("continuum, {}", f.label),
            colour: c,
            mark: if c == 0 { Mark::Line } else { Mark::Dashed },
            points: points(&|k| (line[k], 0.0)),
        });
    }
    Ok(Figure {
        title: title.into(),
        x_label: first.x_label.clone(),
        y_label: first.y_label.clone(),
        series,
        // A decaying correlation leaves the upper right empty; G(q) the lower left.
        legend: if linear_y {
            Legend::UpperRight
        } else {
            Legend::LowerLeft
        },
        linear_y,
        linear_x: false,
    })
}

/// What the swirl ratio changes against the paper's: per fitted quantity, in per cent.
fn shift_note(paper: &Fitted, own: &Fitted) -> String {
    let pct = |a: f64, b: f64| 100.0 * (b / a - 1.0);
    let (p, o) = (&paper.fits, &own.fits);
    format!(
        "(B+μ)/μ = {:.3} instead of {}: ξ_T {:+.1} %, v0/v̄ {:+.1} %, τ {:+.1} %, μ/ζ {:+.1} % \
         (ξ_T = {:.2} against {:.2}, v0/v̄ = {:.3} against {:.3}, τ = {:.3} against {:.3})",
        own.ratio,
        paper.ratio,
        pct(p.xi_transverse.value, o.xi_transverse.value),
        pct(p.speed_ratio, o.speed_ratio),
        pct(p.persistence_time.value, o.persistence_time.value),
        pct(p.shear_over_friction, o.shear_over_friction),
        o.xi_transverse.value,
        p.xi_transverse.value,
        o.speed_ratio,
        p.speed_ratio,
        o.persistence_time.value,
        p.persistence_time.value,
    )
}

/// The series fitted once with the paper's ratio and once with swirl's, each into its own
/// folder of the figure's (`fig4-ratioR/`: the figure's data, made again by `--verify`).
fn fit_both(
    scene: &PivScene,
    base: &Path,
    scale: Scale,
    w: &Writer,
) -> Result<Vec<Fitted>, CliError> {
    let (own, packing) = disks_ratio(scale)?;
    let mut fits = Vec::new();
    for (ratio, label) in [
        (
            PAPER_RATIO.value,
            format!("the paper's (B+μ)/μ = {}", PAPER_RATIO.value),
        ),
        (
            own.value,
            format!("swirl's (B+μ)/μ = {:.3} ({packing}, D(q))", own.value),
        ),
    ] {
        let mut s = scene.clone();
        s.fit.modulus_ratio = ratio;
        let out = w.dir.join(format!("fig4-ratio{ratio:.4}"));
        let res = run_piv_scene(&s, base, &out)?;
        let paper = res.paper_fits()?;
        fits.push(Fitted {
            ratio,
            label,
            res,
            fits: paper,
        });
    }
    Ok(fits)
}

/// The three panels (SVG) and the fits' CSVs, by name.
fn panels(fits: &[Fitted], w: &Writer) -> Result<Vec<String>, CliError> {
    let mut files: Vec<String> = fits
        .iter()
        .flat_map(|f| {
            let dir = format!("fig4-ratio{:.4}", f.ratio);
            f.res
                .curves
                .iter()
                .map(move |c| format!("{dir}/{}.csv", c.name))
        })
        .collect();
    files.extend([
        w.figure(
            &panel(
                fits,
                "velocity_structure",
                "Fig. 4: G(q)/<|v|²> and the ξ_T fits",
                false,
            )?,
            "fig4_velocity_structure",
        )?,
        w.figure(
            &panel(
                fits,
                "velocity_correlation",
                "Fig. 4: C_vv(r)/<|v|²> and the continuum at each fit",
                true,
            )?,
            "fig4_velocity_correlation",
        )?,
        w.figure(
            &panel(
                fits,
                "velocity_autocorrelation",
                "Fig. 4: <v(t)·v(0)>/<|v|²> and the τ fits",
                true,
            )?,
            "fig4_velocity_autocorrelation",
        )?,
    ]);
    Ok(files)
}

/// The section.
pub(super) fn run(scale: Scale, w: &Writer) -> Result<Section, CliError> {
    let (scene, base) = piv_scene(w.piv.as_deref())?;
    let synthetic = scene.piv.synthetic.as_ref().map(|g| g.xi_transverse);
    let fits = fit_both(&scene, &base, scale, w)?;
    let rows = fits.iter().flat_map(|f| rows(f, synthetic)).collect();
    let mut notes = vec![
        format!(
            "series: {} ({} frames, {} masked vectors)",
            match &w.piv {
                Some(p) => p.display().to_string(),
                None => "the built-in synthetic series (scenes/piv-fit-synthetic.toml, generated with (B+μ)/μ = 4.3)".into(),
            },
            fits[0].res.frames,
            fits[0].res.masked
        ),
        shift_note(&fits[0], &fits[1]),
    ];
    if synthetic.is_some() {
        notes.push(
            "the paper's experimental claims (ξ_T ≈ 100 µm, v0/v̄ ≈ 10, τ ≈ 2.5 h) need the \
             experiment's PIV series: run `swirl reproduce fig4 --piv SCENE.toml` with a PIV scene \
             that names it"
                .into(),
        );
    }
    let files = panels(&fits, w)?;
    Ok(Section {
        figure: "fig4",
        title: "the experiment: PIV fits with the paper's and swirl's modulus ratio",
        protocol: format!(
            "{}: the PIV scene's fit (ξ_T from G(q) at fixed (B+μ)/μ, then τ from the autocorrelation at that ξ_T), once per ratio",
            scale.describe()
        ),
        rows,
        files,
        notes,
    })
}
