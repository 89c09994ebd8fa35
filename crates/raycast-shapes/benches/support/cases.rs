//! The fixed cases of the shapes' speed-against-accuracy measurement (the criterion bench
//! `shapes`, the tradeoff report of `cargo xtask tradeoff shapes`, which includes this
//! file, and the reference's own test in `tests/reference.rs`): every shape on the same fixed,
//! seeded ray set (near rays, far rays from 1e5 sizes away, and for the sphere far spheres
//! at 1e6 and 1e7, a small sphere of radius 1e-4 and grazing rays within 1e-6 of tangency),
//! with its f64 reference.
//!
//! The reference of a ray is computed in f64 independently of every preset: the first
//! sign change of the shape's implicit function `f` (as the crate docs write it) along the f64
//! ray, in the kept part of the surface, found by sampling the ray's stretch through the
//! padded bounds at 4096 points and refining each bracket with
//! [`raycast_core::roots::illinois`]; for spheres, the closed form of the closest approach.
//! A tangent touch or a chord shorter than a sample step has no sign change, so such a ray
//! counts as a miss of the reference (and as `lost` for a preset that hits it). `Exact`'s
//! promise is also tested against an independent f64 oracle in `tests/shapes.rs`
//! (`exact_is_within_a_few_ulps_of_f64`); this table is not a test. The error
//! reported is the relative error of `t` against the reference's.

#![allow(dead_code)]

use glam::{DVec3, Vec3A};
use raycast_core::{Aabb, Intersect, Interval, Ray};
use raycast_shapes::{
    Analytic, Cone, Cylinder, Ellipsoid, Hyperboloid, Implicit, Paraboloid, Parametric, Quadric,
    Sphere, Torus,
};
use raycast_testkit::Rng;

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
    /// The kept part of the implicit surface `f = 0` (the shape's z range, clip box or
    /// parameter domain), in f64.
    pub keep: fn(DVec3) -> bool,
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
        keep: |_| true,
    }
}

/// True when `lo ≤ p.z ≤ hi`: the kept part of the shapes cut in z.
fn z_in(lo: f64, hi: f64, p: DVec3) -> bool {
    (lo..=hi).contains(&p.z)
}

/// The fixed cases of the table (and of the criterion bench).
#[must_use]
pub fn cases() -> Vec<Case> {
    let mut rng = Rng::new(2026);
    let mut out = vec![
        sphere_case("sphere/near", 5.0, 1.0, false, &mut rng),
        sphere_case("sphere/grazing", 5.0, 1.0, true, &mut rng),
        sphere_case("sphere/far-1e6", 1e6, 1.0, false, &mut rng),
        sphere_case("sphere/far-1e7", 1e7, 1.0, false, &mut rng),
        sphere_case("sphere/small-1e-4", 1.0, 1e-4, false, &mut rng),
    ];
    let mut add = |name: &'static str,
                   shape: Analytic,
                   f: fn(DVec3) -> f64,
                   keep: fn(DVec3) -> bool,
                   dist: f64,
                   n: usize| {
        let b = shape.bounds();
        let size = b.extent().as_dvec3().length() * 0.5;
        out.push(Case {
            name,
            rays: aimed(&mut rng, &b, dist, n),
            shape,
            f,
            size,
            sphere: None,
            keep,
        });
    };
    let all = |_: DVec3| true;
    let ell: Analytic = Ellipsoid::new(Vec3A::new(1.0, 2.0, 0.5))
        .expect("valid")
        .into();
    let fe = |p: DVec3| p.x * p.x + (p.y / 2.0).powi(2) + (p.z / 0.5).powi(2) - 1.0;
    add("ellipsoid/near", ell.clone(), fe, all, 3.0, 2000);
    add("ellipsoid/far-1e5", ell, fe, all, 1e5, 2000);
    let cyl: Analytic = Cylinder::new(1.0, -1.0, 1.0, 360.0, false)
        .expect("valid")
        .into();
    let fc = |p: DVec3| p.x * p.x + p.y * p.y - 1.0;
    let kc = |p: DVec3| z_in(-1.0, 1.0, p);
    add("cylinder/near", cyl.clone(), fc, kc, 3.0, 2000);
    add("cylinder/far-1e5", cyl, fc, kc, 1e5, 2000);
    let cone: Analytic = Cone::new(1.0, 2.0, 360.0).expect("valid").into();
    add(
        "cone/near",
        cone,
        |p| p.x * p.x + p.y * p.y - 0.25 * (2.0 - p.z).powi(2),
        |p| z_in(0.0, 2.0, p),
        3.0,
        2000,
    );
    let par: Analytic = Paraboloid::new(1.0, 0.0, 2.0, 360.0).expect("valid").into();
    add(
        "paraboloid/near",
        par,
        |p| p.z - 2.0 * (p.x * p.x + p.y * p.y),
        |p| z_in(0.0, 2.0, p),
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
        |p| z_in(-1.0, 1.0, p),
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
        |p| p.abs().max_element() <= 1.0,
        3.0,
        2000,
    );
    let torus: Analytic = Torus::new(1.0, 0.25).expect("valid").into();
    let ft = |p: DVec3| ((p.x * p.x + p.y * p.y).sqrt() - 1.0).powi(2) + p.z * p.z - 0.0625;
    add("torus/near", torus.clone(), ft, all, 3.0, 2000);
    add("torus/far-1e5", torus, ft, all, 1e5, 2000);
    let imp: Analytic = Implicit::from_expr(
        "(sqrt(x^2+y^2)-1)^2 + z^2 - 0.0625",
        Aabb::new(Vec3A::new(-1.5, -1.5, -0.5), Vec3A::new(1.5, 1.5, 0.5)),
    )
    .expect("valid")
    .into();
    add("implicit/near", imp, ft, all, 3.0, 500);
    let pm: Analytic =
        Parametric::from_exprs("u", "v", "0.5*sin(2*u)*cos(v)", [-1.0, 1.0], [-1.5, 1.5])
            .expect("valid")
            .into();
    add(
        "parametric/near",
        pm,
        |p| p.z - 0.5 * (2.0 * p.x).sin() * p.y.cos(),
        |p| p.x.abs() <= 1.0 && p.y.abs() <= 1.5,
        3.0,
        500,
    );
    out
}

/// The near root (≥ 0) of a sphere in f64 by the closest approach and the half chord.
pub fn sphere_root(o: DVec3, d: DVec3, c: DVec3, r: f64) -> Option<f64> {
    let f = o - c;
    let tc = -f.dot(d) / d.length_squared();
    let l = (f + tc * d).length();
    let half = ((r - l) * (r + l)).sqrt() / d.length();
    [tc - half, tc + half].into_iter().find(|t| *t >= 0.0)
}

/// The first root `t ≥ 0` of `f` along the f64 ray `o + t·d` where `keep` holds, inside the
/// box `b` padded by a thousandth of its diagonal: the stretch through the box sampled at
/// [`SAMPLES`] points, each sign change refined by Illinois regula falsi to f64 precision.
pub fn first_root(
    f: fn(DVec3) -> f64,
    keep: fn(DVec3) -> bool,
    ray: &Ray,
    b: &Aabb,
) -> Option<f64> {
    let pad = b.extent() * 1e-3 + Vec3A::splat(f32::MIN_POSITIVE);
    let span = b.expand(pad).intersect_ray(ray, Interval::POSITIVE)?;
    let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
    // The f32 slab test's ends, widened by a relative 1e-6 (its rounding is far below that).
    let (t0, t1) = (
        (f64::from(span.min) * (1.0 - 1e-6)).max(0.0),
        f64::from(span.max) * (1.0 + 1e-6),
    );
    let g = |t: f64| f(o + t * d);
    let (mut ta, mut fa) = (t0, g(t0));
    for k in 1..=SAMPLES {
        let tb = t0 + (t1 - t0) * f64::from(k) / f64::from(SAMPLES);
        let fb = g(tb);
        let root = if fa == 0.0 {
            Some(ta)
        } else if (fa < 0.0) != (fb < 0.0) && fb != 0.0 {
            Some(raycast_core::roots::illinois(g, ta, tb, fa, fb, 0.0, 200).0)
        } else {
            None
        };
        if let Some(t) = root
            && keep(o + t * d)
        {
            return Some(t);
        }
        (ta, fa) = (tb, fb);
    }
    (fa == 0.0 && keep(o + ta * d)).then_some(ta)
}

/// Samples per ray of [`first_root`].
const SAMPLES: u32 = 4096;
