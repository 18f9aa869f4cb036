//! Fig. 2's claims as rows: the two trends, the thermal column against τ = 0.2, the glass line,
//! and the two models alike, each counted over the map's cells; bounds count only where they
//! decide.

use super::{cell, grid, short, tau_order};
use crate::cli::CliError;
use crate::cli::reproduce::Scale;
use crate::cli::reproduce::report::{Row, Tolerance, Value};
use crate::sweep::MergeReport;

/// What a cell's τ_α is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Kind {
    /// Bracketed between two measured lags.
    Measured,
    /// `F_s` never fell below ½: τ_α is at least the longest lag.
    AtLeast,
    /// `F_s` was below ½ at the first lag: τ_α is at most that lag.
    AtMost,
}

/// One cell of the map: τ_α (mean over replicas), its standard error, and what it is.
#[derive(Debug, Clone, Copy)]
pub(super) struct Cell {
    pub(super) value: f64,
    pub(super) se: f64,
    pub(super) kind: Kind,
}

/// Adjacent pairs `(should be slower, faster)` along one axis: (against the trend beyond 2 SE,
/// rising beyond 2 SE, compared). A bound counts only where it decides: a pair is against the
/// trend when `slow` is below `fast` and `slow` cannot be higher (measured or `≤`) nor `fast`
/// lower (measured or `≥`); it rises by the mirror rule.
fn trend(pairs: &[(Cell, Cell)]) -> (usize, usize, usize) {
    let (mut against, mut rises) = (0, 0);
    for &(slow, fast) in pairs {
        let se = (slow.se * slow.se + fast.se * fast.se).sqrt();
        // Whether the true τ_α can lie above (a `≥` bound) or below (a `≤` bound) the value.
        let not_higher = |c: Cell| c.kind != Kind::AtLeast;
        let not_lower = |c: Cell| c.kind != Kind::AtMost;
        if not_higher(slow) && not_lower(fast) && slow.value < fast.value - 2.0 * se {
            against += 1;
        }
        if not_lower(slow) && not_higher(fast) && slow.value > fast.value + 2.0 * se {
            rises += 1;
        }
    }
    (against, rises, pairs.len())
}

/// The two trends: at fixed τ, τ_α grows as T_eff falls; at fixed T_eff, it grows with τ.
fn trends(r: &MergeReport) -> [(usize, usize, usize); 2] {
    let (taus, temps) = grid(r);
    let mut cooling = Vec::new();
    for tau in &taus {
        for w in temps.windows(2) {
            if let (Some(lo), Some(hi)) = (cell(r, tau, &w[0]), cell(r, tau, &w[1])) {
                cooling.push((lo, hi));
            }
        }
    }
    let mut persistence = Vec::new();
    for t in &temps {
        for w in taus.windows(2) {
            if let (Some(short), Some(long)) = (cell(r, &w[0], t), cell(r, &w[1], t)) {
                persistence.push((long, short));
            }
        }
    }
    [trend(&cooling), trend(&persistence)]
}

/// Rows and notes being gathered for the section.
type Gathered<'a> = (&'a mut Vec<Row>, &'a mut Vec<String>);

/// The two trends as counts: adjacent pairs against each beyond 2 SE (the paper: none), and
/// those rising beyond 2 SE in the notes. A trend that no pair shows fails the figure: a grid of
/// bounds alone shows nothing.
pub(super) fn trend_rows(
    model: &str,
    r: &MergeReport,
    (rows, notes): Gathered<'_>,
) -> Result<(), CliError> {
    let [cool, persist] = trends(r);
    for (what, (against, rises, n)) in [
        ("at fixed τ, τ_α grows as T_eff falls", cool),
        ("at fixed T_eff, τ_α grows with τ", persist),
    ] {
        rows.push(Row::new(
            format!("{model}: {what} (adjacent pairs against it by more than 2 SE)"),
            (Value::count(0, n), "the paper's Fig. 2"),
            Some(Value::count(against, n)),
            Tolerance::AtMost(0.0),
            format!("{against} of {n} pairs go against the trend"),
        ));
        notes.push(format!(
            "{model}: {what}: {rises} of {n} adjacent pairs rise by more than 2 SE, {against} fall"
        ));
        if against > 0 || rises == 0 {
            return Err(format!(
                "{model}: the paper's trend '{what}' is not shown: {against} of {n} adjacent pairs against it, {rises} rising beyond 2 SE"
            ).into());
        }
    }
    Ok(())
}

/// "Nearly indistinguishable": at each T_eff where both are measured, the ratio of the thermal
/// column's τ_α to τ = 0.2's, with its SE (independent replicas); the row counts the T_eff whose
/// ratio lies outside [½, 2] by more than 2 SE.
pub(super) fn thermal_row(model: &str, r: &MergeReport, (rows, notes): Gathered<'_>) {
    let (_, temps) = grid(r);
    let (mut outside, mut compared, mut ratios) = (0, 0, Vec::new());
    for t in &temps {
        let (Some(a), Some(b)) = (cell(r, "thermal", t), cell(r, "0.2", t)) else {
            continue;
        };
        if a.kind != Kind::Measured || b.kind != Kind::Measured {
            continue;
        }
        let ratio = a.value / b.value;
        let se = ratio * ((a.se / a.value).powi(2) + (b.se / b.value).powi(2)).sqrt();
        compared += 1;
        if ratio - 2.0 * se > 2.0 || ratio + 2.0 * se < 0.5 {
            outside += 1;
        }
        let ratio = crate::cli::reproduce::report::value_text(Value::new(ratio, se));
        ratios.push(format!("{ratio} at T_eff = {}", short(t)));
    }
    rows.push(Row::new(
        format!("{model}: the thermal column is nearly indistinguishable from τ = 0.2 (T_eff where τ_α(thermal)/τ_α(0.2) lies outside [½, 2] by more than 2 SE)"),
        (Value::count(0, compared), "the paper's Fig. 2 text"),
        Some(Value::count(outside, compared)),
        Tolerance::AtMost(0.0),
        format!("ratios {}", ratios.join(", ")),
    ));
    notes.push(format!(
        "{model}: τ_α(thermal)/τ_α(τ = 0.2), where both are measured: {}",
        if ratios.is_empty() {
            "none".into()
        } else {
            ratios.join("; ")
        }
    ));
}

/// τ_α* of the glass line: a fifth of the sweeps' longest lag (500 quick, 25000 paper), so that
/// a crossing is measured rather than bounded.
fn threshold(scale: Scale) -> f64 {
    match scale {
        Scale::Quick => 100.0,
        Scale::Paper => 5000.0,
    }
}

/// Where τ_α crosses τ_α* in each τ column: the index of the first T_eff row (coolest first)
/// below it (the number of rows when none is), per column in τ order, with the notes' text.
pub(super) fn glass_line(
    model: &str,
    r: &MergeReport,
    scale: Scale,
    (rows, notes): Gathered<'_>,
) -> Vec<usize> {
    let (taus, temps) = grid(r);
    let star = threshold(scale);
    let mut at = Vec::new();
    let mut text = Vec::new();
    for tau in &taus {
        let below =
            |t: &String| cell(r, tau, t).is_some_and(|c| c.value < star && c.kind != Kind::AtLeast);
        let i = temps.iter().position(below).unwrap_or(temps.len());
        text.push(match i {
            0 => format!("τ = {tau}: T_g < {}", short(&temps[0])),
            i if i == temps.len() => format!("τ = {tau}: T_g > {}", short(&temps[i - 1])),
            i => format!(
                "τ = {tau}: T_g in ({}, {}]",
                short(&temps[i - 1]),
                short(&temps[i])
            ),
        });
        at.push(i);
    }
    notes.push(format!(
        "{model}: glass line, where τ_α falls below {star}: {}",
        text.join("; ")
    ));
    let moderate: Vec<usize> = taus
        .iter()
        .zip(&at)
        .filter(|(t, _)| tau_order(t) <= 20.0)
        .map(|(_, &i)| i)
        .collect();
    let reference = moderate.first().copied().unwrap_or(0);
    let off = moderate
        .iter()
        .filter(|&&i| i.abs_diff(reference) > 1)
        .count();
    rows.push(Row::new(
        format!("{model}: the glass line lies at about constant T_eff for moderate τ (columns τ ≤ 20 whose crossing of τ_α = {star} is more than one T_eff row from the thermal column's)"),
        (Value::count(0, moderate.len()), "the paper's Fig. 2 text"),
        Some(Value::count(off, moderate.len())),
        Tolerance::AtMost(0.0),
        text.join("; "),
    ));
    let top = moderate.iter().copied().max().unwrap_or(0);
    let large: Vec<usize> = taus
        .iter()
        .zip(&at)
        .filter(|(t, _)| tau_order(t) > 20.0)
        .map(|(_, &i)| i)
        .collect();
    let stays = large.iter().filter(|&&i| i <= top).count();
    rows.push(Row::new(
        format!("{model}: the glass line moves to higher T_eff at large τ (columns τ > 20 whose crossing is not above every moderate column's)"),
        (Value::count(0, large.len()), "the paper's Fig. 2 text"),
        Some(Value::count(stays, large.len())),
        Tolerance::AtMost(0.0),
        text.join("; "),
    ));
    at
}

/// "Soft disks and SPV are alike": τ columns whose glass-line crossings lie more than one T_eff
/// row apart between the two models.
pub(super) fn alike_row(lines: &[(&str, Vec<usize>)], rows: &mut Vec<Row>) {
    let [(_, a), (_, b)] = lines else {
        return;
    };
    let apart = a.iter().zip(b).filter(|(x, y)| x.abs_diff(**y) > 1).count();
    let n = a.len().min(b.len());
    rows.push(Row::new(
        "soft disks and SPV are alike (τ columns whose glass-line crossings lie more than one T_eff row apart)",
        (Value::count(0, n), "the paper's Fig. 2 text"),
        Some(Value::count(apart, n)),
        Tolerance::AtMost(0.0),
        format!("{apart} of {n} columns apart"),
    ));
}

#[cfg(test)]
mod tests {
    use super::super::{TAU, TEFF};
    use super::*;
    use crate::sweep::PointRow;
    use std::collections::BTreeMap;

    /// A grid written by hand: columns thermal, 0.2, 200 over T_eff 1e-3, 1e-2, 1e-1, with
    /// (τ_α, reached, last_above) per cell and no scatter.
    fn grid_of(cells: &[(&str, &str, f64, bool, f64)]) -> MergeReport {
        let points = cells
            .iter()
            .map(|&(tau, t, v, reached, above)| PointRow {
                axes: BTreeMap::from([(TAU.to_string(), tau.into()), (TEFF.to_string(), t.into())]),
                replicas: 2,
                mean: vec![v, f64::from(u8::from(reached)), above, 0.0, 0.0, 0.0, 0.0],
                standard_error: vec![0.0; 7],
            })
            .collect();
        MergeReport {
            incomplete: false,
            missing: Vec::new(),
            runs: Vec::new(),
            points,
            files: Vec::new(),
        }
    }

    #[test]
    fn bounds_count_only_where_they_decide_and_the_glass_line_is_found() {
        let nan = f64::NAN;
        let r = grid_of(&[
            ("thermal", "1e-3", 500.0, false, nan),
            ("thermal", "1e-2", 40.0, true, 30.0),
            ("thermal", "1e-1", 0.5, true, 0.0),
            ("0.2", "1e-3", 500.0, false, nan),
            ("0.2", "1e-2", 80.0, true, 70.0),
            ("0.2", "1e-1", 2.0, true, 1.5),
            ("200.0", "1e-3", 500.0, false, nan),
            ("200.0", "1e-2", 500.0, false, nan),
            ("200.0", "1e-1", 300.0, true, 290.0),
        ]);
        assert_eq!(cell(&r, "thermal", "1e-1").unwrap().kind, Kind::AtMost);
        assert_eq!(cell(&r, "0.2", "1e-3").unwrap().kind, Kind::AtLeast);
        // Cooling pairs (6): each column rises twice, except 200's ≥ 500 over ≥ 500, which
        // decides nothing; none is against the trend.
        // Persistence pairs (6): at 1e-1, 0.2's 2 over thermal's ≤ 0.5 rises (a ≤ bound on the
        // faster side decides), and 200's 300 over 2 rises.
        let [cool, persist] = trends(&r);
        assert_eq!(cool, (0, 5, 6));
        assert_eq!(persist, (0, 4, 6));
        // A ≤ bound on the slower side can neither rise nor go against the trend: the same
        // pair turned round is not counted.
        let low = Cell {
            value: 0.5,
            se: 0.0,
            kind: Kind::AtMost,
        };
        let high = Cell {
            value: 2.0,
            se: 0.0,
            kind: Kind::Measured,
        };
        assert_eq!(trend(&[(low, high)]), (1, 0, 1));
        assert_eq!(trend(&[(high, low)]), (0, 1, 1));
        // τ_α* = 100: thermal and 0.2 cross between 1e-3 and 1e-2 (row 1), τ = 200 above 1e-1.
        let (mut rows, mut notes) = (Vec::new(), Vec::new());
        let at = glass_line("soft", &r, Scale::Quick, (&mut rows, &mut notes));
        assert_eq!(at, vec![1, 1, 3]);
        assert_eq!(rows.len(), 2);
        assert!(rows.iter().all(|r| r.swirl.unwrap().value == 0.0));
        // The ratio at 1e-2 is 0.5, inside [½, 2]; 1e-1 has a bound and is not compared.
        thermal_row("soft", &r, (&mut rows, &mut notes));
        assert_eq!(rows[2].swirl, Some(Value::count(0, 1)));
    }
}
