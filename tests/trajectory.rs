//! Extended-XYZ trajectories: swirl → XYZ → swirl gives the same bits for every field of every
//! frame; a run's trajectory holds every snapshot with its exact velocities; malformed files are
//! rejected with the file and line.

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use swirl::geometry::Vec2;
use swirl::io::{
    Frame,
    xyz::{append_xyz_frame, parse_xyz_frames},
};
use swirl::scene::{Scene, run_scene};

fn bits(v: &[Vec2]) -> Vec<u64> {
    v.iter()
        .flat_map(|p| [p.x.to_bits(), p.y.to_bits()])
        .collect()
}

fn random_frame(rng: &mut Pcg64, n: usize, t: f64) -> Frame {
    let mut vec = |scale: f64| -> Vec<Vec2> {
        (0..n)
            .map(|_| {
                Vec2::new(
                    scale * (rng.random::<f64>() - 0.5),
                    scale * rng.random::<f64>(),
                )
            })
            .collect()
    };
    let (positions, velocities, polarities) = (vec(1e3), vec(1e-7), vec(2.0));
    Frame {
        time: Some(t),
        domain: Some([1e3 / 3.0, 517.25]),
        species: (0..n)
            .map(|i| if i % 7 == 0 { "R" } else { "C" }.into())
            .collect(),
        positions,
        velocities: Some(velocities),
        radii: Some((0..n).map(|i| 0.85 + 0.3 * (i as f64 / n as f64)).collect()),
        polarities: Some(polarities),
        ids: None,
    }
}

#[test]
fn written_frames_read_back_bit_for_bit() {
    let mut rng = Pcg64::seed_from_u64(5);
    let mut frames: Vec<Frame> = (0..3)
        .map(|k| random_frame(&mut rng, 50, 0.1 * k as f64))
        .collect();
    // Awkward numbers: tiny, negative zero, the largest allowed.
    frames[1].positions[0] = Vec2::new(-0.0, 1e-300);
    frames[1].velocities.as_mut().unwrap()[1] = Vec2::new(5e-324, -1e15);
    frames[2].domain = None;
    frames[2].polarities = None;
    let mut text = String::new();
    for f in &frames {
        append_xyz_frame(&mut text, f);
    }
    let back = parse_xyz_frames(&text, "round.xyz").unwrap();
    assert_eq!(back.len(), 3);
    for (a, b) in frames.iter().zip(&back) {
        assert_eq!(bits(&a.positions), bits(&b.positions));
        assert_eq!(
            bits(a.velocities.as_ref().unwrap()),
            bits(b.velocities.as_ref().unwrap())
        );
        assert_eq!(
            a.polarities.as_deref().map(bits),
            b.polarities.as_deref().map(bits)
        );
        let r = |f: &Frame| {
            f.radii
                .as_ref()
                .unwrap()
                .iter()
                .map(|x| x.to_bits())
                .collect::<Vec<_>>()
        };
        assert_eq!(r(a), r(b));
        assert_eq!(
            (a.time, a.domain, &a.species),
            (b.time, b.domain, &b.species)
        );
    }
}

#[test]
fn a_runs_trajectory_holds_every_snapshot_exactly() {
    let text = r#"
        name = "traj"
        seed = 3
        [model]
        kind = "soft_disks"
        box_side = 12.0
        [dynamics]
        effective_temperature = 1e-3
        persistence_time = 1.0
        transient = 1.0
        duration = 3.0
        snapshot_interval = 0.5
        [observables]
        trajectory = { every = 1 }
    "#;
    let scene = Scene::from_toml(text, "traj.toml").unwrap();
    let dir = std::env::temp_dir().join(format!("swirl-traj-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let res = run_scene(&scene, &dir, &mut |_, _| {}).unwrap();
    let frames = swirl::io::xyz::read_xyz_frames(&dir.join("trajectory.xyz")).unwrap();
    assert_eq!(frames.len() as u64, res.snapshots);
    // <|v|²> over the snapshots from the file's velocities equals the run's own.
    let msv: f64 = frames
        .iter()
        .map(|f| {
            let v = f.velocities.as_ref().unwrap();
            v.iter().map(|v| v.norm_squared()).sum::<f64>() / v.len() as f64
        })
        .sum::<f64>()
        / frames.len() as f64;
    assert!(
        (msv / res.mean_square_velocity - 1.0).abs() < 1e-13,
        "{msv} vs {}",
        res.mean_square_velocity
    );
    // The soft disks' radii (0.85–1.15 of the mean), the box, times one interval apart.
    let r = frames[0].radii.as_ref().unwrap();
    assert_eq!(r.len(), res.particles);
    assert!(r.iter().all(|&r| (0.85..=1.15).contains(&r)));
    assert_eq!(frames[0].domain, Some([12.0, 12.0]));
    let dt = frames[1].time.unwrap() - frames[0].time.unwrap();
    assert!((dt - 0.5).abs() < 1e-12);
    // Polarities: unit vectors, and v_i = v0 n_i + F_i/ζ with Σ F_i = 0 (pair forces), so
    // Σ v_i = v0 Σ n_i in every frame.
    let v0 = res.speed;
    for f in &frames {
        let n = f.polarities.as_ref().expect("polarity column");
        assert!(n.iter().all(|n| (n.norm() - 1.0).abs() < 1e-15));
        let sv: swirl::geometry::Vec2 = f.velocities.as_ref().unwrap().iter().sum();
        let sn: swirl::geometry::Vec2 = n.iter().sum();
        assert!(
            (sv - sn * v0).norm() < 1e-12 * v0 * n.len() as f64,
            "{sv:?} vs {:?}",
            sn * v0
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn malformed_trajectories_name_file_and_line() {
    let good = "2\nProperties=species:S:1:pos:R:2:velo:R:2 Time=0\nC 0 0 1 1\nC 1 1 1 1\n";
    let cases = [
        (good.replace("velo:R:2", "velo:R:1"), 2),
        (good.replace("C 1 1 1 1", "C 1 1 1"), 4),
        (good.replace("Time=0", "Time=x"), 2),
        (
            format!("{good}3\nProperties=species:S:1:pos:R:2\nC 0 0\n"),
            5,
        ),
        (good.replace("C 0 0 1 1", "C 0 0 nan 1"), 3),
    ];
    for (text, line) in cases {
        let e = parse_xyz_frames(&text, "t.xyz").unwrap_err();
        assert_eq!((e.file.as_str(), e.line), ("t.xyz", line), "{text:?}: {e}");
    }
    assert_eq!(
        parse_xyz_frames(good, "t.xyz").unwrap()[0]
            .velocities
            .as_ref()
            .unwrap()
            .len(),
        2
    );
}
