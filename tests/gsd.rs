//! GSD trajectories: swirl → GSD → swirl gives the same bits for every field of every frame (the
//! f64 log chunks), the schema's float32 chunks hold the same values rounded, a chunk missing from
//! a later frame takes frame 0's (the HOOMD schema's rule), and a damaged file is an error naming
//! the file. GSD's own Python package reads and writes against swirl in `tests/gsd_python.rs`.

use hoomd_gsd::file_layer::{GsdFile, Mode};
use swirl::geometry::Vec2;
use swirl::io::Frame;
use swirl::io::gsd::{read_gsd, write_gsd};

fn frames() -> Vec<Frame> {
    let mk = |k: usize| {
        // A different number of particles in each frame, as cells that divide give.
        let n = 40 + 3 * k;
        let pos: Vec<Vec2> = (0..n)
            .map(|i| {
                Vec2::new(
                    (i as f64 * 0.7331 + k as f64).sin() * 9.0,
                    (i as f64 / 3.0).cos() * 7.0 + 1e-9,
                )
            })
            .collect();
        Frame {
            time: Some(0.01 * (k as f64 + 1.0) / 3.0),
            domain: (k != 2).then_some([100.0 / 3.0, 17.0]),
            species: (0..n)
                .map(|i| if i >= 35 { "R" } else { "C" }.into())
                .collect(),
            velocities: Some(
                pos.iter()
                    .map(|p| Vec2::new(p.y * 1e-3, -p.x / 7.0))
                    .collect(),
            ),
            polarities: Some(
                (0..n)
                    .map(|i| {
                        let t = i as f64 * 0.37 - 3.0;
                        Vec2::new(t.cos(), t.sin())
                    })
                    .collect(),
            ),
            radii: Some(
                (0..n)
                    .map(|i| 0.85 + 0.3 * i as f64 / n as f64 + k as f64 * 1e-3)
                    .collect(),
            ),
            ids: Some((0..n as u64).map(|i| 1000 + 7 * i + k as u64).collect()),
            positions: pos,
        }
    };
    (0..3).map(mk).collect()
}

fn bits(v: &[Vec2]) -> Vec<u64> {
    v.iter()
        .flat_map(|p| [p.x.to_bits(), p.y.to_bits()])
        .collect()
}

fn dir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("swirl-gsd-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn swirl_gsd_swirl_gives_the_same_bits() {
    let d = dir("round");
    let path = d.join("t.gsd");
    let written = frames();
    write_gsd(&path, &written, &[0, 500, 1000]).unwrap();
    let (back, steps) = read_gsd(&path).unwrap();
    assert_eq!(steps, vec![0, 500, 1000]);
    for (a, b) in written.iter().zip(&back) {
        assert_eq!(bits(&a.positions), bits(&b.positions));
        assert_eq!(
            bits(a.velocities.as_ref().unwrap()),
            bits(b.velocities.as_ref().unwrap())
        );
        assert_eq!(
            bits(a.polarities.as_ref().unwrap()),
            bits(b.polarities.as_ref().unwrap())
        );
        assert_eq!(a.radii, b.radii);
        assert_eq!(a.ids, b.ids);
        assert_eq!(
            (a.time, a.domain, &a.species),
            (b.time, b.domain, &b.species)
        );
    }
    // The schema's own chunks hold the same values as float32.
    let f = GsdFile::open(&path, Mode::Read).unwrap();
    let p: Vec<[f32; 3]> = f
        .iter_arrays::<f32, 3>(1, "particles/position")
        .unwrap()
        .collect();
    assert_eq!(p[7][0], written[1].positions[7].x as f32);
    assert_eq!(p[7][2], 0.0);
    let q: Vec<[f32; 4]> = f
        .iter_arrays::<f32, 4>(0, "particles/orientation")
        .unwrap()
        .collect();
    let angle = 2.0 * f64::from(q[3][3]).atan2(f64::from(q[3][0]));
    let n = written[0].polarities.as_ref().unwrap()[3];
    assert!((angle.cos() - n.x).abs() < 1e-6 && (angle.sin() - n.y).abs() < 1e-6);
    let diameter: Vec<f32> = f
        .iter_scalars::<f32>(0, "particles/diameter")
        .unwrap()
        .collect();
    assert_eq!(
        diameter[4],
        (2.0 * written[0].radii.as_ref().unwrap()[4]) as f32
    );
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_missing_chunk_takes_frame_zeros_and_damage_is_named() {
    let d = dir("fallback");
    let path = d.join("h.gsd");
    {
        // A file written by another program, float32 only, types and typeid in frame 0 alone.
        let mut f = GsdFile::create(&path, "other", "hoomd", (1, 4)).unwrap();
        for k in 0..2u64 {
            f.write_scalars("configuration/step", [k * 10]).unwrap();
            f.write_scalars("configuration/box", [8.0f32, 6.0, 1.0, 0.0, 0.0, 0.0])
                .unwrap();
            f.write_scalars("particles/N", [2u32]).unwrap();
            f.write_arrays(
                "particles/position",
                [[1.0f32 + k as f32, 2.0, 0.0], [-1.5, 0.25, 0.0]],
            )
            .unwrap();
            if k == 0 {
                f.write_scalars("particles/typeid", [1u32, 0]).unwrap();
                f.write_arrays("particles/types", [*b"A\0\0\0", *b"big\0"])
                    .unwrap();
            }
            f.end_frame().unwrap();
        }
        f.sync_all().unwrap();
    }
    let (frames, steps) = read_gsd(&path).unwrap();
    assert_eq!(steps, vec![0, 10]);
    assert_eq!(frames[1].positions[0], Vec2::new(2.0, 2.0));
    assert_eq!(frames[1].species, vec!["big".to_string(), "A".to_string()]);
    assert_eq!(frames[0].domain, Some([8.0, 6.0]));
    assert!(frames[0].velocities.is_none() && frames[0].radii.is_none());
    // A damaged file: the error names it.
    std::fs::write(&path, b"GSD? not really").unwrap();
    let e = read_gsd(&path).unwrap_err();
    assert!(e.file.ends_with("h.gsd"), "{e}");
    assert!(read_gsd(&d.join("absent.gsd")).is_err());
    std::fs::remove_dir_all(&d).unwrap();
}

/// A scene's trajectory written as GSD holds the same frames, bit for bit, as the same scene's
/// extended XYZ: two writers, two readers, one run.
#[test]
fn a_scene_writes_the_same_trajectory_as_gsd_and_as_xyz() {
    let toml = |format: &str| {
        format!(
            "name = \"traj\"\nseed = 3\n[model]\nkind = \"soft_disks\"\nbox_side = 12.0\n\
             [dynamics]\neffective_temperature = 1e-3\npersistence_time = 1.0\ntransient = 1.0\n\
             duration = 3.0\nsnapshot_interval = 0.5\n[observables]\n\
             trajectory = {{ every = 2{format} }}\n"
        )
    };
    let d = dir("scene");
    let run = |text: &str, out: &str| {
        let scene = swirl::scene::Scene::from_toml(text, "traj.toml").unwrap();
        swirl::scene::run_scene(&scene, &d.join(out), &mut |_, _| {}).unwrap()
    };
    let res = run(&toml(""), "xyz");
    run(&toml(", format = \"gsd\""), "gsd");
    let xyz = swirl::io::xyz::read_xyz_frames(&d.join("xyz/trajectory.xyz")).unwrap();
    let (gsd, steps) = read_gsd(&d.join("gsd/trajectory.gsd")).unwrap();
    assert_eq!(xyz.len() as u64, res.snapshots.div_ceil(2));
    assert_eq!(gsd.len(), xyz.len());
    for (a, b) in xyz.iter().zip(&gsd) {
        assert_eq!(bits(&a.positions), bits(&b.positions));
        assert_eq!(
            bits(a.velocities.as_ref().unwrap()),
            bits(b.velocities.as_ref().unwrap())
        );
        assert_eq!((&a.radii, a.domain, a.time), (&b.radii, b.domain, b.time));
        let n = |f: &Frame| bits(f.polarities.as_ref().expect("polarities"));
        assert_eq!(n(a), n(b));
    }
    // Steps of dt = 0.01: the first snapshot after the transient of 1.0, then every 2 × 0.5.
    assert_eq!(steps[0], 150);
    assert_eq!(steps[1] - steps[0], 100);
    std::fs::remove_dir_all(&d).unwrap();
}
/// Every 64-bit word of a valid file set to a huge value in turn: refused with an error naming
/// the file or read, never a panic (hoomd-gsd 1.4.0 asserts on a damaged index; swirl refuses).
#[test]
fn damaged_files_are_refused_not_panicked_on() {
    let d = dir("damaged");
    let path = d.join("v.gsd");
    write_gsd(&path, &frames()[..1], &[0]).unwrap();
    let good = std::fs::read(&path).unwrap();
    let bad = d.join("bad.gsd");
    let mut refused = 0;
    for w in 0..good.len() / 8 {
        let mut b = good.clone();
        b[8 * w..8 * w + 8].copy_from_slice(&(1u64 << 40).to_ne_bytes());
        std::fs::write(&bad, &b).unwrap();
        let r = std::panic::catch_unwind(|| read_gsd(&bad));
        let r = r.unwrap_or_else(|_| panic!("word {w}: read_gsd panicked"));
        if let Err(e) = r {
            assert!(e.file.ends_with("bad.gsd"), "{e}");
            refused += 1;
        }
    }
    assert!(refused > 0);
    std::fs::remove_dir_all(&d).unwrap();
}
