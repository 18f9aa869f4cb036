//! `cargo xtask fuzz [--cases N | --quick]`: property-based fuzzing of every reader (scenes,
//! configurations, trajectories, PIV CSV, PIVlab ASCII, OpenPIV text, ImageJ PIV, the PIV folder
//! formats, sweep specs and memory-bounded cases: `fuzz_more`) with
//! proptest — arbitrary bytes, and mutations of valid
//! files (truncation, deleted and duplicated lines, swapped columns, NaN/inf/huge/garbage tokens,
//! duplicated keys). Counts panics (must be 0) and rejections that fail to name the file and the
//! line or key (must be 0); writes `target/fuzz/report.json`.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::process::ExitCode;

use crate::fuzz_case::{Reader, Row};
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

const SCENE: &str = r#"name = "fuzz"
seed = 1
[model]
kind = "soft_disks"
box_side = 20.0
packing_fraction = 1.0
[dynamics]
effective_temperature = 0.001
persistence_time = 2.0
duration = 10.0
snapshot_interval = 1.0
[observables]
velocity_structure = { q_max = 1.0, blocks = 4 }
velocity_correlation = { r_max = 5.0, bin_width = 0.5, blocks = 4 }
[predictions]
modes = true
"#;

const XYZ: &str = "3\nLattice=\"10 0 0 0 10 0 0 0 1\" Properties=species:S:1:pos:R:2:radius:R:1 Time=0\nA 1.0 2.0 1.0\nA 3.5 2.0 0.9\nA 5.0 7.0 1.1\n";

const TRAJECTORY: &str = "2\nLattice=\"10 0 0 0 10 0 0 0 1\" Properties=species:S:1:pos:R:2:velo:R:2:radius:R:1:polarity:R:2 Time=0 pbc=\"T T F\"\nC 1e0 2e0 1e-2 -2e-2 1e0 1e0 0e0\nR 3.5e0 2e0 0e0 1e-3 9e-1 0e0 1e0\n2\nProperties=species:S:1:pos:R:2:velo:R:2 Time=5e-1\nC 1.1e0 2e0 1e-2 -2e-2\nR 3.5e0 2.1e0 0e0 1e-3\n";

const SAMOS: &str = "# id type radius x y z vx vy vz nx ny nz omega\n0 1 1.0 0.5 0.5 0 0 0 0 1 0 0 0\n1 1 1.0 2.5 0.5 0 0 0 0 1 0 0 0\n2 1 1.0 1.5 2.0 0 0 0 0 1 0 0 0\n";

const TABLE: &str = "# x y radius\n0.5 0.5 1.0\n2.5 0.5 1.0\n1.5 2.0 1.0\n";

const CSV: &str = "frame,x [um],y [um],vx [um/h],vy [um/h]\n0,0,0,1,2\n0,16,0,1,2\n0,0,16,1,2\n0,16,16,NaN,2\n1,0,0,1,2\n1,16,0,1,2\n1,0,16,1,2\n1,16,16,1,2\n";

const IMAGEJ: &str = "4 4 1.0 0.5 1.1 0.4 0.9\n12 4 -1.0 0.0 1.0 3.1 0.8\n4 12 NaN NaN NaN NaN 0\n12 12 2.0 2.0 2.8 0.7 0.9\n";

const PIVLAB: &str = "PIVlab, ASCII chart output - 16-Dec-2026\nFRAME: 1, filenames: a.tif & b.tif\nx [m],y [m],u [m/s],v [m/s],Vector type [-]\n0,0,1e-09,-2e-09,1\n1.6e-05,0,3e-09,0,1\n0,1.6e-05,5e-10,5e-10,2\n1.6e-05,1.6e-05,NaN,NaN,0\n";

const OPENPIV: &str = "# x\ty\tu\tv\tflags\tmask\n1.6000e+01\t1.6000e+01\t2.0000e+00\t-1.0000e+00\t0.0000e+00\t0.0000e+00\n4.8000e+01\t1.6000e+01\t9.0000e+00\t9.0000e+00\t1.0000e+00\t0.0000e+00\n1.6000e+01\t4.8000e+01\t0.0000e+00\t0.0000e+00\t0.0000e+00\t1.0000e+00\n";

fn readers() -> Vec<Reader> {
    let mut all = vec![
        Reader {
            name: "scene (TOML)",
            valid: SCENE,
            file: "fuzz.toml",
            read: |t, f| {
                swirl::scene::Scene::from_toml(t, f)
                    .map(|_| ())
                    .map_err(|e| e.to_string())
            },
        },
        Reader {
            name: "configuration (extended XYZ)",
            valid: XYZ,
            file: "fuzz.xyz",
            read: read_config,
        },
        Reader {
            name: "trajectory (extended XYZ)",
            valid: TRAJECTORY,
            file: "traj.xyz",
            read: |t, f| {
                swirl::io::xyz::parse_xyz_frames(t, f)
                    .map(|_| ())
                    .map_err(|e| e.to_string())
            },
        },
        Reader {
            name: "configuration (SAMoS)",
            valid: SAMOS,
            file: "fuzz.dat",
            read: read_config,
        },
        Reader {
            name: "configuration (table)",
            valid: TABLE,
            file: "fuzz.txt",
            read: read_config,
        },
    ];
    all.extend(piv_readers());
    all.extend(crate::fuzz_more::readers());
    all
}

/// The PIV readers.
fn piv_readers() -> Vec<Reader> {
    vec![
        Reader {
            name: "PIV CSV",
            valid: CSV,
            file: "fuzz.csv",
            read: |t, f| {
                swirl::analysis::parse_piv_csv(t, f, 1.0, None)
                    .map(|_| ())
                    .map_err(|e| e.to_string())
            },
        },
        Reader {
            name: "PIVlab ASCII",
            valid: PIVLAB,
            file: "PIVlab_0001.txt",
            read: |t, f| {
                let units = swirl::analysis::Units::new("µm", "h");
                swirl::analysis::parse_pivlab(t, f, None, &units)
                    .map(|_| ())
                    .map_err(|e| e.to_string())
            },
        },
        Reader {
            name: "OpenPIV text",
            valid: OPENPIV,
            file: "exp1_001.txt",
            read: |t, f| {
                swirl::analysis::parse_openpiv(t, f, [0.5, 2.0])
                    .map(|_| ())
                    .map_err(|e| e.to_string())
            },
        },
        Reader {
            name: "ImageJ PIV",
            valid: IMAGEJ,
            file: "fuzz_000.txt",
            read: |t, f| {
                swirl::analysis::parse_imagej_piv(t, f, 0.5, 1.0)
                    .map(|_| ())
                    .map_err(|e| e.to_string())
            },
        },
    ]
}

fn read_config(t: &str, f: &str) -> Result<(), String> {
    swirl::io::config::parse_configuration(t, f)
        .map(|_| ())
        .map_err(|e| e.to_string())
}

const TOKENS: &[&str] = &[
    "NaN",
    "nan",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "1e999",
    "-0",
    "0",
    "",
    "abc",
    "\"",
    "=",
    "[",
    "]",
    "{",
    "}",
    ",",
    "99999999999999999999",
    "-1",
    "1e-320",
    "#",
    "\t",
    "µ",
    "[um]",
];

/// Mutations of a valid file.
fn mutated(valid: &'static str) -> impl Strategy<Value = String> {
    let lines: Vec<String> = valid.lines().map(str::to_string).collect();
    let n = lines.len();
    (
        0..7u8,
        0..n.max(1),
        0..n.max(1),
        0..TOKENS.len(),
        any::<u16>(),
        any::<u8>(),
    )
        .prop_map(move |(op, a, b, tok, at, byte)| {
            let mut l = lines.clone();
            match op {
                // Truncate anywhere.
                0 => {
                    let s = l.join("\n");
                    let cut = at as usize % (s.len() + 1);
                    return String::from_utf8_lossy(&s.as_bytes()[..cut]).into_owned();
                }
                1 => {
                    l.remove(a);
                }
                2 => {
                    let dup = l[a].clone();
                    l.insert(b, dup);
                }
                3 => {
                    // Swap two columns of a line (whitespace or comma separated).
                    let sep = if l[a].contains(',') { ',' } else { ' ' };
                    let mut f: Vec<String> = l[a].split(sep).map(str::to_string).collect();
                    if f.len() > 1 {
                        let (i, j) = (at as usize % f.len(), byte as usize % f.len());
                        f.swap(i, j);
                    }
                    l[a] = f.join(&sep.to_string());
                }
                4 | 5 => {
                    // Replace one token of a line.
                    let sep = if l[a].contains(',') { ',' } else { ' ' };
                    let mut f: Vec<String> = l[a].split(sep).map(str::to_string).collect();
                    let k = at as usize % f.len().max(1);
                    if let Some(x) = f.get_mut(k) {
                        *x = TOKENS[tok].to_string();
                    }
                    l[a] = f.join(&sep.to_string());
                }
                _ => {
                    // Insert a byte.
                    let mut s = l[a].clone().into_bytes();
                    let k = at as usize % (s.len() + 1);
                    s.insert(k, byte);
                    l[a] = String::from_utf8_lossy(&s).into_owned();
                }
            }
            l.join("\n")
        })
}

fn inputs(valid: &'static str) -> impl Strategy<Value = String> {
    prop_oneof![
        1 => prop::collection::vec(any::<u8>(), 0..300)
            .prop_map(|b| String::from_utf8_lossy(&b).into_owned()),
        1 => prop::collection::vec(prop::sample::select(TOKENS.to_vec()), 0..40)
            .prop_map(|t| t.join(" ")),
        6 => mutated(valid),
        // Several mutations in a row.
        2 => mutated(valid).prop_flat_map(move |_| mutated(valid)),
    ]
}

/// `[--cases N | --quick]` → the number of cases per reader.
fn parse(args: &[String]) -> Result<u32, String> {
    let mut cases: u32 = 100_000;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--quick" => cases = 2_000,
            "--cases" => {
                cases = it
                    .next()
                    .and_then(|v| v.parse().ok())
                    .ok_or("--cases needs a number")?
            }
            other => {
                return Err(format!(
                    "unknown option '{other}' for fuzz\nusage: cargo xtask fuzz [--cases N | --quick]"
                ));
            }
        }
    }
    Ok(cases)
}

/// `cases` generated inputs through one reader: panics, rejections, rejections that do not
/// name the file and a line or key. The valid example must be accepted.
fn fuzz_reader(r: &Reader, cases: u32) -> Result<Row, String> {
    let mut row = Row::new(r.name);
    let config = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    let rng = TestRng::deterministic_rng(RngAlgorithm::ChaCha);
    let mut runner = TestRunner::new_with_rng(config, rng);
    (r.read)(r.valid, r.file)
        .map_err(|e| format!("the valid {} example is rejected: {e}", r.name))?;
    let strategy = inputs(r.valid);
    for _ in 0..cases {
        let Ok(tree) = strategy.new_tree(&mut runner) else {
            continue;
        };
        let text = tree.current();
        row.cases += 1;
        match catch_unwind(AssertUnwindSafe(|| (r.read)(&text, r.file))) {
            Ok(Ok(())) => row.accepted += 1,
            Ok(Err(msg)) => {
                row.rejected += 1;
                // The file, and where in it: a line (readers, TOML syntax), a key, a frame or
                // particle, or the file as a whole.
                let located = ["line", "`", "frame", "particle", "the file"]
                    .iter()
                    .any(|w| msg.contains(w));
                if !msg.contains(r.file) || !located {
                    row.unnamed_rejections += 1;
                    row.example_unnamed.get_or_insert(msg);
                }
            }
            Err(_) => {
                row.panics += 1;
                row.example_panic.get_or_insert(text.clone());
            }
        }
    }
    Ok(row)
}

fn print_rows(rows: &[Row]) {
    println!(
        "{:<30} {:>9} {:>9} {:>9} {:>7} {:>9}",
        "reader", "cases", "accepted", "rejected", "panics", "unnamed"
    );
    for r in rows {
        println!(
            "{:<30} {:>9} {:>9} {:>9} {:>7} {:>9}",
            r.reader, r.cases, r.accepted, r.rejected, r.panics, r.unnamed_rejections
        );
        if let Some(p) = &r.example_panic {
            println!("  panic on: {p:?}");
        }
        if let Some(m) = &r.example_unnamed {
            println!("  rejection without file and line/key: {m}");
        }
    }
}

/// Runs the fuzzer.
pub fn run(args: &[String]) -> ExitCode {
    let cases = match parse(args) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    // The memory-bounded cases refuse above 1 GB, whatever the machine (set before any thread).
    // SAFETY: no other thread runs yet.
    unsafe { std::env::set_var(swirl::scene::memory::ENV, "1G") };
    // Panics are counted, not printed.
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let mut rows: Result<Vec<Row>, String> =
        readers().iter().map(|r| fuzz_reader(r, cases)).collect();
    if let Ok(r) = &mut rows {
        match crate::fuzz_gsd::fuzz_gsd(cases) {
            Ok(g) => r.push(g),
            Err(e) => rows = Err(e),
        }
    }
    std::panic::set_hook(hook);
    let rows = match rows {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
    };
    print_rows(&rows);
    let json = serde_json::to_string_pretty(&rows).expect("serialisable");
    let path = crate::report::target_dir().join("fuzz").join("report.json");
    if let Err(e) = crate::report::write_atomic(&path, json.as_bytes()) {
        eprintln!("error: {}: {e}", path.display());
        return ExitCode::FAILURE;
    }
    let bad = rows
        .iter()
        .any(|r| r.panics > 0 || r.unnamed_rejections > 0);
    if bad {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}
