//! Criterion benches of the core kernels every query runs: the robust slab test and the
//! world → local ray transform.

use criterion::{Criterion, criterion_group, criterion_main};
use raycast::prelude::*;
use std::hint::black_box;

/// A fixed set of rays from a sphere of radius 4 toward jittered points near the unit box.
fn rays(n: usize) -> Vec<Ray> {
    let mut rng = raycast_testkit::Rng::new(0x9e37_79b9);
    let mut next = move || rng.range(-1.0, 1.0);
    (0..n)
        .map(|_| {
            let o = Vec3A::new(next(), next(), next()).normalize_or(Vec3A::X) * 4.0;
            let target = Vec3A::new(next(), next(), next()) * 1.5;
            Ray::new(o, target - o)
        })
        .collect()
}

fn aabb(c: &mut Criterion) {
    let rays = rays(1024);
    let b = Aabb::new(Vec3A::splat(-1.0), Vec3A::ONE);
    let mut g = c.benchmark_group("core/aabb");
    g.bench_function("intersect_ray", |bench| {
        bench.iter(|| {
            rays.iter()
                .filter(|r| black_box(&b).intersect_ray(r, Interval::POSITIVE).is_some())
                .count()
        })
    });
    let inv: Vec<(Vec3A, Vec3A)> = rays.iter().map(|r| (r.origin, r.inv_dir())).collect();
    g.bench_function("intersect_inv", |bench| {
        bench.iter(|| {
            inv.iter()
                .filter(|(o, i)| {
                    black_box(&b)
                        .intersect_inv(*o, *i, Interval::POSITIVE)
                        .is_some()
                })
                .count()
        })
    });
    g.finish();
}

fn transform(c: &mut Criterion) {
    let rays = rays(1024);
    let xf = Transform::try_from_srt(
        Vec3::new(1.0, 2.0, 0.5),
        Vec3::new(10.0, 20.0, 30.0),
        Vec3::ONE,
    )
    .unwrap();
    // The whole ray is summed, origin and direction, so neither half of the transform can
    // be optimised away.
    c.bench_function("core/transform/inverse_ray", |bench| {
        bench.iter(|| {
            rays.iter()
                .map(|r| {
                    let l = black_box(&xf).inverse_ray(r);
                    l.origin + l.dir
                })
                .sum::<Vec3A>()
        })
    });
}

criterion_group!(benches, aabb, transform);
criterion_main!(benches);
