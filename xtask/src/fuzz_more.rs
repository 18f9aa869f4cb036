//! The fuzzer's readers of folders and sweeps, and its memory-bounded cases: a PIV series as a
//! folder of per-frame files (ImageJ, PIVlab, OpenPIV; the fuzzed text is cut into frames at
//! `@@` lines and written as `fuzz_000.txt`, `fuzz_001.txt`, …), sweep specs read and planned,
//! and inputs whose numbers ask for more memory than the limit (`SWIRL_MEMORY_LIMIT`, set to
//! 1 GB for the run): a scene whose G(q) lattice is built once the scene is accepted, and PIV
//! CSVs over huge coordinate ranges. An input the memory check lets through that then cannot be
//! allocated aborts the fuzzer: the count of aborts is the fuzzer's exit status.

use std::path::{Path, PathBuf};

use crate::fuzz_case::Reader;

const IMAGEJ: &str = "4 4 1.0 0.5 1.1 0.4 0.9\n12 4 -1.0 0.0 1.0 3.1 0.8\n4 12 NaN NaN NaN NaN 0\n12 12 2.0 2.0 2.8 0.7 0.9\n@@\n4 4 1.5 0.5 1.1 0.4 0.9\n12 4 -1.0 0.5 1.0 3.1 0.8\n4 12 1.0 NaN NaN NaN 0\n12 12 2.0 1.0 2.8 0.7 0.9\n";

const PIVLAB: &str = "PIVlab, ASCII chart output - 16-Dec-2026\nFRAME: 1, filenames: a.tif & b.tif\nx [m],y [m],u [m/s],v [m/s],Vector type [-]\n0,0,1e-09,-2e-09,1\n1.6e-05,0,3e-09,0,1\n0,1.6e-05,5e-10,5e-10,2\n1.6e-05,1.6e-05,NaN,NaN,0\n@@\nPIVlab, ASCII chart output - 16-Dec-2026\nFRAME: 2, filenames: b.tif & c.tif\nx [m],y [m],u [m/s],v [m/s],Vector type [-]\n0,0,2e-09,-2e-09,1\n1.6e-05,0,3e-09,1e-09,1\n0,1.6e-05,5e-10,5e-10,2\n1.6e-05,1.6e-05,1e-09,NaN,0\n";

const OPENPIV: &str = "# x\ty\tu\tv\tflags\tmask\n1.6000e+01\t1.6000e+01\t2.0000e+00\t-1.0000e+00\t0.0000e+00\t0.0000e+00\n4.8000e+01\t1.6000e+01\t9.0000e+00\t9.0000e+00\t1.0000e+00\t0.0000e+00\n1.6000e+01\t4.8000e+01\t0.0000e+00\t0.0000e+00\t0.0000e+00\t1.0000e+00\n@@\n# x\ty\tu\tv\tflags\tmask\n1.6000e+01\t1.6000e+01\t1.0000e+00\t-1.0000e+00\t0.0000e+00\t0.0000e+00\n4.8000e+01\t1.6000e+01\t3.0000e+00\t9.0000e+00\t1.0000e+00\t0.0000e+00\n1.6000e+01\t4.8000e+01\t0.0000e+00\t1.0000e+00\t0.0000e+00\t1.0000e+00\n";

const SWEEP: &str = "name = \"fuzz\"\nretries = 1\nseeds = [1, 2]\n[scene]\nname = \"s\"\nseed = 4\n[scene.model]\nkind = \"soft_disks\"\nbox_side = 10.0\n[scene.dynamics]\neffective_temperature = 1e-2\npersistence_time = 1.0\nduration = 20.0\nsnapshot_interval = 0.5\n[[axis]]\nkey = \"dynamics.persistence_time\"\nvalues = [0.5, 2.0]\n[[axis]]\nkey = \"dynamics.effective_temperature\"\nrange = { from = 1e-2, to = 1e-1, points = 3, scale = \"log\" }\n[merge]\ncolumns = [\"tau_alpha.value\"]\n";

/// A scene whose G(q) tables are large but allowed: mutations of its numbers ask for more.
const BIG_SCENE: &str = "name = \"big\"\nseed = 1\n[model]\nkind = \"soft_disks\"\nbox_side = 300.0\n[dynamics]\neffective_temperature = 0.001\npersistence_time = 2.0\nduration = 10.0\nsnapshot_interval = 1.0\n[observables]\nvelocity_structure = { q_max = 3.0, blocks = 4 }\n";

/// A PIV CSV on a grid of 16: mutations put points 10¹⁵⁺ apart.
const FAR_CSV: &str = "frame,x [um],y [um],vx [um/h],vy [um/h]\n0,0,0,1,2\n0,16,0,1,2\n0,0,16,1,2\n0,16,16,3,2\n1,0,0,1,2\n1,16,0,1,2\n1,0,16,1,2\n1,16,16,1,2\n";

/// The fuzzed text as per-frame files in a folder of its own; their paths.
fn frames_on_disk(text: &str) -> std::io::Result<(PathBuf, Vec<PathBuf>)> {
    use std::sync::atomic::{AtomicU64, Ordering};
    static NEXT: AtomicU64 = AtomicU64::new(0);
    let k = NEXT.fetch_add(1, Ordering::Relaxed) % 64;
    let dir = std::env::temp_dir().join(format!("swirl-fuzz-{}-{k}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir)?;
    let mut paths = Vec::new();
    for (i, frame) in text.split("\n@@\n").enumerate().take(50) {
        let p = dir.join(format!("fuzz_{i:03}.txt"));
        std::fs::write(&p, frame)?;
        paths.push(p);
    }
    Ok((dir, paths))
}

/// Reads the frames of `text` with `read`, removing the folder after.
fn folder(
    text: &str,
    read: impl Fn(&[&Path]) -> Result<swirl::analysis::PivData, swirl::analysis::Error>,
) -> Result<(), String> {
    let (dir, paths) = frames_on_disk(text).map_err(|e| format!("fuzz_000.txt: {e}"))?;
    let refs: Vec<&Path> = paths.iter().map(PathBuf::as_path).collect();
    let r = read(&refs).map(|_| ()).map_err(|e| e.to_string());
    let _ = std::fs::remove_dir_all(&dir);
    r
}

fn units() -> swirl::analysis::Units {
    swirl::analysis::Units::new("µm", "h")
}

/// The readers of folders, sweeps and the memory-bounded cases.
pub(crate) fn readers() -> Vec<Reader> {
    vec![
        Reader {
            name: "PIV folder (ImageJ)",
            valid: IMAGEJ,
            file: "fuzz_00",
            read: |t, _| {
                folder(t, |p| {
                    swirl::analysis::read_imagej_piv(p, 0.5, 1.0, units())
                })
            },
        },
        Reader {
            name: "PIV folder (PIVlab)",
            valid: PIVLAB,
            file: "fuzz_00",
            read: |t, _| folder(t, |p| swirl::analysis::read_pivlab(p, 1.0, None, units())),
        },
        Reader {
            name: "PIV folder (OpenPIV)",
            valid: OPENPIV,
            file: "fuzz_00",
            read: |t, _| {
                folder(t, |p| {
                    swirl::analysis::read_openpiv(p, 1.0, [0.5, 0.5], units())
                })
            },
        },
        Reader {
            name: "sweep spec (planned)",
            valid: SWEEP,
            file: "fuzz-sweep.toml",
            read: |t, f| {
                let spec = swirl::sweep::SweepSpec::from_toml(t, Path::new(f))
                    .map_err(|e| e.to_string())?;
                swirl::sweep::plan(&spec, Path::new("/nonexistent/fuzz"), 0)
                    .map(|_| ())
                    .map_err(|e| e.to_string())
            },
        },
        Reader {
            name: "scene + G(q) lattice (memory)",
            valid: BIG_SCENE,
            file: "big.toml",
            read: |t, f| {
                let s = swirl::scene::Scene::from_toml(t, f).map_err(|e| e.to_string())?;
                lattice(&s);
                Ok(())
            },
        },
        Reader {
            name: "PIV CSV, far points (memory)",
            valid: FAR_CSV,
            file: "far.csv",
            read: |t, f| {
                swirl::analysis::parse_piv_csv(t, f, 1.0, None)
                    .map(|_| ())
                    .map_err(|e| e.to_string())
            },
        },
    ]
}

/// Builds the accepted scene's wave-vector lattice (its largest table after the cells), which
/// the scene's memory check must have bounded.
fn lattice(s: &swirl::scene::Scene) {
    if let (swirl::scene::Model::SoftDisks(m), Some(g)) =
        (&s.model, &s.observables.velocity_structure)
        && let Ok(b) = swirl::geometry::PeriodicBox::new(m.sides()[0], m.sides()[1])
    {
        let _ = swirl::geometry::QLattice::new(&b, g.q_max);
    }
}
