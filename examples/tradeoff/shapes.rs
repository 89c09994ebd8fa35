//! Analytic shapes: the quadric solve, the torus quartic, implicit root finding and
//! parametric Newton, every preset on the fixed cases of `raycast-shapes`'s
//! `benches/support/cases.rs` against their f64 reference.

#[path = "../../crates/raycast-shapes/benches/support/cases.rs"]
mod cases;

use crate::report::{Area, Ctx, Point, median_max, time};
use raycast::core::{Accuracy, Intersect, Interval};
use std::fmt::Write as _;
use std::hint::black_box;

/// Which area a case belongs to.
fn group(case: &str) -> &'static str {
    match case.split('/').next().unwrap_or("") {
        "torus" => "torus",
        "implicit" => "implicit",
        "parametric" => "parametric",
        _ => "quadrics",
    }
}

/// Sums of one (group, preset) over its cases.
#[derive(Default)]
struct Sum {
    ns: f64,
    rays: usize,
    errors: Vec<f64>,
    false_hits: usize,
    false_misses: usize,
}

/// The four shape areas.
pub fn areas(ctx: Ctx) -> Vec<Area> {
    let groups = [
        (
            "quadrics",
            "Quadric solve (sphere, ellipsoid, cylinder, cone, paraboloid, hyperboloid, quadric)",
        ),
        ("torus", "Torus quartic"),
        ("implicit", "Implicit root finding"),
        ("parametric", "Parametric Newton"),
    ];
    let mut tables: Vec<String> = groups.iter().map(|_| table_head()).collect();
    let mut sums: Vec<[Sum; 3]> = groups.iter().map(|_| Default::default()).collect();
    for case in cases::cases() {
        let g = groups
            .iter()
            .position(|(n, _)| *n == group(case.name))
            .unwrap_or(0);
        let n = if ctx.quick {
            case.rays.len().min(200)
        } else {
            case.rays.len()
        };
        let rays = &case.rays[..n];
        // The reference, independent of every preset: the f64 first root of f in the kept
        // part (sphere: closed form).
        let bounds = case.shape.bounds();
        let reference: Vec<Option<f64>> = rays
            .iter()
            .map(|r| {
                let (o, d) = (r.origin.as_dvec3(), r.dir.as_dvec3());
                match case.sphere {
                    Some((c, radius)) => cases::sphere_root(o, d, c, radius),
                    None => cases::first_root(case.f, case.keep, r, &bounds),
                }
            })
            .collect();
        for (k, accuracy) in Accuracy::ALL.into_iter().enumerate() {
            let shape = case.shape.clone().with_accuracy(accuracy);
            let t = time(ctx.repeats(), 1.0, || {
                for r in rays {
                    if let Some(h) = shape.intersect(black_box(r), Interval::POSITIVE) {
                        black_box(shape.surface(r, &h));
                    }
                }
                rays.len()
            });
            let mut errors = Vec::new();
            let (mut false_hits, mut false_misses) = (0, 0);
            for (r, t_ref) in rays.iter().zip(&reference) {
                match (shape.intersect_surface(r, Interval::POSITIVE), t_ref) {
                    (Some(s), Some(t_ref)) => {
                        // The hit's t, with the f64 remainder it carries, relative to t_ref.
                        errors.push((f64::from(s.t) - t_ref).abs() / t_ref.abs().max(1e-300));
                    }
                    (None, None) => {}
                    (Some(_), None) => false_hits += 1,
                    (None, Some(_)) => false_misses += 1,
                }
            }
            let (med, max) = median_max(errors.clone());
            let _ = writeln!(
                tables[g],
                "| {} | {} | {t} | {med:.1e} | {max:.1e} | {false_hits} | {false_misses} | {n} |",
                case.name,
                accuracy.name(),
            );
            let s = &mut sums[g][k];
            s.ns += t.median * n as f64;
            s.rays += n;
            s.errors.extend(errors);
            s.false_hits += false_hits;
            s.false_misses += false_misses;
        }
    }
    groups
        .iter()
        .zip(tables)
        .zip(sums)
        .map(|((&(name, title), table), sums)| {
            let mut points = Vec::new();
            let checks = Vec::new();
            for (accuracy, s) in Accuracy::ALL.into_iter().zip(sums) {
                let (med, _) = median_max(s.errors);
                points.push(Point {
                    label: accuracy.name().to_owned(),
                    x: s.ns / s.rays.max(1) as f64,
                    y: med,
                });
            }
            Area {
                name,
                title,
                about: ABOUT.to_owned(),
                table,
                points,
                x_label: "ns per ray (closest hit + surface record)",
                y_label: "median relative error of t",
                checks,
            }
        })
        .collect()
}

fn table_head() -> String {
    "| case | preset | ns/ray median (min–max) | median rel. t error | max rel. t error | false hits | false misses | rays |\n|---|---|---:|---:|---:|---:|---:|---:|\n".to_owned()
}

const ABOUT: &str = "Fixed seeded ray sets per shape (near rays; far rays from 10⁵ sizes away; for the sphere far spheres at 10⁶ and 10⁷, a sphere of radius 10⁻⁴ and grazing rays within 10⁻⁶ of tangency). Reference: the f64 first root of the implicit function along the f64 ray in the kept part (4096 samples per ray, each sign change refined by Illinois to f64 width; the sphere's closed form). A tangent touch has no sign change, so grazing hits count as false hits of the reference's miss. Time: closest hit plus surface record, median of the repeats (min–max). The plot's point is each preset's median error over every case of the area against its mean ns/ray. The presets' guarantees on these shapes are asserted by the extremes suite (`cargo xtask extremes`).";
