//! Ray-origin offsets for secondary rays: none, a fixed `t_min`, a fixed push along the
//! normal, and the error-bound offset every preset uses (`SurfaceHit::spawn_ray`, pbrt-v4
//! §6.8.6).

use crate::report::{Area, Check, Ctx, Point, time};
use raycast::core::glam::Vec3A;
use raycast::core::{Accuracy, Intersect, Interval, Ray, SurfaceHit, Transform};
use raycast::mesh::{Mesh, MeshOptions};
use raycast::shapes::{Analytic, Sphere, Torus};
use raycast_testkit::{MeshParams, Rng};
use std::fmt::Write as _;
use std::hint::black_box;

/// An offset method: the secondary ray and its interval for direction `w` from `s`.
type Method = fn(&SurfaceHit, Vec3A) -> (Ray, Interval);

const METHODS: [(&str, Method); 4] = [
    ("none", |s, w| (Ray::new(s.p, w), Interval::POSITIVE)),
    ("t_min 1e-4", |s, w| {
        (Ray::new(s.p, w), Interval::new(1e-4, f32::INFINITY))
    }),
    ("normal · 1e-4", |s, w| {
        let n = if s.normal.dot(w) < 0.0 {
            -s.normal
        } else {
            s.normal
        };
        (Ray::new(s.p + 1e-4 * n, w), Interval::POSITIVE)
    }),
    ("error bound (all presets)", |s, w| {
        (s.spawn_ray(w), Interval::POSITIVE)
    }),
];

pub fn area(ctx: Ctx) -> Area {
    let at = |v: f32| Transform::translate(raycast::core::glam::Vec3::splat(v)).expect("finite");
    let sphere = |v: f32| -> Box<dyn Intersect> {
        let s: Analytic = Sphere::new(Vec3A::splat(v), 1.0).expect("valid").into();
        Box::new(s)
    };
    let torus = |v: f32| -> Box<dyn Intersect> {
        let t: Analytic = Torus::new(1.0, 0.25).expect("valid").into();
        Box::new(t.transformed(at(v)))
    };
    let mesh = |v: f32| -> Box<dyn Intersect> {
        let p = MeshParams::star_sphere(4, 0, 0.0).place(1.0, Vec3A::splat(v));
        let data = raycast::mesh::MeshData {
            positions: p.positions,
            indices: p.indices,
            ..Default::default()
        };
        Box::new(Mesh::new(data, MeshOptions::default()).expect("valid mesh"))
    };
    let mut cases: Vec<(String, Box<dyn Intersect>)> = Vec::new();
    for v in [0.0f32, 1e2, 1e4] {
        cases.push((format!("sphere at {v:e}"), sphere(v)));
        cases.push((format!("torus at {v:e} (transformed)"), torus(v)));
        cases.push((format!("2k-triangle sphere mesh at {v:e}"), mesh(v)));
    }
    let n = ctx.pick(4000, 500);
    let mut table = String::from(
        "| surface | offset | ns per spawn + trace | self-hits | secondary rays |\n|---|---|---:|---:|---:|\n",
    );
    let mut totals = [(0.0f64, 0usize, 0usize); 4];
    let mut checks = Vec::new();
    for (name, shape) in &cases {
        let b = shape.bounds();
        let mut rng = Rng::new(0x5BA4);
        // Hits of seeded rays from outside, and two directions per hit: one to each side.
        let mut spawns: Vec<(SurfaceHit, Vec3A)> = Vec::new();
        while spawns.len() < n {
            let o = b.center() + 3.0 * b.extent().length() * rng.dir_f32();
            let target = rng.in_box(&b).as_vec3a();
            let Some(s) = shape.intersect_surface(&Ray::new(o, target - o), Interval::POSITIVE)
            else {
                continue;
            };
            for side in [s.normal, -s.normal] {
                // At least 0.05 off the tangent plane: a legitimate second crossing is then
                // farther than the self-hit reach below.
                let w = (side + 0.9 * rng.dir_f32()).normalize_or(side);
                spawns.push((s, w));
            }
        }
        for (k, (method, spawn)) in METHODS.iter().enumerate() {
            let t = time(ctx.repeats(), 1.0, || {
                for (s, w) in &spawns {
                    let (r, range) = spawn(s, *w);
                    black_box(shape.intersect(&r, range));
                }
                spawns.len()
            });
            // A self-hit: the surface found again within 4 error bounds of the hit point
            // (a legitimate second crossing at 0.05 off the tangent plane is a chord of at
            // least 0.1 of the smallest curvature radius, 0.025 here: farther away).
            let bad = spawns
                .iter()
                .filter(|(s, w)| {
                    let (r, range) = spawn(s, *w);
                    let reach = 4.0 * s.p_error.max_element().max(f32::MIN_POSITIVE);
                    shape
                        .intersect(&r, range)
                        .is_some_and(|h| (r.at(h.t) - s.p).abs().max_element() <= reach)
                })
                .count();
            let _ = writeln!(
                table,
                "| {name} | {method} | {:.1} | {bad} | {} |",
                t.median,
                spawns.len()
            );
            if k == 3 {
                checks.push(Check {
                    preset: Accuracy::Robust,
                    what: format!("spawned rays, {name}: self-hits"),
                    count: bad,
                });
            }
            totals[k].0 += t.median * spawns.len() as f64;
            totals[k].1 += spawns.len();
            totals[k].2 += bad;
        }
    }
    let points = METHODS
        .iter()
        .zip(totals)
        .map(|((m, _), (ns, n, bad))| Point {
            label: (*m).to_owned(),
            x: ns / n.max(1) as f64,
            y: bad as f64 / n.max(1) as f64,
        })
        .collect();
    Area {
        name: "spawn",
        title: "Ray-origin offsets: self-intersections",
        about: format!(
            "Surfaces near the origin and at 10² and 10⁴ from it (a sphere, a transformed torus, a 2,048-triangle sphere mesh); {n} secondary rays per surface from the hits of seeded rays, half leaving on each side, at least 0.05 off the tangent plane. A self-hit is the surface found again within 4 of the hit's error bounds (`SurfaceHit::p_error`) of the hit point (a legitimate second crossing is farther). Every preset uses the error-bound offset (`raycast_core::offset_ray_origin`: the hit's error bound along the normal, rounded away); the other rows are the usual fixed epsilons, which fail once the coordinates' ulp outgrows them. The plot's y is the fraction of secondary rays that self-hit."
        ),
        table,
        points,
        x_label: "ns per spawned ray (offset + closest hit)",
        y_label: "fraction of self-hits",
        checks,
    }
}
