//! PIVlab's ASCII export and OpenPIV's text output read back against hand-written files: units
//! converted exactly, every delimiter giving the same field, masks and flags honoured, and
//! malformed input rejected with the file and line named.

use swirl_analysis::{Error, Units, parse_openpiv, parse_pivlab, read_openpiv, read_pivlab};

/// A 2 × 2 grid, 16 µm apart, in PIVlab's SI export: the vector at (16, 16) µm is masked
/// (type 0, NaN), the one at (0, 16) interpolated (type 2, kept).
const PIVLAB: &str = "PIVlab, ASCII chart output - 16-Dec-2026\r
FRAME: 1, filenames: a.tif & b.tif, conversion factor xy (px -> m): 1e-06, conversion factor uv (px/frame -> m/s): 1e-06\r
x [m],y [m],u [m/s],v [m/s],Vector type [-]\r
0,0,1e-09,-2e-09,1\r
1.6e-05,0,3e-09,0,1\r
0,1.6e-05,5e-10,5e-10,2\r
1.6e-05,1.6e-05,NaN,NaN,0\r
";

/// Two fields with the same grid and the same velocity bits (NaN included).
fn same(a: &swirl_analysis::VelocityField, b: &swirl_analysis::VelocityField) -> bool {
    let bits = |f: &swirl_analysis::VelocityField| -> Vec<u64> {
        f.velocity()
            .iter()
            .flat_map(|v| [v.x.to_bits(), v.y.to_bits()])
            .collect()
    };
    a.shape() == b.shape()
        && a.spacing() == b.spacing()
        && a.origin() == b.origin()
        && bits(a) == bits(b)
}

fn um_h() -> Units {
    Units::new("µm", "h")
}

#[test]
fn pivlab_converts_si_to_the_units_asked_for() {
    let f = parse_pivlab(PIVLAB, "frame_0001.txt", None, &um_h()).unwrap();
    assert_eq!(f.shape(), (2, 2));
    // 1.6e-5 m = 16 µm; 1e-9 m/s = 1e-9 · 1e6 µm / (1/3600 h) = 3.6 µm/h.
    assert!((f.spacing()[0] - 16.0).abs() < 1e-12 && (f.spacing()[1] - 16.0).abs() < 1e-12);
    let v = f.velocity();
    assert!((v[0].x - 3.6).abs() < 1e-12 && (v[0].y + 7.2).abs() < 1e-12);
    assert!((v[1].x - 10.8).abs() < 1e-12);
    assert!(
        (v[2].x - 1.8).abs() < 1e-12,
        "interpolated vectors are kept"
    );
    assert_eq!(f.masked_count(), 1);
    assert!(!f.is_valid(3));
    // The same numbers tab- and space-delimited, and with a velocity written as 0 but typed 0:
    // the same field, bit for bit.
    for delimiter in ["\t", " "] {
        let text = PIVLAB
            .replace(',', delimiter)
            .replace(&format!("FRAME: 1{delimiter}"), "FRAME: 1,");
        let g = parse_pivlab(&text, "frame_0001.txt", None, &um_h()).unwrap();
        assert!(same(&g, &f), "delimiter {delimiter:?}");
    }
    let typed = PIVLAB.replace("NaN,NaN,0", "0,0,0");
    assert!(same(
        &parse_pivlab(&typed, "t.txt", None, &um_h()).unwrap(),
        &f
    ));
    // Without a header the file's units must be given: mm and mm/s here.
    let bare: String = PIVLAB.lines().skip(3).map(|l| format!("{l}\n")).collect();
    let mm = Units::new("mm", "s");
    let g = parse_pivlab(&bare, "bare.txt", Some(&mm), &um_h()).unwrap();
    assert!((g.spacing()[0] - 1.6e-2).abs() < 1e-15);
    assert!((g.velocity()[0].x - 3.6e-3).abs() < 1e-15);
}

/// The file and line of a rejection.
fn where_(e: Error) -> (String, usize, String) {
    match e {
        Error::Parse { file, line, what } => (file, line, what),
        other => panic!("expected a parse error, got {other:?}"),
    }
}

#[test]
fn pivlab_rejections_name_file_and_line() {
    let (f, l, w) =
        where_(parse_pivlab(PIVLAB, "p.txt", None, &Units::new("px", "frame")).unwrap_err());
    assert_eq!((f.as_str(), l), ("p.txt", 3));
    assert!(w.contains("[m]") && w.contains("[px]"), "{w}");
    let px = PIVLAB.replace(
        "x [m],y [m],u [m/s],v [m/s]",
        "x [px],y [px],u [px/frame],v [px/frame]",
    );
    let (_, l, w) = where_(parse_pivlab(&px, "p.txt", None, &um_h()).unwrap_err());
    assert_eq!(l, 3, "{w}");
    let bad = PIVLAB.replace("3e-09,0,1", "3e-09,zero,1");
    let (_, l, w) = where_(parse_pivlab(&bad, "p.txt", None, &um_h()).unwrap_err());
    assert_eq!(l, 5);
    assert!(w.contains("'zero'"), "{w}");
    // A vector given twice names its line.
    let twice = format!("{PIVLAB}0,0,1e-09,-2e-09,1\r\n");
    let (_, l, w) = where_(parse_pivlab(&twice, "p.txt", None, &um_h()).unwrap_err());
    assert_eq!(l, 8, "{w}");
    let bare: String = PIVLAB.lines().skip(3).map(|l| format!("{l}\n")).collect();
    assert!(parse_pivlab(&bare, "p.txt", None, &um_h()).is_err());
    // Px stays px.
    let g = parse_pivlab(&px, "p.txt", None, &Units::new("px", "frame")).unwrap();
    assert_eq!(g.spacing(), [1.6e-5, 1.6e-5]);
}

/// OpenPIV's `tools.save` output (tab-delimited, `%.4e`): a 3 × 1 row of vectors, the second
/// flagged invalid, the third under the image mask; the first valid.
const OPENPIV: &str = "# x\ty\tu\tv\tflags\tmask
1.6000e+01\t1.6000e+01\t2.0000e+00\t-1.0000e+00\t0.0000e+00\t0.0000e+00
4.8000e+01\t1.6000e+01\t9.0000e+00\t9.0000e+00\t1.0000e+00\t0.0000e+00
8.0000e+01\t1.6000e+01\t0.0000e+00\t0.0000e+00\t0.0000e+00\t1.0000e+00
";

#[test]
fn openpiv_honours_flags_and_masks() {
    // Pixels of 0.5 µm, velocities in px/frame with a frame every 0.25 h: 2 µm/h per px/frame.
    let f = parse_openpiv(OPENPIV, "exp_001.txt", [0.5, 2.0]).unwrap();
    assert_eq!(f.shape(), (3, 1));
    assert_eq!(f.spacing()[0], 16.0);
    assert_eq!(f.origin().x, 8.0);
    assert_eq!(f.velocity()[0].x, 4.0);
    assert_eq!(f.velocity()[0].y, -2.0);
    assert_eq!(f.masked_count(), 2);
    // Flag 2 (interpolated) is kept.
    let interpolated = OPENPIV.replace("9.0000e+00\t1.0000e+00", "9.0000e+00\t2.0000e+00");
    assert_eq!(
        parse_openpiv(&interpolated, "e.txt", [1.0, 1.0])
            .unwrap()
            .masked_count(),
        1
    );
    let (f, l, w) = where_(
        parse_openpiv(
            &OPENPIV.replace("9.0000e+00\t9", "x\t9"),
            "e.txt",
            [1.0, 1.0],
        )
        .unwrap_err(),
    );
    assert_eq!((f.as_str(), l), ("e.txt", 3));
    assert!(w.contains("'x'"), "{w}");
    assert!(matches!(
        parse_openpiv(OPENPIV, "e.txt", [0.0, 1.0]),
        Err(Error::InvalidParameter { .. })
    ));
}

#[test]
fn series_of_files_share_one_grid() {
    let dir = std::env::temp_dir().join(format!("swirl-piv-tools-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let a = dir.join("a.txt");
    let b = dir.join("b.txt");
    std::fs::write(&a, PIVLAB).unwrap();
    std::fs::write(&b, PIVLAB.replace("1e-09,-2e-09", "2e-09,-2e-09")).unwrap();
    let d = read_pivlab(&[&a, &b], 0.5, None, um_h()).unwrap();
    assert_eq!(d.series.frames().len(), 2);
    assert_eq!(d.masked, 2);
    assert!((d.series.frames()[1].velocity()[0].x - 7.2).abs() < 1e-12);
    std::fs::write(&a, OPENPIV).unwrap();
    std::fs::write(&b, OPENPIV.replace("8.0000e+01", "1.1200e+02")).unwrap();
    let (f, _, w) = where_(read_openpiv(&[&a, &b], 1.0, [1.0, 1.0], um_h()).unwrap_err());
    assert!(f.ends_with("b.txt") && w.contains("differs"), "{f}: {w}");
    std::fs::remove_dir_all(&dir).unwrap();
}
