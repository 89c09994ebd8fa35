//! Every shape of `raycast-shapes` through the `raycast-testkit` conformance suite, under
//! the presets that promise error bounds (`Robust`, `Exact`), against the implicit
//! function of each surface, written out in f64. One spec per shape: the function, the
//! kept part of partial shapes, and a parametrisation to aim rays with.

use glam::{DVec3, Vec2, Vec3A};
use raycast_core::{Aabb, Accuracy, Intersect, Interval, Ray};
use raycast_shapes::*;
use raycast_testkit::params::{QuadricKind, QuadricParams, unit_from_uv};
use raycast_testkit::strategy::{arb_quadric, arb_sphere, samples};
use raycast_testkit::{Check, Config, Conformance, Waiver, check_conformance, oracle};
use std::f64::consts::TAU;

type F = Box<dyn Fn(DVec3) -> f64>;
/// An exact oracle: every crossing of a ray in an interval.
type Roots = Box<dyn Fn(&Ray, Interval) -> Vec<f64>>;

/// A shape with its reference.
struct Spec<S> {
    shape: S,
    f: F,
    grad: Option<Box<dyn Fn(DVec3) -> DVec3>>,
    keep: Box<dyn Fn(DVec3) -> bool>,
    sample: Box<dyn Fn(Vec2) -> DVec3>,
    /// An exact f64 oracle for the crossings, where the testkit has one (else dense sampling).
    roots: Option<Roots>,
}

impl<S: Intersect + std::fmt::Debug> Conformance for Spec<S> {
    type Shape = S;
    fn shape(&self) -> &S {
        &self.shape
    }
    fn implicit(&self, p: DVec3) -> f64 {
        (self.f)(p)
    }
    fn gradient(&self, p: DVec3) -> DVec3 {
        match &self.grad {
            Some(g) => g(p),
            None => {
                let h = 1e-6 * p.abs().max_element().max(1e-3);
                let d = |e: DVec3| ((self.f)(p + e * h) - (self.f)(p - e * h)) / (2.0 * h);
                DVec3::new(d(DVec3::X), d(DVec3::Y), d(DVec3::Z))
            }
        }
    }
    fn keeps(&self, p: DVec3) -> bool {
        (self.keep)(p)
    }
    fn sample_surface(&self, uv: Vec2) -> Vec3A {
        (self.sample)(uv).as_vec3a()
    }
    fn reference_roots(&self, ray: &Ray, range: Interval, samples: u32) -> Vec<f64> {
        match &self.roots {
            Some(r) => r(ray, range),
            None => {
                // The default dense sampling (the trait's provided method, spelled out).
                let b = self.region();
                let pad = b.extent().as_dvec3().length() * 1e-3;
                let Some((t0, t1)) =
                    oracle::clip_box(b.min.as_dvec3() - pad, b.max.as_dvec3() + pad, ray, range)
                else {
                    return Vec::new();
                };
                let (o, d) = oracle::ray_f64(ray);
                oracle::implicit_roots(|p| (self.f)(p), ray, t0, t1, samples)
                    .into_iter()
                    .filter(|t| (self.keep)(o + *t * d))
                    .collect()
            }
        }
    }
}

fn spec<S>(
    shape: S,
    f: impl Fn(DVec3) -> f64 + 'static,
    sample: impl Fn(Vec2) -> DVec3 + 'static,
) -> Spec<S> {
    Spec {
        shape,
        f: Box::new(f),
        grad: None,
        keep: Box::new(|_| true),
        sample: Box::new(sample),
        roots: None,
    }
}

impl<S> Spec<S> {
    fn keeping(mut self, keep: impl Fn(DVec3) -> bool + 'static) -> Self {
        self.keep = Box::new(keep);
        self
    }
    fn with_gradient(mut self, g: impl Fn(DVec3) -> DVec3 + 'static) -> Self {
        self.grad = Some(Box::new(g));
        self
    }
    fn with_oracle(mut self, r: impl Fn(&Ray, Interval) -> Vec<f64> + 'static) -> Self {
        self.roots = Some(Box::new(r));
        self
    }
}

/// The least share of a check's cases that must hit the shape: a check that sees no hits
/// proves nothing, so a mis-aimed strategy cannot pass silently.
const MIN_HIT_SHARE: f64 = 1.0 / 8.0;
/// The same for [`Check::Transform`], lower: its translations reach `10^8`, where f32 can
/// no longer place a small shape and the world casts legitimately miss it.
const MIN_TRANSFORM_HIT_SHARE: f64 = 1.0 / 32.0;

/// The checks of `summary` below their least share of hits.
fn thin(summary: &raycast_testkit::Summary) -> Vec<(Check, u32, u32)> {
    let mut thin = summary.thin(MIN_HIT_SHARE);
    thin.retain(|&(c, cases, hits)| {
        c != Check::Transform || f64::from(hits) < MIN_TRANSFORM_HIT_SHARE * f64::from(cases)
    });
    thin
}

/// Runs the suite and fails with its report, or when a check saw too few hits; then every
/// check again with [`Config::thorough`]'s case counts (2048 per check, 50 000 closest-hit
/// cases, 256 reference samples), which every built-in shape must pass. The shape's own
/// waivers, skips, seed and tolerances are kept.
fn check<S: Intersect + std::fmt::Debug>(spec: &Spec<S>, config: &Config) {
    let thorough = thorough(config);
    for config in [config, &thorough] {
        match check_conformance(spec, config) {
            Err(failures) => panic!("{failures}"),
            Ok(summary) => {
                let thin = thin(&summary);
                assert!(
                    thin.is_empty(),
                    "checks with fewer than {MIN_HIT_SHARE} of their cases hitting (check, cases, hits): {thin:?}\nshape: {:?}",
                    spec.shape
                );
            }
        }
    }
}

/// `φ = atan2(y, x)` in degrees, `[0, 360)`, and the partial-shape test on it (with a
/// sliver of slack for points the f32 shape rounds across the cut).
fn in_phi(p: DVec3, phi_max: f64) -> bool {
    phi_max >= 360.0 || oracle::phi_deg(p) <= phi_max + 1e-9 || oracle::phi_deg(p) >= 360.0 - 1e-9
}

fn around(phi_max: f64, u: f32) -> (f64, f64) {
    let phi = (phi_max / 360.0) * TAU * f64::from(u);
    (phi.cos(), phi.sin())
}

/// The point of the torus `(big, small)` at `uv` (`u` around the axis, `v` around the tube).
fn torus_point(big: f64, small: f64, uv: Vec2) -> DVec3 {
    let (cp, sp) = around(360.0, uv.x);
    let th = TAU * f64::from(uv.y);
    let rho = big + small * th.cos();
    DVec3::new(rho * cp, rho * sp, small * th.sin())
}

/// `∇f` of the torus implicit `(|p|² + big² − small²)² − 4big²(x² + y²)`.
fn torus_gradient(big: f64, small: f64, p: DVec3) -> DVec3 {
    let k = p.length_squared() + big * big - small * small;
    4.0 * k * p - 8.0 * big * big * DVec3::new(p.x, p.y, 0.0)
}

/// The roots that lie in `range`.
fn in_range(roots: Vec<f64>, range: Interval) -> Vec<f64> {
    roots
        .into_iter()
        .filter(|t| f64::from(range.min) <= *t && *t <= f64::from(range.max))
        .collect()
}

/// `config` with [`Config::thorough`]'s case counts.
fn thorough(config: &Config) -> Config {
    let t = Config::thorough();
    Config {
        cases: t.cases,
        hit_cases: t.hit_cases,
        reference_samples: t.reference_samples,
        ..config.clone()
    }
}

const PRESETS: [Accuracy; 2] = [Accuracy::Robust, Accuracy::Exact];

#[test]
fn spheres() {
    for (i, s) in samples(&arb_sphere(), 3, 11).into_iter().enumerate() {
        for a in PRESETS {
            let shape = Sphere::new(s.center, s.radius).unwrap().with_accuracy(a);
            let spec = spec(
                shape,
                move |p| s.implicit(p),
                move |uv| s.surface_point(uv).as_dvec3(),
            )
            .with_gradient(move |p| s.gradient(p))
            .with_oracle(move |r, range| in_range(oracle::sphere_roots(&s, r), range));
            check(&spec, &Config::default().with_seed(i as u64));
        }
    }
    // The same sphere through the `Analytic` enum's dispatch.
    let s = samples(&arb_sphere(), 1, 12)[0];
    let shape = Analytic::from(Sphere::new(s.center, s.radius).unwrap());
    let spec = spec(
        shape,
        move |p| s.implicit(p),
        move |uv| s.surface_point(uv).as_dvec3(),
    )
    .with_gradient(move |p| s.gradient(p));
    check(&spec, &Config::quick());
}

#[test]
fn partial_spheres() {
    let (c, r, z0, z1, phi_max) = (
        Vec3A::new(0.5, -1.0, 2.0),
        2.0f32,
        -1.0f32,
        1.5f32,
        270.0f32,
    );
    for a in PRESETS {
        let shape = Sphere::partial(c, r, z0, z1, phi_max)
            .unwrap()
            .with_accuracy(a);
        let cd = c.as_dvec3();
        let spec = spec(
            shape,
            move |p| (p - cd).length_squared() - f64::from(r * r),
            move |uv| {
                let z = f64::from(z0) + f64::from(uv.y) * f64::from(z1 - z0);
                let (cs, sn) = around(phi_max.into(), uv.x);
                let rho = (f64::from(r * r) - z * z).max(0.0).sqrt();
                cd + DVec3::new(rho * cs, rho * sn, z)
            },
        )
        .with_gradient(move |p| 2.0 * (p - cd))
        .keeping(move |p| {
            let q = p - cd;
            (f64::from(z0)..=f64::from(z1)).contains(&q.z) && in_phi(q, phi_max.into())
        });
        check(&spec, &Config::default());
    }
}

#[test]
fn planes() {
    let (point, n) = (
        Vec3A::new(1.0, 2.0, -3.0),
        Vec3A::new(0.3, -0.4, 0.5).normalize(),
    );
    let shape = Plane::new(point, n).unwrap();
    let (q, nd) = (point.as_dvec3(), n.as_dvec3());
    let (t, b) = (
        nd.any_orthonormal_vector(),
        nd.cross(nd.any_orthonormal_vector()),
    );
    let spec = spec(
        shape,
        move |p| nd.dot(p - q),
        move |uv| q + (f64::from(uv.x) - 0.5) * 4.0 * t + (f64::from(uv.y) - 0.5) * 4.0 * b,
    )
    .with_gradient(move |_| nd);
    check(&spec, &Config::default());
}

#[test]
fn ellipsoids() {
    let radii = Vec3A::new(2.0, 0.5, 1.25);
    for a in PRESETS {
        let shape = Ellipsoid::new(radii).unwrap().with_accuracy(a);
        let k = radii.as_dvec3().recip();
        let spec = spec(
            shape,
            move |p| (p * k).length_squared() - 1.0,
            move |uv| unit_from_uv(uv) / k,
        )
        .with_gradient(move |p| 2.0 * p * k * k);
        check(&spec, &Config::default());
    }
}

#[test]
fn cylinders_open_and_partial() {
    let (r, z0, z1, phi_max) = (1.5f32, -1.0f32, 2.0f32, 300.0f64);
    for a in PRESETS {
        let shape = Cylinder::new(r, z0, z1, phi_max as f32, false)
            .unwrap()
            .with_accuracy(a);
        let rd = f64::from(r);
        let spec = spec(
            shape,
            move |p| p.x * p.x + p.y * p.y - rd * rd,
            move |uv| {
                let (c, s) = around(phi_max, uv.x);
                DVec3::new(
                    rd * c,
                    rd * s,
                    f64::from(z0) + f64::from(uv.y) * f64::from(z1 - z0),
                )
            },
        )
        .with_gradient(|p| DVec3::new(2.0 * p.x, 2.0 * p.y, 0.0))
        .keeping(move |p| (f64::from(z0)..=f64::from(z1)).contains(&p.z) && in_phi(p, phi_max));
        check(&spec, &Config::default());
    }
}

#[test]
fn closed_cylinders() {
    let (r, z0, z1) = (1.5f64, -1.0f64, 2.0f64);
    for a in PRESETS {
        let shape = Cylinder::new(r as f32, z0 as f32, z1 as f32, 360.0, true)
            .unwrap()
            .with_accuracy(a);
        // Inside negative: the largest of the side's and the caps' signed distances.
        let f = move |p: DVec3| (p.truncate().length() - r).max(z0 - p.z).max(p.z - z1);
        let spec = spec(shape, f, move |uv| {
            let (c, s) = around(360.0, uv.x);
            DVec3::new(r * c, r * s, z0 + f64::from(uv.y) * (z1 - z0))
        })
        .with_gradient(move |p| {
            // The gradient of the largest term: the side's or a cap's normal.
            let side = p.truncate().length() - r;
            if side >= (z0 - p.z).max(p.z - z1) {
                DVec3::new(p.x, p.y, 0.0).normalize_or_zero()
            } else if z0 - p.z > p.z - z1 {
                -DVec3::Z
            } else {
                DVec3::Z
            }
        });
        check(&spec, &Config::default());
    }
}

#[test]
fn cones() {
    let (r, h, phi_max) = (1.0f64, 2.0f64, 360.0f64);
    for a in PRESETS {
        let shape = Cone::new(r as f32, h as f32, phi_max as f32)
            .unwrap()
            .with_accuracy(a);
        let k = (r / h) * (r / h);
        let spec = spec(
            shape,
            move |p| p.x * p.x + p.y * p.y - k * (h - p.z) * (h - p.z),
            move |uv| {
                let z = f64::from(uv.y) * h * 0.98;
                let (c, s) = around(phi_max, uv.x);
                DVec3::new(r * (1.0 - z / h) * c, r * (1.0 - z / h) * s, z)
            },
        )
        .with_gradient(move |p| DVec3::new(2.0 * p.x, 2.0 * p.y, 2.0 * k * (h - p.z)))
        .keeping(move |p| (0.0..=h).contains(&p.z) && in_phi(p, phi_max));
        check(&spec, &Config::default());
    }
}

#[test]
fn paraboloids() {
    let (r, z0, z1, phi_max) = (1.0f64, 0.25f64, 2.0f64, 200.0f64);
    for a in PRESETS {
        let shape = Paraboloid::new(r as f32, z0 as f32, z1 as f32, phi_max as f32)
            .unwrap()
            .with_accuracy(a);
        let k = z1 / (r * r);
        let spec = spec(
            shape,
            move |p| p.z - k * (p.x * p.x + p.y * p.y),
            move |uv| {
                let z = z0 + f64::from(uv.y) * (z1 - z0);
                let (c, s) = around(phi_max, uv.x);
                let rho = (z / k).sqrt();
                DVec3::new(rho * c, rho * s, z)
            },
        )
        .with_gradient(move |p| DVec3::new(-2.0 * k * p.x, -2.0 * k * p.y, 1.0))
        .keeping(move |p| (z0..=z1).contains(&p.z) && in_phi(p, phi_max));
        check(&spec, &Config::default());
    }
}

#[test]
fn hyperboloids() {
    let radii = Vec3A::new(1.0, 1.5, 0.75);
    for (sheets, z0, z1) in [(1u8, -1.5f64, 1.0f64), (2, 1.0, 2.5)] {
        for a in PRESETS {
            let shape = Hyperboloid::new(radii, sheets, z0 as f32, z1 as f32, 360.0)
                .unwrap()
                .with_accuracy(a);
            let k = radii.as_dvec3().recip();
            let sign = if sheets == 1 { 1.0 } else { -1.0 };
            let spec = spec(
                shape,
                move |p| (p.x * k.x).powi(2) + (p.y * k.y).powi(2) - (p.z * k.z).powi(2) - sign,
                move |uv| {
                    let z = z0 + f64::from(uv.y) * (z1 - z0);
                    let s = (sign + (z * k.z).powi(2)).max(0.0).sqrt();
                    let (c, sn) = around(360.0, uv.x);
                    DVec3::new(s * c / k.x, s * sn / k.y, z)
                },
            )
            .with_gradient(move |p| {
                2.0 * DVec3::new(p.x * k.x * k.x, p.y * k.y * k.y, -p.z * k.z * k.z)
            })
            .keeping(move |p| (z0..=z1).contains(&p.z));
            check(&spec, &Config::default());
        }
    }
}

#[test]
fn disks() {
    let (r, ri, h, phi_max) = (2.0f64, 0.5f64, 0.75f64, 250.0f64);
    let shape = Disk::new(r as f32, ri as f32, h as f32, phi_max as f32).unwrap();
    let spec = spec(
        shape,
        move |p| p.z - h,
        move |uv| {
            let rho = ri + f64::from(uv.y) * (r - ri);
            let (c, s) = around(phi_max, uv.x);
            DVec3::new(rho * c, rho * s, h)
        },
    )
    .with_gradient(|_| DVec3::Z)
    .keeping(move |p| (ri..=r).contains(&p.truncate().length()) && in_phi(p, phi_max))
    .with_oracle(move |ray, range| {
        oracle::disk(r, ri, h, phi_max, ray, range)
            .into_iter()
            .collect()
    });
    check(&spec, &Config::default());
}

/// Quads (parallelograms): a rectangle facing down as the Cornell box's light does, a
/// slanted parallelogram, and a small one far out, each against the plane's exact root
/// kept where its `u, v` (by the dual edges, in f64) lie in `[0, 1]`.
#[test]
fn quads() {
    let cases = [
        // Mitsuba's Cornell light: y = 0.99, facing −y (edges along z then x).
        (
            Vec3A::new(-0.235, 0.99, -0.22),
            Vec3A::new(0.0, 0.0, 0.44),
            Vec3A::new(0.47, 0.0, 0.0),
        ),
        (
            Vec3A::new(1.0, -2.0, 0.5),
            Vec3A::new(2.0, 0.5, -0.25),
            Vec3A::new(0.75, 1.5, 1.0),
        ),
        (
            Vec3A::new(3e3, -1e3, 2e3),
            Vec3A::new(0.1, 0.0, 0.02),
            Vec3A::new(0.0, 0.05, 0.0),
        ),
    ];
    for (i, (c, eu, ev)) in cases.into_iter().enumerate() {
        let shape = Quad::new(c, eu, ev).unwrap();
        let (cd, u, v) = (c.as_dvec3(), eu.as_dvec3(), ev.as_dvec3());
        let n = u.cross(v);
        let unit = n.normalize();
        let (du, dv) = (
            v.cross(n) / n.length_squared(),
            n.cross(u) / n.length_squared(),
        );
        let keep = move |p: DVec3| {
            let q = p - cd;
            (0.0..=1.0).contains(&q.dot(du)) && (0.0..=1.0).contains(&q.dot(dv))
        };
        let spec = spec(
            shape,
            move |p| unit.dot(p - cd),
            move |uv| cd + f64::from(uv.x) * u + f64::from(uv.y) * v,
        )
        .with_gradient(move |_| unit)
        .keeping(keep)
        .with_oracle(move |ray, range| {
            let (o, d) = oracle::ray_f64(ray);
            let t = n.dot(cd - o) / n.dot(d);
            in_range(vec![t], range)
                .into_iter()
                .filter(|t| t.is_finite() && keep(o + *t * d))
                .collect()
        });
        check(&spec, &Config::default().with_seed(i as u64));
    }
}

/// The quadric `q` with its f64 implicit function, gradient, clip box and exact roots.
fn quadric_spec(q: QuadricParams, a: Accuracy) -> Spec<Quadric> {
    let shape = Quadric::new(q.rows, q.bounds).unwrap().with_accuracy(a);
    let b = q.bounds;
    spec(
        shape,
        move |p| q.implicit(p),
        move |uv| q.surface_point(uv).as_dvec3(),
    )
    .with_gradient(move |p| q.gradient(p))
    .keeping(move |p| b.contains(p.as_vec3a()))
    .with_oracle(move |r, range| {
        let (o, d) = oracle::ray_f64(r);
        let roots = in_range(oracle::quadric_roots(&q.matrix(), r), range);
        roots
            .into_iter()
            .filter(|t| b.contains((o + *t * d).as_vec3a()))
            .collect()
    })
}

#[test]
fn quadrics_by_matrix() {
    for (i, q) in samples(&arb_quadric(), 6, 5).into_iter().enumerate() {
        for a in PRESETS {
            check(&quadric_spec(q, a), &Config::default().with_seed(i as u64));
        }
    }
}

/// `f32`s from their bits.
fn from_bits<const N: usize>(b: [u32; N]) -> [f32; N] {
    b.map(f32::from_bits)
}

/// The affine map with the 12 column-major entries `cols` (bits), as a transform.
fn transform_from_bits(cols: [u32; 12]) -> raycast_core::Transform {
    let m = raycast_core::glam::Affine3A::from_cols_array(&from_bits(cols));
    raycast_core::Transform::try_from_affine(m).unwrap()
}

/// A ray passing 0.003 from a cone's apex under a transform that scales by 0.33, 6e-4 and
/// 1.2e-4 along skewed axes: the world hit point, taken back to local space, lies 0.003
/// from the local hit within an error box 0.5 tall, and `∇f` turns by 2.43 rad between
/// them (around the apex). The world normal is the local one, right at the local hit,
/// which lies in the box: `transform` accepts it.
#[test]
fn a_world_normal_near_a_cones_apex_is_held_at_the_local_hit() {
    use raycast_testkit::{Replay, replay};
    let q = QuadricParams {
        kind: QuadricKind::Cone,
        rows: from_bits([
            0x3e062188, 0x3da7f673, 0x3d7fd776, 0x3e8ccb4d, 0x3da7f673, 0x3e2107e0, 0xbd7f99c5,
            0xbe8ca95a, 0x3d7fd776, 0xbd7f99c5, 0x3dc3ce10, 0x3ed78280, 0x3e8ccb4d, 0xbe8ca95a,
            0x3ed78280, 0x3fed3297,
        ]),
        bounds: Aabb::new(
            Vec3A::from_array(from_bits([0xc17f8345, 0xc16986ae, 0xc1a30769])),
            Vec3A::from_array(from_bits([0x417f8345, 0x416986ae, 0x41392d35])),
        ),
    };
    let case = Replay {
        ray: Ray::new(
            Vec3A::from_array(from_bits([0xc3bd9f69, 0xc3811f57, 0x442e15cc])),
            Vec3A::from_array(from_bits([0x48058595, 0x47b5d77c, 0xc876b657])),
        ),
        range: Interval::POSITIVE,
        extra: Vec3A::X,
        transform: Some(transform_from_bits([
            0x3ea663a3, 0xbc9eca11, 0x3cebe7bd, 0x37db57cc, 0x3a28f382, 0x3911793e, 0x374c9a85,
            0x37d5707d, 0xb8fcb4c3, 0x00000000, 0x42e81ad4, 0x40970678,
        ])),
    };
    for a in PRESETS {
        let hit = replay(
            &quadric_spec(q, a),
            &Config::default(),
            Check::Transform,
            &case,
        );
        assert_eq!(hit, Ok(true), "{a:?}");
    }
}

#[test]
fn cuboids() {
    let (lo, hi) = (Vec3A::new(-1.0, 0.5, 2.0), Vec3A::new(3.0, 0.75, 4.0));
    let shape = Cuboid::new(lo, hi).unwrap();
    let (c, e) = (((lo + hi) * 0.5).as_dvec3(), ((hi - lo) * 0.5).as_dvec3());
    let spec = spec(
        shape,
        move |p| ((p - c).abs() - e).max_element(),
        move |uv| {
            // Face `⌊6u⌋`, position on it from the fraction of 6u and v.
            let face = ((uv.x * 6.0) as usize).min(5);
            let (s, t) = (
                2.0 * f64::from(uv.x * 6.0).fract() - 1.0,
                2.0 * f64::from(uv.y) - 1.0,
            );
            let (axis, sign) = (face / 2, if face.is_multiple_of(2) { -1.0 } else { 1.0 });
            let mut q = DVec3::ZERO;
            q[axis] = sign;
            q[(axis + 1) % 3] = s * 0.98;
            q[(axis + 2) % 3] = t * 0.98;
            c + q * e
        },
    )
    .with_oracle(move |r, range| {
        let whole = oracle::clip_box(c - e, c + e, r, Interval::ALL);
        in_range(whole.map_or(Vec::new(), |(t0, t1)| vec![t0, t1]), range)
    })
    .with_gradient(move |p| {
        // The normal of the face whose slab term is largest.
        let d = (p - c).abs() - e;
        let axis = if d.x >= d.y && d.x >= d.z {
            0
        } else if d.y >= d.z {
            1
        } else {
            2
        };
        let mut n = DVec3::ZERO;
        n[axis] = (p[axis] - c[axis]).signum();
        n
    });
    check(&spec, &Config::default());
}

/// The torus of radii 2 and 0.5 with its f64 implicit function, gradient and a dense
/// sampling oracle clipped to its box.
fn torus_spec(a: Accuracy) -> Spec<Torus> {
    let (big, small) = (2.0f64, 0.5f64);
    let shape = Torus::new(big as f32, small as f32)
        .unwrap()
        .with_accuracy(a);
    spec(
        shape,
        move |p| oracle::torus_implicit(big, small, p),
        move |uv| torus_point(big, small, uv),
    )
    .with_oracle(move |ray, range| {
        let ext = DVec3::new(big + small, big + small, small) * (1.0 + 1e-6);
        let Some((t0, t1)) = oracle::clip_box(-ext, ext, ray, range) else {
            return Vec::new();
        };
        oracle::implicit_roots(|p| oracle::torus_implicit(big, small, p), ray, t0, t1, 4096)
    })
    .with_gradient(move |p| torus_gradient(big, small, p))
}

#[test]
fn tori() {
    for a in PRESETS {
        check(&torus_spec(a), &Config::default());
    }
}

/// Rays that meet the torus at its box's face, where the hit's f32 `t` lies before the
/// box's rounded near bound (the slab test widens only its far bound): the hit must be
/// found again when the interval is cut to `[min, t]`, which empties the box's clip of
/// the unwidened range. One crosses the bottom of the tube along `+z` at `t ≈ 1.9e10`,
/// one enters it obliquely from 800 units away.
#[test]
fn a_torus_hit_at_its_box_face_survives_the_interval_cut_at_it() {
    use raycast_testkit::{Replay, replay};
    let ray = |o: [u32; 3], d: [u32; 3]| {
        let v = |b: [u32; 3]| Vec3A::from_array(b.map(f32::from_bits));
        Ray::new(v(o), v(d))
    };
    let rays = [
        ray(
            [0x40004fb9, 0x00000000, 0xc5d6e07e],
            [0x00000000, 0x00000000, 0x34c5f326],
        ),
        ray(
            [0xc384fbf3, 0xc4242004, 0xc3d88de6],
            [0x4334c1ab, 0x43e07815, 0x43940f54],
        ),
    ];
    for a in PRESETS {
        let spec = torus_spec(a);
        for ray in rays {
            // The case as reported: the hit t rounds below the box's near bound.
            let h = spec.shape.intersect(&ray, Interval::POSITIVE).unwrap();
            let entry = spec.shape.bounds().intersect_ray(&ray, Interval::POSITIVE);
            assert!(entry.is_some_and(|e| h.t < e.min), "{a:?} {ray:?}");
            let case = Replay {
                ray,
                range: Interval::POSITIVE,
                extra: Vec3A::X,
                transform: None,
            };
            let hit = replay(&spec, &Config::default(), Check::Interval, &case);
            assert_eq!(hit, Ok(true), "{a:?} {ray:?}");
        }
    }
}

#[test]
fn implicit_expressions() {
    let bounds = Aabb::new(Vec3A::splat(-1.5), Vec3A::splat(1.5));
    let shape = Implicit::from_expr("x^2 + y^2 + z^2 - 1", bounds).unwrap();
    let spec = spec(shape, |p| p.length_squared() - 1.0, unit_from_uv).with_gradient(|p| 2.0 * p);
    check(&spec, &Config::quick());
}

#[test]
fn implicit_closures() {
    // A torus as an f32 closure (central-difference normals).
    let (big, small) = (1.0f32, 0.4f32);
    let e = big + small + 0.1;
    let bounds = Aabb::new(
        Vec3A::new(-e, -e, -small - 0.1),
        Vec3A::new(e, e, small + 0.1),
    );
    let shape = Implicit::new(
        move |p: Vec3A| {
            let k = p.length_squared() + big * big - small * small;
            k * k - 4.0 * big * big * (p.x * p.x + p.y * p.y)
        },
        bounds,
    )
    .unwrap();
    let (bd, sd) = (f64::from(big), f64::from(small));
    let spec = spec(
        shape,
        move |p| oracle::torus_implicit(bd, sd, p),
        move |uv| torus_point(bd, sd, uv),
    )
    .with_gradient(move |p| torus_gradient(bd, sd, p));
    // Known: an f32 closure's sign is noise within its rounding band, and a hit found by
    // one marching grid can be lost when the range is cut to [min, t] (a different grid):
    // that part of `Interval` is waived, "t lies in the range" still holds. Expression
    // surfaces (f64) keep all of it; see `implicit_expressions`.
    // Its normals are central differences of the f32 closure (`Implicit::gradient`), which
    // its rounding turns past the default 1e-3 rad now and then (1.01e-3 rad seen among
    // fresh seeds): held to 3e-3 rad.
    let config = Config {
        normal_tolerance: 3e-3,
        ..Config::quick()
    };
    check(&spec, &config.waiving(&[Waiver::Recut]));
}

#[test]
fn parametric_surfaces() {
    // The unit sphere as S(u, v) = (cos u sin v, sin u sin v, cos v): S_u × S_v points
    // inward here, so the reference is written with the matching sign.
    let shape = Parametric::from_exprs(
        "cos(u) * sin(v)",
        "sin(u) * sin(v)",
        "cos(v)",
        [0.0, std::f32::consts::TAU],
        [0.0, std::f32::consts::PI],
    )
    .unwrap();
    let spec = spec(
        shape,
        |p| 1.0 - p.length_squared(),
        |uv| unit_from_uv(Vec2::new(uv.x, 0.02 + 0.96 * uv.y)),
    )
    .with_gradient(|p| -2.0 * p);
    check(&spec, &Config::quick());
}

/// The corner case of the self-hit check, by hand: a ray spawned inward from the corner
/// `(2, −0.5, −2)` off the `+x` face, heading out through `−y`, exits there at `t ≈ 0` — a
/// legitimate crossing of the neighbouring face, not a re-hit of the face it left — and
/// rays heading into the box from there do not meet the adjacent faces at all.
#[test]
fn a_ray_spawned_at_a_corner_leaves_through_the_adjacent_face() {
    let b = Cuboid::new(Vec3A::new(-1.0, -0.5, -2.0), Vec3A::new(2.0, 0.5, 1.0)).unwrap();
    let ray = Ray::new(Vec3A::new(3.0, -0.5, -2.0), -Vec3A::X);
    let s = b.intersect_surface(&ray, Interval::POSITIVE).unwrap();
    let corner = Vec3A::new(2.0, -0.5, -2.0);
    assert_eq!(s.normal, Vec3A::X);
    // On the +x face, within its error bound of the corner, but strictly off the -y and -z
    // faces (kept off the edges).
    assert!(((s.p - corner).abs()).cmple(s.p_error).all(), "{s:?}");
    assert!(s.p.x == 2.0 && s.p.y > -0.5 && s.p.z > -2.0, "{s:?}");
    for (w, exits) in [
        (Vec3A::new(-0.0141, -0.0071, 0.0), Some(-Vec3A::Y)),
        (Vec3A::new(-0.0141, 0.0071, 0.0), None),
        (Vec3A::new(-1.0, 0.3, 0.2), None),
    ] {
        let spawned = s.spawn_ray(w);
        // Off the +x face to the inside, strictly inside the box.
        let o = spawned.origin;
        assert!(
            o.x < 2.0 && o.y > -0.5 && o.z > -2.0 && b.contains(o),
            "{o:?}"
        );
        let again = b.intersect(&spawned, Interval::POSITIVE).unwrap();
        let s2 = b.surface(&spawned, &again);
        assert!(
            s2.normal.dot(w) > 0.0,
            "the next crossing must leave the box"
        );
        match exits {
            // Out through the adjacent face, just past the origin.
            Some(n) => {
                assert!(
                    again.t >= 0.0 && again.t * w.length() <= 1e-5,
                    "t = {}",
                    again.t
                );
                assert_eq!(s2.normal, n);
            }
            // Into the box: the next crossing is far away.
            None => assert!(again.t * w.length() > 0.1, "t = {}", again.t),
        }
    }
}

/// A cap hit next to the rim stays in the cap's disk after rounding, so a ray spawned
/// inward from it starts inside the solid.
#[test]
fn cylinder_cap_points_stay_inside_the_rim() {
    let r = 1.5f32;
    let c = Cylinder::new(r, -1.0, 2.0, 360.0, true).unwrap();
    let mut caps = 0;
    for i in 0..4000 {
        let phi = f64::from(i) * 0.001_570_796 + 0.01;
        // Just inside the rim, in f64, seen obliquely so the point is rounded.
        let rim = DVec3::new(phi.cos(), phi.sin(), 0.0) * (f64::from(r) * (1.0 - 1e-9));
        let target = DVec3::new(rim.x, rim.y, 2.0);
        let dir = DVec3::new(0.3 * (phi * 7.0).sin(), 0.2, -1.0);
        let origin = target - 3.0 * dir;
        let ray = Ray::new(origin.as_vec3a(), dir.as_vec3a());
        let Some(s) = c.intersect_surface(&ray, Interval::POSITIVE) else {
            continue;
        };
        if s.normal != Vec3A::Z {
            continue;
        }
        caps += 1;
        let rho2 = f64::from(s.p.x).powi(2) + f64::from(s.p.y).powi(2);
        assert!(
            rho2 <= f64::from(r).powi(2),
            "cap point {:?} outside the rim",
            s.p
        );
        let o = s.spawn_ray(-Vec3A::Z).origin;
        assert!(c.contains(o), "spawned origin {o:?} outside the solid");
    }
    assert!(caps > 1000, "only {caps} cap hits");
}

/// The largest of the terms of a capped solid `max(side, z0 − z, z − z1)` and its gradient:
/// the side's, or a cap's normal.
fn capped(side: f64, side_grad: DVec3, z0: f64, z1: f64, z: f64) -> (f64, DVec3) {
    let (lo, hi) = (z0 - z, z - z1);
    if side >= lo.max(hi) {
        (side, side_grad)
    } else if lo > hi {
        (lo, -DVec3::Z)
    } else {
        (hi, DVec3::Z)
    }
}

/// A point on a capped solid of revolution for `uv`: the side for `v < 0.6`, else a cap,
/// with the side's radius `rho(z)`.
fn capped_point(uv: Vec2, z0: f64, z1: f64, rho: impl Fn(f64) -> f64) -> DVec3 {
    let (c, s) = around(360.0, uv.x);
    let v = f64::from(uv.y);
    if v < 0.6 {
        let z = z0 + v / 0.6 * (z1 - z0);
        DVec3::new(rho(z) * c, rho(z) * s, z)
    } else {
        let (z, w) = if v < 0.8 {
            (z0, (v - 0.6) / 0.2)
        } else {
            (z1, (v - 0.8) / 0.2)
        };
        DVec3::new(rho(z) * w * c, rho(z) * w * s, z)
    }
}

#[test]
fn closed_cones_and_frusta() {
    let (r, h) = (1.0f64, 2.0f64);
    for (z0, z1) in [(0.0f64, 2.0f64), (0.25, 1.5)] {
        for a in PRESETS {
            let shape = Cone::closed(r as f32, h as f32)
                .unwrap()
                .z_range(z0 as f32, z1 as f32)
                .unwrap()
                .with_accuracy(a);
            assert!(shape.is_closed());
            let side = move |p: DVec3| p.truncate().length() - r * (h - p.z) / h;
            let grad =
                move |p: DVec3| DVec3::new(p.x, p.y, 0.0).normalize_or_zero() + DVec3::Z * r / h;
            let spec = spec(
                shape,
                move |p| capped(side(p), grad(p), z0, z1, p.z).0,
                move |uv| capped_point(uv, z0, z1.min(h * 0.98), |z| r * (h - z) / h),
            )
            .with_gradient(move |p| capped(side(p), grad(p), z0, z1, p.z).1);
            check(&spec, &Config::default());
        }
    }
    // Open and cut cones are not solids; a bad z range is refused.
    assert!(!Cone::open(1.0, 2.0).unwrap().is_closed());
    assert!(
        !Cone::closed(1.0, 2.0)
            .unwrap()
            .phi_max(270.0)
            .unwrap()
            .is_closed()
    );
    assert!(Cone::closed(1.0, 2.0).unwrap().z_range(0.5, 2.5).is_err());
    assert!(Cone::closed(1.0, 2.0).unwrap().z_range(1.0, 0.5).is_err());
}

/// The closed paraboloid of radius 1 at its rim `z1`, capped at `z0` (when above the
/// vertex) and `z1`, with its capped implicit function and face gradients.
fn closed_paraboloid_spec(z0: f64, z1: f64, a: Accuracy) -> Spec<Paraboloid> {
    let r = 1.0f64;
    let shape = Paraboloid::new(r as f32, z0 as f32, z1 as f32, 360.0)
        .unwrap()
        .caps(true)
        .with_accuracy(a);
    assert!(shape.is_closed());
    let k = z1 / (r * r);
    // Inside negative: k ρ² − z is the bowl's inside.
    let side = move |p: DVec3| k * (p.x * p.x + p.y * p.y) - p.z;
    let grad = move |p: DVec3| DVec3::new(2.0 * k * p.x, 2.0 * k * p.y, -1.0);
    spec(
        shape,
        move |p| capped(side(p), grad(p), z0, z1, p.z).0,
        move |uv| capped_point(uv, z0, z1, |z| (z / k).sqrt()),
    )
    .with_gradient(move |p| capped(side(p), grad(p), z0, z1, p.z).1)
}

#[test]
fn closed_paraboloids() {
    for (z0, z1) in [(0.0f64, 2.0f64), (0.25, 2.0)] {
        for a in PRESETS {
            check(&closed_paraboloid_spec(z0, z1, a), &Config::default());
        }
    }
    assert!(Paraboloid::closed(1.0, 2.0).unwrap().is_closed());
    assert!(!Paraboloid::open(1.0, 2.0).unwrap().is_closed());
}

/// The closed cylinder of radius 0.75, z in [-0.5, 1.25], with its exact implicit function
/// and face gradients (as `closed_cylinders` describes it).
fn closed_cylinder_spec(a: Accuracy) -> Spec<Cylinder> {
    capped_cylinder_spec(0.75, -0.5, 1.25, a)
}

/// The closed cylinder of radius `r`, z in `[z0, z1]`, with its exact implicit function and
/// face gradients.
fn capped_cylinder_spec(r: f64, z0: f64, z1: f64, a: Accuracy) -> Spec<Cylinder> {
    let shape = Cylinder::closed(r as f32, z0 as f32, z1 as f32)
        .unwrap()
        .with_accuracy(a);
    let f = move |p: DVec3| (p.truncate().length() - r).max(z0 - p.z).max(p.z - z1);
    spec(shape, f, move |uv| capped_point(uv, z0, z1, |_| r)).with_gradient(move |p| {
        let side = p.truncate().length() - r;
        capped(
            side,
            DVec3::new(p.x, p.y, 0.0).normalize_or_zero(),
            z0,
            z1,
            p.z,
        )
        .1
    })
}

/// A ray in the plane of the top cap, under a strongly anisotropic transform: the world ray,
/// tilted across the cap by the transform's rounding, hits the cap at t = −4.57e-9 while the
/// local ray, exactly in the cap's plane, hits the side at t = −1.67e-8. Both are right (an
/// in-plane ray meets a planar face along a segment); `transform` accepts it, as it does at
/// `Config::thorough()`'s counts, where the case was found.
#[test]
fn an_in_plane_ray_on_a_cap_under_an_anisotropic_transform_is_excused() {
    use raycast_core::glam::Affine3A;
    use raycast_testkit::{Replay, replay};
    let m = Affine3A::from_cols(
        Vec3A::new(39.656742, -274.43463, -0.24625127),
        Vec3A::new(-0.35507843, -0.05047238, -0.933473),
        Vec3A::new(-0.4535822, -0.06570221, 0.17608798),
        Vec3A::ZERO,
    );
    let case = Replay {
        ray: Ray::new(
            Vec3A::new(0.15086648, 0.0, 1.25),
            Vec3A::new(53984290.0, 0.0, 0.0),
        ),
        range: Interval::ALL,
        extra: Vec3A::X,
        transform: Some(raycast_core::Transform::try_from_affine(m).unwrap()),
    };
    for a in PRESETS {
        let spec = closed_cylinder_spec(a);
        let hit = replay(&spec, &Config::thorough(), Check::Transform, &case);
        assert_eq!(hit, Ok(true), "{a:?}");
    }
}

/// A ray in the plane of the top cap that meets the bowl at the rim, under a transform
/// whose error box, taken back to local space, is 0.04 wide across the rim: the box's
/// centre lies on the cap, its corners off the rim on the bowl, where the bowl's gradient
/// has turned 0.011 rad from its value at the rim. The world normal is the bowl's at the
/// local hit on the rim, which lies in the box: `transform` accepts it.
#[test]
fn a_world_normal_at_a_paraboloids_rim_is_held_at_the_local_hit() {
    use raycast_testkit::{Replay, replay};
    let case = Replay {
        ray: Ray::new(
            Vec3A::from_array(from_bits([0x3f063798, 0xc05db3dc, 0x40000000])),
            Vec3A::Y,
        ),
        range: Interval::POSITIVE,
        extra: Vec3A::X,
        transform: Some(transform_from_bits([
            0x3c88a02f, 0xbd92ce11, 0xbcf566a2, 0xba1dfa41, 0xb9e99cf6, 0x3a3f8da3, 0x3ce1caf1,
            0xbb2134d9, 0x3caded85, 0x420c4dc4, 0x00000000, 0x00000000,
        ])),
    };
    for a in PRESETS {
        let spec = closed_paraboloid_spec(0.0, 2.0, a);
        let hit = replay(&spec, &Config::default(), Check::Transform, &case);
        assert_eq!(hit, Ok(true), "{a:?}");
    }
}

/// A ray from 740 units away that enters the closed cylinder through its top cap at the
/// rim and leaves through the side within the same f32 `t` (8871.427, whose ulp is 1e-3):
/// no exit lies after the entry, and `crossings` lists the entry and the exit at that `t`.
/// `inside` has no point between them to start from and passes the case by.
#[test]
fn a_ray_clipping_a_rim_within_one_ulp_of_t_leaves_at_once() {
    use raycast_core::Crossings;
    use raycast_testkit::{Replay, replay};
    let ray = Ray::new(
        Vec3A::from_array(from_bits([0xc3e5b3c7, 0xbfa94a76, 0x4410db35])),
        Vec3A::from_array(from_bits([0x3d546fe0, 0x00000000, 0xbd854cf5])),
    );
    for a in PRESETS {
        let spec = capped_cylinder_spec(1.5, -1.0, 2.0, a);
        let h = spec.shape.intersect(&ray, Interval::POSITIVE).unwrap();
        let after = Interval::new(raycast_core::next_up(h.t), f32::INFINITY);
        assert!(spec.shape.intersect(&ray, after).is_none(), "{a:?}");
        let mut out = Crossings::new();
        spec.shape
            .crossings(&ray, Interval::new(h.t, h.t), &mut out)
            .unwrap();
        let entering: Vec<bool> = out.iter().map(|x| x.entering).collect();
        assert_eq!(entering, [true, false], "{a:?}");
        let case = Replay {
            ray,
            range: Interval::POSITIVE,
            extra: Vec3A::X,
            transform: None,
        };
        let hit = replay(&spec, &Config::default(), Check::Inside, &case);
        assert_eq!(hit, Ok(false), "{a:?}");
    }
}

/// Rays whose first crossing of an expression sphere lies next to an f32 rounding midpoint
/// of `t`: the march over the range cut at the rounded `t` refines the root to another
/// point of its bracket, within the tolerance, that rounds to the next f32 past the cut.
/// The hit must still be found there (at the range's end); one ray is nearly tangent, one
/// starts on the sphere with a direction of length 2e4.
#[test]
fn an_implicit_hit_next_to_a_rounding_midpoint_survives_the_interval_cut_at_it() {
    use raycast_testkit::{Replay, replay};
    let bounds = Aabb::new(Vec3A::splat(-1.5), Vec3A::splat(1.5));
    let shape = Implicit::from_expr("x^2 + y^2 + z^2 - 1", bounds).unwrap();
    let spec = spec(shape, |p| p.length_squared() - 1.0, unit_from_uv).with_gradient(|p| 2.0 * p);
    let cases = [
        (
            [0xbf80e6e3, 0xbd20cccc, 0x3d44f8fb],
            [0x3ed60f0f, 0x40301ffc, 0xc096b506],
            Interval::POSITIVE,
        ),
        (
            [0xbf41f7b5, 0xbf24aa5e, 0x3de256b6],
            [0x4650c1cb, 0xc639a29f, 0x461fa3c7],
            Interval::ALL,
        ),
    ];
    for (o, d, range) in cases {
        let case = Replay {
            ray: Ray::new(
                Vec3A::from_array(from_bits(o)),
                Vec3A::from_array(from_bits(d)),
            ),
            range,
            extra: Vec3A::X,
            transform: None,
        };
        let hit = replay(&spec, &Config::quick(), Check::Interval, &case);
        assert_eq!(hit, Ok(true), "{:?}", case.ray);
    }
}
