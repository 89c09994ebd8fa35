//! Speed against accuracy, measured: every shape under every [`Accuracy`] on the same fixed,
//! seeded ray set (near rays, far rays from 1e5 sizes away, and for the sphere far spheres
//! at 1e6 and 1e7, a small sphere of radius 1e-4 and grazing rays within 1e-6 of tangency),
//! against an f64 reference. `cargo xtask tradeoff shapes` prints [`table`].
//!
//! The reference of a ray is the f64 root of the shape's implicit function `f` (as written
//! in issue 3) along the f64 ray, polished by Newton steps (central-difference derivative)
//! from the `Exact` hit, or, for spheres, the closed form of the closest approach.
//! Known limit: for non-sphere shapes the reference starts from `Exact`'s own hit, so a ray
//! `Exact` misses or solves for the wrong root costs it nothing here; `Exact`'s promise is
//! tested against an independent f64 oracle in `tests/shapes.rs`
//! (`exact_is_within_a_few_ulps_of_f64`). This table is not a test. The error
//! of a hit is `|p − p_ref|` divided by the shape's size (so 1e-7 is an f32 ulp of the
//! shape); `lost` counts rays where the method and the reference disagree on hit or miss.

use crate::{
    Analytic, Cone, Cylinder, Ellipsoid, Hyperboloid, Implicit, Paraboloid, Parametric, Quadric,
    Sphere, Torus,
};
use glam::{DVec3, Vec3A};
use raycast_core::{Aabb, Accuracy, Intersect, Interval, Ray};
use std::fmt::Write;
use std::hint::black_box;
use std::time::Instant;

/// One row group of the table: a shape, its reference function and its rays.
pub struct Case {
    /// Row label (`"sphere/far-1e7"`).
    pub name: &'static str,
    /// The shape at the default accuracy (rows re-solve it with each).
    pub shape: Analytic,
    /// The implicit function as written, in f64.
    pub f: fn(DVec3) -> f64,
    /// The shape's size (errors are divided by it).
    pub size: f64,
    /// The fixed ray set.
    pub rays: Vec<Ray>,
    /// Centre and radius of a sphere case (its reference is the closed form).
    pub sphere: Option<(DVec3, f64)>,
}

/// SplitMix64: a seeded generator, so the ray set is the same on every run.
struct Rng(u64);

impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn dir(&mut self) -> DVec3 {
        loop {
            let p = DVec3::new(self.unit(), self.unit(), self.unit()) * 2.0 - 1.0;
            let l = p.length_squared();
            if l > 1e-4 && l <= 1.0 {
                return p / l.sqrt();
            }
        }
    }
    fn in_box(&mut self, b: &Aabb) -> DVec3 {
        b.min.as_dvec3() + DVec3::new(self.unit(), self.unit(), self.unit()) * b.extent().as_dvec3()
    }
}

/// Rays from `dist` box-diagonals away aimed at random points of the shape's box.
fn aimed(rng: &mut Rng, b: &Aabb, dist: f64, n: usize) -> Vec<Ray> {
    let (c, r) = (b.center().as_dvec3(), b.extent().as_dvec3().length());
    (0..n)
        .map(|_| {
            let o = c + dist * r * rng.dir();
            let t = rng.in_box(b);
            Ray::new(o.as_vec3a(), (t - o).as_vec3a())
        })
        .collect()
}

/// Rays from the origin to a sphere of radius `r` centred `dist` away.
fn sphere_case(name: &'static str, dist: f32, r: f32, grazing: bool, rng: &mut Rng) -> Case {
    let c = Vec3A::new(0.6, -0.48, 0.64) * dist;
    let cd = c.as_dvec3();
    let rays = (0..2000)
        .map(|_| {
            // Grazing: aim at a point 1e-6·r inside the silhouette, seen from the origin.
            let w = rng.dir();
            let side = (w - w.dot(cd.normalize()) * cd.normalize()).normalize();
            let reach = if grazing {
                1.0 - 1e-6 * rng.unit()
            } else {
                0.9 * rng.unit()
            };
            Ray::new(Vec3A::ZERO, (cd + side * f64::from(r) * reach).as_vec3a())
        })
        .collect();
    let f = match name {
        "sphere/far-1e6" => |p: DVec3| (p - DVec3::new(0.6, -0.48, 0.64) * 1e6).length() - 1.0,
        "sphere/far-1e7" => |p: DVec3| (p - DVec3::new(0.6, -0.48, 0.64) * 1e7).length() - 1.0,
        "sphere/small-1e-4" => |p: DVec3| (p - DVec3::new(0.6, -0.48, 0.64)).length() - 1e-4,
        _ => |p: DVec3| (p - DVec3::new(0.6, -0.48, 0.64) * 5.0).length() - 1.0,
    };
    let sphere = Some((cd, f64::from(r)));
    Case {
        name,
        shape: Sphere::new(c, r).expect("valid sphere").into(),
        f,
        size: f64::from(r),
        rays,
        sphere,
    }
}

/// The fixed cases of the table (and of the criterion bench).
#[must_use]
pub fn cases() -> Vec<Case> {
    let mut rng = Rng(2026);
    let mut out = vec![
        sphere_case("sphere/near", 5.0, 1.0, false, &mut rng),
        sphere_case("sphere/grazing", 5.0, 1.0, true, &mut rng),
        sphere_case("sphere/far-1e6", 1e6, 1.0, false, &mut rng),
        sphere_case("sphere/far-1e7", 1e7, 1.0, false, &mut rng),
        sphere_case("sphere/small-1e-4", 1.0, 1e-4, false, &mut rng),
    ];
    let mut add =
        |name: &'static str, shape: Analytic, f: fn(DVec3) -> f64, dist: f64, n: usize| {
            let b = shape.bounds();
            let size = b.extent().as_dvec3().length() * 0.5;
            out.push(Case {
                name,
                rays: aimed(&mut rng, &b, dist, n),
                shape,
                f,
                size,
                sphere: None,
            });
        };
    let ell: Analytic = Ellipsoid::new(Vec3A::new(1.0, 2.0, 0.5))
        .expect("valid")
        .into();
    let fe = |p: DVec3| p.x * p.x + (p.y / 2.0).powi(2) + (p.z / 0.5).powi(2) - 1.0;
    add("ellipsoid/near", ell.clone(), fe, 3.0, 2000);
    add("ellipsoid/far-1e5", ell, fe, 1e5, 2000);
    let cyl: Analytic = Cylinder::new(1.0, -1.0, 1.0, 360.0, false)
        .expect("valid")
        .into();
    let fc = |p: DVec3| p.x * p.x + p.y * p.y - 1.0;
    add("cylinder/near", cyl.clone(), fc, 3.0, 2000);
    add("cylinder/far-1e5", cyl, fc, 1e5, 2000);
    let cone: Analytic = Cone::new(1.0, 2.0, 360.0).expect("valid").into();
    add(
        "cone/near",
        cone,
        |p| p.x * p.x + p.y * p.y - 0.25 * (2.0 - p.z).powi(2),
        3.0,
        2000,
    );
    let par: Analytic = Paraboloid::new(1.0, 0.0, 2.0, 360.0).expect("valid").into();
    add(
        "paraboloid/near",
        par,
        |p| p.z - 2.0 * (p.x * p.x + p.y * p.y),
        3.0,
        2000,
    );
    let hyp: Analytic = Hyperboloid::new(Vec3A::ONE, 1, -1.0, 1.0, 360.0)
        .expect("valid")
        .into();
    add(
        "hyperboloid/near",
        hyp,
        |p| p.x * p.x + p.y * p.y - p.z * p.z - 1.0,
        3.0,
        2000,
    );
    #[rustfmt::skip]
    let saddle = [1.0, 0.0, 0.0, 0.0,  0.0, -1.0, 0.0, 0.0,  0.0, 0.0, 0.0, -0.5,  0.0, 0.0, -0.5, 0.0];
    let q: Analytic = Quadric::new(saddle, Aabb::new(Vec3A::splat(-1.0), Vec3A::ONE))
        .expect("valid")
        .into();
    add(
        "quadric/near",
        q,
        |p| p.x * p.x - p.y * p.y - p.z,
        3.0,
        2000,
    );
    let torus: Analytic = Torus::new(1.0, 0.25).expect("valid").into();
    let ft = |p: DVec3| ((p.x * p.x + p.y * p.y).sqrt() - 1.0).powi(2) + p.z * p.z - 0.0625;
    add("torus/near", torus.clone(), ft, 3.0, 2000);
    add("torus/far-1e5", torus, ft, 1e5, 2000);
    let imp: Analytic = Implicit::from_expr(
        "(sqrt(x^2+y^2)-1)^2 + z^2 - 0.0625",
        Aabb::new(Vec3A::new(-1.5, -1.5, -0.5), Vec3A::new(1.5, 1.5, 0.5)),
    )
    .expect("valid")
    .into();
    add("implicit/near", imp, ft, 3.0, 500);
    let pm: Analytic =
        Parametric::from_exprs("u", "v", "0.5*sin(2*u)*cos(v)", [-1.0, 1.0], [-1.5, 1.5])
            .expect("valid")
            .into();
    add(
        "parametric/near",
        pm,
        |p| p.z - 0.5 * (2.0 * p.x).sin() * p.y.cos(),
        3.0,
        500,
    );
    out
}

/// The near root (≥ 0) of a sphere in f64 by the closest approach and the half chord.
fn sphere_root(o: DVec3, d: DVec3, c: DVec3, r: f64) -> Option<f64> {
    let f = o - c;
    let tc = -f.dot(d) / d.length_squared();
    let l = (f + tc * d).length();
    let half = ((r - l) * (r + l)).sqrt() / d.length();
    [tc - half, tc + half].into_iter().find(|t| *t >= 0.0)
}

/// The f64 root of `f` along the ray near `t0` (Newton with a central-difference slope).
fn polish(f: fn(DVec3) -> f64, o: DVec3, d: DVec3, t0: f64) -> f64 {
    let mut t = t0;
    for _ in 0..4 {
        let h = 1e-7 * (t.abs() + 1.0);
        let (fp, fm) = (f(o + (t + h) * d), f(o + (t - h) * d));
        let step = f(o + t * d) / ((fp - fm) / (2.0 * h));
        if !step.is_finite() || step.abs() > 1e-3 * (t.abs() + 1.0) {
            break;
        }
        t -= step;
    }
    t
}

/// One measured row.
#[derive(Clone, Debug)]
pub struct Row {
    /// Case name.
    pub case: &'static str,
    /// Accuracy preset.
    pub accuracy: Accuracy,
    /// Nanoseconds per ray (closest hit plus, for hits, the surface record).
    pub ns_per_ray: f64,
    /// Median hit-point error over the shape's size.
    pub median_error: f64,
    /// Largest hit-point error over the shape's size.
    pub max_error: f64,
    /// Rays where hit/miss disagrees with the reference.
    pub lost: usize,
    /// Rays in the set.
    pub rays: usize,
}

/// Measures every case under every accuracy.
#[must_use]
pub fn rows() -> Vec<Row> {
    let mut out = Vec::new();
    for case in cases() {
        // The reference: Exact's hit polished on f (sphere: closed form).
        let exact = case.shape.clone().with_accuracy(Accuracy::Exact);
        let reference: Vec<Option<DVec3>> = case
            .rays
            .iter()
            .map(|r| {
                let (o, d) = (r.origin.as_dvec3(), r.dir.as_dvec3());
                let t = match case.sphere {
                    Some((c, radius)) => sphere_root(o, d, c, radius)?,
                    None => f64::from(exact.intersect(r, Interval::POSITIVE)?.t),
                };
                Some(o + polish(case.f, o, d, t) * d)
            })
            .collect();
        for accuracy in Accuracy::ALL {
            let shape = case.shape.clone().with_accuracy(accuracy);
            // Time: repeat the set until 20 ms have passed.
            let start = Instant::now();
            let mut n = 0usize;
            while start.elapsed().as_millis() < 20 || n == 0 {
                for r in &case.rays {
                    if let Some(h) = shape.intersect(black_box(r), Interval::POSITIVE) {
                        black_box(shape.surface(r, &h));
                    }
                }
                n += case.rays.len();
            }
            let ns_per_ray = start.elapsed().as_nanos() as f64 / n as f64;
            let mut errors = Vec::new();
            let mut lost = 0;
            for (r, p_ref) in case.rays.iter().zip(&reference) {
                match (shape.intersect_surface(r, Interval::POSITIVE), p_ref) {
                    (Some(s), Some(p)) => errors.push((s.p.as_dvec3() - *p).length() / case.size),
                    (None, None) => {}
                    _ => lost += 1,
                }
            }
            errors.sort_by(f64::total_cmp);
            let median_error = errors.get(errors.len() / 2).copied().unwrap_or(f64::NAN);
            let max_error = errors.last().copied().unwrap_or(f64::NAN);
            out.push(Row {
                case: case.name,
                accuracy,
                ns_per_ray,
                median_error,
                max_error,
                lost,
                rays: case.rays.len(),
            });
        }
    }
    out
}

/// The tradeoff table as Markdown.
#[must_use]
pub fn table() -> String {
    let mut s = String::from(
        "| case | accuracy | ns/ray | median error | max error | lost / rays |\n|---|---|---:|---:|---:|---:|\n",
    );
    for r in rows() {
        let _ = writeln!(
            s,
            "| {} | {} | {:.0} | {:.1e} | {:.1e} | {} / {} |",
            r.case,
            r.accuracy.name(),
            r.ns_per_ray,
            r.median_error,
            r.max_error,
            r.lost,
            r.rays
        );
    }
    s.push_str("\nerror = |p − p_ref| / shape size; p_ref = f64 root of the implicit function along the ray.\n");
    s
}
