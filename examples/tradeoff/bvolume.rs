//! Bounding volumes around an expensive object: sphere, AABB and k-DOPs, each ray test in
//! both of its methods (`Fast`: textbook f32; `Robust` = `Exact`: conservative f64).

#[path = "../../crates/raycast-mesh/tests/support/chain.rs"]
mod chain;

use crate::report::{Area, Check, Ctx, Point, time};
use chain::SphereChain;
use raycast::core::{Aabb, Accuracy, Intersect, Interval, Ray};
use raycast::mesh::bvolume::{BoundingSphere, Dop14, Dop26, Volume};
use raycast_testkit::Rng;
use std::fmt::Write as _;
use std::hint::black_box;

/// Seeded rays from a sphere `distance` box diagonals around `b`, aimed at points in `b`
/// grown by half its size: rays near, through and past the object.
fn rays(b: Aabb, n: usize, distance: f32) -> Vec<Ray> {
    let mut rng = Rng::new(0x5EED);
    let (c, e) = (b.center(), b.extent());
    let radius = distance * e.length();
    (0..n)
        .map(|_| {
            let origin = c + rng.dir_f32() * radius;
            let target = c
                + (raycast::core::glam::Vec3A::new(rng.f32(), rng.f32(), rng.f32()) - 0.5)
                    * e
                    * 2.0;
            Ray::new(origin, target - origin)
        })
        .collect()
}

/// The area: per ray set and volume, the test's own cost, the share pruned, the hits lost
/// and the guarded query's time against the bare object's.
pub fn area(ctx: Ctx) -> Area {
    use raycast::core::glam::Vec3A;
    let chain = SphereChain::new(
        Vec3A::new(-4.0, -3.0, -2.0),
        Vec3A::new(4.0, 3.0, 2.0),
        64,
        0.15,
    );
    let pts = chain.hull_points();
    let fallback = BoundingSphere {
        center: Vec3A::ZERO,
        radius: 0.0,
        accuracy: Accuracy::Robust,
    };
    let sphere = BoundingSphere::from_points(&pts).unwrap_or(fallback);
    let aabb = Aabb::from_points(pts.iter().copied());
    let (d14, d26) = (Dop14::from_points(&pts), Dop26::from_points(&pts));
    let mut volumes: Vec<(&str, Accuracy, Box<dyn Volume>)> =
        vec![("AABB", Accuracy::Robust, Box::new(aabb))];
    for acc in [Accuracy::Fast, Accuracy::Robust] {
        volumes.push(("sphere (Ritter)", acc, Box::new(sphere.with_accuracy(acc))));
        if let Some(d) = d14 {
            volumes.push(("14-DOP", acc, Box::new(d.with_accuracy(acc))));
        }
        if let Some(d) = d26 {
            volumes.push(("26-DOP", acc, Box::new(d.with_accuracy(acc))));
        }
    }
    volumes.sort_by_key(|v| (v.0, v.1));
    let range = Interval::POSITIVE;
    let mut table = String::from(
        "| rays | volume | preset | test ns/ray | pruned % | lost hits | guarded ns/ray median (min–max) | speed-up |\n|---|---|---|---:|---:|---:|---:|---:|\n",
    );
    let (mut points, mut checks) = (Vec::new(), Vec::new());
    let n = ctx.pick(20_000, 2_000);
    for (set, distance) in [("near", 2.0), ("far", 1e4)] {
        let rays = rays(chain.bounds(), n, distance);
        let nf = rays.len() as f64;
        let hits_of = |f: &dyn Fn(&Ray) -> bool| rays.iter().filter(|r| f(r)).count();
        let bare = time(ctx.repeats(), 1.0, || {
            hits_of(&|r| black_box(chain.intersect(r, range)).is_some());
            rays.len()
        });
        let hits = hits_of(&|r| chain.intersect(r, range).is_some());
        let _ = writeln!(
            table,
            "| {set} | none ({hits} hits) | - | 0.0 | 0.0 | 0 | {bare} | 1.00 |"
        );
        for (name, acc, v) in &volumes {
            let test = time(ctx.repeats(), 1.0, || {
                hits_of(&|r| black_box(v.clip(r, range)).is_some());
                rays.len()
            });
            let passed = hits_of(&|r| v.clip(r, range).is_some());
            let guarded =
                |r: &Ray| v.clip(r, range).is_some() && chain.intersect(r, range).is_some();
            let total = time(ctx.repeats(), 1.0, || {
                hits_of(&|r| black_box(guarded(r)));
                rays.len()
            });
            let lost = hits - hits_of(&guarded);
            let pruned = 100.0 * (rays.len() - passed) as f64 / nf;
            let _ = writeln!(
                table,
                "| {set} | {name} | {} | {:.1} | {pruned:.1} | {lost} | {total} | {:.2} |",
                acc.name(),
                test.median,
                bare.median / total.median
            );
            if *acc != Accuracy::Fast {
                checks.push(Check {
                    preset: *acc,
                    what: format!("bounding volume {name} ({set} rays): lost hits"),
                    count: lost,
                });
            }
            points.push(Point {
                label: format!("{name} {} {set}", acc.name()),
                x: total.median,
                y: lost as f64 / hits.max(1) as f64,
            });
        }
    }
    Area {
        name: "bvolume",
        title: "Bounding volumes around a chain of 64 spheres",
        about: format!(
            "A chain of 64 spheres of radius 0.15 along the diagonal of an 8 × 6 × 4 box (an elongated, rotated object axis-aligned volumes fit badly), {n} seeded rays per set, origins 2 and 10⁴ object sizes away. `lost hits`: rays the bare object hits that the guarded one misses (the reference is the bare object). `Robust` (= `Exact`) tests are conservative: f64 with the error bound, rounded outward. The plot's y is the fraction of hits lost."
        ),
        table,
        points,
        x_label: "guarded closest-hit ns per ray",
        y_label: "fraction of hits lost",
        checks,
    }
}
