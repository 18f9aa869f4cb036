//! `si-moduli`: the moduli of the paper's packings by every route, side by side — (1) the
//! correctly phased D(q), intercept of λ/q² against q²; (2) the paper's stated fit, a line
//! through the origin over the first 15 shells; (3) D(q) with per-component phases; (4) a
//! homogeneous strain of the box, relaxed (Born minus Ξᵀ K⁺ Ξ) and affine (Born and stress
//! alone) — for the soft disks and for SPV at p0 = 3.6 and 3.5.

use crate::cli::CliError;
use swirl_geometry::{PeriodicBox, Vec2};
use swirl_models::{BlockHessian, Potential, SoftDisks, Spv};
use swirl_modes::{
    Moduli, StrainModuli, dispersion, moduli, moduli_from_strain, moduli_per_component,
    moduli_through_origin,
};

use super::report::{PAPER_BULK, PAPER_RATIO, PAPER_SHEAR, Row, Section, Tolerance, Value};
use super::{Scale, Writer};
use crate::dynamics::{SpvRecipe, soft_disk_packing, spv_periodic_packing};

/// The fit range of routes (1) and (3), as the scenes use (physics §5).
const Q_FIT: f64 = 1.5;
/// The paper's number of shells for its through-origin fit.
const PAPER_SHELLS: usize = 15;
/// Routes (1) and the strain route's affine part measure the same thing; a finite sample's
/// anisotropy (box strains shear along the axes only, D(q) averages every direction) leaves
/// them this far apart: a model tolerance.
const AFFINE_TOLERANCE: f64 = 0.02;

/// One packing's moduli by every route.
struct Routes {
    name: String,
    dq: Moduli,
    origin: Moduli,
    per_component: Moduli,
    strain: StrainModuli,
}

impl Routes {
    fn of(
        name: String,
        (domain, positions): (&PeriodicBox, &[Vec2]),
        potential: &mut dyn Potential,
        make: &mut swirl_modes::InBox<'_>,
    ) -> Result<(Self, BlockHessian), CliError> {
        let h = potential.hessian(positions).map_err(|x| x.to_string())?;
        let routes = Self {
            name,
            dq: moduli(&h, domain, positions, Q_FIT)?,
            origin: moduli_through_origin(&h, domain, positions, PAPER_SHELLS)?,
            per_component: moduli_per_component(&h, domain, positions, Q_FIT)?,
            strain: moduli_from_strain(make, domain, positions, &h)?,
        };
        Ok((routes, h))
    }

    fn all(&self) -> [(&'static str, &Moduli); 5] {
        [
            ("(1) D(q), intercept of λ/q²", &self.dq),
            ("(2) D(q), through the origin, 15 shells", &self.origin),
            ("(3) D(q), per-component phases", &self.per_component),
            ("(4) strain, relaxed", &self.strain.moduli),
            ("(4) strain, affine (Born + stress)", &self.strain.affine),
        ]
    }
}

fn ratio(m: &Moduli) -> Value {
    // (B + μ)/μ = 1 + B/μ, with the SEs propagated as independent.
    let r = 1.0 + m.bulk / m.shear;
    let se =
        ((m.bulk_se / m.shear).powi(2) + (m.bulk * m.shear_se / m.shear.powi(2)).powi(2)).sqrt();
    Value::new(r, se)
}

/// The soft-disk packing with its routes and what the D(q) panel needs.
struct Disks {
    routes: Routes,
    domain: PeriodicBox,
    positions: Vec<Vec2>,
    hessian: BlockHessian,
}

/// The paper's soft disks (φ = 1, 30 % polydispersity, k = 1) at the scale's box side.
fn soft_disks(scale: Scale) -> Result<Disks, CliError> {
    let side = match scale {
        Scale::Quick => 40.0,
        Scale::Paper => 100.0,
    };
    let p = soft_disk_packing(side, 1.0, 0.3, 1.0, 1, 1e-12)?;
    let mut disks = SoftDisks::new(p.domain, p.radii.clone(), 1.0)?;
    let radii = p.radii.clone();
    let mut make = move |b: PeriodicBox| -> Result<Box<dyn Potential>, swirl_modes::Error> {
        Ok(Box::new(SoftDisks::new(b, radii.clone(), 1.0)?))
    };
    let name = format!("soft disks, φ = 1, N = {}", p.positions.len());
    let (routes, hessian) = Routes::of(name, (&p.domain, &p.positions), &mut disks, &mut make)?;
    Ok(Disks {
        routes,
        domain: p.domain,
        positions: p.positions,
        hessian,
    })
}

/// The soft disks' `(B + μ)/μ` by route (1), the D(q) moduli the continuum takes, with the
/// packing it was measured on.
pub(super) fn disks_ratio(scale: Scale) -> Result<(Value, String), CliError> {
    let d = soft_disks(scale)?;
    Ok((ratio(&d.routes.dq), d.routes.name))
}

/// Periodic SPV at shape index `p0` (the paper's cells otherwise).
fn spv(scale: Scale, p0: f64) -> Result<Routes, CliError> {
    let cells = match scale {
        Scale::Quick => 400,
        Scale::Paper => 3183,
    };
    let recipe = SpvRecipe {
        shape_index: p0,
        ..SpvRecipe::paper(cells)
    };
    let p = spv_periodic_packing(&recipe, 1, 1e-12)?;
    let domain = p.domain.ok_or("a periodic SPV packing has a box")?;
    let tiles = p.cells.clone();
    let mut make = move |b: PeriodicBox| -> Result<Box<dyn Potential>, swirl_modes::Error> {
        Ok(Box::new(Spv::periodic(b, tiles.clone())?))
    };
    let mut model = Spv::periodic(domain, p.cells.clone())?;
    let name = format!("SPV, periodic, p0 = {p0}, N = {cells}");
    Ok(Routes::of(name, (&domain, &p.positions), &mut model, &mut make)?.0)
}

/// The rows of one packing: every route against the paper's values (soft disks only), and
/// route (1) against the strain route's affine and relaxed parts.
fn rows(r: &Routes, against_paper: bool) -> Vec<Row> {
    let mut rows = Vec::new();
    let v = |x: f64, se: f64| Some(Value::new(x, se));
    for (route, m) in r.all() {
        if against_paper {
            let why = "a different route or packing (see the other routes' rows)";
            for (name, stated, value, se) in [
                ("B", PAPER_BULK, m.bulk, m.bulk_se),
                ("μ", PAPER_SHEAR, m.shear, m.shear_se),
            ] {
                let claim = format!("{}: {name} by {route}", r.name);
                rows.push(Row::paper(
                    claim,
                    stated,
                    v(value, se),
                    Tolerance::Sigmas(3.0),
                    why,
                ));
            }
        }
        rows.push(Row::paper(
            format!("{}: (B + μ)/μ by {route}", r.name),
            PAPER_RATIO,
            Some(ratio(m)),
            Tolerance::Relative(0.05),
            "the packing's own ratio",
        ));
    }
    let dq = (Value::new(r.dq.shear, r.dq.shear_se), "route (1), μ");
    let a = r.strain.affine;
    let b = r.strain.born;
    let anisotropy = 100.0 * (b[1] - b[0]).abs() / (0.5 * (b[0] + b[1]));
    let why = format!(
        "the sample is anisotropic: W_xxxx and W_yyyy differ by {anisotropy:.1} %, and box strains shear along the axes only while D(q) averages every direction"
    );
    rows.push(Row::new(
        format!("{}: μ, strain affine = D(q)", r.name),
        dq,
        v(a.shear, a.shear_se),
        Tolerance::Relative(AFFINE_TOLERANCE),
        why,
    ));
    let m = r.strain.moduli;
    let drop = 100.0 * (1.0 - m.shear / r.dq.shear);
    rows.push(Row::new(format!("{}: μ, strain relaxed = D(q)", r.name), dq, v(m.shear, m.shear_se), Tolerance::Relative(AFFINE_TOLERANCE), format!("the non-affine relaxation Ξᵀ K⁺ Ξ lowers μ by {drop:.1} %: D(q) measures a plane wave's (affine) energy")));
    rows
}

/// The least-squares line `y = a + b x`.
fn line(x: &[f64], y: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxx: f64 = x.iter().map(|v| (v - mx).powi(2)).sum();
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    (my - sxy / sxx * mx, sxy / sxx)
}

/// The D(q) panels of the soft disks: shell averages of λ_L/q² and λ_T/q² against q², with the
/// fitted line of route (1), the strain route's affine and relaxed values and the paper's.
fn dq_panel(
    h: &BlockHessian,
    domain: &PeriodicBox,
    positions: &[Vec2],
    r: &Routes,
    w: &Writer,
) -> Result<Vec<String>, CliError> {
    // The dispersion route (1) fits.
    let d = dispersion(h, domain, positions, Q_FIT)?;
    let q2 = d.q2;
    let (sa, sr) = (r.strain.affine, r.strain.moduli);
    let panels = [
        (
            "si_moduli_dq_longitudinal",
            "B + μ",
            d.longitudinal,
            [
                sa.bulk + sa.shear,
                sr.bulk + sr.shear,
                PAPER_BULK.value + PAPER_SHEAR.value,
            ],
        ),
        (
            "si_moduli_dq_transverse",
            "μ",
            d.transverse,
            [sa.shear, sr.shear, PAPER_SHEAR.value],
        ),
    ];
    let mut files = Vec::new();
    for (name, modulus, y, [affine, relaxed, paper]) in panels {
        let (a, b) = line(&q2, &y);
        let flat = |v: f64| vec![v; y.len()];
        use crate::scene::PredictedCurve;
        let curve = crate::scene::Curve {
            name: name.into(),
            x_label: "q² (1/σ̄²)".into(),
            y_label: format!("λ/q² per shell (force·length): → {modulus} as q → 0"),
            se: vec![0.0; y.len()],
            predictions: vec![
                PredictedCurve::other(
                    format!(
                        "route (1): {a:.4} {} {:.4} q²",
                        if b < 0.0 { "−" } else { "+" },
                        b.abs()
                    ),
                    q2.iter().map(|x| a + b * x).collect(),
                ),
                PredictedCurve::other(format!("strain, affine: {affine:.4}"), flat(affine)),
                PredictedCurve::other(format!("strain, relaxed: {relaxed:.4}"), flat(relaxed)),
                PredictedCurve::other(format!("the paper: {paper:.3}"), flat(paper)),
            ],
            x: q2.clone(),
            y,
            ..Default::default()
        };
        let title = format!("si-moduli: D(q) of the soft disks, {modulus}");
        files.extend(w.curve(&curve, &title)?);
    }
    Ok(files)
}

/// The section.
pub(super) fn run(scale: Scale, w: &Writer) -> Result<Section, CliError> {
    let d = soft_disks(scale)?;
    let mut rows = rows(&d.routes, true);
    let mut notes = Vec::new();
    let mut files = dq_panel(&d.hessian, &d.domain, &d.positions, &d.routes, w)?;
    let mut all = vec![d.routes];
    for p0 in [3.6, 3.5] {
        let r = spv(scale, p0)?;
        rows.extend(self::rows(&r, false));
        all.push(r);
    }
    let mut csv = String::from(
        "# packing, route, B, SE(B), mu, SE(mu), (B+mu)/mu (per cell, force·length)\npacking,route,B,B_se,mu,mu_se,ratio\n",
    );
    for r in &all {
        for (route, m) in r.all() {
            csv.push_str(&format!(
                "\"{}\",\"{route}\",{},{},{},{},{}\n",
                r.name,
                m.bulk,
                m.bulk_se,
                m.shear,
                m.shear_se,
                ratio(m).value
            ));
        }
        let s = &r.strain;
        notes.push(format!(
            "{}: stress (σxx, σyy) = ({:.4e}, {:.4e}); Born (Wxxxx, Wyyyy, Wxxyy) = ({:.4}, {:.4}, {:.4}); relaxation ({:.4}, {:.4}, {:.4}) per area",
            r.name, s.stress[0], s.stress[1], s.born[0], s.born[1], s.born[2], s.relaxation[0], s.relaxation[1], s.relaxation[2]
        ));
    }
    // Whether route (3) carries the material at all: its ratio beside route (1)'s, per packing.
    let pairs: Vec<String> = all
        .iter()
        .map(|r| {
            let (three, one) = (ratio(&r.per_component), ratio(&r.dq));
            format!(
                "{} {:.2} ± {:.2} (route 1: {:.2})",
                r.name, three.value, three.standard_error, one.value
            )
        })
        .collect();
    notes.push(format!(
        "(B + μ)/μ by per-component phases, route (3): {}",
        pairs.join("; ")
    ));
    files.push(w.text("si_moduli.csv", &csv)?);
    Ok(Section {
        figure: "si-moduli",
        title: "the moduli of the paper's packings by every route",
        protocol: format!(
            "Packings relaxed to max |F| ≤ 1e-12 ({}). D(q) routes fit the shells with |q| ≤ {Q_FIT} (route 2: the first {PAPER_SHELLS}). The strain route differentiates the energy and forces of the model in boxes stretched by ±1e-4 and ±2e-4 (the difference is its stated error) and solves K⁺ by one sparse factorisation. Relation used: D(q)/a → W_ijkl q_j q_l with W = C + σ δ (acoustic tensor), so (B + μ)_D = a W_xxxx and μ_D = a (W_xxxx − W_xxyy + σ)/2; checked on the prestressed triangular lattice to 1e-6 (crates/modes/tests/strain.rs).",
            scale.describe()
        ),
        rows,
        files,
        notes,
    })
}
