//! `swirl analyse`: a trajectory from a file measured by the scene's observables. A scene's own
//! trajectory analysed again gives the scene's curves bit for bit; straight-line motion gives
//! the exact MSD and autocorrelation; bad trajectories are refused by frame and key.

use std::path::{Path, PathBuf};

use swirl::geometry::Vec2;
use swirl::io::{Frame, trajectory::read_trajectory};
use swirl::scene::{
    Analysis, LagSettings, Observable, Observables, Scene, SceneError, analyse_trajectory,
    run_scene,
};

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("swirl-analyse-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

const OBSERVABLES: &str = "\
    velocity_structure = { q_max = 2.0, blocks = 4 }\n\
    velocity_correlation = { r_max = 5.0, bin_width = 0.5, blocks = 4 }\n\
    velocity_autocorrelation = { max_lag = 2.0, blocks = 4 }\n\
    self_intermediate_scattering = { max_lag = 2.0, blocks = 4, q = 6.0 }\n\
    mean_square_displacement = { max_lag = 2.0, blocks = 4 }\n\
    speed_distribution = { bins = 20 }\n";

fn analysis(name: &str, observables: Observables, frame_interval: Option<f64>) -> Analysis {
    Analysis {
        name: name.into(),
        file: format!("{name}.gsd"),
        observables,
        every: 1,
        domain: None,
        frame_interval,
    }
}

/// Every curve a scene measures, from its GSD trajectory read back and analysed: the same x,
/// values and standard errors to the bit, the same `<|v|²>` and `τ_α`.
#[test]
fn a_scenes_trajectory_analysed_gives_the_scenes_curves() {
    let d = dir("scene");
    let text = format!(
        "name = \"again\"\nseed = 5\n[model]\nkind = \"soft_disks\"\nbox_side = 12.0\n\
         [dynamics]\neffective_temperature = 1e-3\npersistence_time = 1.0\ntransient = 1.0\n\
         duration = 12.0\nsnapshot_interval = 0.25\n[observables]\n{OBSERVABLES}\
         trajectory = {{ every = 1, format = \"gsd\" }}\n"
    );
    let scene = Scene::from_toml(&text, "again.toml").unwrap();
    let run = run_scene(&scene, &d.join("run"), &mut |_, _| {}).unwrap();
    let (frames, steps) = read_trajectory(&[d.join("run/trajectory.gsd")]).unwrap();
    assert_eq!(frames.len() as u64, run.snapshots);
    assert_eq!(steps.unwrap().len(), frames.len());
    let mut o = scene.observables.clone();
    o.trajectory = None;
    let res = analyse_trajectory(&frames, &analysis("again", o, Some(0.25)), &d.join("a")).unwrap();
    assert_eq!(res.curves.len(), 6);
    assert_eq!(res.curves.len(), run.curves.len());
    for (a, s) in res.curves.iter().zip(&run.curves) {
        assert_eq!(a.name, s.name);
        assert_eq!(bits(&a.x), bits(&s.x), "{}: x", a.name);
        assert_eq!(bits(&a.y), bits(&s.y), "{}: y", a.name);
        assert_eq!(bits(&a.se), bits(&s.se), "{}: se", a.name);
    }
    let [m, _] = res.mean_square_velocity.unwrap();
    assert_eq!(m.to_bits(), run.mean_square_velocity.to_bits());
    let (ta, ts) = (res.tau_alpha.unwrap(), run.tau_alpha.unwrap());
    assert_eq!((ta.value, ta.reached), (ts.value, ts.reached));
    // The frames' own times (0.25 apart up to rounding) give the same interval.
    let from_times = analysis("t", scene.observables.clone(), None);
    let mut no_traj = from_times.clone();
    no_traj.observables.trajectory = None;
    let r = analyse_trajectory(&frames, &no_traj, &d.join("t")).unwrap();
    assert!(
        (r.frame_interval - 0.25).abs() < 1e-12,
        "{}",
        r.frame_interval
    );
    assert_eq!(r.time_unit, "file");
    // The trajectory entry is refused by key.
    let e = analyse_trajectory(&frames, &from_times, &d.join("x")).unwrap_err();
    assert!(e.to_string().contains("observables.trajectory"), "{e}");
    std::fs::remove_dir_all(&d).unwrap();
}

/// Four particles in the open plane moving in straight lines at speeds ±u (no drift):
/// `MSD(t) = |u|² t²` and `⟨v(t)·v(0)⟩ = |u|²` exactly, at every lag.
fn straight_lines(frames: usize, dt: f64) -> Vec<Frame> {
    let u = [
        Vec2::new(0.3, 0.1),
        Vec2::new(-0.3, -0.1),
        Vec2::new(0.3, 0.1),
        Vec2::new(-0.3, -0.1),
    ];
    let r0 = [
        Vec2::new(0.0, 0.0),
        Vec2::new(5.0, 0.0),
        Vec2::new(0.0, 5.0),
        Vec2::new(5.0, 5.0),
    ];
    (0..frames)
        .map(|k| {
            let t = k as f64 * dt;
            Frame {
                time: Some(t),
                positions: r0.iter().zip(&u).map(|(r, u)| r + u * t).collect(),
                velocities: Some(u.to_vec()),
                species: vec!["C".into(); 4],
                ..Frame::default()
            }
        })
        .collect()
}

#[test]
fn straight_lines_give_the_exact_msd_and_autocorrelation() {
    let d = dir("lines");
    let lag = Some(LagSettings {
        max_lag: Some(8.0),
        blocks: Some(4),
        ..LagSettings::default()
    });
    let o = Observables {
        velocity_autocorrelation: lag.clone(),
        mean_square_displacement: lag,
        ..Observables::default()
    };
    let frames = straight_lines(40, 0.5);
    let mut a = analysis("lines", o, None);
    a.every = 2;
    let res = analyse_trajectory(&frames, &a, &d).unwrap();
    assert_eq!(
        (res.frames, res.frame_interval, res.domain),
        (20, 1.0, None)
    );
    let u2: f64 = 0.3 * 0.3 + 0.1 * 0.1;
    let auto = &res.curves[0];
    let msd = &res.curves[1];
    assert_eq!(
        auto.name.observable(),
        Some(Observable::VelocityAutocorrelation)
    );
    assert_eq!(
        msd.name.observable(),
        Some(Observable::MeanSquareDisplacement)
    );
    assert_eq!(msd.x.len(), 9);
    for k in 0..msd.x.len() {
        let t = msd.x[k];
        assert_eq!(t, k as f64);
        assert!(
            (msd.y[k] - u2 * t * t).abs() <= 1e-12 * (1.0 + t * t),
            "{t}: {}",
            msd.y[k]
        );
        assert!((auto.y[k] - u2).abs() <= 1e-15, "{t}: {}", auto.y[k]);
    }
    std::fs::remove_dir_all(&d).unwrap();
}

fn refused(frames: &[Frame], a: &Analysis, d: &Path) -> String {
    match analyse_trajectory(frames, a, d) {
        Err(e @ (SceneError::Trajectory { .. } | SceneError::Value { .. })) => e.to_string(),
        other => panic!("expected a refusal, got {other:?}"),
    }
}

#[test]
fn bad_trajectories_are_refused_by_frame_and_key() {
    let d = dir("bad");
    let lag = || {
        Some(LagSettings {
            max_lag: Some(4.0),
            blocks: Some(4),
            ..LagSettings::default()
        })
    };
    let o = Observables {
        velocity_autocorrelation: lag(),
        ..Observables::default()
    };
    let a = analysis("bad", o.clone(), None);
    let mut frames = straight_lines(30, 0.5);
    frames[7].positions.pop();
    let e = refused(&frames, &a, &d);
    assert!(
        e.contains("bad.gsd, frame 7") && e.contains("3 particles"),
        "{e}"
    );
    let mut frames = straight_lines(30, 0.5);
    frames[12].time = Some(6.2);
    let e = refused(&frames, &a, &d);
    assert!(e.contains("frame 12") && e.contains("evenly spaced"), "{e}");
    let mut frames = straight_lines(30, 0.5);
    frames.iter_mut().for_each(|f| f.velocities = None);
    let e = refused(&frames, &a, &d);
    assert!(
        e.contains("observables.velocity_autocorrelation") && e.contains("fs and msd"),
        "{e}"
    );
    // G(q) needs a box; a lag that leaves one block is refused by the scene's own check.
    let g = Observables {
        velocity_structure: Some(Default::default()),
        ..Observables::default()
    };
    let e = refused(&straight_lines(30, 0.5), &analysis("bad", g, None), &d);
    assert!(
        e.contains("observables.velocity_structure") && e.contains("--box"),
        "{e}"
    );
    let mut long = o;
    long.velocity_autocorrelation.as_mut().unwrap().max_lag = Some(13.0);
    let e = refused(&straight_lines(30, 0.5), &analysis("bad", long, None), &d);
    assert!(e.contains("observables.velocity_autocorrelation"), "{e}");
    std::fs::remove_dir_all(&d).unwrap();
}

/// From the command line: an extended-XYZ file and SAMoS frames (one file each) give the same
/// MSD, with CSVs and plots written.
#[test]
fn the_command_reads_xyz_and_samos_frames() {
    let d = dir("cli");
    let frames = straight_lines(24, 0.5);
    let mut xyz = String::new();
    let samos: Vec<PathBuf> = frames
        .iter()
        .enumerate()
        .map(|(k, f)| {
            swirl::io::xyz::append_xyz_frame(&mut xyz, f);
            let mut t = String::from("# id type x y vx vy\n");
            for (i, (r, v)) in f
                .positions
                .iter()
                .zip(f.velocities.as_ref().unwrap())
                .enumerate()
            {
                t.push_str(&format!("{i} 1 {:e} {:e} {:e} {:e}\n", r.x, r.y, v.x, v.y));
            }
            let p = d.join(format!("cells_{k:04}.dat"));
            std::fs::write(&p, t).unwrap();
            p
        })
        .collect();
    std::fs::write(d.join("lines.xyz"), xyz).unwrap();
    let swirl = |files: Vec<String>, out: &str| {
        let mut args: Vec<String> = vec!["analyse".into()];
        args.extend(files);
        args.extend(
            [
                "--observables",
                "msd,autocorr",
                "--max-lag",
                "4",
                "--frame-interval",
                "0.5",
            ]
            .map(String::from),
        );
        args.extend(["--out".into(), d.join(out).display().to_string()]);
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_swirl"))
            .args(&args)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read_to_string(d.join(out).join("mean_square_displacement.csv")).unwrap()
    };
    let a = swirl(vec![d.join("lines.xyz").display().to_string()], "xyz");
    let b = swirl(
        samos.iter().map(|p| p.display().to_string()).collect(),
        "samos",
    );
    assert_eq!(a, b);
    assert!(d.join("xyz/plots/mean_square_displacement.svg").exists());
    assert!(d.join("samos/results.json").exists());
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_swirl"))
        .args([
            "analyse",
            &d.join("lines.xyz").display().to_string(),
            "--every",
            "0",
        ])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("every"));
    std::fs::remove_dir_all(&d).unwrap();
}
