//! Peak memory of the streamed time correlations: writes a snapshot file of `N` random walkers
//! in a periodic box for `T` snapshots (default 100 000 × 1000, 3.2 GB on disk), then measures
//! the velocity autocorrelation, the MSD and F_s (the 32 vectors of the shell |q| = 2π, drift
//! removed) from it, printing the peak resident memory (Linux `VmHWM`) and the times.
//!
//! `cargo run --release --example stream_memory -- [N] [T] [DIR]`

use std::time::Instant;

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use swirl::geometry::{Domain, PeriodicBox, Vec2};
use swirl::scene::{FrameStore, Scene, stream_time_correlations};

fn peak_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).map_or(Ok(100_000), |a| a.parse())?;
    let t: usize = args.get(2).map_or(Ok(1000), |a| a.parse())?;
    let dir = std::path::PathBuf::from(args.get(3).map_or("runs/stream_memory", |s| s));
    std::fs::create_dir_all(&dir)?;
    let side = (n as f64 * std::f64::consts::PI).sqrt();
    let b = PeriodicBox::square(side)?;
    let scene = Scene::from_toml(
        &format!(
            "name = \"stream\"\nseed = 1\n[model]\nkind = \"soft_disks\"\nbox_side = {side}\n\
             [dynamics]\neffective_temperature = 1e-3\npersistence_time = 1.0\ndt = 0.01\n\
             transient = 0.0\nduration = {}\nsnapshot_interval = 0.01\n[observables]\n\
             velocity_autocorrelation = {{}}\nmean_square_displacement = {{}}\n\
             self_intermediate_scattering = {{}}\n",
            t as f64 * 0.01
        ),
        "stream.toml",
    )?;
    let start = Instant::now();
    let path = dir.join("frames.bin");
    let mut frames = FrameStore::create(&path, n, false)?;
    let mut rng = Pcg64::seed_from_u64(1);
    let mut pos: Vec<Vec2> = (0..n)
        .map(|_| Vec2::new(rng.random::<f64>() * side, rng.random::<f64>() * side))
        .collect();
    let mut vel = vec![Vec2::zeros(); n];
    for s in 0..t {
        for (p, v) in pos.iter_mut().zip(&mut vel) {
            *v = Vec2::new(rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5);
            *p = b.wrap(*p + *v * 0.01);
        }
        frames.push(s as u64, &pos, &vel, &[])?;
    }
    frames.sync()?;
    let wrote = start.elapsed().as_secs_f64();
    println!(
        "wrote {n} cells × {t} snapshots in {wrote:.1} s; peak {:?} MiB",
        peak_mib()
    );
    let start = Instant::now();
    let res = stream_time_correlations(&scene, &mut frames, n, Some(b))?;
    let took = start.elapsed().as_secs_f64();
    for c in &res.curves {
        println!(
            "{}: {} lags, value at lag 1 = {:e}",
            c.name,
            c.x.len(),
            c.y[1]
        );
    }
    println!(
        "time correlations in {took:.1} s on {} threads; peak resident {:.0} MiB",
        rayon::current_num_threads(),
        peak_mib().unwrap_or(f64::NAN)
    );
    std::fs::remove_file(&path)?;
    Ok(())
}
