//! Reference intersections in f64: what the f32 shapes are compared against.
//!
//! Each oracle takes the f32 ray exactly (every f32 is an f64) and solves in f64:
//! quadrics by the stable quadratic `q = −½(B + sign(B)√Δ)`, `t = q/A, C/q` (Press et al.,
//! *Numerical Recipes* §5.6) on `A = dᵀQd, B = 2oᵀQd, C = oᵀQo` in homogeneous
//! coordinates, which covers sphere, ellipsoid, cylinder, cone, paraboloid and hyperboloid;
//! planes, disks and boxes in closed form; triangles by Möller–Trumbore in f64; meshes by
//! brute force over every triangle; the torus and any other implicit surface by dense
//! sampling of `f(o + td)` and bisection of every sign change ([`implicit_roots`]).
//! Roots where `f` touches zero without changing sign (exact tangency) are not reported.

use crate::params::{MeshParams, SphereParams};
use glam::{DMat4, DVec2, DVec3, DVec4};
use raycast_core::{Interval, Ray};

/// The ray in f64 (exact).
#[inline]
#[must_use]
pub fn ray_f64(ray: &Ray) -> (DVec3, DVec3) {
    (ray.origin.as_dvec3(), ray.dir.as_dvec3())
}

#[inline]
fn in_range(range: Interval, t: f64) -> bool {
    f64::from(range.min) <= t && t <= f64::from(range.max)
}

/// The real roots of `a t² + b t + c = 0`, ascending (the linear root when `a = 0`).
#[must_use]
pub fn quadratic(a: f64, b: f64, c: f64) -> Vec<f64> {
    if a == 0.0 {
        return if b != 0.0 { vec![-c / b] } else { Vec::new() };
    }
    let disc = b * b - 4.0 * a * c;
    if !(disc >= 0.0) {
        return Vec::new();
    }
    let q = -0.5 * (b + disc.sqrt().copysign(b));
    if q == 0.0 {
        return vec![0.0, 0.0];
    }
    let (t0, t1) = (q / a, c / q);
    vec![t0.min(t1), t0.max(t1)]
}

/// Both roots of the ray against a sphere.
#[must_use]
pub fn sphere_roots(s: &SphereParams, ray: &Ray) -> Vec<f64> {
    let (o, d) = ray_f64(ray);
    let f = o - s.center.as_dvec3();
    let r = f64::from(s.radius);
    quadratic(d.dot(d), 2.0 * f.dot(d), f.dot(f) - r * r)
}

/// The closest sphere hit in `range`.
#[must_use]
pub fn sphere(s: &SphereParams, ray: &Ray, range: Interval) -> Option<f64> {
    ray.is_valid().then(|| {
        sphere_roots(s, ray)
            .into_iter()
            .find(|t| in_range(range, *t))
    })?
}

/// The closest hit of a sphere cut to `z_min ≤ z ≤ z_max` and `φ ≤ phi_max` (degrees), with
/// `z` and `φ = atan2(y, x) ∈ [0, 360)` taken of `p − center`.
#[must_use]
pub fn partial_sphere(
    s: &SphereParams,
    z_min: f64,
    z_max: f64,
    phi_max: f64,
    ray: &Ray,
    range: Interval,
) -> Option<f64> {
    if !ray.is_valid() {
        return None;
    }
    let (o, d) = ray_f64(ray);
    let c = s.center.as_dvec3();
    sphere_roots(s, ray).into_iter().find(|t| {
        let p = o + *t * d - c;
        in_range(range, *t) && (z_min..=z_max).contains(&p.z) && phi_deg(p) <= phi_max
    })
}

/// `atan2(y, x)` in degrees, in `[0, 360)`.
#[inline]
#[must_use]
pub fn phi_deg(p: DVec3) -> f64 {
    p.y.atan2(p.x).to_degrees().rem_euclid(360.0)
}

/// Every root of `[p 1] Q [p 1]ᵀ = 0` along the ray, ascending.
#[must_use]
pub fn quadric_roots(q: &DMat4, ray: &Ray) -> Vec<f64> {
    let (o, d) = ray_f64(ray);
    let (oh, dh) = (
        DVec4::new(o.x, o.y, o.z, 1.0),
        DVec4::new(d.x, d.y, d.z, 0.0),
    );
    let (qo, qd) = (*q * oh, *q * dh);
    quadratic(dh.dot(qd), 2.0 * oh.dot(qd), oh.dot(qo))
}

/// The closest quadric hit in `range` whose point `keep` accepts (clip boxes, `φ` and `z`
/// ranges of partial shapes).
#[must_use]
pub fn quadric(q: &DMat4, ray: &Ray, range: Interval, keep: impl Fn(DVec3) -> bool) -> Option<f64> {
    if !ray.is_valid() {
        return None;
    }
    let (o, d) = ray_f64(ray);
    quadric_roots(q, ray)
        .into_iter()
        .find(|t| in_range(range, *t) && keep(o + *t * d))
}

/// The closest hit of the plane through `point` with normal `normal`.
#[must_use]
pub fn plane(point: DVec3, normal: DVec3, ray: &Ray, range: Interval) -> Option<f64> {
    if !ray.is_valid() {
        return None;
    }
    let (o, d) = ray_f64(ray);
    let t = normal.dot(point - o) / normal.dot(d);
    (t.is_finite() && in_range(range, t)).then_some(t)
}

/// The closest boundary crossing of the box `[min, max]` in `range` (the entry, or the
/// exit for an origin inside).
#[must_use]
pub fn cuboid(min: DVec3, max: DVec3, ray: &Ray, range: Interval) -> Option<f64> {
    let all = Interval::new(f32::NEG_INFINITY, f32::INFINITY);
    let (t0, t1) = clip_box(min, max, ray, all)?;
    [t0, t1]
        .into_iter()
        .find(|t| t.is_finite() && in_range(range, *t))
}

/// The closest hit of the disk at `z = height` with `inner ≤ √(x² + y²) ≤ radius` and
/// `φ ≤ phi_max` (degrees).
#[must_use]
pub fn disk(
    radius: f64,
    inner: f64,
    height: f64,
    phi_max: f64,
    ray: &Ray,
    range: Interval,
) -> Option<f64> {
    let t = plane(DVec3::new(0.0, 0.0, height), DVec3::Z, ray, range)?;
    let (o, d) = ray_f64(ray);
    let p = o + t * d;
    let r = p.truncate().length();
    (inner <= r && r <= radius && phi_deg(p) <= phi_max).then_some(t)
}

/// The torus about the z axis: `(|p|² + R² − r²)² − 4R²(x² + y²)`.
#[inline]
#[must_use]
pub fn torus_implicit(major: f64, minor: f64, p: DVec3) -> f64 {
    let k = p.length_squared() + major * major - minor * minor;
    k * k - 4.0 * major * major * (p.x * p.x + p.y * p.y)
}

/// The closest torus hit in `range`, by dense sampling (4096 steps over the part of the ray
/// inside the torus's bounding box) and bisection.
#[must_use]
pub fn torus(major: f64, minor: f64, ray: &Ray, range: Interval) -> Option<f64> {
    // Padded so that no root lies on the clip boundary itself.
    let ext = DVec3::new(major + minor, major + minor, minor) * (1.0 + 1e-6);
    let (t0, t1) = clip_box(-ext, ext, ray, range)?;
    implicit_roots(|p| torus_implicit(major, minor, p), ray, t0, t1, 4096)
        .into_iter()
        .next()
}

/// The part `[t0, t1]` of `range` where the ray is inside the box, in f64.
#[must_use]
pub fn clip_box(min: DVec3, max: DVec3, ray: &Ray, range: Interval) -> Option<(f64, f64)> {
    if !ray.is_valid() {
        return None;
    }
    let (o, d) = ray_f64(ray);
    let (mut t0, mut t1) = (f64::from(range.min), f64::from(range.max));
    for a in 0..3 {
        if d[a] == 0.0 {
            if o[a] < min[a] || o[a] > max[a] {
                return None;
            }
            continue;
        }
        let (n, f) = ((min[a] - o[a]) / d[a], (max[a] - o[a]) / d[a]);
        t0 = t0.max(n.min(f));
        t1 = t1.min(n.max(f));
    }
    (t0 <= t1).then_some((t0, t1))
}

/// Every sign change of `f(o + td)` over `[t0, t1]` (finite), found by sampling `samples`
/// equal steps and bisecting each bracket to f64 precision; ascending.
#[must_use]
pub fn implicit_roots(
    f: impl Fn(DVec3) -> f64,
    ray: &Ray,
    t0: f64,
    t1: f64,
    samples: u32,
) -> Vec<f64> {
    let (o, d) = ray_f64(ray);
    let g = |t: f64| f(o + t * d);
    let mut roots = Vec::new();
    if !(t0.is_finite() && t1.is_finite() && t0 <= t1) {
        return roots;
    }
    let n = samples.max(1);
    let (mut ta, mut fa) = (t0, g(t0));
    for k in 1..=n {
        let tb = if k == n {
            t1
        } else {
            t0 + (t1 - t0) * (f64::from(k) / f64::from(n))
        };
        let fb = g(tb);
        if fa == 0.0 {
            roots.push(ta);
        } else if fa * fb < 0.0 {
            let (mut lo, mut hi, flo) = (ta, tb, fa);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if mid <= lo || mid >= hi {
                    break;
                }
                if g(mid) * flo > 0.0 {
                    lo = mid
                } else {
                    hi = mid
                }
            }
            roots.push(0.5 * (lo + hi));
        }
        (ta, fa) = (tb, fb);
    }
    if fa == 0.0 {
        roots.push(ta);
    }
    roots
}

/// Möller–Trumbore in f64 for an f64 ray: `(t, b1, b2)`, or `None` for a miss, a ray in
/// the triangle's plane or a degenerate triangle.
#[must_use]
pub fn triangle_f64(tri: &[DVec3; 3], o: DVec3, d: DVec3) -> Option<(f64, DVec2)> {
    let [p0, p1, p2] = *tri;
    let (e1, e2) = (p1 - p0, p2 - p0);
    let pv = d.cross(e2);
    let det = e1.dot(pv);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let inv = 1.0 / det;
    let s = o - p0;
    let b1 = s.dot(pv) * inv;
    let qv = s.cross(e1);
    let b2 = d.dot(qv) * inv;
    if b1 < 0.0 || b2 < 0.0 || b1 + b2 > 1.0 {
        return None;
    }
    Some((e2.dot(qv) * inv, DVec2::new(b1, b2)))
}

/// The triangle hit in `range`: `(t, barycentrics)`.
#[must_use]
pub fn triangle(tri: &[glam::Vec3A; 3], ray: &Ray, range: Interval) -> Option<(f64, DVec2)> {
    if !ray.is_valid() {
        return None;
    }
    let (o, d) = ray_f64(ray);
    triangle_f64(&tri.map(|v| v.as_dvec3()), o, d).filter(|(t, _)| in_range(range, *t))
}

/// Brute-force closest hit over every triangle: `(t, triangle index)`; ties keep the lower index.
#[must_use]
pub fn mesh(m: &MeshParams, ray: &Ray, range: Interval) -> Option<(f64, u32)> {
    (0..m.indices.len())
        .filter_map(|i| triangle(&m.triangle(i), ray, range).map(|(t, _)| (t, i as u32)))
        .min_by(|a, b| a.0.total_cmp(&b.0))
}

/// Every triangle hit along the ray in `range`, ascending.
#[must_use]
pub fn mesh_all(m: &MeshParams, ray: &Ray, range: Interval) -> Vec<f64> {
    let mut v: Vec<f64> = (0..m.indices.len())
        .filter_map(|i| triangle(&m.triangle(i), ray, range).map(|h| h.0))
        .collect();
    v.sort_by(f64::total_cmp);
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3A;

    #[test]
    fn quadratic_is_stable_where_the_textbook_cancels() {
        // t² − 1e8 t + 1 = 0: small root 1e-8; the textbook form gives 0 or garbage.
        let r = quadratic(1.0, -1e8, 1.0);
        assert!((r[0] - 1e-8).abs() < 1e-22 && (r[1] - 1e8).abs() < 1e-6);
        assert!(quadratic(1.0, 0.0, 1.0).is_empty());
        assert_eq!(quadratic(0.0, 2.0, -4.0), vec![2.0]);
    }

    #[test]
    fn sphere_and_quadric_agree() {
        let s = SphereParams {
            center: Vec3A::new(0.0, 0.0, 1e6),
            radius: 1.0,
        };
        let ray = Ray::new(Vec3A::new(0.25, 0.0, 0.0), Vec3A::Z);
        let t = sphere(&s, &ray, Interval::POSITIVE).unwrap();
        assert!((t - (1e6 - (1.0f64 - 0.0625).sqrt())).abs() < 1e-9);
        #[rustfmt::skip]
        let q = DMat4::from_cols_array(&[
            1.0, 0.0, 0.0, 0.0,
            0.0, 1.0, 0.0, 0.0,
            0.0, 0.0, 1.0, -1e6,
            0.0, 0.0, -1e6, 1e12 - 1.0,
        ]);
        let tq = quadric(&q, &ray, Interval::POSITIVE, |_| true).unwrap();
        assert!((tq - t).abs() < 1e-6, "{tq} vs {t}");
        // Cut the near half away: the far side is hit.
        let half = partial_sphere(&s, 0.0, 1.0, 360.0, &ray, Interval::POSITIVE).unwrap();
        assert!((half - (1e6 + (1.0f64 - 0.0625).sqrt())).abs() < 1e-9);
    }

    #[test]
    fn closed_forms() {
        let ray = Ray::new(Vec3A::new(0.5, 0.5, -2.0), Vec3A::new(0.0, 0.0, 2.0));
        assert_eq!(
            plane(DVec3::ZERO, DVec3::Z, &ray, Interval::POSITIVE),
            Some(1.0)
        );
        assert_eq!(
            cuboid(DVec3::ZERO, DVec3::ONE, &ray, Interval::POSITIVE),
            Some(1.0)
        );
        assert_eq!(
            cuboid(DVec3::ZERO, DVec3::ONE, &ray, Interval::new(1.1, 9.0)),
            Some(1.5)
        );
        assert_eq!(
            disk(1.0, 0.0, 0.5, 360.0, &ray, Interval::POSITIVE),
            Some(1.25)
        );
        assert_eq!(disk(1.0, 0.8, 0.5, 360.0, &ray, Interval::POSITIVE), None);
        // φ of (0.5, 0.5) is 45°.
        assert_eq!(disk(1.0, 0.0, 0.5, 40.0, &ray, Interval::POSITIVE), None);
    }

    #[test]
    fn torus_by_sampling_matches_the_closed_form_on_the_axis_plane() {
        // Along the x axis from far away: hits at x = R + r, R − r, −(R − r), −(R + r).
        let ray = Ray::new(Vec3A::new(10.0, 0.0, 0.0), -Vec3A::X);
        let t = torus(2.0, 0.5, &ray, Interval::POSITIVE).unwrap();
        assert!((t - 7.5).abs() < 1e-9, "{t}");
        let t = torus(2.0, 0.5, &ray, Interval::new(8.0, 100.0)).unwrap();
        assert!((t - 8.5).abs() < 1e-9, "{t}");
        // Through the hole along z: miss.
        assert_eq!(
            torus(
                2.0,
                0.5,
                &Ray::new(Vec3A::new(0.0, 0.0, 5.0), -Vec3A::Z),
                Interval::POSITIVE
            ),
            None
        );
    }

    use crate::strategy::{arb_quadric, arb_sphere, arb_unit_vec3};
    use proptest::prelude::*;
    use proptest::test_runner::RngSeed;

    /// A ray from outside aimed near `target`.
    fn aimed(target: DVec3, size: f64, dir: glam::Vec3A, jitter: glam::Vec3A) -> Ray {
        let aim = target + jitter.as_dvec3() * (0.3 * size);
        Ray::new((aim - dir.as_dvec3() * 3.0 * size).as_vec3a(), dir)
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 256,
            rng_seed: RngSeed::Fixed(0x0eac1e),
            failure_persistence: None,
            ..ProptestConfig::default()
        })]

        /// The closed-form sphere agrees with dense sampling of its implicit function.
        #[test]
        fn sphere_matches_dense_sampling(s in arb_sphere(), dir in arb_unit_vec3(), jitter in arb_unit_vec3()) {
            let r = f64::from(s.radius);
            let ray = aimed(s.center.as_dvec3(), r, dir, jitter);
            let dense = implicit_roots(|p| s.implicit(p), &ray, 0.0, 6.0 * r, 4096);
            let exact = sphere_roots(&s, &ray).into_iter().filter(|t| *t >= 0.0).collect::<Vec<_>>();
            // Dense sampling can only miss a chord shorter than its step.
            if dense.len() == 2 {
                prop_assert_eq!(exact.len(), 2);
                for (a, b) in dense.iter().zip(&exact) {
                    prop_assert!((a - b).abs() <= 1e-9 * r, "{a} vs {b}");
                }
            }
        }

        /// The matrix quadric agrees with dense sampling of `[p 1] Q [p 1]ᵀ` inside its box.
        #[test]
        fn quadric_matches_dense_sampling(q in arb_quadric(), dir in arb_unit_vec3(), jitter in arb_unit_vec3()) {
            let size = q.bounds.extent().as_dvec3().length();
            let ray = aimed(q.bounds.center().as_dvec3(), size, dir, jitter);
            let keep = |p: DVec3| q.bounds.contains(p.as_vec3a());
            let Some((t0, t1)) = clip_box(q.bounds.min.as_dvec3(), q.bounds.max.as_dvec3(), &ray, Interval::POSITIVE) else {
                return Ok(());
            };
            let (o, d) = ray_f64(&ray);
            let dense: Vec<f64> = implicit_roots(|p| q.implicit(p), &ray, t0, t1, 4096).into_iter().filter(|t| keep(o + *t * d)).collect();
            let first = quadric(&q.matrix(), &ray, Interval::POSITIVE, keep);
            if let Some(t) = dense.first() {
                let f = first.unwrap_or(f64::NAN);
                prop_assert!((f - t).abs() <= 1e-6 * size, "closed form {f} vs dense {t}");
            }
        }
    }

    #[test]
    fn mesh_brute_force_finds_the_nearest_triangle() {
        let m = MeshParams::star_sphere(2, 1, 0.0);
        let ray = Ray::new(Vec3A::new(0.1, 0.2, -5.0), Vec3A::Z);
        let (t, i) = mesh(&m, &ray, Interval::POSITIVE).unwrap();
        assert!(t > 3.9 && t < 4.1 && m.normal(i as usize).z < 0.0);
        assert_eq!(mesh_all(&m, &ray, Interval::POSITIVE).len(), 2);
        let tri = [Vec3A::ZERO, Vec3A::X, Vec3A::Y];
        let hit = triangle(
            &tri,
            &Ray::new(Vec3A::new(0.25, 0.25, 1.0), -Vec3A::Z),
            Interval::POSITIVE,
        )
        .unwrap();
        assert_eq!(hit, (1.0, DVec2::new(0.25, 0.25)));
        assert!(
            triangle(
                &[Vec3A::ZERO, Vec3A::X, Vec3A::X * 2.0],
                &ray,
                Interval::ALL
            )
            .is_none()
        );
    }
}
