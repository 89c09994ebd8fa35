//! The density mapping of a seeded tank frame (`raycast_testkit::tank_frame`, r = 0.01),
//! timed once, stage by stage: the SPH volumes alone, then the whole tiled build a fluid
//! object makes (iso 0.6, support 4r). A probe for profilers (`perf record`,
//! `valgrind --tool=callgrind`); the timed figures are the criterion bench's
//! (`cargo bench -p raycast-fluid --bench fluid -- fluid/tank`).
//!
//! `cargo run --release -p raycast-fluid --example tank_density -- PARTICLES [CELL] [shuffled]`
//! (`shuffled`: the particles in a seeded random order, as a simulation that does not sort
//! its particles writes them, instead of the generator's lattice order).
// ci-args: 20000 1.0

use raycast_fluid::{CubicSpline, DensityGrid, Volume, sph_volumes};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (Some(n), cell) = (
        args.first().and_then(|s| s.parse::<usize>().ok()),
        args.get(1).map_or(Some(1.0), |s| s.parse::<f32>().ok()),
    ) else {
        eprintln!("usage: tank_density PARTICLES [CELL] [shuffled]");
        std::process::exit(2);
    };
    let Some(cell) = cell else {
        eprintln!("tank_density: CELL must be a number (the cell size in particle radii)");
        std::process::exit(2);
    };
    let r = 0.01;
    let mut p = raycast_testkit::tank_frame(n, r, 1);
    if args.get(2).is_some_and(|s| s == "shuffled") {
        // Fisher–Yates with the testkit's seeded generator.
        let mut rng = raycast_testkit::Rng::new(2);
        for i in (1..p.len()).rev() {
            p.swap(i, rng.below(i + 1));
        }
    }
    let t = Instant::now();
    let v = sph_volumes(&p, &CubicSpline::new(4.0 * r));
    let sph = t.elapsed().as_secs_f64();
    std::hint::black_box(v);
    let t = Instant::now();
    let g = match DensityGrid::build_tiled(&p, r, cell, 4.0, Volume::Sph, 0.6) {
        Ok(g) => g,
        Err(e) => {
            eprintln!("tank_density: {e}");
            std::process::exit(1);
        }
    };
    let all = t.elapsed().as_secs_f64();
    let s = g.stats();
    println!(
        "{n} particles @ {cell}r: SPH volumes {:.3} s, whole build {:.3} s ({:.2} M particles/s); \
         {} blocks ({} dense, {} tiles), {:.1} MiB",
        sph,
        all,
        n as f64 / all / 1e6,
        s.blocks,
        s.dense_blocks,
        s.tiles,
        s.bytes as f64 / (1u64 << 20) as f64
    );
}
