//! Where a path tracer's rays spend the fluid cast: the rays of
//! `benches/mitsuba/suite/fluid.toml` (splashsurf's dam break frame at 0.5r, its camera at
//! 256² pixels; at each first hit on the fluid or the floor one shadow ray to a seeded
//! point of the quad light and one cosine-distributed bounce), each kind of ray counted
//! through the walk (blocks, sub-blocks and cells visited, cells handed to the root finder,
//! hits) and timed through `Intersect::intersect` on one thread. A probe for profilers and
//! for the figures of BENCHMARKS.md's fluid cast section; the images are the CLI's.
//!
//! `cargo run --release -p raycast-fluid --example cast_profile -- [PIXELS]`
// ci-args: 16

use glam::{DVec3, Vec3A};
use raycast_core::{Intersect, Interval, Ray};
use raycast_fluid::{DensityGrid, Fluid, FluidParams, Method, WalkStats};
use std::time::Instant;

/// Rays of one kind and what the walk did for them.
#[derive(Default)]
struct Tally {
    rays: Vec<Ray>,
    st: WalkStats,
    hits: u64,
}

fn main() {
    let n: usize = match std::env::args().nth(1).map(|s| s.parse()) {
        None => 256,
        Some(Ok(n)) if n > 0 => n,
        Some(_) => {
            eprintln!("usage: cast_profile [PIXELS]");
            std::process::exit(2);
        }
    };
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/fluid/dam_break_frame_23_24389_particles.bgeo"
    );
    let t = Instant::now();
    let p = raycast_fluid::read_particles(file).expect("the dam break frame");
    let read = t.elapsed();
    // The steps of `Fluid::from_particles` with the defaults (0.5r, support 4r, iso 0.6,
    // SPH volumes), timed apart: the tiled grid, then what the walk keeps beside it.
    let params = FluidParams::new(0.025);
    let t = Instant::now();
    let grid = DensityGrid::build_tiled(
        &p,
        params.radius,
        params.cell_size,
        params.kernel_radius,
        params.volume,
        params.iso,
    )
    .expect("a grid");
    let build = t.elapsed();
    let t = Instant::now();
    let f =
        Fluid::from_grid(grid, params.iso, params.method, params.smooth_normals).expect("a fluid");
    let walk = t.elapsed();
    let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
    println!(
        "{} particles read in {:.1} ms, grid built in {:.1} ms, skip distances and cell masks in {:.2} ms",
        p.len(),
        ms(read),
        ms(build),
        ms(walk)
    );
    // The scene's camera: eye, look-at, 40° vertical field of view.
    let eye = Vec3A::new(3.6, 3.4, 6.4);
    let w = (Vec3A::new(0.0, 0.7, 0.0) - eye).normalize();
    let u = w.cross(Vec3A::Y).normalize();
    let v = u.cross(w);
    let h = (20f32.to_radians()).tan();
    let mut rng = raycast_testkit::Rng::new(7);
    let (mut primary, mut shadow, mut bounce) =
        (Tally::default(), Tally::default(), Tally::default());
    for i in 0..n * n {
        let (x, y) = ((i % n) as f32 + 0.5, (i / n) as f32 + 0.5);
        let (sx, sy) = (2.0 * x / n as f32 - 1.0, 1.0 - 2.0 * y / n as f32);
        primary
            .rays
            .push(Ray::new(eye, (w + h * (sx * u + sy * v)).normalize()));
    }
    let cast = |f: &Fluid, r: &Ray, tally: &mut Tally| {
        let (hit, st) = f.first_hit_with(r, 0.0, 1e30, Method::Marmitt, true);
        tally.st.blocks += st.blocks;
        tally.st.sub_blocks += st.sub_blocks;
        tally.st.cells += st.cells;
        tally.st.root_tests += st.root_tests;
        tally.hits += u64::from(hit.is_some());
        hit.map(|(t, _)| t)
    };
    for r in primary.rays.clone() {
        let floor = (r.dir.y < 0.0).then(|| -r.origin.y / r.dir.y);
        let fluid = cast(&f, &r, &mut primary);
        let (t, normal) = match (fluid, floor) {
            (Some(t), fl) if fl.is_none_or(|fl| f64::from(fl) > t) => {
                let p = r.origin.as_dvec3() + t * r.dir.as_dvec3();
                (t as f32, f.normal(p, r.dir))
            }
            (_, Some(fl)) => (fl, Vec3A::Y),
            _ => continue,
        };
        let p = r.at(t) + 1e-4 * normal;
        let light = Vec3A::new(rng.range(1.0, 3.0), 6.0, rng.range(1.0, 3.0));
        shadow.rays.push(Ray::new(p, light - p));
        // A cosine-distributed direction about the normal.
        let (a, b) = (rng.unit(), rng.unit());
        let (s, c) = (std::f64::consts::TAU * a).sin_cos();
        let local = DVec3::new(b.sqrt() * c, b.sqrt() * s, (1.0 - b).sqrt()).as_vec3a();
        let tx = normal.any_orthonormal_vector();
        let ty = normal.cross(tx);
        let d = local.x * tx + local.y * ty + local.z * normal;
        bounce.rays.push(Ray::new(p, d));
    }
    for r in shadow.rays.clone() {
        cast(&f, &r, &mut shadow);
    }
    for r in bounce.rays.clone() {
        cast(&f, &r, &mut bounce);
    }
    let bounds = f.bounds();
    println!(
        "kind: rays, of them reaching the fluid's box | per ray: blocks, sub-blocks, cells, root tests, hits | ns per ray through Intersect::intersect (one thread, median of 5)"
    );
    for (name, tally) in [
        ("primary", &primary),
        ("shadow", &shadow),
        ("bounce", &bounce),
    ] {
        let boxed = tally
            .rays
            .iter()
            .filter(|r| bounds.intersect_ray(r, Interval::POSITIVE).is_some())
            .count();
        let mut times: Vec<f64> = (0..5)
            .map(|_| {
                let t = Instant::now();
                let mut k = 0usize;
                for r in &tally.rays {
                    k += usize::from(
                        std::hint::black_box(&f)
                            .intersect(r, Interval::POSITIVE)
                            .is_some(),
                    );
                }
                std::hint::black_box(k);
                t.elapsed().as_secs_f64() * 1e9 / tally.rays.len() as f64
            })
            .collect();
        times.sort_by(f64::total_cmp);
        let m = tally.rays.len() as f64;
        println!(
            "{name}: {}, {boxed} | {:.2} {:.2} {:.2} {:.2} {:.3} | {:.0} ns",
            tally.rays.len(),
            tally.st.blocks as f64 / m,
            tally.st.sub_blocks as f64 / m,
            tally.st.cells as f64 / m,
            tally.st.root_tests as f64 / m,
            tally.hits as f64 / m,
            times[2]
        );
    }
}
