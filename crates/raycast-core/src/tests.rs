//! Tests of the provided trait methods and the transform wrapper, on a minimal sphere.

use crate::*;
use glam::{Vec2, Vec3, Vec3A};
use proptest::prelude::*;

/// Unit sphere at the origin, solved naively in f64: a reference for the provided methods.
struct UnitSphere;

impl UnitSphere {
    fn roots(ray: &Ray) -> Option<(f64, f64)> {
        let o = ray.origin.as_dvec3();
        let d = ray.dir.as_dvec3();
        let (a, b, c) = (d.dot(d), 2.0 * o.dot(d), o.dot(o) - 1.0);
        let disc = b * b - 4.0 * a * c;
        if !(disc >= 0.0) {
            return None;
        }
        let q = -0.5 * (b + disc.sqrt().copysign(b));
        let (t0, t1) = (q / a, c / q);
        Some((t0.min(t1), t0.max(t1)))
    }
}

impl Intersect for UnitSphere {
    fn bounds(&self) -> Aabb {
        Aabb::new(Vec3A::splat(-1.0), Vec3A::ONE)
    }
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        let (t0, t1) = Self::roots(ray)?;
        [t0 as f32, t1 as f32]
            .into_iter()
            .find(|t| range.contains(*t))
            .map(Hit::at)
    }
    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        let p = ray.at(hit.t).normalize();
        SurfaceHit {
            t: hit.t,
            p,
            p_error: Vec3A::splat(gamma(5)),
            normal: p,
            shading_normal: p,
            uv: Vec2::ZERO,
            prim: NO_PRIM,
            part: 0,
        }
    }
    fn is_closed(&self) -> bool {
        true
    }
    fn contains(&self, p: Vec3A) -> bool {
        p.length_squared() <= 1.0
    }
}

/// Slabs `k ≤ x ≤ k + 0.5` for every integer `k`: a ray along x crosses the boundary
/// without end.
struct Slabs;

impl Intersect for Slabs {
    fn bounds(&self) -> Aabb {
        Aabb::INFINITE
    }
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        // Boundaries at x = k/2; the first one at or after range.min.
        let x0 = ray.origin.x + range.min * ray.dir.x;
        let mut t = ((x0 * 2.0).ceil() / 2.0 - ray.origin.x) / ray.dir.x;
        if t < range.min {
            // x0 rounded down onto the boundary just passed.
            t += 0.5 / ray.dir.x;
        }
        range.contains(t).then(|| Hit::at(t))
    }
    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        let p = ray.at(hit.t);
        // Entering where x is a whole number (going +x).
        let n = if (p.x.round() - p.x).abs() < 0.25 {
            -Vec3A::X
        } else {
            Vec3A::X
        };
        SurfaceHit {
            t: hit.t,
            p,
            p_error: Vec3A::ZERO,
            normal: n,
            shading_normal: n,
            uv: Vec2::ZERO,
            prim: NO_PRIM,
            part: 0,
        }
    }
    fn is_closed(&self) -> bool {
        true
    }
}

#[test]
fn a_crossing_list_too_long_is_an_error_not_a_truncation() {
    let ray = Ray::new(Vec3A::new(0.25, 0.0, 0.0), Vec3A::X);
    // A short stretch fits: 0.5, 1.0, …, 10.0 — 20 crossings.
    let mut out = Crossings::new();
    Slabs
        .crossings(&ray, Interval::new(0.0, 9.8), &mut out)
        .unwrap();
    assert_eq!(out.len(), 20);
    assert!(!out[0].entering && out[1].entering);
    // 4000 crossings do not.
    let mut out = Crossings::new();
    assert_eq!(
        Slabs.crossings(&ray, Interval::new(0.0, 2000.0), &mut out),
        Err(CrossingsError::TooMany {
            limit: MAX_CROSSINGS
        })
    );
}

#[test]
fn default_crossings_alternate() {
    let ray = Ray::new(Vec3A::new(-3.0, 0.2, 0.1), Vec3A::X);
    let mut out = Crossings::new();
    UnitSphere
        .crossings(&ray, Interval::POSITIVE, &mut out)
        .unwrap();
    assert_eq!(out.len(), 2);
    assert!(out[0].entering && !out[1].entering && out[0].hit.t < out[1].hit.t);
    // From inside only the exit remains.
    let mut out = Crossings::new();
    UnitSphere
        .crossings(
            &Ray::new(Vec3A::ZERO, Vec3A::Y),
            Interval::POSITIVE,
            &mut out,
        )
        .unwrap();
    assert_eq!(out.len(), 1);
    assert!(!out[0].entering);
}

#[test]
fn boxed_and_borrowed_shapes_forward() {
    let boxed: Box<dyn Intersect> = Box::new(UnitSphere);
    let ray = Ray::new(Vec3A::new(0.0, 0.0, -5.0), Vec3A::Z);
    assert_eq!(
        boxed.intersect(&ray, Interval::POSITIVE).map(|h| h.t),
        Some(4.0)
    );
    assert!(boxed.is_closed() && boxed.contains(Vec3A::ZERO));
    assert!(!boxed.intersect_any(&ray, Interval::up_to(3.9)));
}

#[test]
fn transformed_shape_keeps_t_and_moves_normals() {
    let xf = Transform::try_from_srt(
        Vec3::new(2.0, 1.0, 1.0),
        Vec3::new(0.0, 0.0, 90.0),
        Vec3::new(0.0, 0.0, 10.0),
    )
    .unwrap();
    let s = UnitSphere.transformed(xf);
    // The ellipsoid has semi-axis 2 along world y now.
    let ray = Ray::new(Vec3A::new(0.0, -5.0, 10.0), Vec3A::Y * 0.5);
    let hit = s.intersect_surface(&ray, Interval::POSITIVE).unwrap();
    assert!((hit.t - 6.0).abs() < 1e-5, "t = {}", hit.t);
    assert!((hit.normal - -Vec3A::Y).length() < 1e-5);
    assert!(s.bounds().contains(hit.p));
    assert!(s.contains(Vec3A::new(0.0, 1.9, 10.0)) && !s.contains(Vec3A::new(1.1, 0.0, 10.0)));
}

fn arb_vec(range: std::ops::Range<f32>) -> impl Strategy<Value = Vec3A> {
    (range.clone(), range.clone(), range).prop_map(|(x, y, z)| Vec3A::new(x, y, z))
}

proptest! {
    /// A ray leaving a hit point with the error-bounded offset, into the outside, never
    /// hits the sphere again, for points far from the origin too: the sphere is convex, so a
    /// ray that leaves it outward has nothing left to meet (any hit, at any `t`, is a
    /// self-hit).
    #[test]
    fn offset_origin_escapes_the_surface(dir in arb_vec(-1.0..1.0), scale in -3.0f32..7.0, target in arb_vec(-1.0..1.0)) {
        prop_assume!(dir.length() > 1e-3 && target.length() > 1e-3);
        let s = 10f32.powf(scale);
        let xf = Transform::try_from_srt(Vec3::splat(s), Vec3::ZERO, Vec3::splat(3.0 * s)).unwrap();
        let shape = UnitSphere.transformed(xf);
        let aim = xf.point(target.normalize());
        let origin = aim + dir.normalize() * 4.0 * s;
        let ray = Ray::new(origin, aim - origin);
        if let Some(hit) = shape.intersect_surface(&ray, Interval::POSITIVE) {
            let out = hit.normal + Vec3A::new(0.1, 0.2, 0.3) * 0.01;
            let again = shape.intersect(&hit.spawn_ray(out), Interval::POSITIVE);
            prop_assert!(again.is_none(), "an outward ray re-hits the convex sphere at {:?}", again);
        }
    }

    /// The slab test agrees with an f64 clip of the ray against the box.
    #[test]
    fn slab_test_is_conservative(o in arb_vec(-4.0..4.0), d in arb_vec(-1.0..1.0)) {
        let b = Aabb::new(Vec3A::new(-1.0, -0.5, 0.0), Vec3A::new(1.0, 0.5, 2.0));
        let (mut t0, mut t1) = (0.0f64, f64::INFINITY);
        for a in 0..3 {
            let (lo, hi, oa, da) = (b.min[a] as f64, b.max[a] as f64, o[a] as f64, d[a] as f64);
            if da == 0.0 {
                if oa < lo || oa > hi { t0 = 1.0; t1 = 0.0; }
                continue;
            }
            let (n, f) = ((lo - oa) / da, (hi - oa) / da);
            t0 = t0.max(n.min(f));
            t1 = t1.min(n.max(f));
        }
        let exact_hit = t0 <= t1;
        let got = b.intersect_ray(&Ray::new(o, d), Interval::POSITIVE);
        if exact_hit {
            prop_assert!(got.is_some());
        }
    }
}

#[test]
fn hit_debug_prints_no_prim_as_none() {
    let h = Hit::at(1.5);
    let text = format!("{h:?}");
    assert!(text.contains("prim: None"), "{text}");
    assert!(!text.contains("4294967295"), "{text}");
    let on = format!("{:?}", Hit::on_prim(1.5, Vec2::ZERO, 7));
    assert!(on.contains("prim: Some(7)"), "{on}");
}

#[test]
fn transforms_compose_by_mul_right_first() {
    let t = Transform::translate(Vec3A::new(1.0, 0.0, 0.0)).unwrap();
    let s = Transform::scale(Vec3::splat(2.0)).unwrap();
    let p = Vec3A::new(1.0, 2.0, 3.0);
    // s first, then t.
    assert_eq!((t * s).point(p), t.point(s.point(p)));
    assert_eq!((t * s).point(p), Vec3A::new(3.0, 4.0, 6.0));
    assert_eq!((s * t).point(p), Vec3A::new(4.0, 4.0, 6.0));
    assert_eq!(t * s, t.then_after(&s));
    assert_eq!((t * s).inverse().point((t * s).point(p)), p);
    // Vec3 and Vec3A are both accepted.
    assert_eq!(t, Transform::translate(Vec3::X).unwrap());
    assert_eq!(
        Transform::rotate(Vec3A::Z, 90.0).unwrap(),
        Transform::rotate(Vec3::Z, 90.0).unwrap()
    );
}

#[test]
fn pinhole_rays_cover_the_field_of_view() {
    let (w, h) = (40u32, 20u32);
    let eye = Vec3A::new(1.0, 2.0, -5.0);
    let cam = Pinhole::look_at(eye, Vec3A::new(1.0, 2.0, 0.0), Vec3A::Y, 90.0, w, h).unwrap();
    assert_eq!(cam.size(), (w, h));
    let rays: Vec<Ray> = cam.rays().collect();
    assert_eq!(rays.len(), (w * h) as usize);
    assert!(rays.iter().all(|r| r.origin == eye));
    // The image's top edge is 45° above the axis; image right is forward × up = -x, so the
    // left edge leans to +x.
    let top = cam.ray_through(20.0, 0.0).dir.normalize();
    assert!((top.angle_between(Vec3A::Z).to_degrees() - 45.0).abs() < 1e-3 && top.y > 0.0);
    let left = cam.ray_through(0.0, 10.0).dir;
    assert!(left.x > 0.0 && cam.ray_through(40.0, 10.0).dir.x < 0.0);
    // Row-major: the second ray is one pixel right of the first, the w-th one row down.
    assert_eq!(rays[1], cam.ray(1, 0));
    assert_eq!(rays[w as usize], cam.ray(0, 1));
    assert!(rays[w as usize].dir.y < rays[0].dir.y);
    assert_eq!(
        Pinhole::look_at(eye, eye, Vec3A::Y, 60.0, 1, 1),
        Err(PinholeError::BadFrame)
    );
    assert_eq!(
        Pinhole::look_at(eye, Vec3A::ZERO, Vec3A::Y, 180.0, 1, 1),
        Err(PinholeError::BadImage)
    );
}
