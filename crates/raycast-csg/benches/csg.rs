//! `csg/{scene}/{csg,plain}`: rays per second through a CSG tree and through the same
//! leaves as a plain closest-hit list (no CSG), so the cost of CSG is the ratio of the two.
//! Scenes: a cube minus a sphere that pokes out of its faces, and a balanced 16-leaf tree of spheres and boxes
//! (unions of pairs, then of pairs of pairs, four levels) spread over a 4×4 grid, so bounds
//! pruning has work to skip. Rays: 4096 primary-like rays from a camera at z = 6 over the
//! scene's extent, the same for both variants.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use raycast_core::glam::Vec3A;
use raycast_core::{Intersect, Interval, Ray};
use raycast_csg::{Csg, Op};
use raycast_shapes::{Analytic, Cuboid, Sphere};
use std::hint::black_box;

type Leaf = Box<dyn Intersect + Send + Sync>;

fn rays(half: f32) -> Vec<Ray> {
    let n = 64;
    (0..n * n)
        .map(|i| {
            let (x, y) = ((i % n) as f32 + 0.5, (i / n) as f32 + 0.5);
            let target = Vec3A::new(
                -half + 2.0 * half * x / n as f32,
                -half + 2.0 * half * y / n as f32,
                0.0,
            );
            let o = Vec3A::new(0.3, 0.2, 6.0);
            Ray::new(o, target - o)
        })
        .collect()
}

/// The closest hit of a plain list of shapes.
fn closest(list: &[Analytic], ray: &Ray) -> Option<f32> {
    let mut range = Interval::POSITIVE;
    let mut best = None;
    for s in list {
        if let Some(h) = s.intersect(ray, range) {
            range.max = h.t;
            best = Some(h.t);
        }
    }
    best
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("csg");
    // A cube minus a sphere that pokes out of its faces.
    let cube: Analytic = Cuboid::new(Vec3A::splat(-1.0), Vec3A::ONE).unwrap().into();
    let ball: Analytic = Sphere::new(Vec3A::ZERO, 1.3).unwrap().into();
    let plain = [cube.clone(), ball.clone()];
    let tree = Csg::difference(cube, ball).unwrap();
    let rs = rays(1.5);
    g.throughput(Throughput::Elements(rs.len() as u64));
    g.bench_function("cube_minus_sphere/csg", |b| {
        b.iter(|| {
            rs.iter()
                .filter(|r| tree.intersect(r, Interval::POSITIVE).is_some())
                .count()
        });
    });
    g.bench_function("cube_minus_sphere/plain", |b| {
        b.iter(|| {
            rs.iter()
                .filter(|r| closest(black_box(&plain), r).is_some())
                .count()
        });
    });

    // A balanced 16-leaf tree on a 4×4 grid: spheres and boxes alternating, unions of
    // pairs, of pairs of pairs, and so on up (four levels).
    let mut leaves: Vec<Analytic> = Vec::new();
    for i in 0..16 {
        let (x, y) = ((i % 4) as f32 * 1.5 - 2.25, (i / 4) as f32 * 1.5 - 2.25);
        let c = Vec3A::new(x, y, 0.0);
        leaves.push(if i % 2 == 0 {
            Sphere::new(c, 0.6).unwrap().into()
        } else {
            Cuboid::new(c - 0.5, c + 0.5).unwrap().into()
        });
    }
    let l1: Vec<Leaf> = leaves
        .chunks(2)
        .map(|p| Box::new(Csg::union(p[0].clone(), p[1].clone()).unwrap()) as Leaf)
        .collect();
    let mut it = l1.into_iter();
    let mut l2: Vec<Leaf> = Vec::new();
    while let (Some(a), Some(b)) = (it.next(), it.next()) {
        l2.push(Box::new(Csg::new(Op::Union, [a, b]).unwrap()));
    }
    let mut it = l2.into_iter();
    let mut l3: Vec<Leaf> = Vec::new();
    while let (Some(a), Some(b)) = (it.next(), it.next()) {
        l3.push(Box::new(Csg::new(Op::Union, [a, b]).unwrap()));
    }
    let balanced = Csg::new(Op::Union, l3).unwrap();
    let rs = rays(3.2);
    g.throughput(Throughput::Elements(rs.len() as u64));
    g.bench_function("balanced16/csg", |b| {
        b.iter(|| {
            rs.iter()
                .filter(|r| balanced.intersect(r, Interval::POSITIVE).is_some())
                .count()
        });
    });
    g.bench_function("balanced16/plain", |b| {
        b.iter(|| {
            rs.iter()
                .filter(|r| closest(black_box(&leaves), r).is_some())
                .count()
        });
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
