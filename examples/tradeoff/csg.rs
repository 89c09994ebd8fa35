//! CSG crossing merges: the coincidence tolerance that makes two crossings one event, on
//! operands that share faces (where the textbook merge reports a face that is not there).

use crate::report::{Area, Check, Ctx, Point, time};
use raycast::core::glam::{Vec3, Vec3A};
use raycast::core::{Accuracy, Crossings, Intersect, Interval, Ray, Transform, gamma};
use raycast::csg::{Op, Tolerance, merge, starts_inside};
use raycast::shapes::{Analytic, Cuboid};
use raycast_testkit::Rng;
use std::fmt::Write as _;
use std::hint::black_box;

/// A tolerance rule: the tolerance for one ray.
type Rule = fn(&Ray) -> Tolerance;

const RULES: [(&str, Rule); 4] = [
    ("exact t only", |_| Tolerance::EXACT),
    ("γ(2)", |r| Tolerance {
        rel: gamma(2),
        ..Tolerance::for_ray(r)
    }),
    ("γ(8) (all presets)", Tolerance::for_ray),
    ("γ(64)", |r| Tolerance {
        rel: gamma(64),
        ..Tolerance::for_ray(r)
    }),
];

pub fn area(ctx: Ctx) -> Area {
    let n = ctx.pick(20_000, 1_000);
    let mut table = String::from(
        "| operands | rule | ns per merge | wrong crossing lists | rays |\n|---|---|---:|---:|---:|\n",
    );
    let mut totals = [(0.0f64, 0usize, 0usize); 4];
    let mut checks = Vec::new();
    for offset in [0.0f32, 1e3, 1e5] {
        let xf =
            Transform::try_from_srt(Vec3::ONE, Vec3::new(30.0, -45.0, 60.0), Vec3::splat(offset))
                .expect("valid transform");
        // Each box is the unit cube scaled and moved along x in its own frame, then
        // placed: the two children reach their shared face by different roundings.
        let cube = |x0: f32, x1: f32| {
            let c: Analytic = Cuboid::new(Vec3A::ZERO, Vec3A::ONE).expect("valid").into();
            let local = Transform::try_from_srt(
                Vec3::new(x1 - x0, 1.0, 1.0),
                Vec3::ZERO,
                Vec3::new(x0, 0.0, 0.0),
            )
            .expect("valid transform");
            c.transformed(local).transformed(xf)
        };
        // Union of [0,1] and [1,2] along x (a shared face at x = 1): one solid [0, 2].
        // Difference [0,2] − [1,2] (shared faces at x = 2): the solid [0, 1].
        let cases = [
            (
                "[0,1]³ ∪ [1,2]×[0,1]² (shared face)",
                Op::Union,
                cube(0.0, 1.0),
                cube(1.0, 2.0),
                2.0f32,
            ),
            (
                "[0,2]×[0,1]² − [1,2]×[0,1]² (shared faces)",
                Op::Difference,
                cube(0.0, 2.0),
                cube(1.0, 2.0),
                1.0,
            ),
        ];
        let mut rng = Rng::new(0xC56);
        let rays: Vec<Ray> = (0..n)
            .map(|_| {
                let (u, v) = (rng.range(0.05, 0.95), rng.range(0.05, 0.95));
                let o = xf.point(Vec3A::new(-1.0, u, v));
                let target = xf.point(Vec3A::new(
                    3.0,
                    rng.range(0.05, 0.95),
                    rng.range(0.05, 0.95),
                ));
                Ray::new(o, target - o)
            })
            .collect();
        for (name, op, a, b, _exit) in &cases {
            let lists: Vec<(Crossings, Crossings)> = rays
                .iter()
                .map(|r| {
                    let (mut xa, mut xb) = (Crossings::new(), Crossings::new());
                    a.crossings(r, Interval::POSITIVE, &mut xa)
                        .expect("few crossings");
                    b.crossings(r, Interval::POSITIVE, &mut xb)
                        .expect("few crossings");
                    (xa, xb)
                })
                .collect();
            for (k, (rule_name, rule)) in RULES.iter().enumerate() {
                let mut out = Crossings::new();
                let t = time(ctx.repeats(), 1.0, || {
                    for (r, (xa, xb)) in rays.iter().zip(&lists) {
                        out.clear();
                        black_box(merge(
                            *op,
                            (xa, starts_inside(xa)),
                            (xb, starts_inside(xb)),
                            rule(r),
                            &mut out,
                        ));
                    }
                    rays.len()
                });
                // Right: one entering and one leaving crossing (the solid is one box).
                let wrong = rays
                    .iter()
                    .zip(&lists)
                    .filter(|(r, (xa, xb))| {
                        let mut out = Crossings::new();
                        merge(
                            *op,
                            (xa, starts_inside(xa)),
                            (xb, starts_inside(xb)),
                            rule(r),
                            &mut out,
                        );
                        !(out.len() == 2 && out[0].entering && !out[1].entering)
                    })
                    .count();
                let _ = writeln!(
                    table,
                    "| {name} at {offset:e} | {rule_name} | {:.1} | {wrong} | {} |",
                    t.median,
                    rays.len()
                );
                if k == 2 {
                    checks.push(Check {
                        preset: Accuracy::Robust,
                        what: format!("CSG {name} at {offset:e}: wrong crossing lists"),
                        count: wrong,
                    });
                }
                totals[k].0 += t.median * rays.len() as f64;
                totals[k].1 += rays.len();
                totals[k].2 += wrong;
            }
        }
    }
    let points = RULES
        .iter()
        .zip(totals)
        .map(|((m, _), (ns, n, wrong))| Point {
            label: (*m).to_owned(),
            x: ns / n.max(1) as f64,
            y: wrong as f64 / n.max(1) as f64,
        })
        .collect();
    Area {
        name: "csg",
        title: "CSG crossing merges: coincident faces",
        about: format!(
            "Two boxes sharing faces, each the unit cube scaled and moved in its own frame and then placed (rotated 30°, −45°, 60°, at the origin, 10³ and 10⁵), {n} seeded rays per placement through both along their long axis; the children's crossing lists are computed once and each rule merges them (`raycast_csg::merge`). Right answer: one entering and one leaving crossing. Every preset uses `γ(8)` relative to the ray's magnitudes (`Tolerance::for_ray`); the other rows show what a tighter or looser rule costs: with exact `t` only, the rounding of the two children's shared face leaves a spurious face inside the solid. The plot's y is the fraction of wrong lists."
        ),
        table,
        points,
        x_label: "ns per merge",
        y_label: "fraction of wrong crossing lists",
        checks,
    }
}
