//! The numerical extremes of the shapes: far and small spheres with a stated `t` bound, grazing
//! rays, rays along axes, through apexes and in a disk's plane, NaN/inf parameters, partial
//! shapes seen through their cut-away parts, and `Quadric` against every special quadric.

use glam::{DVec3, Vec3A};
use raycast_core::{
    Aabb, Accuracy, Intersect, Interval, MACHINE_EPSILON, Ray, SurfaceHit, gamma_f64,
};
use raycast_shapes::*;
use raycast_testkit::Rng;

fn v(x: f32, y: f32, z: f32) -> Vec3A {
    Vec3A::new(x, y, z)
}

/// The near root of the f64 sphere reference: closest approach, then the half chord.
fn sphere_reference(o: DVec3, d: DVec3, c: DVec3, r: f64) -> Option<f64> {
    let f = o - c;
    let tc = -f.dot(d) / d.length_squared();
    let l2 = (f + tc * d).length_squared();
    (l2 <= r * r).then(|| tc - ((r - l2.sqrt()) * (r + l2.sqrt())).sqrt() / d.length())
}

/// Rays from the origin to points within 0.9 r of a sphere of radius `r` at distance
/// `dist`: `Robust` and `Exact` hit every one with
/// `|t − t*| ≤ ε|t*| + γ64(16)(|o − c| + r)/|d|` (the bound of the sphere module; the
/// reference's own f64 error is far below it), and the hit point lies within its error
/// bound of the exact intersection.
fn far_or_small(dist: f32, r: f32) {
    let mut rng = Rng::new(11);
    let center = v(dist * 0.6, dist * -0.48, dist * 0.64);
    for acc in [Accuracy::Robust, Accuracy::Exact] {
        let s = Sphere::new(center, r).unwrap().with_accuracy(acc);
        let c = center.as_dvec3();
        for _ in 0..2000 {
            let target =
                c + 0.9 * f64::from(r) * DVec3::new(rng.sym(), rng.sym(), rng.sym()) / 3f64.sqrt();
            let ray = Ray::new(Vec3A::ZERO, target.as_vec3a());
            let (o, d) = (DVec3::ZERO, ray.dir.as_dvec3());
            let Some(t_ref) = sphere_reference(o, d, c, f64::from(r)) else {
                continue;
            };
            let hit = s
                .intersect(&ray, Interval::POSITIVE)
                .unwrap_or_else(|| panic!("{acc:?}: missed sphere at {dist}"));
            let bound = f64::from(MACHINE_EPSILON) * t_ref
                + gamma_f64(16) * (c.length() + f64::from(r)) / d.length();
            assert!(
                (f64::from(hit.t) - t_ref).abs() <= bound,
                "{acc:?} dist {dist}: t {} vs {t_ref} (bound {bound:e})",
                hit.t
            );
            let sh: SurfaceHit = s.surface(&ray, &hit);
            let p_ref = o + t_ref * d;
            for i in 0..3 {
                // The stored residual gives the point; only the f32 rounding is left.
                let slack = f64::from(sh.p_error[i]) + 1e-9 * f64::from(r);
                assert!(
                    (f64::from(sh.p[i]) - p_ref[i]).abs() <= slack,
                    "{acc:?}: p {} vs {p_ref}",
                    sh.p
                );
            }
        }
    }
}

#[test]
fn far_sphere_at_1e6() {
    far_or_small(1e6, 1.0);
}

#[test]
fn far_sphere_at_1e7() {
    far_or_small(1e7, 1.0);
}

#[test]
fn small_sphere_radius_1e_4() {
    far_or_small(1.0, 1e-4);
}

/// Every hit is finite and on the surface given by `f` within tolerance; misses are fine.
fn hit_or_clean_miss(
    shape: &dyn Intersect,
    ray: Ray,
    f: impl Fn(DVec3) -> f64,
    tol: f64,
) -> Option<SurfaceHit> {
    let s = shape.intersect_surface(&ray, Interval::POSITIVE)?;
    assert!(
        s.t.is_finite() && s.p.is_finite() && s.normal.is_finite(),
        "non-finite hit {s:?}"
    );
    assert!(
        (s.normal.length() - 1.0).abs() < 1e-5,
        "normal {}",
        s.normal
    );
    assert!(
        f(s.p.as_dvec3()).abs() <= tol,
        "hit {} off the surface: f = {:e}",
        s.p,
        f(s.p.as_dvec3())
    );
    Some(s)
}

#[test]
fn grazing_rays_hit_on_the_surface_or_miss() {
    for acc in Accuracy::ALL {
        let sphere = Sphere::new(Vec3A::ZERO, 1.0).unwrap().with_accuracy(acc);
        let cyl = Cylinder::new(1.0, -1.0, 1.0, 360.0, false)
            .unwrap()
            .with_accuracy(acc);
        let cone = Cone::new(1.0, 2.0, 360.0).unwrap().with_accuracy(acc);
        for k in -20..=20 {
            let y = 1.0 + k as f32 * 1e-7;
            hit_or_clean_miss(
                &sphere,
                Ray::new(v(-5.0, y, 0.0), Vec3A::X),
                |p| p.length_squared() - 1.0,
                1e-6,
            );
            hit_or_clean_miss(
                &cyl,
                Ray::new(v(-5.0, y, 0.3), Vec3A::X),
                |p| p.x * p.x + p.y * p.y - 1.0,
                1e-6,
            );
            // Tangent to the cone along the generator through (0.5, 0, 1).
            let x = 0.5 + k as f32 * 1e-7;
            hit_or_clean_miss(
                &cone,
                Ray::new(v(x, -3.0, 1.0), Vec3A::Y),
                |p| p.x * p.x + p.y * p.y - 0.25 * (2.0 - p.z).powi(2),
                1e-6,
            );
        }
        // Exactly tangent rays of the robust methods are found.
        if acc != Accuracy::Fast {
            assert!(
                sphere
                    .intersect(&Ray::new(v(-5.0, 1.0, 0.0), Vec3A::X), Interval::POSITIVE)
                    .is_some()
            );
            assert!(
                cyl.intersect(&Ray::new(v(-5.0, 1.0, 0.0), Vec3A::X), Interval::POSITIVE)
                    .is_some()
            );
        }
    }
}

#[test]
fn rays_along_a_cylinder_axis() {
    let open = Cylinder::new(1.0, -1.0, 1.0, 360.0, false).unwrap();
    let closed = Cylinder::new(1.0, -1.0, 1.0, 360.0, true).unwrap();
    let axis = Ray::new(v(0.0, 0.0, -5.0), Vec3A::Z);
    assert!(open.intersect(&axis, Interval::POSITIVE).is_none());
    let s = closed.intersect_surface(&axis, Interval::POSITIVE).unwrap();
    assert_eq!((s.t, s.p, s.normal), (4.0, v(0.0, 0.0, -1.0), -Vec3A::Z));
    // Inside the closed cylinder, along the axis: the top cap from inside.
    let s = closed
        .intersect_surface(&Ray::new(Vec3A::ZERO, Vec3A::Z), Interval::POSITIVE)
        .unwrap();
    assert_eq!((s.t, s.normal), (1.0, Vec3A::Z));
    // A ray lying in the side (x = r): on the surface everywhere; a hit on it or a miss.
    for c in [open, closed] {
        hit_or_clean_miss(
            &c,
            Ray::new(v(1.0, 0.0, -5.0), Vec3A::Z),
            |p| p.x * p.x + p.y * p.y - 1.0,
            1e-6,
        );
    }
    // Parallel to the axis, off it, inside: the open cylinder is missed, the caps are hit.
    let r = Ray::new(v(0.5, 0.25, -5.0), -Vec3A::Z);
    assert!(
        open.intersect(&r, Interval::POSITIVE).is_none()
            && closed.intersect(&r, Interval::POSITIVE).is_none()
    );
    let r = Ray::new(v(0.5, 0.25, 5.0), -Vec3A::Z);
    assert_eq!(closed.intersect(&r, Interval::POSITIVE).unwrap().t, 4.0);
}

#[test]
fn rays_through_a_cone_apex() {
    let f = |p: DVec3| p.x * p.x + p.y * p.y - 0.25 * (2.0 - p.z).powi(2);
    for acc in Accuracy::ALL {
        let cone = Cone::new(1.0, 2.0, 360.0).unwrap().with_accuracy(acc);
        // Down the axis onto the apex.
        let s = hit_or_clean_miss(&cone, Ray::new(v(0.0, 0.0, 5.0), -Vec3A::Z), f, 1e-6);
        if acc != Accuracy::Fast {
            let s = s.expect("the apex is hit");
            assert!((s.p - v(0.0, 0.0, 2.0)).length() < 1e-3, "{}", s.p);
        }
        // Obliquely through the apex, and up the axis from inside.
        hit_or_clean_miss(
            &cone,
            Ray::new(v(-1.0, 0.0, 3.0), v(1.0, 0.0, -1.0)),
            f,
            1e-6,
        );
        hit_or_clean_miss(&cone, Ray::new(v(0.0, 0.0, 0.5), Vec3A::Z), f, 1e-6);
        // Along a generator (the whole line lies on the cone).
        hit_or_clean_miss(
            &cone,
            Ray::new(v(-0.5, 0.0, 3.0), v(0.5, 0.0, -1.0)),
            f,
            1e-6,
        );
    }
}

#[test]
fn rays_in_a_disk_plane_miss() {
    let d = Disk::new(1.0, 0.0, 0.5, 360.0).unwrap();
    for dir in [Vec3A::X, v(1.0, 1.0, 0.0), v(-1.0, 0.25, -0.0)] {
        assert!(
            d.intersect(&Ray::new(v(-3.0, 0.0, 0.5), dir), Interval::POSITIVE)
                .is_none()
        );
        assert!(
            d.intersect(&Ray::new(v(0.0, 0.0, 0.5), dir), Interval::POSITIVE)
                .is_none()
        );
    }
    let s = d
        .intersect_surface(&Ray::new(v(0.25, 0.0, 2.0), -Vec3A::Z), Interval::POSITIVE)
        .unwrap();
    assert_eq!((s.t, s.p, s.normal), (1.5, v(0.25, 0.0, 0.5), Vec3A::Z));
}

#[test]
fn cut_away_parts_show_the_far_side() {
    // Sphere without the quadrant phi ∈ (270°, 360°): a ray entering there hits the back.
    let s = Sphere::partial(Vec3A::ZERO, 1.0, -1.0, 1.0, 270.0).unwrap();
    let r = Ray::new(v(3.0, -3.0, 0.0), v(-1.0, 1.0, 0.0));
    let h = s.intersect_surface(&r, Interval::POSITIVE).unwrap();
    assert!(
        (h.p - v(-0.70710677, 0.70710677, 0.0)).length() < 1e-6,
        "{}",
        h.p
    );
    assert!(
        h.normal.dot(r.dir) > 0.0,
        "the far side is seen from inside"
    );
    // A cap cut off at z_max = 0.5: straight down through the opening to the bottom.
    let s = Sphere::partial(Vec3A::ZERO, 1.0, -1.0, 0.5, 360.0).unwrap();
    let h = s
        .intersect_surface(&Ray::new(v(0.0, 0.0, 5.0), -Vec3A::Z), Interval::POSITIVE)
        .unwrap();
    assert_eq!((h.t, h.normal), (6.0, -Vec3A::Z));
    // Cylinder cut at 180°: a ray from −y sees the inside of the +y half.
    let c = Cylinder::new(1.0, -1.0, 1.0, 180.0, false).unwrap();
    let h = c
        .intersect_surface(&Ray::new(v(0.0, -5.0, 0.0), Vec3A::Y), Interval::POSITIVE)
        .unwrap();
    assert!((h.p - v(0.0, 1.0, 0.0)).length() < 1e-6 && h.normal.dot(Vec3A::Y) > 0.99);
    // Cone, paraboloid, hyperboloid and disk cut at 90°: the far side through the gap.
    let cut: [(Analytic, f32); 3] = [
        (Cone::new(1.0, 2.0, 90.0).unwrap().into(), 0.5),
        (Paraboloid::new(1.0, 0.0, 1.0, 90.0).unwrap().into(), 0.5),
        (
            Hyperboloid::new(Vec3A::ONE, 1, -1.0, 1.0, 90.0)
                .unwrap()
                .into(),
            0.0,
        ),
    ];
    for (shape, z) in cut {
        let h = shape
            .intersect_surface(
                &Ray::new(v(-3.0, -3.0, z), v(1.0, 1.0, 0.0)),
                Interval::POSITIVE,
            )
            .unwrap();
        assert!(h.p.x > 0.0 && h.p.y > 0.0, "{shape:?}");
    }
    let disk = Disk::new(1.0, 0.0, 0.0, 90.0).unwrap();
    assert!(
        disk.intersect(&Ray::new(v(-0.5, -0.5, 1.0), -Vec3A::Z), Interval::POSITIVE)
            .is_none()
    );
    assert!(
        disk.intersect(&Ray::new(v(0.5, 0.5, 1.0), -Vec3A::Z), Interval::POSITIVE)
            .is_some()
    );
}

#[test]
fn torus_hole_and_tube() {
    let t = Torus::new(1.0, 0.25).unwrap();
    assert!(
        t.intersect(&Ray::new(v(0.0, 0.0, -5.0), Vec3A::Z), Interval::POSITIVE)
            .is_none()
    );
    let s = t
        .intersect_surface(&Ray::new(v(-5.0, 0.0, 0.0), Vec3A::X), Interval::POSITIVE)
        .unwrap();
    assert!((s.t - 3.75).abs() < 1e-6 && s.normal == -Vec3A::X);
    // Four crossings through both tubes.
    let mut xs = raycast_core::Crossings::new();
    t.crossings(
        &Ray::new(v(-5.0, 0.0, 0.0), Vec3A::X),
        Interval::POSITIVE,
        &mut xs,
    )
    .unwrap();
    let ts: Vec<f32> = xs.iter().map(|c| c.hit.t).collect();
    for (a, b) in ts.iter().zip([3.75, 4.25, 5.75, 6.25]) {
        assert!((a - b).abs() < 1e-5, "{ts:?}");
    }
    assert_eq!(
        xs.iter().map(|c| c.entering).collect::<Vec<_>>(),
        [true, false, true, false]
    );
    // Grazing the top of the tube.
    hit_or_clean_miss(
        &t,
        Ray::new(v(-5.0, 0.0, 0.25), Vec3A::X),
        |p| ((p.x * p.x + p.y * p.y).sqrt() - 1.0).powi(2) + p.z * p.z - 0.0625,
        1e-6,
    );
}

#[test]
fn bad_parameters_are_errors() {
    let (nan, inf) = (f32::NAN, f32::INFINITY);
    assert!(
        Plane::new(v(nan, 0.0, 0.0), Vec3A::Z).is_err()
            && Plane::new(Vec3A::ZERO, Vec3A::ZERO).is_err()
    );
    assert!(
        Sphere::new(Vec3A::ZERO, nan).is_err()
            && Sphere::new(Vec3A::ZERO, -1.0).is_err()
            && Sphere::new(v(inf, 0.0, 0.0), 1.0).is_err()
    );
    assert!(
        Sphere::partial(Vec3A::ZERO, 1.0, 0.5, 0.2, 360.0).is_err()
            && Sphere::partial(Vec3A::ZERO, 1.0, -1.0, 1.0, 0.0).is_err()
    );
    assert!(
        Sphere::partial(Vec3A::ZERO, 1.0, 2.0, 3.0, 360.0).is_err()
            && Sphere::partial(Vec3A::ZERO, 1.0, -1.0, 1.0, 400.0).is_err()
    );
    assert!(Ellipsoid::new(v(1.0, 0.0, 1.0)).is_err() && Ellipsoid::new(v(1.0, nan, 1.0)).is_err());
    assert!(
        Cylinder::new(0.0, 0.0, 1.0, 360.0, false).is_err()
            && Cylinder::new(1.0, 1.0, 1.0, 360.0, true).is_err()
    );
    assert!(
        Cylinder::new(1.0, 0.0, inf, 360.0, false).is_err()
            && Cylinder::new(1.0, 0.0, 1.0, nan, false).is_err()
    );
    assert!(Cone::new(1.0, -2.0, 360.0).is_err() && Cone::new(nan, 2.0, 360.0).is_err());
    assert!(
        Paraboloid::new(1.0, -0.5, 1.0, 360.0).is_err()
            && Paraboloid::new(1.0, 0.0, 0.0, 360.0).is_err()
    );
    assert!(
        Hyperboloid::new(Vec3A::ONE, 3, -1.0, 1.0, 360.0).is_err()
            && Hyperboloid::new(v(1.0, -1.0, 1.0), 1, -1.0, 1.0, 360.0).is_err()
    );
    assert!(
        Disk::new(1.0, 1.0, 0.0, 360.0).is_err()
            && Disk::new(1.0, -0.1, 0.0, 360.0).is_err()
            && Disk::new(1.0, 0.0, nan, 360.0).is_err()
    );
    let b = Aabb::new(Vec3A::splat(-1.0), Vec3A::ONE);
    let mut rows = [0.0; 16];
    assert!(Quadric::new(rows, b).is_err());
    rows[0] = 1.0;
    rows[1] = 2.0;
    assert!(Quadric::new(rows, b).is_err(), "asymmetric");
    rows[1] = 0.0;
    assert!(
        Quadric::new(rows, Aabb::INFINITE).is_err() && Quadric::new(rows, Aabb::EMPTY).is_err()
    );
    rows[5] = nan;
    assert!(Quadric::new(rows, b).is_err());
    assert!(
        Cuboid::new(Vec3A::ONE, Vec3A::ZERO).is_err()
            && Cuboid::new(Vec3A::ZERO, v(1.0, inf, 1.0)).is_err()
    );
    assert!(
        Torus::new(1.0, 2.0).is_err()
            && Torus::new(0.0, 0.0).is_err()
            && Torus::new(nan, 0.1).is_err()
    );
    assert!(Implicit::from_expr("x^2 + w", b).is_err() && Implicit::from_expr("x^2 +", b).is_err());
    assert!(Implicit::from_expr("x^2 + y^2 - 1", Aabb::INFINITE).is_err());
    assert!(Implicit::new(|p: Vec3A| p.x, Aabb::new(Vec3A::ZERO, v(1.0, 0.0, 1.0))).is_err());
    assert!(Parametric::from_exprs("u", "v", "t", [0.0, 1.0], [0.0, 1.0]).is_err());
    assert!(Parametric::from_exprs("u", "v", "0", [1.0, 0.0], [0.0, 1.0]).is_err());
    assert!(
        Parametric::from_exprs("u", "v", "ln(u)", [-1.0, 1.0], [0.0, 1.0]).is_err(),
        "NaN on the domain"
    );
    assert!(Parametric::new(|q| Vec3A::new(q.x, q.y, 0.0), [0.0, nan], [0.0, 1.0]).is_err());
}

/// Each special quadric with its `Quadric` matrix (row-major `Q`) and its clipping box.
#[rustfmt::skip]
fn special_quadrics() -> Vec<(Analytic, [f32; 16], Aabb)> {
    let b = |lo: Vec3A, hi: Vec3A| Aabb::new(lo, hi);
    vec![
        // (x − c)² − r², c = (0.25, −0.125, 0.375), r = 1.5.
        (Sphere::new(v(0.25, -0.125, 0.375), 1.5).unwrap().into(),
         [1.0, 0.0, 0.0, -0.25,  0.0, 1.0, 0.0, 0.125,  0.0, 0.0, 1.0, -0.375,  -0.25, 0.125, -0.375, 0.21875 - 2.25],
         b(v(-1.25, -1.625, -1.125), v(1.75, 1.375, 1.875))),
        (Ellipsoid::new(v(1.0, 2.0, 0.5)).unwrap().into(),
         [1.0, 0.0, 0.0, 0.0,  0.0, 0.25, 0.0, 0.0,  0.0, 0.0, 4.0, 0.0,  0.0, 0.0, 0.0, -1.0],
         b(v(-1.0, -2.0, -0.5), v(1.0, 2.0, 0.5))),
        (Cylinder::new(1.0, -1.0, 1.0, 360.0, false).unwrap().into(),
         [1.0, 0.0, 0.0, 0.0,  0.0, 1.0, 0.0, 0.0,  0.0, 0.0, 0.0, 0.0,  0.0, 0.0, 0.0, -1.0],
         b(v(-1.0, -1.0, -1.0), v(1.0, 1.0, 1.0))),
        // x² + y² − ¼(2 − z)² = x² + y² − ¼z² + z − 1.
        (Cone::new(1.0, 2.0, 360.0).unwrap().into(),
         [1.0, 0.0, 0.0, 0.0,  0.0, 1.0, 0.0, 0.0,  0.0, 0.0, -0.25, 0.5,  0.0, 0.0, 0.5, -1.0],
         b(v(-1.0, -1.0, 0.0), v(1.0, 1.0, 2.0))),
        // z − 2(x² + y²).
        (Paraboloid::new(1.0, 0.0, 2.0, 360.0).unwrap().into(),
         [-2.0, 0.0, 0.0, 0.0,  0.0, -2.0, 0.0, 0.0,  0.0, 0.0, 0.0, 0.5,  0.0, 0.0, 0.5, 0.0],
         b(v(-1.0, -1.0, 0.0), v(1.0, 1.0, 2.0))),
        (Hyperboloid::new(v(1.0, 2.0, 1.0), 1, -1.0, 1.0, 360.0).unwrap().into(),
         [1.0, 0.0, 0.0, 0.0,  0.0, 0.25, 0.0, 0.0,  0.0, 0.0, -1.0, 0.0,  0.0, 0.0, 0.0, -1.0],
         b(v(-1.5, -3.0, -1.0), v(1.5, 3.0, 1.0))),
        (Hyperboloid::new(v(1.0, 2.0, 1.0), 2, -2.0, 2.0, 360.0).unwrap().into(),
         [1.0, 0.0, 0.0, 0.0,  0.0, 0.25, 0.0, 0.0,  0.0, 0.0, -1.0, 0.0,  0.0, 0.0, 0.0, 1.0],
         b(v(-1.8, -3.6, -2.0), v(1.8, 3.6, 2.0))),
    ]
}

/// `Quadric` with each special shape's matrix gives the same hits and normals.
#[test]
fn quadric_agrees_with_each_special_quadric() {
    let mut rng = Rng::new(5);
    for (shape, rows, bounds) in special_quadrics() {
        let q = Quadric::new(rows, bounds).unwrap();
        let (mut both, mut differ) = (0, 0);
        for _ in 0..4000 {
            let c = bounds.center().as_dvec3();
            let o = c + 4.0 * DVec3::new(rng.sym(), rng.sym(), rng.sym());
            let target = bounds.min.as_dvec3()
                + DVec3::new(rng.unit(), rng.unit(), rng.unit()) * bounds.extent().as_dvec3();
            let ray = Ray::new(o.as_vec3a(), (target - o).as_vec3a());
            match (
                shape.intersect_surface(&ray, Interval::POSITIVE),
                q.intersect_surface(&ray, Interval::POSITIVE),
            ) {
                (Some(a), Some(b)) => {
                    both += 1;
                    assert!(
                        (a.t - b.t).abs() <= 1e-5 * a.t.abs(),
                        "{}: t {} vs {}",
                        shape.kind(),
                        a.t,
                        b.t
                    );
                    assert!(
                        a.normal.dot(b.normal) > 1.0 - 1e-5,
                        "{}: normal {} vs {}",
                        shape.kind(),
                        a.normal,
                        b.normal
                    );
                }
                (None, None) => {}
                _ => differ += 1,
            }
        }
        // Only rays through the clipping rims (f32 bound against f32 z test) may differ.
        assert!(
            both > 500 && differ <= 4,
            "{}: {both} agree, {differ} differ",
            shape.kind()
        );
    }
}

/// `Fast` (the f32 textbook formula, `A`, `H` and `C` in f32) against the f64 roots of
/// `pᵀQp` written out from the matrix (the testkit's sign-change oracle, bisected to f64
/// width), for each special quadric's matrix: the linear part `b` enters `H` and `C`
/// (the offset sphere, cone and paraboloid), the constant `c` enters `C`. Rays from
/// 4 units around aimed into the box; where the first f64 root in the box crosses at
/// more than 0.1 of the normal and lies more than 1e-3 inside every face, `Fast` hits
/// it within 1e-3 of the box's size (the f32 coefficients' rounding moves it by about
/// 1e-5 there).
#[test]
fn fast_quadric_roots_are_the_f64_roots() {
    let mut rng = Rng::new(23);
    for (shape, rows, bounds) in special_quadrics() {
        let q = Quadric::new(rows, bounds)
            .unwrap()
            .with_accuracy(Accuracy::Fast);
        let f = |p: DVec3| form(&rows, p);
        let (lo, hi) = (bounds.min.as_dvec3(), bounds.max.as_dvec3());
        let size = (hi - lo).max_element();
        let mut checked = 0;
        for _ in 0..2000 {
            let c = bounds.center().as_dvec3();
            let o = c + 4.0 * DVec3::new(rng.sym(), rng.sym(), rng.sym());
            let target = lo + DVec3::new(rng.unit(), rng.unit(), rng.unit()) * (hi - lo);
            let ray = Ray::new(o.as_vec3a(), (target - o).as_vec3a());
            let (o, d) = raycast_testkit::oracle::ray_f64(&ray);
            let Some((t0, t1)) =
                raycast_testkit::oracle::clip_box(lo, hi, &ray, Interval::POSITIVE)
            else {
                continue;
            };
            let roots = raycast_testkit::oracle::implicit_roots(f, &ray, t0, t1, 1024);
            let Some(&t_ref) = roots.first() else {
                continue;
            };
            let p = o + t_ref * d;
            let g = DVec3::new(
                f(p + DVec3::X * 1e-6) - f(p - DVec3::X * 1e-6),
                f(p + DVec3::Y * 1e-6) - f(p - DVec3::Y * 1e-6),
                f(p + DVec3::Z * 1e-6) - f(p - DVec3::Z * 1e-6),
            );
            let inland = (p - lo).min_element().min((hi - p).min_element()) > 1e-3 * size;
            if !(g.normalize().dot(d.normalize()).abs() > 0.1 && inland) {
                continue;
            }
            let hit = q.intersect(&ray, Interval::POSITIVE);
            let t = hit.map(|h| f64::from(h.t));
            assert!(
                t.is_some_and(|t| (t - t_ref).abs() * d.length() <= 1e-3 * size),
                "{}: Fast t {t:?}, f64 root {t_ref} (ray {ray:?})",
                shape.kind()
            );
            checked += 1;
        }
        assert!(
            checked > 300,
            "{}: only {checked} rays checked",
            shape.kind()
        );
    }
}

/// A ray exactly tangent to an ellipsoid (semi-axes 2, 1, ½: every coefficient exact, so
/// `H² − AC = 0` to the bit) touches it at one point, listed as an entry and then an exit
/// at the same `t`: whether `f` is negative between the two roots decides that (the
/// gradient there is perpendicular to the ray, and its sign tells nothing), for a long
/// direction as for a short one.
#[test]
fn a_tangent_touch_enters_and_leaves_at_once() {
    let e = Ellipsoid::new(v(2.0, 1.0, 0.5)).unwrap();
    for (o, d) in [
        (v(-8.0, 1.0, 0.0), Vec3A::X),
        (v(0.0, -1.0, 6.0), -Vec3A::Z),
        (v(2.0, -4.0, 0.0), Vec3A::Y),
        (v(0.0, 5.0, 0.5), -Vec3A::Y),
        // A short direction: `A = 2⁻²²` is tiny, but so is `dᵀ|M|d`, whose 1e-12 sets the
        // margin below which the sign of `A` counts as lost.
        (v(-8.0, 1.0, 0.0), Vec3A::X / 1024.0),
    ] {
        for acc in [Accuracy::Robust, Accuracy::Exact] {
            let mut xs = raycast_core::Crossings::new();
            e.with_accuracy(acc)
                .crossings(&Ray::new(o, d), Interval::POSITIVE, &mut xs)
                .unwrap();
            let got: Vec<(f32, bool)> = xs.iter().map(|x| (x.hit.t, x.entering)).collect();
            let t = (o.dot(-d)) / d.length_squared();
            assert_eq!(
                got,
                [(t, true), (t, false)],
                "{acc:?}: ray from {o} along {d}"
            );
        }
    }
}

/// `Quadric::value` is `pᵀQp` of its matrix, written out term by term.
#[test]
fn quadric_value_is_the_form_of_its_matrix() {
    let mut rng = Rng::new(29);
    for (shape, rows, bounds) in special_quadrics() {
        let q = Quadric::new(rows, bounds).unwrap();
        for _ in 0..200 {
            let p = v(rng.sym() as f32, rng.sym() as f32, rng.sym() as f32) * 3.0;
            let (want, got) = (form(&rows, p.as_dvec3()), q.value(p));
            assert!(
                (got - want).abs() <= 1e-12 * (1.0 + p.as_dvec3().length_squared()),
                "{}: value {got} at {p}, pᵀQp = {want}",
                shape.kind()
            );
        }
    }
}

/// `pᵀQp` for homogeneous `p = (x, y, z, 1)` and row-major `Q`, term by term in f64.
fn form(rows: &[f32; 16], p: DVec3) -> f64 {
    let h = [p.x, p.y, p.z, 1.0];
    (0..16)
        .map(|k| f64::from(rows[k]) * h[k / 4] * h[k % 4])
        .sum()
}

/// From points within 1e-4 of an `Ellipsoid` ball's centre (a camera inside a dome),
/// `Exact` leaves through the far root `t_c + √(r² − l²)/|d|` within the sphere module's
/// bound. Its Newton step is taken at `o + t·d` itself: the reflected point `o − t·d` lies
/// within twice the offset of the sphere too, and a step from there (small enough to be
/// taken) moves `t` by about that much.
#[test]
fn exact_ball_seen_from_near_its_centre() {
    let mut rng = Rng::new(13);
    let s = Ellipsoid::new(Vec3A::ONE)
        .unwrap()
        .with_accuracy(Accuracy::Exact);
    for _ in 0..2000 {
        let o = DVec3::new(rng.sym(), rng.sym(), rng.sym()) * 1e-4;
        let d = DVec3::new(rng.sym(), rng.sym(), rng.sym());
        let ray = Ray::new(o.as_vec3a(), d.as_vec3a());
        let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
        let tc = -o.dot(d) / d.length_squared();
        let l = (o + tc * d).length();
        let t_ref = tc + ((1.0 - l) * (1.0 + l)).sqrt() / d.length();
        let hit = s
            .intersect(&ray, Interval::POSITIVE)
            .expect("a ray from inside leaves");
        let bound =
            f64::from(MACHINE_EPSILON) * t_ref + gamma_f64(16) * (o.length() + 1.0) / d.length();
        assert!(
            (f64::from(hit.t) - t_ref).abs() <= bound,
            "t {} vs {t_ref} (bound {bound:e}, ray {ray:?})",
            hit.t
        );
    }
}

/// Exact's Newton step is taken at the ray's own point `o + t·d`: rays built so that a point
/// computed any other way from `o`, `t` and `d` (`o ⊙ t·d`, `o + t + d`, `o + t / d`,
/// component by component) lies 10⁻⁵ off the ball, where a step from it would be small
/// enough to be taken and would move `t` by about 10⁻⁵, two orders above the bound the true
/// root keeps.
#[test]
fn exact_steps_from_the_rays_own_point() {
    let u = DVec3::ONE / 3f64.sqrt();
    let eta = 1e-5;
    // Each ray meets the ball at `q = u` at t = 1/2 (the first two cases) or at (5, 0, 0).
    let t = 0.5;
    // o + t + d = (1 + η)·u with o = u − t·d: d = 2η·u − 1.
    let plus = 2.0 * eta * u - DVec3::ONE;
    // o + t / d = (1 + η)·u: d_i² + 2η·u_i·d_i − 1 = 0 per component.
    let over = (eta * eta * u * u + 1.0).powf(0.5) - eta * u;
    // o_x·(t·d_x) = 5(1 + η) with o_x + t·d_x = 5, along x.
    let root = (5.0 - (25.0 - 20.0 * (1.0 + eta)).sqrt()) / 2.0;
    let cases = [
        (1.0, u - t * plus, plus),
        (1.0, u - t * over, over),
        (5.0, DVec3::new(root, 0.0, 0.0), DVec3::X),
    ];
    for (r, o, d) in cases {
        let s = Ellipsoid::new(Vec3A::splat(r as f32))
            .unwrap()
            .with_accuracy(Accuracy::Exact);
        let ray = Ray::new(o.as_vec3a(), d.as_vec3a());
        let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
        // The first root at t > 0 (the near one from outside, the far one from inside).
        let tc = -o.dot(d) / d.length_squared();
        let l = (o + tc * d).length();
        let w = ((r - l) * (r + l)).sqrt() / d.length();
        let t_ref = if tc - w > 0.0 { tc - w } else { tc + w };
        let hit = s
            .intersect(&ray, Interval::POSITIVE)
            .expect("the ray meets the ball");
        let bound =
            f64::from(MACHINE_EPSILON) * t_ref + gamma_f64(16) * (o.length() + r) / d.length();
        assert!(
            (f64::from(hit.t) - t_ref).abs() <= bound,
            "t {} vs {t_ref} (bound {bound:e}, ray {ray:?})",
            hit.t
        );
    }
}
