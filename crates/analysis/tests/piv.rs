//! PIV readers: values read back exactly, masks counted, and every malformed input rejected with
//! an error that names the file and the line.

use swirl_analysis::{Error, Units, parse_imagej_piv, parse_piv_csv, read_imagej_piv};

/// A 3 × 2 grid (spacing 16 µm) over two frames; frame 1 lacks the point (32, 16) and has a NaN.
const CSV: &str = "\
frame,x [µm],y [µm],vx [µm/h],vy [µm/h],quality
0,0,0,1.0,2.0,1
0,16,0,1.5,2.5,1
0,32,0,-1.0,0.5,1
0,0,16,0.0,0.0,1
0,16,16,3.0,-3.0,1
0,32,16,1.0,1.0,1
# a comment
1,0,0,2.0,2.0,1
1,16,0,NaN,NaN,0
1,32,0,1.0,1.0,1
1,0,16,1.0,1.0,1
1,16,16,1.0,1.0,1
";

#[test]
fn csv_is_read_with_units_grid_and_masks() {
    let d = parse_piv_csv(CSV, "cells.csv", 10.0 / 60.0, None).unwrap();
    assert_eq!(d.units, Units::new("µm", "h"));
    let frames = d.series.frames();
    assert_eq!(frames.len(), 2);
    assert_eq!(frames[0].shape(), (3, 2));
    assert_eq!(frames[0].spacing(), [16.0, 16.0]);
    // Row-major: (ix, iy) = (1, 1) is index 4.
    assert_eq!(frames[0].velocity()[4].x, 3.0);
    assert_eq!(frames[0].velocity()[2].y, 0.5);
    assert_eq!(d.masked, 2);
    assert!(!frames[1].is_valid(1) && !frames[1].is_valid(5));
    assert!((d.series.frame_interval() - 1.0 / 6.0).abs() < 1e-15);
    // Units from the caller when the header has none; a conflict is an error.
    let plain = CSV.replace(" [µm]", "").replace(" [µm/h]", "");
    let d = parse_piv_csv(&plain, "plain.csv", 1.0, Some(Units::new("px", "frame"))).unwrap();
    assert_eq!(d.units.length, "px");
    let e = parse_piv_csv(CSV, "cells.csv", 1.0, Some(Units::new("mm", "h"))).unwrap_err();
    assert!(e.to_string().contains("differ"), "{e}");
}

/// The error of a malformed file, with its line.
fn rejected(text: &str) -> (usize, String) {
    match parse_piv_csv(text, "bad.csv", 1.0, Some(Units::new("µm", "h"))) {
        Err(Error::Parse { file, line, what }) => {
            assert_eq!(file, "bad.csv");
            (line, what)
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
}

#[test]
fn malformed_csv_names_file_and_line() {
    let header = "frame,x,y,vx,vy\n";
    assert_eq!(rejected("").0, 1);
    let (l, w) = rejected("frame,x,y,vx\n0,0,0,1\n");
    assert_eq!(l, 1);
    assert!(w.contains("'vy'"), "{w}");
    let (l, w) = rejected(&format!("{header}0,0,0,1,1\n0,1,0,abc,1\n"));
    assert_eq!(l, 3);
    assert!(w.contains("'abc'"), "{w}");
    let (l, _) = rejected(&format!("{header}0,0,0,1,1\n0,1,0,1\n"));
    assert_eq!(l, 3);
    // Ragged grid: x = 2.3 next to 0, 1, 2 (0.3 does not divide 1).
    let (l, w) = rejected(&format!(
        "{header}0,0,0,1,1\n0,1,0,1,1\n0,2,0,1,1\n0,2.3,1,1,1\n"
    ));
    assert_eq!(l, 5);
    assert!(w.contains("regular grid"), "{w}");
    // A duplicate vector.
    let (l, w) = rejected(&format!("{header}0,0,0,1,1\n0,1,0,1,1\n0,0,0,2,2\n"));
    assert_eq!(l, 4);
    assert!(w.contains("line 2"), "{w}");
    // A missing frame, a fractional frame, infinite velocity, NaN position.
    assert!(
        rejected(&format!(
            "{header}0,0,0,1,1\n0,1,0,1,1\n2,0,0,1,1\n2,1,0,1,1\n"
        ))
        .1
        .contains("missing")
    );
    assert_eq!(rejected(&format!("{header}0,0,0,1,1\n0.5,1,0,1,1\n")).0, 3);
    assert_eq!(rejected(&format!("{header}0,0,0,1,1\n0,1,0,inf,1\n")).0, 3);
    assert_eq!(rejected(&format!("{header}0,0,0,1,1\n0,NaN,0,1,1\n")).0, 3);
    // Header only; no units anywhere.
    assert!(rejected(header).1.contains("no data"));
    match parse_piv_csv(
        &format!("{header}0,0,0,1,1\n0,1,0,1,1\n"),
        "u.csv",
        1.0,
        None,
    ) {
        Err(Error::Parse { line: 1, what, .. }) => assert!(what.contains("units")),
        other => panic!("{other:?}"),
    }
    // A frame with every vector missing.
    let (_, w) = rejected(&format!("{header}0,0,0,1,1\n0,1,0,1,1\n1,0,0,NaN,1\n"));
    assert!(w.contains("frame 1"), "{w}");
}

#[test]
fn imagej_frames_are_scaled_and_checked() {
    // x y ux uy mag ang p … in pixels; two columns of 3 rows, spacing 8 px.
    let text = "\
# ImageJ PIV
4 4 1.0 0.5 1.1 0.4 0.9
12 4 -1.0 0.0 1.0 3.1 0.8
4 12 NaN NaN NaN NaN 0
12 12 2.0 2.0 2.8 0.7 0.9
4 20 0.0 1.0 1.0 1.5 0.9
12 20 0.5 0.5 0.7 0.7 0.9
";
    // 0.5 µm per pixel, 10 min = 1/6 h between frames: v = u · 0.5 · 6 µm/h.
    let f = parse_imagej_piv(text, "frame_000.txt", 0.5, 1.0 / 6.0).unwrap();
    assert_eq!(f.shape(), (2, 3));
    assert_eq!(f.spacing(), [4.0, 4.0]);
    assert!((f.velocity()[0].x - 3.0).abs() < 1e-12 && (f.velocity()[0].y - 1.5).abs() < 1e-12);
    assert_eq!(f.masked_count(), 1);
    match parse_imagej_piv("4 4 1.0\n", "f.txt", 1.0, 1.0) {
        Err(Error::Parse { line: 1, .. }) => {}
        other => panic!("{other:?}"),
    }
    match parse_imagej_piv("4 4 1 1\n12 4 x 1\n", "f.txt", 1.0, 1.0) {
        Err(Error::Parse { line: 2, file, .. }) => assert_eq!(file, "f.txt"),
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        parse_imagej_piv("", "f.txt", 1.0, 1.0),
        Err(Error::Parse { .. })
    ));
    assert!(matches!(
        parse_imagej_piv(text, "f.txt", -1.0, 1.0),
        Err(Error::InvalidParameter { .. })
    ));
    // Files: a missing one is an I/O error naming it; differing grids are rejected.
    let dir = std::env::temp_dir().join(format!("swirl-piv-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (a, b) = (dir.join("a.txt"), dir.join("b.txt"));
    std::fs::write(&a, text).unwrap();
    std::fs::write(&b, "0 0 1 1\n10 0 1 1\n0 10 1 1\n10 10 1 1\n").unwrap();
    let d = read_imagej_piv(&[&a, &a], 0.5, 1.0, Units::new("µm", "h")).unwrap();
    assert_eq!(d.series.frames().len(), 2);
    assert_eq!(d.masked, 2);
    match read_imagej_piv(&[&a, &b], 0.5, 1.0, Units::new("µm", "h")) {
        Err(Error::Parse { file, .. }) => assert!(file.ends_with("b.txt")),
        other => panic!("{other:?}"),
    }
    let missing = dir.join("nope.txt");
    match read_imagej_piv(&[&missing], 0.5, 1.0, Units::new("µm", "h")) {
        Err(Error::Io { file, .. }) => assert!(file.ends_with("nope.txt")),
        other => panic!("{other:?}"),
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
