//! Criterion groups `fluid/{stage}/{case}`: `fluid/density/{frame}@{cell}` (particles/s of
//! the density mapping, Sph volumes, on the bunny and dam break frames at cell sizes 1.5r,
//! 0.75r and 0.5r) and `fluid/trace/{method}/{frame}@{cell}` (closest hits and surface
//! records over 128² primary rays; Mrays/s per method). Before the timings the bench prints
//! the untimed figures over 32² rays: grid memory against a dense grid, cells visited per
//! ray with and without the two min/max macro-cell levels (and the blocks and sub-blocks the
//! macro levels step through), missed roots per method against the default; then, per
//! frame and cell size, the default method's time against the single linear step over the
//! 128² rays, alternated seven times (the median of the ratios); and before each density
//! timing the particles per CPU-second of the same build (`RAYON_NUM_THREADS=1`: one
//! core's throughput, which the load of other processes does not dilute).
//!
//! `fluid/tank/{stage}/{n}@{cell}` times the same mapping on the seeded tank frames of
//! `raycast_testkit::tank_frame` (r = 0.01, a simulation's size: 2M particles unless
//! `RAYCAST_TANK_PARTICLES` says otherwise): `sph_volumes/{n}` the SPH volumes alone and
//! `density/{n}@{cell}` the whole tiled build a fluid object makes (SPH volumes and the grid,
//! iso 0.6), at 0.5r, 1.0r and 1.5r; particles/s.
//!
//! `cargo bench -p raycast-fluid --bench fluid` (prefix `nice` on a shared machine);
//! `cargo bench -p raycast-fluid --bench fluid -- fluid/tank` for the tank frames alone.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::{Vec3, Vec3A};
use raycast_core::{Intersect, Interval, Ray};
use raycast_fluid::{
    CubicSpline, DensityGrid, Fluid, FluidParams, Method, Volume, read_particles, sph_volumes,
};
use std::hint::black_box;
use std::path::PathBuf;
use std::time::Instant;

const R: f32 = 0.025;
const FRAMES: [(&str, &str); 2] = [
    ("bunny", "bunny_frame_14_7705_particles.vtk"),
    ("dam_break", "dam_break_frame_23_24389_particles.bgeo"),
];
const CELLS: [f32; 3] = [1.5, 0.75, 0.5];
const METHODS: [(&str, Method); 4] = [
    ("linear", Method::Linear),
    ("neubauer3", Method::Neubauer(3)),
    ("cubic", Method::Cubic),
    ("marmitt", Method::Marmitt),
];

fn particles(file: &str) -> Vec<Vec3> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/fluid")
        .join(file);
    read_particles(p).unwrap()
}

/// `n²` rays from a point outside the box toward a grid over the box's middle.
fn primary_rays(f: &Fluid, n: usize) -> Vec<Ray> {
    let b = f.bounds();
    let c = b.center();
    let e = b.extent();
    let eye = c + Vec3A::new(0.9, 0.6, 1.4) * e.max_element();
    let (u, v) = (Vec3A::new(1.0, 0.0, -0.6).normalize(), Vec3A::Y);
    (0..n * n)
        .map(|i| {
            let (x, y) = (
                (i % n) as f32 / n as f32 - 0.5,
                (i / n) as f32 / n as f32 - 0.5,
            );
            let target = c + (u * x + v * y) * e.max_element();
            Ray::new(eye, target - eye)
        })
        .collect()
}

/// The untimed figures, printed once.
fn report() {
    println!("fluid figures (frame, cell size; untimed)");
    for (name, file) in FRAMES {
        let p = particles(file);
        for cell in CELLS {
            let mut params = FluidParams::new(R);
            params.cell_size = cell;
            let f = Fluid::from_particles(&p, &params).unwrap();
            let st = f.grid().stats();
            let rays = primary_rays(&f, 32);
            let (mut with, mut without, mut hits) = (0u64, 0u64, 0u64);
            let (mut blocks, mut subs) = (0u64, 0u64);
            let mut missed = [0u64; 4];
            for r in &rays {
                let (h, a) = f.first_hit_with(r, 0.0, 1e30, Method::Marmitt, true);
                let (h2, b) = f.first_hit_with(r, 0.0, 1e30, Method::Marmitt, false);
                assert_eq!(
                    h.map(|x| x.0),
                    h2.map(|x| x.0),
                    "the block level changes no hit"
                );
                with += a.cells;
                blocks += a.blocks;
                subs += a.sub_blocks;
                without += b.cells;
                let Some((t, _)) = h else { continue };
                hits += 1;
                // A miss: no hit, or one more than half a cell away from the default's.
                let half_cell = 0.5 * f.grid().spacing() / f64::from(r.dir.length());
                for (m, (_, method)) in METHODS.iter().enumerate() {
                    let (g, _) = f.first_hit_with(r, 0.0, 1e30, *method, true);
                    if g.is_none_or(|(tg, _)| (tg - t).abs() > half_cell) {
                        missed[m] += 1;
                    }
                }
            }
            let n = rays.len() as f64;
            println!(
                "{name}@{cell}r: {} blocks, {:.2} MB sparse vs {:.2} MB dense ({:.1}x); cells/ray {:.1} with macro-cells, {:.1} without ({:.1}x); with them also {:.1} blocks and {:.1} sub-blocks/ray (all steps {:.1}, {:.1}x fewer); of {hits} hits missed: linear {}, neubauer3 {}, cubic {}, marmitt {}",
                st.blocks,
                st.bytes as f64 / 1e6,
                st.dense_bytes as f64 / 1e6,
                st.dense_bytes as f64 / st.bytes as f64,
                with as f64 / n,
                without as f64 / n,
                without as f64 / with.max(1) as f64,
                blocks as f64 / n,
                subs as f64 / n,
                (with + blocks + subs) as f64 / n,
                without as f64 / (with + blocks + subs).max(1) as f64,
                missed[0],
                missed[1],
                missed[2],
                missed[3],
            );
        }
    }
}

/// CPU seconds this process has used (user + system, all threads), from `/proc/self/stat`
/// (fields 14 and 15, in clock ticks of `USER_HZ` = 100 on Linux; proc(5)), or `None` where
/// there is no such file.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // The fields after the command name in parentheses, from field 3 (the state) on.
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// Particles per CPU-second of the density mapping: builds repeated until they used at
/// least one CPU-second (the tick is 10 ms, so the figure is good to about 1%). Unlike the
/// wall-clock figure it does not count the time other processes take the cores from this
/// one; with `RAYON_NUM_THREADS=1` it is one core's throughput.
fn particles_per_cpu_second(p: &[Vec3], build: impl Fn(&[Vec3])) -> Option<f64> {
    let start = cpu_seconds()?;
    let mut builds = 0u64;
    while cpu_seconds()? - start < 1.0 {
        build(p);
        builds += 1;
    }
    Some(builds as f64 * p.len() as f64 / (cpu_seconds()? - start))
}

fn density(c: &mut Criterion) {
    report();
    let mut group = c.benchmark_group("fluid/density");
    group.sample_size(10);
    for (name, file) in FRAMES {
        let p = particles(file);
        group.throughput(Throughput::Elements(p.len() as u64));
        for cell in CELLS {
            let build = |p: &[Vec3]| {
                black_box(DensityGrid::build(p, R, cell, 4.0, Volume::Sph).unwrap());
            };
            if let Some(rate) = particles_per_cpu_second(&p, build) {
                println!(
                    "{name}@{cell}r density mapping: {:.2} M particles per CPU-second ({} threads)",
                    rate / 1e6,
                    rayon::current_num_threads()
                );
            }
            group.bench_function(format!("{name}@{cell}r"), |b| {
                b.iter(|| black_box(DensityGrid::build(&p, R, cell, 4.0, Volume::Sph).unwrap()));
            });
        }
    }
    group.finish();
}

/// The density mapping on a seeded tank frame of simulation size.
fn tank(c: &mut Criterion) {
    const TANK_R: f32 = 0.01;
    let n = std::env::var("RAYCAST_TANK_PARTICLES")
        .ok()
        .and_then(|s| s.parse::<usize>().ok())
        .unwrap_or(2_000_000);
    let p = raycast_testkit::tank_frame(n, TANK_R, 1);
    let name = if n.is_multiple_of(1_000_000) {
        format!("{}M", n / 1_000_000)
    } else {
        n.to_string()
    };
    let mut group = c.benchmark_group("fluid/tank");
    group.sample_size(10);
    group.throughput(Throughput::Elements(n as u64));
    let kernel = CubicSpline::new(4.0 * TANK_R);
    let threads = rayon::current_num_threads();
    let volumes = |p: &[Vec3]| {
        black_box(sph_volumes(p, &kernel));
    };
    if let Some(rate) = particles_per_cpu_second(&p, volumes) {
        println!(
            "tank {name} SPH volumes: {:.2} M particles per CPU-second ({threads} threads)",
            rate / 1e6
        );
    }
    group.bench_function(format!("sph_volumes/{name}"), |b| b.iter(|| volumes(&p)));
    for cell in [1.0, 1.5, 0.5] {
        let build = |p: &[Vec3]| {
            black_box(DensityGrid::build_tiled(p, TANK_R, cell, 4.0, Volume::Sph, 0.6).unwrap());
        };
        if let Some(rate) = particles_per_cpu_second(&p, build) {
            println!(
                "tank {name}@{cell}r density mapping: {:.2} M particles per CPU-second ({threads} threads)",
                rate / 1e6
            );
        }
        group.bench_function(format!("density/{name}@{cell}r"), |b| b.iter(|| build(&p)));
    }
    group.finish();
}

/// All closest hits and surface records of `rays`.
fn trace_all(f: &Fluid, rays: &[Ray]) {
    for r in rays {
        if let Some(h) = f.intersect(black_box(r), Interval::POSITIVE) {
            black_box(f.surface(r, &h));
        }
    }
}

/// The default method's time over the single linear step's on the same rays, alternated
/// seven times: the median ratio.
fn marmitt_over_linear(f: &Fluid, rays: &[Ray]) -> f64 {
    let (lin, marm) = (
        f.clone().with_method(Method::Linear),
        f.clone().with_method(Method::Marmitt),
    );
    let time = |f: &Fluid| {
        let t = Instant::now();
        trace_all(f, rays);
        t.elapsed().as_secs_f64()
    };
    let mut ratios: Vec<f64> = (0..7).map(|_| time(&marm) / time(&lin)).collect();
    ratios.sort_by(f64::total_cmp);
    ratios[3]
}

fn trace(c: &mut Criterion) {
    let mut group = c.benchmark_group("fluid/trace");
    group.sample_size(10);
    for (name, file) in FRAMES {
        let p = particles(file);
        for cell in CELLS {
            let mut params = FluidParams::new(R);
            params.cell_size = cell;
            let fluid = Fluid::from_particles(&p, &params).unwrap();
            let rays = primary_rays(&fluid, 128);
            println!(
                "{name}@{cell}r: marmitt / linear time, alternated: {:.2}x",
                marmitt_over_linear(&fluid, &rays)
            );
            group.throughput(Throughput::Elements(rays.len() as u64));
            for (m, method) in METHODS {
                let f = fluid.clone().with_method(method);
                group.bench_function(format!("{m}/{name}@{cell}r"), |b| {
                    b.iter(|| trace_all(&f, &rays));
                });
            }
        }
    }
    group.finish();
}

criterion_group!(benches, density, trace, tank);
criterion_main!(benches);
