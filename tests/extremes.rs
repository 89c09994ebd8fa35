//! The extremes suite: named deterministic cases against the facade's shapes and
//! meshes, each run under every `Accuracy` preset. Prints the table
//! (`cargo test -p raycast --test extremes -- --nocapture`, which `cargo xtask extremes`
//! runs) and fails where a preset breaks the guarantee it documents (`Fast` promises
//! nothing, `Robust`/`Exact` promise their stated bounds, no leaks and no self-hits), or
//! where the table in the `raycast-testkit` crate docs differs from the one printed
//! (`cargo xtask extremes --write` regenerates it).
//! Expected values come from the f64 oracles of `raycast-testkit` on the exact f32 inputs.

#![cfg(all(feature = "shapes", feature = "mesh", feature = "csg"))]

use raycast::core::{Accuracy, Crossings, Intersect, Interval, Ray, Transform};
use raycast::csg::Csg;
use raycast::mesh::{BuildConfig, Bvh};
use raycast::mesh::{Mesh, MeshData, MeshOptions, Triangle};
use raycast::shapes::{Cone, Cuboid, Cylinder, Disk, Plane, Quad, Sphere};
use raycast_core::glam::{DVec3, Vec3A};
use raycast_testkit::extremes::{Case, Guarantee, Outcome, core_cases, run};
use raycast_testkit::oracle;
use raycast_testkit::params::{MeshParams, SphereParams};

const EPS: f64 = f32::EPSILON as f64;

fn t_of(s: &impl Intersect, r: &Ray) -> Option<f32> {
    s.intersect(r, Interval::POSITIVE).map(|h| h.t)
}

/// A hit or a clean miss: a hit must have a finite `t`, a finite point and error bound, a
/// unit normal, and its point must lie within its error bound of the surface `f = 0` (`f`
/// the shape's implicit function in f64, [`within_error_box`]).
fn clean(s: &impl Intersect, r: &Ray, f: impl Fn(DVec3) -> f64) -> Result<Option<f32>, String> {
    let Some(h) = s.intersect_surface(r, Interval::POSITIVE) else {
        return Ok(None);
    };
    if !(h.t.is_finite() && h.p.is_finite() && h.p_error.is_finite()) {
        return Err(format!("t = {}, p = {}", h.t, h.p));
    }
    if (h.normal.length() - 1.0).abs() > 1e-5 {
        return Err(format!("normal length {}", h.normal.length()));
    }
    if !within_error_box(&f, h.p.as_dvec3(), h.p_error.as_dvec3()) {
        return Err(format!(
            "point {} is not within its error bound {} of the surface (f = {:e})",
            h.p,
            h.p_error,
            f(h.p.as_dvec3())
        ));
    }
    Ok(Some(h.t))
}

/// True when the surface `f = 0` passes through the box `p ± e`: `f` is zero at `p` or at
/// a corner, or changes sign between `p` and a corner (`f` continuous, evaluated in f64 on
/// the exact f32 inputs; the boxes here are far larger than f64's rounding of `f`).
fn within_error_box(f: &impl Fn(DVec3) -> f64, p: DVec3, e: DVec3) -> bool {
    let f0 = f(p);
    f0 == 0.0
        || (0..8).any(|k| {
            let s = DVec3::new(
                if k & 1 == 0 { -1.0 } else { 1.0 },
                if k & 2 == 0 { -1.0 } else { 1.0 },
                if k & 4 == 0 { -1.0 } else { 1.0 },
            );
            let fc = f(p + s * e);
            fc == 0.0 || (fc < 0.0) != (f0 < 0.0)
        })
}

/// The implicit function of the sphere (`c`, `r`): the signed distance.
fn sphere_f(c: Vec3A, r: f32) -> impl Fn(DVec3) -> f64 {
    let (c, r) = (c.as_dvec3(), f64::from(r));
    move |p| (p - c).length() - r
}

/// The open cone of base radius 1 at z = 0 and apex (0, 0, 2) of the cases below.
fn cone_f(p: DVec3) -> f64 {
    p.truncate().length() - 0.5 * (2.0 - p.z)
}

fn sphere(c: Vec3A, r: f32, a: Accuracy) -> Sphere {
    Sphere::new(c, r).expect("valid sphere").with_accuracy(a)
}

/// Robust's stated bound for spheres: `|t − t*| ≤ ε|t| + γ64(16)(|f| + r)/|d|`, with a factor
/// of two of headroom.
fn sphere_bound(t: f64, f: f64, r: f64, d: f64) -> f64 {
    2.0 * (EPS * t.abs() + raycast_core::gamma_f64(16) * (f + r) / d)
}

/// The f64 oracle's first hit of `ray` (t ≥ 0) on the sphere (`center`, `radius`).
fn oracle_sphere_t(center: Vec3A, radius: f32, ray: &Ray) -> f64 {
    oracle::sphere(&SphereParams { center, radius }, ray, Interval::POSITIVE).expect("oracle hit")
}

fn far_sphere(dist: f32) -> Case {
    Case::from(
        format!("sphere r = 1 at {dist:.0e}, ray 0.5 off centre"),
        Accuracy::Robust,
        move |a| {
            let c = Vec3A::new(dist, 0.5, 0.0);
            let ray = Ray::new(Vec3A::ZERO, Vec3A::X);
            let want = oracle_sphere_t(c, 1.0, &ray);
            let got = t_of(&sphere(c, 1.0, a), &ray);
            let tol = sphere_bound(want, f64::from(dist), 1.0, 1.0);
            Outcome::expect_t(got, want, tol, 1.0)
        },
    )
}

fn small_sphere(r: f32) -> Case {
    Case::from(
        format!("sphere r = {r:.0e} at distance 1"),
        Accuracy::Robust,
        move |a| {
            let c = Vec3A::new(0.0, 0.0, 1.0);
            let ray = Ray::new(Vec3A::new(0.5 * r, 0.0, 0.0), Vec3A::Z);
            let want = oracle_sphere_t(c, r, &ray);
            Outcome::expect_t(
                t_of(&sphere(c, r, a), &ray),
                want,
                sphere_bound(want, 1.0, r.into(), 1.0),
                1.0,
            )
        },
    )
}

fn sphere_cases() -> Vec<Case> {
    let mut v: Vec<Case> = (1..=7).map(|k| far_sphere(10f32.powi(k))).collect();
    v.push(small_sphere(1e-4));
    v.push(small_sphere(1e-6));
    v.push(Case::from(
        "sphere r = 1e-25 at 1e-20 (r² underflows in f32)",
        Accuracy::Robust,
        |a| {
            let c = Vec3A::splat(1e-20);
            let ray = Ray::new(Vec3A::new(1e-20, 1e-20, 0.0), Vec3A::Z);
            let want = oracle_sphere_t(c, 1e-25, &ray);
            match clean(&sphere(c, 1e-25, a), &ray, sphere_f(c, 1e-25)) {
                Err(e) => Outcome::fail(e),
                Ok(got) => Outcome::expect_t(got, want, sphere_bound(want, 1e-20, 1e-25, 1.0), 1.0),
            }
        },
    ));
    v.push(Case::from(
        "origin 1e-3 above a sphere of radius 1e6",
        Accuracy::Robust,
        |a| {
            let c = Vec3A::new(0.0, 0.0, -1e6);
            let ray = Ray::new(Vec3A::new(0.0, 0.0, 1e-3), -Vec3A::Z);
            let want = oracle_sphere_t(c, 1e6, &ray);
            Outcome::expect_t(
                t_of(&sphere(c, 1e6, a), &ray),
                want,
                sphere_bound(want, 1e6, 1e6, 1.0),
                1.0,
            )
        },
    ));
    v.push(Case::informational(
        "origin 1e-3 above a sphere r = 1 at 1e7 (f32 ulp there is 1)",
        |a| {
            // The origin cannot be represented 1e-3 above the surface: 1e7 + 1 + 1e-3 rounds to
            // 1e7 + 1, onto the sphere. Use camera-relative coordinates (next case) instead.
            let c = Vec3A::new(1e7, 0.0, 0.0);
            let o = Vec3A::new((1e7f64 + 1.0 + 1e-3) as f32, 0.0, 0.0);
            let got = t_of(&sphere(c, 1.0, a), &Ray::new(o, -Vec3A::X));
            Outcome::check(
                got.is_some_and(|t| (f64::from(t) - 1e-3).abs() < 1e-4),
                format!("origin x − 1e7 = {}, t = {got:?}", f64::from(o.x) - 1e7),
            )
        },
    ));
    v.push(Case::from(
        "same, in camera-relative coordinates",
        Accuracy::Robust,
        |a| {
            let c = Vec3A::new(-1.001, 0.0, 0.0);
            let ray = Ray::new(Vec3A::ZERO, -Vec3A::X);
            let want = oracle_sphere_t(c, 1.0, &ray);
            Outcome::expect_t(
                t_of(&sphere(c, 1.0, a), &ray),
                want,
                sphere_bound(want, 1.001, 1.0, 1.0),
                1.0,
            )
        },
    ));
    for (name, offset) in [
        ("grazing sphere 1e-7 inside tangency", 1.0 - 1e-7),
        ("grazing sphere 1e-7 outside tangency", 1.0 + 1e-7),
    ] {
        v.push(Case::from(name, Accuracy::Robust, move |a| {
            let ray = Ray::new(Vec3A::new(offset as f32, 0.0, -5.0), Vec3A::Z);
            let want = oracle::sphere(
                &SphereParams {
                    center: Vec3A::ZERO,
                    radius: 1.0,
                },
                &ray,
                Interval::POSITIVE,
            );
            match (
                clean(
                    &sphere(Vec3A::ZERO, 1.0, a),
                    &ray,
                    sphere_f(Vec3A::ZERO, 1.0),
                ),
                want,
            ) {
                (Err(e), _) => Outcome::fail(e),
                (Ok(got), None) => Outcome::expect_miss(got),
                // The chord is ~9e-4 long: t is ill-conditioned, the hit must still be on the sphere.
                (Ok(got), Some(w)) => Outcome::expect_t(got, w, 1e-3, 1.0),
            }
        }));
    }
    v.push(Case::from(
        "sphere at 1e30, radius 1e29",
        Accuracy::Robust,
        |a| {
            let c = Vec3A::new(1e30, 0.0, 0.0);
            let ray = Ray::new(Vec3A::ZERO, Vec3A::X);
            Outcome::expect_t(t_of(&sphere(c, 1e29, a), &ray), 9e29, 4.0 * EPS, 9e29)
        },
    ));
    v.push(Case::from(
        "sphere at 3e-30, radius 1e-30",
        Accuracy::Robust,
        |a| {
            let c = Vec3A::new(3e-30, 0.0, 0.0);
            let ray = Ray::new(Vec3A::ZERO, Vec3A::X);
            let want = oracle_sphere_t(c, 1e-30, &ray);
            Outcome::expect_t(t_of(&sphere(c, 1e-30, a), &ray), want, 4.0 * EPS, want)
        },
    ));
    v.push(Case::always(
        "sphere: denormal and ±0 direction components",
        |a| {
            let s = sphere(Vec3A::new(0.0, 0.0, 5.0), 1.0, a);
            let tiny = f32::from_bits(1);
            let rays = [
                Vec3A::new(tiny, -0.0, 1.0),
                Vec3A::new(0.0, tiny, 1.0),
                Vec3A::new(-0.0, 0.0, 1.0),
            ];
            let ts: Vec<_> = rays
                .iter()
                .map(|d| {
                    clean(
                        &s,
                        &Ray::new(Vec3A::ZERO, *d),
                        sphere_f(Vec3A::new(0.0, 0.0, 5.0), 1.0),
                    )
                })
                .collect();
            Outcome::check(
                ts.iter()
                    .all(|t| matches!(t, Ok(Some(t)) if (t - 4.0).abs() <= 4.0 * f32::EPSILON)),
                format!("{ts:?}"),
            )
        },
    ));
    v.push(Case::from(
        "sphere: tiny direction length 1e-30",
        Accuracy::Robust,
        |a| {
            let s = sphere(Vec3A::new(0.0, 0.0, 5.0), 1.0, a);
            let got = t_of(&s, &Ray::new(Vec3A::ZERO, Vec3A::new(0.0, 0.0, 1e-30)));
            Outcome::expect_t(got, 4e30, 1e-5, 4e30)
        },
    ));
    v.push(Case::from(
        "origin exactly on a sphere, pointing in",
        Accuracy::Robust,
        |a| {
            let s = sphere(Vec3A::ZERO, 1.0, a);
            let got = clean(
                &s,
                &Ray::new(Vec3A::new(0.0, 0.0, -1.0), Vec3A::Z),
                sphere_f(Vec3A::ZERO, 1.0),
            );
            // The origin's own point (t = 0) or the far side (t = 2); nothing else.
            Outcome::check(
                matches!(got, Ok(Some(t)) if t.abs() <= 1e-6 || (t - 2.0).abs() <= 1e-6),
                format!("{got:?}"),
            )
        },
    ));
    v
}

fn partial_cases() -> Vec<Case> {
    vec![
        Case::from(
            "half sphere (z ≤ 0) seen through its open top",
            Accuracy::Robust,
            |a| {
                let s = Sphere::partial(Vec3A::ZERO, 1.0, -1.0, 0.0, 360.0)
                    .expect("valid")
                    .with_accuracy(a);
                let ray = Ray::new(Vec3A::new(0.2, 0.1, 5.0), -Vec3A::Z);
                let want = oracle::partial_sphere(
                    &SphereParams {
                        center: Vec3A::ZERO,
                        radius: 1.0,
                    },
                    -1.0,
                    0.0,
                    360.0,
                    &ray,
                    Interval::POSITIVE,
                );
                Outcome::expect_t(t_of(&s, &ray), want.expect("oracle hit"), 1e-6, 1.0)
            },
        ),
        Case::from(
            "sphere with phi_max = 90 seen through the cut",
            Accuracy::Robust,
            |a| {
                let s = Sphere::partial(Vec3A::ZERO, 1.0, -1.0, 1.0, 90.0)
                    .expect("valid")
                    .with_accuracy(a);
                // From −x,−y towards +x,+y: the near side (phi ≈ 225°) is cut away.
                let ray = Ray::new(Vec3A::new(-3.0, -3.0, 0.1), Vec3A::new(1.0, 1.0, 0.0));
                let want = oracle::partial_sphere(
                    &SphereParams {
                        center: Vec3A::ZERO,
                        radius: 1.0,
                    },
                    -1.0,
                    1.0,
                    90.0,
                    &ray,
                    Interval::POSITIVE,
                );
                Outcome::expect_t(t_of(&s, &ray), want.expect("oracle hit"), 1e-6, 1.0)
            },
        ),
        Case::from(
            "half cylinder (phi_max = 180) seen through the open side",
            Accuracy::Robust,
            |a| {
                let s = Cylinder::new(1.0, -1.0, 1.0, 180.0, false)
                    .expect("valid")
                    .with_accuracy(a);
                let ray = Ray::new(Vec3A::new(0.3, -5.0, 0.0), Vec3A::Y);
                // Near side y < 0 (phi > 180°) is cut away: the far wall at y = +√(1 − 0.09).
                Outcome::expect_t(t_of(&s, &ray), 5.0 + (1.0f64 - 0.09).sqrt(), 1e-6, 5.0)
            },
        ),
        Case::always("annulus: a ray through the hole of a disk misses", |_| {
            let d = Disk::new(1.0, 0.5, 0.0, 360.0).expect("valid");
            let through = t_of(&d, &Ray::new(Vec3A::new(0.2, 0.1, 3.0), -Vec3A::Z));
            let ring = t_of(&d, &Ray::new(Vec3A::new(0.7, 0.1, 3.0), -Vec3A::Z));
            Outcome::check(
                through.is_none() && ring == Some(3.0),
                format!("hole {through:?}, ring {ring:?}"),
            )
        }),
        Case::always("disk: ray in the disk's plane is a clean miss", |_| {
            // A ray in the plane meets the disk's surface along a segment, not at a
            // crossing: `t = (h − o_z)/d_z` is 0/0, and a disk is a surface of zero
            // thickness, so the answer is a miss (not a NaN, not a hit).
            let d = Disk::new(1.0, 0.0, 0.0, 360.0).expect("valid");
            let got = clean(&d, &Ray::new(Vec3A::new(-3.0, 0.0, 0.0), Vec3A::X), |p| p.z);
            Outcome::check(got == Ok(None), format!("{got:?}"))
        }),
    ]
}

fn grazing_quadric_cases() -> Vec<Case> {
    vec![
        Case::from(
            "cylinder silhouette, 2 ulps (2.4e-7) outside",
            Accuracy::Robust,
            |a| {
                let s = Cylinder::new(1.0, -1.0, 1.0, 360.0, false)
                    .expect("valid")
                    .with_accuracy(a);
                Outcome::expect_miss(
                    clean(
                        &s,
                        &Ray::new(Vec3A::new(1.0 + 2.0 * f32::EPSILON, -5.0, 0.0), Vec3A::Y),
                        |p| p.truncate().length() - 1.0,
                    )
                    .unwrap_or(Some(f32::NAN)),
                )
            },
        ),
        Case::always("cylinder: ray along the axis is a clean miss", |a| {
            let s = Cylinder::new(1.0, -1.0, 1.0, 360.0, false)
                .expect("valid")
                .with_accuracy(a);
            Outcome::check(
                clean(&s, &Ray::new(Vec3A::new(0.0, 0.0, -5.0), Vec3A::Z), |p| {
                    p.truncate().length() - 1.0
                }) == Ok(None),
                "no hit, no NaN",
            )
        }),
        Case::from(
            "cone silhouette, 2 ulps outside and inside",
            Accuracy::Robust,
            |a| {
                // Apex (0, 0, 2), radius 1 at z = 0: radius 0.75 at z = 0.5.
                let s = Cone::new(1.0, 2.0, 360.0).expect("valid").with_accuracy(a);
                let k = 0.25f64;
                #[rustfmt::skip]
                let q = glam::DMat4::from_cols_array(&[
                    1.0, 0.0, 0.0, 0.0,
                    0.0, 1.0, 0.0, 0.0,
                    0.0, 0.0, -k, 2.0 * k,
                    0.0, 0.0, 2.0 * k, -4.0 * k,
                ]);
                let mut out = Vec::new();
                for x in [0.75f32 + 2.0 * f32::EPSILON, 0.75 - 2.0 * f32::EPSILON] {
                    let ray = Ray::new(Vec3A::new(x, -5.0, 0.5), Vec3A::Y);
                    let want = oracle::quadric(&q, &ray, Interval::POSITIVE, |p| {
                        (0.0..=2.0).contains(&p.z)
                    });
                    let got = clean(&s, &ray, cone_f);
                    out.push(match (got, want) {
                        (Err(e), _) => Outcome::fail(e),
                        (Ok(g), None) => Outcome::expect_miss(g),
                        (Ok(g), Some(w)) => Outcome::expect_t(g, w, 1e-3, 1.0),
                    });
                }
                Outcome::check(
                    out.iter().all(|o| o.ok),
                    format!("outside: {}, inside: {}", out[0].note, out[1].note),
                )
            },
        ),
        Case::always("cone: ray down the axis hits the apex at t = 3", |a| {
            // The ray touches the surface at the apex only (a double root of `f` along the
            // axis, where ∇f = 0). The apex belongs to the cone, so it is a hit, as the
            // cone's docs promise ("a ray through it gets the hit"), with the reversed ray
            // direction as the normal and no NaN.
            let s = Cone::new(1.0, 2.0, 360.0).expect("valid").with_accuracy(a);
            let ray = Ray::new(Vec3A::new(0.0, 0.0, 5.0), -Vec3A::Z);
            match clean(&s, &ray, cone_f) {
                Err(e) => Outcome::fail(e),
                // The apex is exact in f32; the double root is found to f64 precision.
                Ok(got) => Outcome::expect_t(got, 3.0, 1e-6, 1.0),
            }
        }),
        Case::from("plane: origin exactly on it", Accuracy::Robust, |_| {
            let p = Plane::new(Vec3A::ZERO, Vec3A::Z).expect("valid");
            let got = clean(
                &p,
                &Ray::new(Vec3A::new(0.3, 0.2, 0.0), Vec3A::new(0.0, 0.6, 0.8)),
                |p| p.z,
            );
            Outcome::check(matches!(got, Ok(None) | Ok(Some(0.0))), format!("{got:?}"))
        }),
        Case::always(
            "cuboid: zero thickness is rejected or a clean result",
            |_| match Cuboid::new(Vec3A::ZERO, Vec3A::new(1.0, 1.0, 0.0)) {
                Err(_) => Outcome::pass("rejected at construction"),
                Ok(c) => Outcome::check(
                    clean(&c, &Ray::new(Vec3A::new(-1.0, 0.5, 0.0), Vec3A::X), |p| {
                        p.z.abs().max(p.x - 1.0).max(-p.x).max(p.y - 1.0).max(-p.y)
                    })
                    .is_ok(),
                    "no NaN",
                ),
            },
        ),
        Case::from(
            "cuboid: ray in the plane of a face",
            Accuracy::Robust,
            |_| {
                let c = Cuboid::new(Vec3A::ZERO, Vec3A::ONE).expect("valid");
                let got = clean(&c, &Ray::new(Vec3A::new(-1.0, 1.0, 0.5), Vec3A::X), |p| {
                    ((p - 0.5).abs() - 0.5).max_element()
                });
                Outcome::check(
                    matches!(got, Ok(Some(t)) if t == 1.0) || got == Ok(None),
                    format!("{got:?}"),
                )
            },
        ),
    ]
}

/// The Cornell box's light (Mitsuba's `mi.cornell_box()`): a rectangle at y = 0.99 facing
/// down, edges along z then x.
fn cornell_light() -> Quad {
    Quad::new(
        Vec3A::new(-0.235, 0.99, -0.22),
        Vec3A::new(0.0, 0.0, 0.44),
        Vec3A::new(0.47, 0.0, 0.0),
    )
    .expect("valid")
}

/// The quad (parallelogram) of `raycast-shapes`: it solves its plane in f64 whatever the
/// preset, so every case is guaranteed from `fast` on.
fn quad_cases() -> Vec<Case> {
    vec![
        Case::always("quad: ray in the quad's plane is a clean miss", |_| {
            // As for the disk: a surface of zero thickness met along a segment, 0/0.
            let q = cornell_light();
            let f = |p: DVec3| p.y - f64::from(0.99f32);
            let along = clean(&q, &Ray::new(Vec3A::new(-2.0, 0.99, 0.0), Vec3A::X), f);
            let diagonal = clean(
                &q,
                &Ray::new(Vec3A::new(-1.0, 0.99, -1.0), Vec3A::new(1.0, 0.0, 1.0)),
                f,
            );
            Outcome::check(
                along == Ok(None) && diagonal == Ok(None),
                format!("{along:?}, {diagonal:?}"),
            )
        }),
        Case::always(
            "quad: 1e-6 inside the Cornell light's corners and edges hit, 1e-6 outside missed",
            |_| {
                // Straight up from below, at each corner and edge midpoint moved 1e-6 toward
                // the centre or away from it (along each axis the point is off the centre).
                let q = cornell_light();
                let (c, eu, ev) = (q.corner(), q.edges().0, q.edges().1);
                let centre = c + 0.5 * (eu + ev);
                let f = |x: DVec3| x.y - f64::from(0.99f32);
                let up = |p: Vec3A| Ray::new(Vec3A::new(p.x, 0.0, p.z), Vec3A::Y);
                let (mut hits, mut leaks) = (0, 0);
                for (a, b) in [
                    (0.0, 0.0),
                    (1.0, 0.0),
                    (0.0, 1.0),
                    (1.0, 1.0),
                    (0.5, 0.0),
                    (0.0, 0.5),
                    (1.0, 0.5),
                    (0.5, 1.0),
                ] {
                    let p = c + a * eu + b * ev;
                    let to_centre = (centre - p) * Vec3A::new(1.0, 0.0, 1.0);
                    let s = Vec3A::select(
                        to_centre.abs().cmpgt(Vec3A::splat(1e-3)),
                        to_centre.signum(),
                        Vec3A::ZERO,
                    );
                    hits += usize::from(clean(&q, &up(p + 1e-6 * s), f) == Ok(Some(0.99)));
                    leaks += usize::from(t_of(&q, &up(p - 1e-6 * s)).is_some());
                }
                Outcome::check(
                    hits == 8 && leaks == 0,
                    format!("{hits} of 8 inside hit at t = 0.99, {leaks} of 8 outside hit"),
                )
            },
        ),
        Case::always(
            "quad: edge 1e-3 at 1e6 (under an f32 ulp there): its corner hit, 4 ulps past an edge missed",
            |_| {
                let c = Vec3A::splat(1e6);
                let q = Quad::new(c, Vec3A::new(1e-3, 0.0, 0.0), Vec3A::new(0.0, 0.0, 1e-3))
                    .expect("valid");
                // f32 spacing at 1e6 is 0.0625: the quad lies within one ulp of its corner.
                let ulp = 0.0625f32;
                let down = |x: f32, z: f32| Ray::new(Vec3A::new(x, 1e6 + 1.0, z), -Vec3A::Y);
                let corner = t_of(&q, &down(1e6, 1e6));
                let past = t_of(&q, &down(1e6 + 4.0 * ulp, 1e6));
                Outcome::check(
                    corner == Some(1.0) && past.is_none(),
                    format!("corner {corner:?}, past the edge {past:?}"),
                )
            },
        ),
        Case::always("quad: denormal and ±0 direction components", |_| {
            let q = cornell_light();
            let rays = [
                Vec3A::new(0.0, 1.0, 0.0),
                Vec3A::new(-0.0, 1.0, 1e-40),
                Vec3A::new(1e-42, 1.0, -0.0),
            ]
            .map(|d| {
                clean(&q, &Ray::new(Vec3A::new(0.0, 0.0, 0.0), d), |p| {
                    p.y - f64::from(0.99f32)
                })
            });
            Outcome::check(
                rays.iter().all(|r| *r == Ok(Some(0.99))),
                format!("{rays:?}"),
            )
        }),
    ]
}

fn mesh_of(p: &MeshParams, a: Accuracy) -> Mesh {
    let data = MeshData {
        name: "extremes".into(),
        positions: p.positions.clone(),
        indices: p.indices.clone(),
        ..MeshData::default()
    };
    Mesh::new(
        data,
        MeshOptions {
            accuracy: a,
            build: BuildConfig::default(),
        },
    )
    .expect("valid mesh")
}

/// Rays from the centre of a closed sphere mesh at `scale`/`center` to each vertex and edge
/// midpoint: leaks counted.
fn watertight(scale: f32, center: Vec3A) -> Case {
    Case::from(
        format!(
            "closed mesh ×{scale:.0e} at {:.0e}: rays through every vertex and edge",
            center.x
        ),
        Accuracy::Robust,
        move |a| {
            let p = MeshParams::star_sphere(2, 9, 0.0).place(scale, center);
            let m = mesh_of(&p, a);
            let targets = vertices_and_edge_midpoints(&p);
            let leaks = targets
                .iter()
                .filter(|&&q| t_of(&m, &Ray::new(center, q - center)).is_none())
                .count();
            Outcome::check(leaks == 0, format!("{leaks} leaks of {}", targets.len()))
        },
    )
}

/// Every vertex of the mesh and the midpoint of every edge (once per triangle side): the
/// targets where rays meet several triangles at once.
fn vertices_and_edge_midpoints(p: &MeshParams) -> Vec<Vec3A> {
    let mid = |u: Vec3A, v: Vec3A| ((u.as_dvec3() + v.as_dvec3()) * 0.5).as_vec3a();
    let edges = p
        .indices
        .iter()
        .flat_map(|t| (0..3).map(move |k| (t[k] as usize, t[(k + 1) % 3] as usize)));
    let mids = edges.map(|(a, b)| mid(p.positions[a], p.positions[b]));
    p.positions.iter().copied().chain(mids).collect()
}

fn mesh_cases() -> Vec<Case> {
    vec![
        watertight(1.0, Vec3A::ZERO),
        watertight(1e-4, Vec3A::ZERO),
        watertight(1e2, Vec3A::new(1e5, 0.0, 0.0)),
        watertight(1.0, Vec3A::new(1e7, 0.0, 0.0)),
        // Rays through shared edges and vertices hit several triangles at one crossing; the
        // mesh merges them, so the list alternates (Möller–Trumbore may also leak there).
        Case::from(
            "closed mesh: crossings through every vertex and edge alternate",
            Accuracy::Robust,
            |a| {
                let p = MeshParams::star_sphere(2, 9, 0.0);
                let m = mesh_of(&p, a);
                let targets = vertices_and_edge_midpoints(&p);
                let o = Vec3A::new(0.0, 0.0, 0.0);
                let bad = targets
                    .iter()
                    .filter(|&&q| {
                        let ray = Ray::new(o - (q - o) * 3.0, q - o);
                        let mut out = raycast_core::Crossings::new();
                        m.crossings(&ray, Interval::POSITIVE, &mut out).unwrap();
                        !(out.len() == 2 && out[0].entering && !out[1].entering)
                    })
                    .count();
                Outcome::check(
                    bad == 0,
                    format!("{bad} of {} not enter-then-exit", targets.len()),
                )
            },
        ),
        Case::always("degenerate triangles never hit", |a| {
            let (p, q) = (Vec3A::new(0.0, 0.0, 1.0), Vec3A::new(1.0, 1.0, 1.0));
            let tris = [
                Triangle::new(p, p, p),
                Triangle::new(p, p, q),
                Triangle::new(p, q, q * 2.0 - p),
            ];
            let ray = Ray::new(Vec3A::new(0.5, 0.5, -1.0), Vec3A::Z);
            let hits = tris
                .iter()
                // No surface to hold a point to: any hit, clean or not, counts.
                .filter(|t| clean(&t.with_accuracy(a), &ray, |_| f64::NAN) != Ok(None))
                .count();
            Outcome::check(hits == 0, format!("{hits} hits"))
        }),
        Case::from(
            "triangle: ray through a vertex, zero/denormal direction parts, hits at t = 1",
            Accuracy::Robust,
            |a| {
                // The ray meets the plane at (0, 2⁻¹⁴⁹, 0): on the edge x = 0 from the vertex
                // (0, 0, 0), one denormal from it. The watertight test counts a zero edge
                // function as inside (Woop et al. 2013, the closed triangle), so it is a hit,
                // at t = 1 exactly (the plane z = 0 from z = 1 along d_z = −1).
                let t = Triangle::new(Vec3A::ZERO, Vec3A::X, Vec3A::Y).with_accuracy(a);
                let tiny = f32::from_bits(1);
                let got = clean(
                    &t,
                    &Ray::new(Vec3A::new(0.0, 0.0, 1.0), Vec3A::new(-0.0, tiny, -1.0)),
                    |p| p.z,
                );
                match got {
                    Err(e) => Outcome::fail(e),
                    Ok(got) => Outcome::expect_t(got, 1.0, 0.0, 1.0),
                }
            },
        ),
        Case::always("BVH of 0 primitives: clean miss", |_| {
            let b = Bvh::build(&[], &BuildConfig::default());
            let ray = Ray::new(Vec3A::ZERO, Vec3A::X);
            let mut n = 0;
            let any = b.any(&ray, Interval::POSITIVE, |_, _| {
                n += 1;
                true
            });
            Outcome::check(
                n == 0 && !any && b.is_empty(),
                format!("{n} primitives visited"),
            )
        }),
        Case::always("mesh of 1 triangle", |a| {
            let p = MeshParams {
                positions: vec![Vec3A::ZERO, Vec3A::X, Vec3A::Y],
                indices: vec![[0, 1, 2]],
                closed: false,
            };
            let got = t_of(
                &mesh_of(&p, a),
                &Ray::new(Vec3A::new(0.25, 0.25, 2.0), -Vec3A::Z),
            );
            Outcome::expect_t(got, 2.0, 0.0, 1.0)
        }),
        Case::always("mesh of 10 000 identical triangles", |a| {
            let n = 10_000;
            let p = MeshParams {
                positions: vec![Vec3A::ZERO, Vec3A::X, Vec3A::Y],
                indices: vec![[0, 1, 2]; n],
                closed: false,
            };
            let m = mesh_of(&p, a);
            let h = m.intersect(
                &Ray::new(Vec3A::new(0.25, 0.25, 2.0), -Vec3A::Z),
                Interval::POSITIVE,
            );
            // Which of the identical triangles answers is the BVH's choice (not printed, so
            // the generated table does not change with the builder); it must be one of them.
            let prim_ok = h.is_some_and(|h| (h.prim as usize) < n);
            Outcome::check(
                h.is_some_and(|h| h.t == 2.0) && prim_ok,
                format!(
                    "t {:?}, prim {}",
                    h.map(|h| h.t),
                    if prim_ok {
                        "one of them"
                    } else {
                        "none of them"
                    }
                ),
            )
        }),
        mesh_at(1e15, Guarantee::From(Accuracy::Robust)),
        mesh_at(1e-15, Guarantee::From(Accuracy::Robust)),
        mesh_at(1e30, Guarantee::Informational),
        mesh_at(1e-30, Guarantee::Informational),
    ]
}

/// A closed mesh at scale `s` about the origin, against f64 brute force on rays from
/// outside through its centre region. Near 1e30 and 1e-30 the f32 edge functions
/// (products of coordinates) overflow or underflow: informational there.
fn mesh_at(s: f32, g: Guarantee) -> Case {
    let name = format!("closed mesh at scale {s:.0e}: 16 rays against brute force");
    let run = move |a: Accuracy| {
        let p = MeshParams::star_sphere(1, 3, 0.2).place(s, Vec3A::ZERO);
        let m = mesh_of(&p, a);
        let mut wrong = 0;
        for k in 0..16 {
            let off = Vec3A::new(
                (k % 4) as f32 * 0.1 - 0.15,
                (k / 4) as f32 * 0.1 - 0.15,
                -3.0,
            ) * s;
            let ray = Ray::new(off, Vec3A::Z * s);
            let want = oracle::mesh(&p, &ray, Interval::POSITIVE).map(|h| h.0);
            let ok = match (t_of(&m, &ray), want) {
                (Some(t), Some(w)) => (f64::from(t) - w).abs() <= 1e-5 * w,
                (None, None) => true,
                _ => false,
            };
            wrong += usize::from(!ok);
        }
        Outcome::check(wrong == 0, format!("{wrong} of 16 differ"))
    };
    match g {
        Guarantee::From(min) => Case::from(name, min, run),
        Guarantee::Informational => Case::informational(name, run),
    }
}

type Solid = Box<dyn Intersect + Send + Sync>;

fn boxed(min: Vec3A, max: Vec3A) -> Solid {
    Box::new(Cuboid::new(min, max).unwrap())
}

/// A cube minus a sphere that pokes out of its faces: the cube `[-1, 1]³` minus the ball of radius 1.3, whose
/// leaf runs the preset.
fn cube_minus_sphere(a: Accuracy) -> Csg<Solid> {
    let ball: Solid = Box::new(sphere(Vec3A::ZERO, 1.3, a));
    Csg::difference(boxed(Vec3A::splat(-1.0), Vec3A::ONE), ball).unwrap()
}

/// CSG trees (`raycast-csg`), every leaf sphere under the preset; the boxes have one
/// method. Each case holds under every preset: the interval algebra and its coincident-
/// face rule add no error of their own.
fn csg_cases() -> Vec<Case> {
    vec![
        // y = z = 1 is an edge the sphere leaves standing (√2 > 1.3): a ray along it
        // grazes two faces; either answer is right on the boundary, but a hit is the edge's
        // entry at x = -1, clean, and the kept corner region next to it is hit.
        Case::always("csg: grazing ray along an edge of cube − sphere", |a| {
            let s = cube_minus_sphere(a);
            let edge = Ray::new(Vec3A::new(-5.0, 1.0, 1.0), Vec3A::X);
            // The f64 implicit of cube − sphere: max(cube, −ball).
            let f = |p: DVec3| (p.abs().max_element() - 1.0).max(1.3 - p.length());
            let along = match clean(&s, &edge, f) {
                Err(e) => return Outcome::fail(e),
                Ok(None) => true,
                Ok(Some(t)) => (t - 4.0).abs() < 1e-5,
            };
            let inside = Ray::new(Vec3A::new(-5.0, 0.99, 0.99), Vec3A::X);
            let near = t_of(&s, &inside).is_some_and(|t| (t - 4.0).abs() < 1e-5);
            Outcome::check(
                along && near,
                format!("edge ok {along}, next to it ok {near}"),
            )
        }),
        // A − B with B's faces in A's (a flush cut of the half x < 0) and A ∪ B of boxes
        // touching at x = 0, under a rotation so the operands' t round differently: rays
        // straight through the coincident faces see no face of B and no seam.
        Case::always("csg: rays exactly through coincident faces", |a| {
            let xf = Transform::rotate(
                raycast_core::glam::Vec3::new(1.0, 2.0, 3.0).normalize(),
                37.0,
            )
            .expect("a unit axis");
            let cut = |min: Vec3A, max: Vec3A| -> Solid {
                Box::new(Cuboid::new(min, max).unwrap().transformed(xf))
            };
            let ball: Solid = Box::new(sphere(Vec3A::new(0.5, 0.0, 0.0), 0.25, a).transformed(xf));
            let whole = cut(Vec3A::splat(-1.0), Vec3A::ONE);
            let flush = Csg::difference(
                cut(Vec3A::splat(-1.0), Vec3A::ONE),
                cut(Vec3A::splat(-1.0), Vec3A::new(0.0, 1.0, 1.0)),
            )
            .unwrap();
            let seam = Csg::union_all([
                cut(Vec3A::splat(-1.0), Vec3A::new(0.0, 1.0, 1.0)),
                cut(Vec3A::new(0.0, -1.0, -1.0), Vec3A::ONE),
                ball,
            ])
            .unwrap();
            let mut bad = 0;
            for i in 0..400 {
                let (u, v) = (
                    (i % 20) as f32 / 20.0 - 0.475,
                    (i / 20) as f32 / 10.0 - 0.95,
                );
                // Down through the flush top face of the cut half: nothing there.
                let down = xf.ray(&Ray::new(Vec3A::new(u - 0.5, v, 5.0), -Vec3A::Z));
                bad += usize::from(t_of(&flush, &down).is_some());
                // From inside the left box across the shared face x = 0: the whole box's
                // exit, never the seam.
                let across = xf.ray(&Ray::new(
                    Vec3A::new(-0.5, v, u),
                    Vec3A::new(1.0, 0.1, -0.2),
                ));
                let want = t_of(&whole, &across);
                let got = t_of(&seam, &across);
                bad += usize::from(match (got, want) {
                    (Some(g), Some(w)) => (g - w).abs() > 1e-5,
                    _ => true,
                });
            }
            Outcome::check(bad == 0, format!("{bad} of 800 rays see a coincident face"))
        }),
        // 64 levels of unions of touching unit boxes along x: one box to a ray along the
        // row, each box found across it; no stack overflow, each level answers.
        Case::always("csg: a tree 64 levels deep", |a| {
            let mut node: Solid = Box::new(sphere(Vec3A::new(0.0, 0.0, 0.0), 0.5, a));
            for i in 1..64 {
                let c = Vec3A::new(i as f32, 0.0, 0.0);
                node = Box::new(Csg::union(node, boxed(c - 0.5, c + 0.5)).unwrap());
            }
            // From inside the first box: one exit, at the far end x = 63.5.
            let row = Ray::new(Vec3A::new(1.0, 0.1, 0.2), Vec3A::X);
            let mut xs = Crossings::new();
            let whole = node.crossings(&row, Interval::POSITIVE, &mut xs).is_ok()
                && xs.len() == 1
                && !xs[0].entering
                && (xs[0].hit.t - 62.5).abs() < 1e-4;
            let parts = [1u32, 17, 63].iter().all(|&i| {
                let r = Ray::new(Vec3A::new(i as f32, 0.0, 5.0), -Vec3A::Z);
                node.intersect_surface(&r, Interval::POSITIVE)
                    .is_some_and(|h| h.part == i && (h.t - 4.5).abs() < 1e-5)
            });
            Outcome::check(whole && parts, format!("row {whole}, parts {parts}"))
        }),
        // Touching boxes 1e5 from the origin: the seam is still no boundary.
        Case::always("csg: touching union at 1e5", |_| {
            let far = 1e5f32;
            let u = Csg::union(
                boxed(Vec3A::new(far - 1.0, -1.0, -1.0), Vec3A::new(far, 1.0, 1.0)),
                boxed(Vec3A::new(far, -1.0, -1.0), Vec3A::new(far + 1.0, 1.0, 1.0)),
            )
            .unwrap();
            let bad = [-0.9f32, -0.3, 0.0, 0.45, 0.8]
                .iter()
                .filter(|&&y| {
                    let r = Ray::new(Vec3A::new(far - 0.5, y, 0.1), Vec3A::new(1.0, 0.01, 0.02));
                    // Tolerance: the box corners' f32 spacing at 1e5 (≈ 0.008).
                    !t_of(&u, &r).is_some_and(|t| (t - 1.5).abs() < 0.02)
                })
                .count();
            Outcome::check(bad == 0, format!("{bad} of 5 rays stop at the seam"))
        }),
        Case::always("csg: NaN and zero-direction rays miss", |a| {
            let s = cube_minus_sphere(a);
            let o = Vec3A::new(-5.0, 0.9, 0.0);
            let bad = [
                Ray::new(Vec3A::new(f32::NAN, 0.0, 0.0), Vec3A::X),
                Ray::new(o, Vec3A::new(f32::NAN, 0.0, 0.0)),
                Ray::new(o, Vec3A::ZERO),
                Ray::new(o, Vec3A::new(f32::INFINITY, 0.0, 0.0)),
            ]
            .iter()
            .filter(|r| {
                let mut xs = Crossings::new();
                t_of(&s, r).is_some()
                    || s.crossings(r, Interval::POSITIVE, &mut xs).is_err()
                    || !xs.is_empty()
            })
            .count();
            Outcome::check(bad == 0, format!("{bad} of 4 report something"))
        }),
    ]
}

#[test]
fn extremes() {
    let mut cases = core_cases();
    cases.extend(sphere_cases());
    cases.extend(partial_cases());
    cases.extend(grazing_quadric_cases());
    cases.extend(quad_cases());
    cases.extend(mesh_cases());
    cases.extend(csg_cases());
    let table = run(&cases);
    let rendered = table.render();
    println!("{rendered}");
    let failures = table.failures();
    assert!(failures.is_empty(), "guarantees broken: {failures:#?}");
    docs_table_is_current(&rendered);
}

/// The `raycast-testkit` crate docs carry the table between two markers. It is generated,
/// not copied: with `RAYCAST_WRITE_EXTREMES` set (`cargo xtask extremes --write`) the block
/// is rewritten from `rendered`; otherwise it must equal `rendered`, so the docs cannot
/// drift from the suite.
fn docs_table_is_current(rendered: &str) {
    const BEGIN: &str =
        "//! <!-- extremes table: generated by `cargo xtask extremes --write` -->\n";
    const END: &str = "//! <!-- end of the extremes table -->\n";
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("crates")
        .join("raycast-testkit")
        .join("src")
        .join("lib.rs");
    let docs = std::fs::read_to_string(&path).expect("the testkit's lib.rs");
    let (Some(a), Some(b)) = (docs.find(BEGIN), docs.find(END)) else {
        panic!("{} has no extremes table markers", path.display());
    };
    let start = a + BEGIN.len();
    let generated: String = rendered.lines().map(|l| format!("//! {l}\n")).collect();
    if std::env::var_os("RAYCAST_WRITE_EXTREMES").is_some() {
        let new = format!("{}{generated}{}", &docs[..start], &docs[b..]);
        std::fs::write(&path, new).expect("write the testkit's lib.rs");
        return;
    }
    assert!(
        docs[start..b] == generated,
        "the extremes table in {} differs from the suite's; run `cargo xtask extremes --write`",
        path.display()
    );
}
