//! Running a scene from Rust and reading its results: a small soft-disk scene in the linear
//! regime, its simulated G(q) beside the mode prediction and ⟨|v|²⟩ beside the mode sum.
//!
//! `cargo run --example run_scene`

use swirl::scene::{Observable, Prediction, Scene, run_scene};

const SCENE: &str = r#"
name = "example"
seed = 11
[model]
kind = "soft_disks"
box_side = 16.0
[dynamics]
effective_temperature = 5e-5
persistence_time = 2.0
transient = 50.0
duration = 400.0
snapshot_interval = 0.5
[observables]
velocity_structure = { q_max = 1.5, blocks = 10 }
[predictions]
modes = true
"#;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let scene = Scene::from_toml(SCENE, "example.toml")?;
    let out = std::env::temp_dir().join("swirl-example-run-scene");
    let res = run_scene(&scene, &out, &mut |_, _| {})?;
    let g = res.curve(Observable::VelocityStructure).ok_or("no G(q)")?;
    let modes = g
        .prediction(Prediction::Modes)
        .ok_or("no mode prediction")?;
    println!("{} disks, {} snapshots", res.particles, res.snapshots);
    println!("q, G/v0² simulated ± SE, modes");
    let v2 = res.speed * res.speed;
    for (k, m) in modes.iter().enumerate() {
        let (q, y, se) = (g.x[k], g.y[k] / v2, g.se[k] / v2);
        println!("{q:.3} {y:.5} ± {se:.5} {:.5}", m / v2);
    }
    let m = res.modes_mean_square_velocity.ok_or("no mode <v²>")?;
    let z = (res.mean_square_velocity - m) / res.mean_square_velocity_se;
    println!(
        "<|v|²> = {:.5e} ± {:.1e}, modes {m:.5e} (z = {z:.2})",
        res.mean_square_velocity, res.mean_square_velocity_se
    );
    assert!(
        z.abs() < 4.0,
        "the linear regime's <|v|²> is the mode sum within 4 SE"
    );
    std::fs::remove_dir_all(&out)?;
    Ok(())
}
