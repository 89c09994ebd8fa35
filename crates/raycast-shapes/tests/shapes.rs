//! Property and extreme-case tests of every shape, one body per property instantiated for
//! every shape by `shape_tests!` (glam's `impl_vec3_float_tests!` pattern). Each shape comes
//! with its implicit function as the crate docs' table of canonical definitions writes it,
//! in f64, as the reference.

use glam::{DMat3, DVec3, Vec2, Vec3, Vec3A};
use proptest::prelude::*;
use raycast_core::{Aabb, Accuracy, Crossings, Intersect, Interval, Ray, SurfaceHit, Transform};
use raycast_shapes::*;
use raycast_testkit::Rng;

/// A shape under test with its reference.
struct Spec {
    shape: Analytic,
    /// The implicit function as written (its gradient gives the normal's direction).
    f: fn(DVec3) -> f64,
    /// The kept part of a partial shape (true everywhere for whole ones), with slack `e`.
    kept: fn(DVec3, f64) -> bool,
    /// Where rays are aimed (the bounds, or a window of an unbounded shape).
    region: Aabb,
    /// Whether spawned rays must never re-hit (f64 evaluation; false for f32 closures).
    no_self_hits: bool,
}

fn always(_: DVec3, _: f64) -> bool {
    true
}

fn phi(p: DVec3) -> f64 {
    let a = p.y.atan2(p.x).to_degrees();
    if a < 0.0 { a + 360.0 } else { a }
}

fn v(x: f32, y: f32, z: f32) -> Vec3A {
    Vec3A::new(x, y, z)
}

fn boxed(lo: f32, hi: f32) -> Aabb {
    Aabb::new(Vec3A::splat(lo), Vec3A::splat(hi))
}

const C: DVec3 = DVec3::new(0.25, -0.125, 0.375);

fn sphere() -> Spec {
    Spec {
        shape: Sphere::new(C.as_vec3a(), 1.5).unwrap().into(),
        f: |p| (p - C).length_squared() - 2.25,
        kept: always,
        region: boxed(-1.5, 1.5),
        no_self_hits: true,
    }
}
fn sphere_partial() -> Spec {
    Spec {
        shape: Sphere::partial(Vec3A::ZERO, 1.0, -0.5, 0.7, 270.0)
            .unwrap()
            .into(),
        f: |p| p.length_squared() - 1.0,
        kept: |p, e| p.z >= -0.5 - e && p.z <= 0.7 + e && phi(p) <= 270.0 + 1e-3,
        region: boxed(-1.0, 1.0),
        no_self_hits: true,
    }
}
fn ellipsoid() -> Spec {
    Spec {
        shape: Ellipsoid::new(v(1.0, 2.0, 0.5)).unwrap().into(),
        f: |p| p.x * p.x + (p.y / 2.0).powi(2) + (p.z / 0.5).powi(2) - 1.0,
        kept: always,
        region: Aabb::new(v(-1.0, -2.0, -0.5), v(1.0, 2.0, 0.5)),
        no_self_hits: true,
    }
}
fn cylinder() -> Spec {
    Spec {
        shape: Cylinder::new(1.0, -1.0, 1.0, 360.0, false).unwrap().into(),
        f: |p| p.x * p.x + p.y * p.y - 1.0,
        kept: |p, e| p.z.abs() <= 1.0 + e,
        region: boxed(-1.0, 1.0),
        no_self_hits: true,
    }
}
fn cylinder_partial() -> Spec {
    Spec {
        shape: Cylinder::new(0.5, 0.0, 2.0, 200.0, false).unwrap().into(),
        f: |p| p.x * p.x + p.y * p.y - 0.25,
        kept: |p, e| p.z >= -e && p.z <= 2.0 + e && phi(p) <= 200.0 + 1e-3,
        region: Aabb::new(v(-0.5, -0.5, 0.0), v(0.5, 0.5, 2.0)),
        no_self_hits: true,
    }
}
fn cylinder_closed() -> Spec {
    Spec {
        shape: Cylinder::new(1.0, -1.0, 1.0, 360.0, true).unwrap().into(),
        // Side or caps: the distance-like max of both.
        f: |p| (p.x * p.x + p.y * p.y - 1.0).max(p.z * p.z - 1.0),
        kept: always,
        region: boxed(-1.0, 1.0),
        no_self_hits: true,
    }
}
fn cone() -> Spec {
    Spec {
        shape: Cone::new(1.0, 2.0, 300.0).unwrap().into(),
        f: |p| p.x * p.x + p.y * p.y - 0.25 * (2.0 - p.z).powi(2),
        kept: |p, e| p.z >= -e && p.z <= 2.0 + e && phi(p) <= 300.0 + 1e-3,
        region: Aabb::new(v(-1.0, -1.0, 0.0), v(1.0, 1.0, 2.0)),
        no_self_hits: true,
    }
}
fn paraboloid() -> Spec {
    Spec {
        shape: Paraboloid::new(1.0, 0.2, 2.0, 250.0).unwrap().into(),
        f: |p| p.z - 2.0 * (p.x * p.x + p.y * p.y),
        kept: |p, e| p.z >= 0.2 - e && p.z <= 2.0 + e && phi(p) <= 250.0 + 1e-3,
        region: Aabb::new(v(-1.0, -1.0, 0.0), v(1.0, 1.0, 2.0)),
        no_self_hits: true,
    }
}
fn hyperboloid1() -> Spec {
    Spec {
        shape: Hyperboloid::new(v(1.0, 1.5, 1.0), 1, -1.0, 1.0, 360.0)
            .unwrap()
            .into(),
        f: |p| p.x * p.x + (p.y / 1.5).powi(2) - p.z * p.z - 1.0,
        kept: |p, e| p.z.abs() <= 1.0 + e,
        region: Aabb::new(v(-1.5, -2.2, -1.0), v(1.5, 2.2, 1.0)),
        no_self_hits: true,
    }
}
fn hyperboloid2() -> Spec {
    Spec {
        shape: Hyperboloid::new(v(1.0, 1.0, 1.0), 2, -3.0, 3.0, 360.0)
            .unwrap()
            .into(),
        f: |p| p.x * p.x + p.y * p.y - p.z * p.z + 1.0,
        kept: |p, e| p.z.abs() <= 3.0 + e,
        region: boxed(-3.0, 3.0),
        no_self_hits: true,
    }
}
// A slanted parallelogram; its numbers are exact in f32, so the reference is the shape.
const QUAD_CORNER: DVec3 = DVec3::new(-1.0, -0.5, 0.25);
const QUAD_U: DVec3 = DVec3::new(1.625, 0.375, 0.625);
const QUAD_V: DVec3 = DVec3::new(-0.3125, 1.25, 0.5);

/// `(u, v)` of a point of the quad's plane: `p − c = u e_u + v e_v`.
fn quad_uv(p: DVec3) -> (f64, f64) {
    let n = QUAD_U.cross(QUAD_V);
    let q = p - QUAD_CORNER;
    let l2 = n.length_squared();
    (q.dot(QUAD_V.cross(n)) / l2, q.dot(n.cross(QUAD_U)) / l2)
}

fn quad() -> Spec {
    let shape = Quad::new(QUAD_CORNER.as_vec3a(), QUAD_U.as_vec3a(), QUAD_V.as_vec3a()).unwrap();
    Spec {
        region: shape.bounds(),
        shape: shape.into(),
        f: |p| QUAD_U.cross(QUAD_V).dot(p - QUAD_CORNER),
        kept: |p, e| {
            let (u, v) = quad_uv(p);
            (-e..=1.0 + e).contains(&u) && (-e..=1.0 + e).contains(&v)
        },
        no_self_hits: true,
    }
}

fn disk() -> Spec {
    Spec {
        shape: Disk::new(1.0, 0.3, 0.5, 300.0).unwrap().into(),
        f: |p| p.z - 0.5,
        kept: |p, e| {
            let r = (p.x * p.x + p.y * p.y).sqrt();
            r <= 1.0 + e && r >= 0.3 - e && phi(p) <= 300.0 + 1e-3
        },
        region: Aabb::new(v(-1.0, -1.0, 0.5), v(1.0, 1.0, 0.5)),
        no_self_hits: true,
    }
}
fn plane() -> Spec {
    Spec {
        shape: Plane::new(v(0.0, 0.0, 0.25), v(0.0, 1.0, 1.0))
            .unwrap()
            .into(),
        f: |p| (p.y + p.z - 0.25) / 2f64.sqrt(),
        kept: always,
        region: boxed(-2.0, 2.0),
        no_self_hits: true,
    }
}
fn quadric() -> Spec {
    // The saddle z = x² − y²: f = x² − y² − z.
    #[rustfmt::skip]
    let rows = [1.0, 0.0, 0.0, 0.0,  0.0, -1.0, 0.0, 0.0,  0.0, 0.0, 0.0, -0.5,  0.0, 0.0, -0.5, 0.0];
    Spec {
        shape: Quadric::new(rows, boxed(-1.0, 1.0)).unwrap().into(),
        f: |p| p.x * p.x - p.y * p.y - p.z,
        kept: |p, e| p.abs().max_element() <= 1.0 + e,
        region: boxed(-1.0, 1.0),
        no_self_hits: true,
    }
}
fn cuboid() -> Spec {
    Spec {
        shape: Cuboid::new(v(-1.0, -0.5, -2.0), v(1.0, 0.5, 2.0))
            .unwrap()
            .into(),
        f: |p| (p.x.abs() - 1.0).max(p.y.abs() - 0.5).max(p.z.abs() - 2.0),
        kept: always,
        region: Aabb::new(v(-1.0, -0.5, -2.0), v(1.0, 0.5, 2.0)),
        no_self_hits: true,
    }
}
fn torus() -> Spec {
    Spec {
        shape: Torus::new(1.0, 0.25).unwrap().into(),
        f: |p| ((p.x * p.x + p.y * p.y).sqrt() - 1.0).powi(2) + p.z * p.z - 0.0625,
        kept: always,
        region: Aabb::new(v(-1.25, -1.25, -0.25), v(1.25, 1.25, 0.25)),
        no_self_hits: true,
    }
}
fn implicit_expr() -> Spec {
    Spec {
        shape: Implicit::from_expr("x^4 + y^4 + z^4 - 1", boxed(-1.5, 1.5))
            .unwrap()
            .into(),
        f: |p| p.x.powi(4) + p.y.powi(4) + p.z.powi(4) - 1.0,
        kept: always,
        region: boxed(-1.0, 1.0),
        no_self_hits: true,
    }
}
fn implicit_closure() -> Spec {
    Spec {
        shape: Implicit::new(|p: Vec3A| p.length_squared() - 1.0, boxed(-2.0, 2.0))
            .unwrap()
            .into(),
        f: |p| p.length_squared() - 1.0,
        kept: always,
        region: boxed(-1.0, 1.0),
        no_self_hits: false,
    }
}
fn parametric_expr() -> Spec {
    Spec {
        shape: Parametric::from_exprs("u", "v", "0.5*sin(2*u)*cos(v)", [-1.0, 1.0], [-1.5, 1.5])
            .unwrap()
            .into(),
        f: |p| p.z - 0.5 * (2.0 * p.x).sin() * p.y.cos(),
        kept: |p, e| p.x.abs() <= 1.0 + e && p.y.abs() <= 1.5 + e,
        region: Aabb::new(v(-1.0, -1.5, -0.5), v(1.0, 1.5, 0.5)),
        no_self_hits: true,
    }
}
fn parametric_closure() -> Spec {
    Spec {
        shape: Parametric::new(|q: Vec2| v(q.x, q.y, q.x * q.y), [-1.0, 1.0], [-1.0, 1.0])
            .unwrap()
            .into(),
        f: |p| p.z - p.x * p.y,
        kept: |p, e| p.x.abs() <= 1.0 + e && p.y.abs() <= 1.0 + e,
        region: boxed(-1.0, 1.0),
        no_self_hits: false,
    }
}

/// A ray from outside `region` aimed at a random point of it.
fn aimed_ray(rng: &mut Rng, region: &Aabb) -> Ray {
    let c = region.center().as_dvec3();
    let r = region.extent().as_dvec3().length().max(1.0);
    let o = c + 3.0 * r * rng.dir();
    let target = rng.in_box(region);
    Ray::new(o.as_vec3a(), (target - o).as_vec3a())
}

/// A cosine-weighted direction about `n`.
fn cosine_dir(rng: &mut Rng, n: Vec3A) -> Vec3A {
    (n.as_dvec3() + rng.dir())
        .normalize_or(n.as_dvec3())
        .as_vec3a()
}

/// Gradient of the reference by central differences in f64.
fn grad(f: fn(DVec3) -> f64, p: DVec3) -> DVec3 {
    let h = 1e-6 * p.abs().max_element().max(1.0);
    let d = |e: DVec3| (f(p + h * e) - f(p - h * e)) / (2.0 * h);
    DVec3::new(d(DVec3::X), d(DVec3::Y), d(DVec3::Z))
}

/// The hit satisfies the reference within its stated error: |f(p)| ≤ 2·Σ|∂f/∂xᵢ|·eᵢ (the
/// true point is within the error box; first order plus a factor 2 for curvature) plus an
/// f64 rounding allowance.
fn check_on_surface(spec: &Spec, s: &SurfaceHit) -> Result<(), String> {
    let p = s.p.as_dvec3();
    let g = grad(spec.f, p);
    let bound = 2.0 * g.abs().dot(s.p_error.as_dvec3()) + 1e-12 * (1.0 + p.length_squared());
    let fp = (spec.f)(p);
    if fp.abs() > bound {
        return Err(format!(
            "f(p) = {fp:e} exceeds {bound:e} at {p} (p_error {})",
            s.p_error
        ));
    }
    Ok(())
}

fn check_normal(spec: &Spec, s: &SurfaceHit) -> Result<(), String> {
    if (s.normal.length() - 1.0).abs() > 1e-5 {
        return Err(format!("normal {} not unit", s.normal));
    }
    let g = grad(spec.f, s.p.as_dvec3());
    if g.length() < 1e-6 {
        return Ok(()); // singular point (apex, edge): no direction to compare
    }
    let g = g.normalize().as_vec3a();
    if s.normal.dot(g) < 1.0 - 1e-3 {
        return Err(format!(
            "normal {} not along the gradient {g} at {}",
            s.normal, s.p
        ));
    }
    Ok(())
}

/// Rays spawned from `n` hits on both sides never hit the surface again close to the origin.
fn self_hits(spec: &Spec, shape: &dyn Intersect, n: usize, seed: u64) -> usize {
    let mut rng = Rng::new(seed);
    let (mut found, mut bad, mut tries) = (0, 0, 0);
    while found < n && tries < 20 * n {
        tries += 1;
        let ray = aimed_ray(&mut rng, &spec.region);
        let Some(s) = shape.intersect_surface(&ray, Interval::POSITIVE) else {
            continue;
        };
        found += 1;
        for side in [s.normal, -s.normal] {
            let w = cosine_dir(&mut rng, side);
            let r2 = s.spawn_ray(w);
            // A self-hit finds the same point again, within a few error bounds of it, so
            // with the same normal up to rounding. Near an edge the ray may legitimately
            // meet the adjacent face (cuboid, cylinder cap) that close, and where the
            // surface curves tightly (a cone near its apex, placed 1000 units out, where the
            // error bound is 5e-4) a grazing ray crosses a genuine chord that short (checked
            // in f64: the ray runs inside the solid and out again); there the normal has
            // turned by the chord's angle, so neither is counted.
            if let Some(h) = shape.intersect(&r2, Interval::POSITIVE)
                && (r2.at(h.t) - s.p).abs().max_element() <= 16.0 * s.p_error.max_element()
                && shape.surface(&r2, &h).normal.dot(s.normal) > 0.999
            {
                bad += 1;
            }
        }
    }
    assert!(found >= n / 2, "only {found} hits in {tries} rays");
    bad
}

/// `10^uniform(lo, hi)`.
fn magnitude(lo: f64, hi: f64) -> impl Strategy<Value = f32> {
    (lo..hi).prop_map(|e| 10f64.powf(e) as f32)
}

fn arb_unit() -> impl Strategy<Value = Vec3A> {
    (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0)
        .prop_filter("non-zero", |(x, y, z)| x * x + y * y + z * z > 1e-3)
        .prop_map(|(x, y, z)| Vec3A::new(x, y, z).normalize())
}

/// Rays aimed at the region from distances `10^(-1…6)` with direction lengths `10^(±4)`.
fn arb_aimed(region: Aabb) -> impl Strategy<Value = Ray> {
    (
        arb_unit(),
        magnitude(-1.0, 6.0),
        (0.0f32..1.0, 0.0f32..1.0, 0.0f32..1.0),
        magnitude(-4.0, 4.0),
    )
        .prop_map(move |(w, dist, (a, b, c), len)| {
            let target = region.min + Vec3A::new(a, b, c) * region.extent();
            let o = target + w * (dist + region.extent().length());
            Ray::new(o, (target - o).normalize() * len)
        })
}

fn arb_transform() -> impl Strategy<Value = Transform> {
    (
        arb_unit(),
        -180.0f32..180.0,
        (
            magnitude(-2.0, 2.0),
            magnitude(-2.0, 2.0),
            magnitude(-2.0, 2.0),
        ),
        arb_unit(),
        magnitude(-3.0, 3.0),
    )
        .prop_map(|(axis, deg, (sx, sy, sz), tdir, tlen)| {
            Transform::translate(Vec3::from(tdir * tlen))
                .unwrap()
                .then_after(&Transform::rotate(axis, deg).unwrap())
                .then_after(&Transform::scale(Vec3::new(sx, sy, sz)).unwrap())
        })
}

macro_rules! shape_tests {
    ($($name:ident),* $(,)?) => {$(
        mod $name {
            use super::*;

            #[test]
            fn no_self_hits_after_spawn_offset() {
                let spec = super::$name();
                if !spec.no_self_hits {
                    return;
                }
                for acc in [Accuracy::Robust, Accuracy::Exact] {
                    let shape = spec.shape.clone().with_accuracy(acc);
                    // 1e5 surface points at the default accuracy; 1e4 more at Exact.
                    let n = if acc == Accuracy::Exact { 10_000 } else { 100_000 };
                    assert_eq!(self_hits(&spec, &shape, n, 7), 0, "{acc:?}");
                }
            }

            #[test]
            fn no_self_hits_when_placed_by_a_transform() {
                let spec = super::$name();
                if !spec.no_self_hits {
                    return;
                }
                let xf = Transform::try_from_srt(Vec3::new(2.0, 0.5, 1.25), Vec3::new(30.0, -45.0, 60.0), Vec3::new(3.0, -1e3, 20.0)).unwrap();
                let placed = spec.shape.clone().transformed(xf);
                let region = xf.aabb(&spec.region);
                let world = Spec { shape: spec.shape.clone(), f: spec.f, kept: spec.kept, region, no_self_hits: true };
                assert_eq!(self_hits(&world, &placed, 10_000, 9), 0);
            }

            #[test]
            fn invalid_rays_miss() {
                let s = super::$name().shape;
                let nan = f32::NAN;
                for (o, d) in [
                    (v(nan, 0.0, 0.0), Vec3A::X),
                    (Vec3A::ZERO, v(0.0, nan, 1.0)),
                    (v(f32::INFINITY, 0.0, 0.0), -Vec3A::X),
                    (v(0.1, 0.2, -5.0), Vec3A::ZERO),
                    (v(0.1, 0.2, -5.0), v(0.0, 0.0, f32::INFINITY)),
                ] {
                    let r = Ray::new(o, d);
                    assert!(s.intersect(&r, Interval::POSITIVE).is_none());
                    assert!(!s.intersect_any(&r, Interval::POSITIVE));
                    let mut c = Crossings::new();
                    s.crossings(&r, Interval::POSITIVE, &mut c).unwrap();
                    assert!(c.is_empty());
                }
                let r = Ray::new(v(0.1, 0.2, -5.0), Vec3A::Z);
                assert!(s.intersect(&r, Interval::new(f32::NAN, 1.0)).is_none());
                assert!(s.intersect(&r, Interval::EMPTY).is_none());
            }

            proptest! {
                #![proptest_config(ProptestConfig { cases: 256, rng_seed: proptest::test_runner::RngSeed::Fixed(3), failure_persistence: None, ..ProptestConfig::default() })]

                #[test]
                fn hits_lie_on_the_surface_in_range_and_bounds(ray in arb_aimed(super::$name().region), a in 0.0f32..1.0, b in 0.0f32..1.0, acc in 1usize..3) {
                    let spec = super::$name();
                    let shape = spec.shape.clone().with_accuracy(Accuracy::ALL[acc]);
                    let full = shape.intersect(&ray, Interval::POSITIVE);
                    // A random sub-range around the full hit.
                    let range = match full {
                        Some(h) => Interval::new(h.t * a, h.t * (1.0 + 3.0 * b)),
                        None => Interval::POSITIVE,
                    };
                    if let Some(h) = shape.intersect(&ray, range) {
                        prop_assert!(range.contains(h.t), "t {} outside {range:?}", h.t);
                        let s = shape.surface(&ray, &h);
                        prop_assert!(s.p.is_finite() && s.p_error.is_finite() && s.normal.is_finite());
                        check_on_surface(&spec, &s).map_err(TestCaseError::fail)?;
                        check_normal(&spec, &s).map_err(TestCaseError::fail)?;
                        let e = 1e-5 * f64::from(spec.region.extent().max_element()) + f64::from(s.p_error.max_element());
                        prop_assert!((spec.kept)(s.p.as_dvec3(), e), "hit {} in the cut-away part", s.p);
                        prop_assert!(shape.bounds().contains(s.p), "hit {} outside bounds {:?}", s.p, shape.bounds());
                        prop_assert_eq!(shape.intersect_any(&ray, range), true);
                    }
                }

                #[test]
                fn transformed_hit_is_local_hit_of_inverse_ray(ray in arb_aimed(super::$name().region), xf in arb_transform()) {
                    let spec = super::$name();
                    let shape = spec.shape.clone();
                    let world = xf.ray(&ray);
                    let placed = shape.clone().transformed(xf);
                    // The local ray built independently of `Transformed` (which maps in f32):
                    // the world ray taken back in f64 through the inverse of the f64 matrix.
                    let m = xf.matrix();
                    let lin = DMat3::from_cols(m.matrix3.x_axis.as_dvec3(), m.matrix3.y_axis.as_dvec3(), m.matrix3.z_axis.as_dvec3());
                    let (shift, inv) = (m.translation.as_dvec3(), lin.inverse());
                    let (ow, dw) = (world.origin.as_dvec3(), world.dir.as_dvec3());
                    let local = Ray::new((inv * (ow - shift)).as_vec3a(), (inv * dw).as_vec3a());
                    let a = placed.intersect_surface(&world, Interval::POSITIVE);
                    let b = shape.intersect_surface(&local, Interval::POSITIVE);
                    // How far `Transformed`'s f32 local ray may be from this one (γ(3) of the
                    // magnitudes, with room), and the condition number of the map.
                    let frob = |a: DMat3| a.to_cols_array().iter().map(|v| v * v).sum::<f64>().sqrt();
                    let kappa = frob(lin) * frob(inv);
                    let eps = f64::from(f32::EPSILON);
                    let blur = 8.0 * eps * (frob(inv) * ow.length() + (inv * shift).length());
                    let size = spec.region.extent().as_dvec3().length();
                    // A hit within a few degrees of tangent, or whose answer flips when the
                    // local origin moves by `blur` along an axis, may legitimately differ.
                    let unstable = |h: &SurfaceHit| {
                        let cos = h.normal.as_dvec3().dot(local.dir.as_dvec3().normalize()).abs();
                        let flips = (0..6).any(|k| {
                            let mut o = local.origin;
                            o[k % 3] += if k < 3 { blur as f32 } else { -(blur as f32) };
                            shape.intersect(&Ray::new(o, local.dir), Interval::POSITIVE).is_some() != b.is_some()
                        });
                        cos < 5e-2 || flips || blur > 1e-3 * size
                    };
                    match (a, b) {
                        (Some(a), None) => prop_assert!(unstable(&a), "world hit at t = {} but the local ray misses", a.t),
                        (None, Some(b)) => prop_assert!(unstable(&b), "local hit at t = {} but the world ray misses", b.t),
                        (Some(a), Some(b)) if !unstable(&b) => {
                            // Same `t` (the direction is not renormalised), within what the
                            // rounding of the ray moves a crossing at this angle.
                            let cos = b.normal.as_dvec3().dot(local.dir.as_dvec3().normalize()).abs();
                            let dl = local.dir.as_dvec3().length();
                            let tol = 1e-5 * f64::from(b.t).abs() + (2.0 * blur + 8.0 * kappa * eps * f64::from(b.t).abs() * dl) / (dl * cos);
                            prop_assert!((f64::from(a.t) - f64::from(b.t)).abs() <= tol, "world t = {} but local t = {} (tolerance {tol:e})", a.t, b.t);
                            // The world point lies on the image of the local one within both
                            // error bounds and that rounding, carried to world space.
                            let pw = lin * b.p.as_dvec3() + shift;
                            let room = a.p_error.as_dvec3() + lin.abs() * (b.p_error.as_dvec3() + DVec3::splat(2.0 * blur + 1e-5 * size));
                            prop_assert!((a.p.as_dvec3() - pw).abs().cmple(room).all(), "world point {} is not the image {pw} of the local one", a.p);
                            prop_assert!(placed.bounds().contains(a.p) || !placed.bounds().is_finite());
                        }
                        _ => {}
                    }
                }

                /// `Accuracy::Exact` promises a hit within a few ulps of the f64 answer: the
                /// first sign change of the f64 implicit function along the f64 ray in the
                /// kept part (the testkit's `implicit_roots` oracle, bisected to f64
                /// precision), away from tangency and the rim where the answer is
                /// ill-conditioned.
                #[test]
                fn exact_is_within_a_few_ulps_of_f64(ray in arb_aimed(super::$name().region)) {
                    let spec = super::$name();
                    // f32 closures promise nothing in f64.
                    if !spec.no_self_hits {
                        return Ok(());
                    }
                    let shape = spec.shape.clone().with_accuracy(Accuracy::Exact);
                    let size = spec.region.extent().as_dvec3().length();
                    let b = shape.bounds();
                    let b = if b.is_finite() { b } else { spec.region };
                    let pad = DVec3::splat(0.05 * size);
                    let Some((t0, t1)) = raycast_testkit::oracle::clip_box(b.min.as_dvec3() - pad, b.max.as_dvec3() + pad, &ray, Interval::POSITIVE) else {
                        return Ok(());
                    };
                    let (o, d) = raycast_testkit::oracle::ray_f64(&ray);
                    let roots = raycast_testkit::oracle::implicit_roots(spec.f, &ray, t0, t1, 4096);
                    let first = roots.into_iter().find(|t| (spec.kept)(o + *t * d, 0.0));
                    let Some(t_ref) = first else { return Ok(()) };
                    let p_ref = o + t_ref * d;
                    let g = grad(spec.f, p_ref);
                    let cos = (g.normalize().dot(d.normalize())).abs();
                    let rim = 1e-4 * size;
                    let inland = (0..6).all(|k| {
                        let mut q = p_ref;
                        q[k % 3] += if k < 3 { rim } else { -rim };
                        (spec.kept)(q, 0.0)
                    });
                    if !(cos > 0.05 && inland) {
                        return Ok(());
                    }
                    let h = shape.intersect_surface(&ray, Interval::POSITIVE);
                    prop_assert!(h.is_some(), "Exact misses the f64 crossing at t = {t_ref:e}");
                    let h = h.unwrap();
                    let ulp = f64::from(f32::EPSILON) * p_ref.abs().max_element().max(size);
                    let err = (h.p.as_dvec3() - p_ref).length();
                    prop_assert!(err <= 4.0 * ulp, "Exact's point {} is {err:e} from the f64 answer {p_ref} ({} ulps)", h.p, err / ulp);
                }

                #[test]
                fn solids_cross_alternately_and_rays_from_inside_hit(ray in arb_aimed(super::$name().region), a in 0.0f32..1.0, b in 0.0f32..1.0, c in 0.0f32..1.0) {
                    let shape = super::$name().shape;
                    if shape.is_closed() {
                        let mut xs = Crossings::new();
                        prop_assert!(shape.crossings(&ray, Interval::POSITIVE, &mut xs).is_ok());
                        for w in xs.windows(2) {
                            prop_assert!(w[0].hit.t <= w[1].hit.t);
                            prop_assert!(w[0].entering != w[1].entering, "crossings do not alternate: {xs:?}");
                        }
                        // Midpoints between crossings agree with the inside test, where the
                        // gap is wider than 1e-3 of the shape and than the f32 rounding of
                        // `o + t·d` itself (which reaches ulps of |o| for a far origin).
                        for w in xs.windows(2) {
                            let t_mid = 0.5 * (w[0].hit.t + w[1].hit.t);
                            let mid = ray.at(t_mid);
                            let gap = (w[1].hit.t - w[0].hit.t) * ray.dir.length();
                            let rounding = 8.0 * f32::EPSILON * (ray.origin.length() + t_mid * ray.dir.length());
                            if gap > (1e-3 * shape.bounds().extent().max_element()).max(rounding) {
                                prop_assert_eq!(shape.contains(mid), w[0].entering);
                            }
                        }
                        // A ray from an inside point hits, and leaves.
                        let bb = shape.bounds();
                        let p = bb.min + Vec3A::new(a, b, c) * bb.extent();
                        if shape.contains(p) {
                            let r = Ray::new(p, ray.dir);
                            let h = shape.intersect_surface(&r, Interval::POSITIVE);
                            prop_assert!(h.is_some(), "no hit from inside point {p}");
                            prop_assert!(h.unwrap().normal.dot(r.dir) >= 0.0);
                        }
                    }
                }
            }
        }
    )*};
}

shape_tests!(
    sphere,
    sphere_partial,
    ellipsoid,
    cylinder,
    cylinder_partial,
    cylinder_closed,
    cone,
    paraboloid,
    hyperboloid1,
    hyperboloid2,
    disk,
    quad,
    plane,
    quadric,
    cuboid,
    torus,
    implicit_expr,
    implicit_closure,
    parametric_expr,
    parametric_closure,
);

#[test]
fn named_constructors_build_what_new_builds() {
    assert_eq!(
        Cylinder::closed(1.5, -1.0, 2.0).unwrap(),
        Cylinder::new(1.5, -1.0, 2.0, 360.0, true).unwrap()
    );
    assert_eq!(
        Cylinder::open(1.5, -1.0, 2.0)
            .unwrap()
            .with_phi_max(90.0)
            .unwrap(),
        Cylinder::new(1.5, -1.0, 2.0, 90.0, false).unwrap()
    );
    assert!(
        Cylinder::closed(1.0, 0.0, 1.0)
            .unwrap()
            .with_phi_max(0.0)
            .is_err()
    );
    assert!(Cylinder::closed(1.0, 2.0, 1.0).is_err());
    assert_eq!(
        Disk::circle(2.0, 0.5)
            .unwrap()
            .with_phi_max(270.0)
            .unwrap()
            .with_hole(0.5)
            .unwrap(),
        Disk::new(2.0, 0.5, 0.5, 270.0).unwrap()
    );
    assert!(Disk::circle(2.0, 0.5).unwrap().with_hole(2.0).is_err());
    let c = Vec3A::new(1.0, 2.0, 3.0);
    assert_eq!(
        Sphere::new(c, 2.0)
            .unwrap()
            .with_phi_max(120.0)
            .unwrap()
            .with_z_range(-1.0, 5.0)
            .unwrap(),
        Sphere::partial(c, 2.0, -1.0, 5.0, 120.0).unwrap()
    );
    assert!(Sphere::new(c, 2.0).unwrap().with_z_range(3.0, 4.0).is_err());
    let radii = Vec3A::new(1.0, 1.5, 0.5);
    assert_eq!(
        Hyperboloid::one_sheet(radii, -1.0, 1.0)
            .unwrap()
            .with_phi_max(200.0)
            .unwrap(),
        Hyperboloid::new(radii, 1, -1.0, 1.0, 200.0).unwrap()
    );
    assert_eq!(
        Hyperboloid::two_sheets(radii, 1.0, 2.0).unwrap(),
        Hyperboloid::new(radii, 2, 1.0, 2.0, 360.0).unwrap()
    );
}
