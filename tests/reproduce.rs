//! `swirl reproduce`: the list names the whole paper, a bad figure name is a usage error, and
//! si-moduli's report holds the rows it computes (verdicts from the numbers, the affine strain
//! route equal to D(q), the relaxed one not).

use std::process::{Command, Output};

fn swirl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_swirl"))
        .args(args)
        .output()
        .expect("the swirl binary starts")
}

#[test]
fn the_list_names_every_figure_of_the_paper() {
    let o = swirl(&["reproduce", "--list"]);
    assert!(o.status.success());
    let text = String::from_utf8(o.stdout).unwrap();
    for fig in [
        "fig2",
        "fig3a",
        "fig3b",
        "fig3c",
        "fig3d",
        "si-moduli",
        "fig4",
    ] {
        assert!(
            text.lines().any(|l| l.starts_with(fig)),
            "{fig} missing:\n{text}"
        );
    }
    let bad = swirl(&["reproduce", "fig9"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("no figure named `fig9`"));
}

#[test]
fn si_moduli_reports_every_route_with_computed_verdicts() {
    let dir = std::env::temp_dir().join(format!("swirl-reproduce-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let o = swirl(&["reproduce", "si-moduli", "--out", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("report.json")).unwrap()).unwrap();
    let rows = json["sections"][0]["rows"].as_array().unwrap();
    let row = |claim: &str| {
        rows.iter()
            .find(|r| r["claim"].as_str().unwrap().contains(claim))
            .unwrap_or_else(|| panic!("no row {claim}"))
    };
    let affine = row("soft disks, φ = 1, N = 509: μ, strain affine = D(q)");
    let relaxed = row("soft disks, φ = 1, N = 509: μ, strain relaxed = D(q)");
    // The verdicts follow from the numbers in the rows, under their 2 % model tolerance.
    for (r, verdict) in [(affine, "agrees"), (relaxed, "differs")] {
        let (s, reference) = (
            r["swirl"]["value"].as_f64().unwrap(),
            r["reference"]["value"].as_f64().unwrap(),
        );
        assert_eq!(r["tolerance"]["relative"], 0.02);
        assert_eq!(((s / reference - 1.0).abs() <= 0.02), verdict == "agrees");
        assert_eq!(r["verdict"], verdict);
    }
    // Every paper row carries the paper's constant, not a copy of swirl's.
    let b = row("B by (1)");
    assert_eq!(b["reference"]["value"], 1.684);
    for f in ["REPORT.md", "si_moduli.csv", "si_moduli_dq_transverse.svg"] {
        assert!(dir.join(f).exists(), "{f}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
