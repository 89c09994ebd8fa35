//! proptest strategies for rays, directions, intervals, transforms and shape parameters.
//!
//! Magnitudes are sampled the way pbrt-v4's tests do, as `10^uniform(lo, hi)` with a
//! random sign, so a few hundred cases cover every binade from `1e-8` to `1e8`; zero, tiny
//! and denormal components are mixed in on purpose because that is where slab tests, edge
//! functions and quadratic solvers break. Shape strategies return plain parameter structs
//! ([`SphereParams`], [`QuadricParams`], [`MeshParams`], triangles as `[Vec3A; 3]`) so the
//! testkit does not depend on the crates it tests; future strategies for CSG trees and
//! particle sets follow the same pattern (a params type with an f64 oracle in
//! [`crate::params`], a strategy here).

use crate::params::{MeshParams, QuadricKind, QuadricParams, SphereParams, Triangle};
use glam::{Affine3A, DMat4, DVec3, DVec4, Quat, Vec3, Vec3A};
use proptest::prelude::*;
use raycast_core::{Aabb, Interval, Ray, Transform};

/// `10^uniform(lo, hi)`.
pub fn arb_magnitude(lo: f32, hi: f32) -> impl Strategy<Value = f32> + Clone {
    (lo..hi).prop_map(|e| 10f32.powf(e))
}

/// `±10^uniform(lo, hi)`.
pub fn arb_signed_magnitude(lo: f32, hi: f32) -> impl Strategy<Value = f32> + Clone {
    (any::<bool>(), arb_magnitude(lo, hi)).prop_map(|(neg, m)| if neg { -m } else { m })
}

/// A positive or negative denormal f32.
pub fn arb_denormal() -> impl Strategy<Value = f32> + Clone {
    (1u32..0x0080_0000, any::<bool>()).prop_map(|(bits, neg)| {
        let v = f32::from_bits(bits);
        if neg { -v } else { v }
    })
}

/// One coordinate: mostly `±10^uniform(-8, 8)`, sometimes `±0`, a denormal, or a small integer.
pub fn arb_coordinate() -> impl Strategy<Value = f32> + Clone {
    prop_oneof![
        12 => arb_signed_magnitude(-8.0, 8.0),
        1 => prop_oneof![Just(0.0f32), Just(-0.0f32)],
        1 => arb_denormal(),
        1 => (-4i32..=4).prop_map(|i| i as f32),
    ]
}

/// A point whose coordinates come from [`arb_coordinate`].
pub fn arb_point() -> impl Strategy<Value = Vec3A> + Clone {
    (arb_coordinate(), arb_coordinate(), arb_coordinate()).prop_map(|(x, y, z)| Vec3A::new(x, y, z))
}

/// A unit vector, uniform on the sphere, with the six axis directions mixed in.
pub fn arb_unit_vec3() -> impl Strategy<Value = Vec3A> + Clone {
    prop_oneof![
        9 => (-1.0f32..=1.0, 0.0f32..std::f32::consts::TAU).prop_map(|(z, phi)| {
            let s = (1.0 - z * z).max(0.0).sqrt();
            Vec3A::new(s * phi.cos(), s * phi.sin(), z).normalize()
        }),
        1 => (0usize..3, any::<bool>()).prop_map(|(axis, neg)| axis_vec(axis, if neg { -1.0 } else { 1.0 })),
    ]
}

fn axis_vec(axis: usize, v: f32) -> Vec3A {
    let mut a = Vec3A::ZERO;
    a[axis] = v;
    a
}

/// A non-zero, finite, generally unnormalised direction: general ones of length
/// `10^uniform(-8, 8)`, per-component wild ones, exactly axis-aligned ones (with `±0`
/// elsewhere), and near-axis ones whose other components are tiny or denormal.
pub fn arb_direction() -> impl Strategy<Value = Vec3A> + Clone {
    prop_oneof![
        4 => (arb_unit_vec3(), arb_magnitude(-8.0, 8.0)).prop_map(|(u, s)| u * s),
        2 => (arb_coordinate(), arb_coordinate(), arb_coordinate())
            .prop_map(|(x, y, z)| Vec3A::new(x, y, z))
            .prop_filter("non-zero direction", |d| *d != Vec3A::ZERO && d.is_finite()),
        1 => (0usize..3, arb_signed_magnitude(-8.0, 8.0), any::<bool>()).prop_map(|(axis, m, neg_zero)| {
            let z = if neg_zero { -0.0 } else { 0.0 };
            let mut d = Vec3A::splat(z);
            d[axis] = m;
            d
        }),
        2 => (0usize..3, arb_signed_magnitude(-8.0, 8.0), arb_tiny(), arb_tiny()).prop_map(|(axis, m, a, b)| {
            let mut d = Vec3A::new(a, a, a);
            d[(axis + 1) % 3] = a * m.abs().min(1.0);
            d[(axis + 2) % 3] = b;
            d[axis] = m;
            d
        }),
    ]
}

/// A tiny value: `±10^uniform(-30, -6)` or a denormal.
fn arb_tiny() -> impl Strategy<Value = f32> + Clone {
    prop_oneof![3 => arb_signed_magnitude(-30.0, -6.0), 1 => arb_denormal()]
}

/// A valid ray: origin from [`arb_point`], direction from [`arb_direction`].
pub fn arb_ray() -> impl Strategy<Value = Ray> + Clone {
    (arb_point(), arb_direction()).prop_map(|(o, d)| Ray::new(o, d))
}

/// An invalid ray: a NaN or infinite component in the origin or direction, or a zero
/// direction. Every query must miss it.
pub fn arb_invalid_ray() -> impl Strategy<Value = Ray> + Clone {
    let bad = prop_oneof![Just(f32::NAN), Just(f32::INFINITY), Just(f32::NEG_INFINITY)];
    prop_oneof![
        (arb_point(), arb_direction(), 0usize..6, bad).prop_map(|(o, d, slot, v)| {
            let (mut o, mut d) = (o, d);
            if slot < 3 {
                o[slot] = v
            } else {
                d[slot - 3] = v
            }
            Ray::new(o, d)
        }),
        (arb_point(), any::<[bool; 3]>()).prop_map(|(o, neg)| {
            let z = |n: bool| if n { -0.0 } else { 0.0 };
            Ray::new(o, Vec3A::new(z(neg[0]), z(neg[1]), z(neg[2])))
        }),
    ]
}

/// A ray parameter interval: `[0, inf]`, `[-inf, inf]`, finite ones over `10^±8`, half-open
/// ones, single points `[a, a]`, empty ones and ones with a NaN end.
pub fn arb_interval() -> impl Strategy<Value = Interval> + Clone {
    let m = || arb_signed_magnitude(-8.0, 8.0);
    prop_oneof![
        4 => Just(Interval::POSITIVE),
        1 => Just(Interval::ALL),
        3 => (m(), m()).prop_map(|(a, b)| Interval::new(a.min(b), a.max(b))),
        2 => arb_magnitude(-8.0, 8.0).prop_map(Interval::up_to),
        1 => m().prop_map(|a| Interval::new(a, f32::INFINITY)),
        1 => m().prop_map(|a| Interval::new(a, a)),
        1 => (m(), m()).prop_map(|(a, b)| Interval::new(a.max(b), a.min(b) - a.abs().max(b.abs()))),
        1 => m().prop_map(|a| Interval::new(f32::NAN, a)),
    ]
}

/// An affine transform: a rotation about a random axis, a non-uniform scale of
/// `10^uniform(-4, 4)` per axis (sometimes a reflection), and a translation with components
/// `±10^uniform(-8, 8)` or zero.
pub fn arb_transform() -> impl Strategy<Value = Transform> + Clone {
    let scale =
        (any::<u8>(), arb_magnitude(-4.0, 4.0)).prop_map(|(r, s)| if r < 16 { -s } else { s });
    let shift = prop_oneof![1 => Just(0.0f32), 4 => arb_signed_magnitude(-8.0, 8.0)];
    rotated_scaled_shifted(scale, shift)
}

/// A random rotation, then per-axis scales drawn from `scale` and a translation drawn from
/// `shift` (scale, then rotate, then translate), kept when invertible.
fn rotated_scaled_shifted(
    scale: impl Strategy<Value = f32> + Clone,
    shift: impl Strategy<Value = f32> + Clone,
) -> impl Strategy<Value = Transform> + Clone {
    (
        arb_unit_vec3(),
        -180.0f32..180.0,
        (scale.clone(), scale.clone(), scale),
        (shift.clone(), shift.clone(), shift),
    )
        .prop_filter_map(
            "invertible transform",
            |(axis, deg, (sx, sy, sz), (tx, ty, tz))| {
                let rot = Quat::from_axis_angle(axis.into(), deg.to_radians());
                let m = Affine3A::from_scale_rotation_translation(
                    Vec3::new(sx, sy, sz),
                    rot,
                    Vec3::new(tx, ty, tz),
                );
                Transform::try_from_affine(m).ok()
            },
        )
}

/// A milder [`arb_transform`]: scales in `10^uniform(-max_log_scale, max_log_scale)`
/// (`max_log_scale > 0`) and translations up to `10^max_log_shift`, for checks that need a
/// well-conditioned matrix.
pub fn arb_transform_within(
    max_log_scale: f32,
    max_log_shift: f32,
) -> impl Strategy<Value = Transform> + Clone {
    let scale = arb_magnitude(-max_log_scale, max_log_scale);
    let shift = prop_oneof![1 => Just(0.0f32), 4 => arb_signed_magnitude(-8.0, max_log_shift)];
    rotated_scaled_shifted(scale, shift)
}

/// A sphere of radius `10^uniform(-4, 4)` centred within `10^3` radii of the origin
/// (per axis: zero or `±radius·10^uniform(-3, 3)`), so that f32 can still resolve it.
pub fn arb_sphere() -> impl Strategy<Value = SphereParams> + Clone {
    let c = prop_oneof![1 => Just(0.0f32), 3 => arb_signed_magnitude(-3.0, 3.0)];
    (arb_magnitude(-4.0, 4.0), c.clone(), c.clone(), c).prop_map(|(radius, x, y, z)| SphereParams {
        center: Vec3A::new(x, y, z) * radius,
        radius,
    })
}

/// A quadric `pᵀQp = 0` clipped to a box: an ellipsoid, hyperboloid of one or two sheets,
/// cone, cylinder or paraboloid with random semi-axes `10^uniform(-1, 1)`, moved by a random
/// rotation and translation and scaled by `10^uniform(-2, 2)`; `Q` is computed in f64 as
/// `A⁻ᵀ Q₀ A⁻¹` and rounded to f32 (the rounded matrix is the shape under test).
pub fn arb_quadric() -> impl Strategy<Value = QuadricParams> + Clone {
    let kind = prop_oneof![
        Just(QuadricKind::Ellipsoid),
        Just(QuadricKind::Hyperboloid1),
        Just(QuadricKind::Hyperboloid2),
        Just(QuadricKind::Cone),
        Just(QuadricKind::Cylinder),
        Just(QuadricKind::Paraboloid),
    ];
    let axes = (
        arb_magnitude(-1.0, 1.0),
        arb_magnitude(-1.0, 1.0),
        arb_magnitude(-1.0, 1.0),
    );
    let shift = prop_oneof![1 => Just(0.0f32), 2 => arb_signed_magnitude(-2.0, 2.0)];
    (
        kind,
        axes,
        arb_unit_vec3(),
        -180.0f32..180.0,
        arb_magnitude(-2.0, 2.0),
        (shift.clone(), shift.clone(), shift),
    )
        .prop_map(|(kind, (a, b, c), axis, deg, s, (tx, ty, tz))| {
            let (a, b, c) = (f64::from(a), f64::from(b), f64::from(c));
            let q0 = match kind {
                QuadricKind::Ellipsoid => DMat4::from_diagonal(DVec4::new(
                    1.0 / (a * a),
                    1.0 / (b * b),
                    1.0 / (c * c),
                    -1.0,
                )),
                QuadricKind::Hyperboloid1 => DMat4::from_diagonal(DVec4::new(
                    1.0 / (a * a),
                    1.0 / (b * b),
                    -1.0 / (c * c),
                    -1.0,
                )),
                QuadricKind::Hyperboloid2 => DMat4::from_diagonal(DVec4::new(
                    1.0 / (a * a),
                    1.0 / (b * b),
                    -1.0 / (c * c),
                    1.0,
                )),
                QuadricKind::Cone => DMat4::from_diagonal(DVec4::new(
                    1.0 / (a * a),
                    1.0 / (b * b),
                    -1.0 / (c * c),
                    0.0,
                )),
                QuadricKind::Cylinder => {
                    DMat4::from_diagonal(DVec4::new(1.0 / (a * a), 1.0 / (b * b), 0.0, -1.0))
                }
                QuadricKind::Paraboloid => {
                    let mut m =
                        DMat4::from_diagonal(DVec4::new(1.0 / (a * a), 1.0 / (b * b), 0.0, 0.0));
                    m.z_axis.w = -0.5;
                    m.w_axis.z = -0.5;
                    m
                }
            };
            // Canonical clip box: 2 semi-axes each way (4 for the unbounded directions).
            let ext = DVec3::new(2.0 * a, 2.0 * b, 2.0 * c.max(a.min(b)));
            let s = f64::from(s);
            let rot = glam::DQuat::from_axis_angle(
                DVec3::from(Vec3::from(axis)),
                f64::from(deg).to_radians(),
            );
            let shift = DVec3::new(tx.into(), ty.into(), tz.into()) * s;
            let fwd = DMat4::from_scale_rotation_translation(DVec3::splat(s), rot, shift);
            let inv = fwd.inverse();
            let q = inv.transpose() * q0 * inv;
            let rows = q.transpose().to_cols_array().map(|v| v as f32);
            // Symmetrise after rounding (the f64 product is symmetric up to rounding).
            let mut sym = rows;
            for i in 0..4 {
                for j in 0..i {
                    sym[4 * j + i] = sym[4 * i + j];
                }
            }
            let corners = [-1.0, 1.0];
            let mut bounds = Aabb::EMPTY;
            for x in corners {
                for y in corners {
                    for z in corners {
                        let p = fwd.transform_point3(ext * DVec3::new(x, y, z));
                        bounds = bounds.grow(p.as_vec3().into());
                    }
                }
            }
            QuadricParams {
                kind,
                rows: sym,
                bounds,
            }
        })
}

/// A triangle: a general one, a sliver (third vertex within `1e-6` of the opposite edge's
/// length from it), or a needle (two vertices within `1e-6` of the size); placed at
/// `±10^uniform(-8, 8)` per axis with a size of `10^uniform(-4, 0)` of that distance
/// (or of `10^uniform(-4, 4)` at the origin). Never exactly degenerate: see
/// [`arb_degenerate_triangle`].
pub fn arb_triangle() -> impl Strategy<Value = Triangle> + Clone {
    let place = (
        prop_oneof![1 => Just(Vec3A::ZERO), 3 => arb_point()],
        arb_magnitude(-4.0, 0.0),
        arb_magnitude(-4.0, 4.0),
    )
        .prop_map(|(c, rel, abs)| {
            let size = if c == Vec3A::ZERO {
                abs
            } else {
                c.abs().max_element() * rel
            };
            (c, size)
        });
    let unit =
        || (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0).prop_map(|(x, y, z)| Vec3A::new(x, y, z));
    (
        place,
        0u8..4,
        unit(),
        unit(),
        unit(),
        0.05f32..0.95,
        arb_magnitude(-6.0, -3.0),
    )
        .prop_map(|((c, size), kind, a, b, e, s, thin)| {
            let p0 = c + a * size;
            let p1 = c + b * size;
            let p2 = match kind {
                // Sliver: almost on the edge p0–p1.
                0 => p0.lerp(p1, s) + e.normalize_or(Vec3A::Z) * (thin * size),
                // Needle: p1 and p2 almost coincide.
                1 => p1 + e.normalize_or(Vec3A::Z) * (thin * size),
                _ => c + e * size,
            };
            [p0, p1, p2]
        })
        .prop_filter("non-degenerate triangle", |t| {
            let [p0, p1, p2] = t.map(|p| p.as_dvec3());
            (p1 - p0).cross(p2 - p0).length_squared() > 0.0 && t.iter().all(|p| p.is_finite())
        })
}

/// An exactly degenerate triangle: repeated vertices or collinear ones (zero area).
pub fn arb_degenerate_triangle() -> impl Strategy<Value = Triangle> + Clone {
    (arb_point(), arb_point(), 0u8..4).prop_map(|(a, b, k)| match k {
        0 => [a, a, a],
        1 => [a, a, b],
        2 => [a, b, b],
        // Collinear: doubling is exact, so a, 2a, 4a lie on one line through the origin.
        _ => [a, a * 2.0, a * 4.0],
    })
}

/// A mesh of at most about `n` triangles: closed ones (a subdivided octahedron whose
/// vertices are pushed radially by `±30%`, star-shaped and hence free of self-intersections)
/// and open ones (the same with a cap of triangles removed, or a random height field),
/// at scale `10^uniform(-4, 4)` and offset up to `10^3` of that scale.
pub fn arb_mesh(n: usize) -> impl Strategy<Value = MeshParams> + Clone {
    let levels = (0..6)
        .take_while(|k| 8usize << (2 * k) <= n.max(8))
        .count()
        .max(1);
    let shift = prop_oneof![1 => Just(0.0f32), 2 => arb_signed_magnitude(-1.0, 3.0)];
    (
        0u8..3,
        0..levels,
        any::<u64>(),
        arb_magnitude(-4.0, 4.0),
        (shift.clone(), shift.clone(), shift),
        2usize..=((n as f64 / 2.0).sqrt().max(2.0) as usize),
    )
        .prop_map(|(kind, level, seed, scale, (x, y, z), grid)| {
            let offset = Vec3A::new(x, y, z) * scale;
            match kind {
                0 | 1 => {
                    let mut m = MeshParams::star_sphere(level as u32, seed, 0.3);
                    if kind == 1 {
                        m.remove_cap(0.5);
                    }
                    m.place(scale, offset)
                }
                _ => MeshParams::height_field(grid, seed).place(scale, offset),
            }
        })
}

/// `n` deterministic samples of a strategy (seeded from `seed`): fixed shape instances for
/// suites that run a check per instance.
#[must_use]
pub fn samples<S: Strategy>(strategy: &S, n: usize, seed: u64) -> Vec<S::Value> {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
    let mut bytes = [0u8; 32];
    bytes[..8].copy_from_slice(&seed.to_le_bytes());
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &bytes);
    let mut runner = TestRunner::new_with_rng(Config::default(), rng);
    (0..n)
        .filter_map(|_| strategy.new_tree(&mut runner).ok().map(|t| t.current()))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::test_runner::TestRunner;

    fn draw<S: Strategy>(s: S, n: usize) -> Vec<S::Value> {
        samples(&s, n, 7)
    }

    #[test]
    fn rays_are_valid_and_cover_the_extremes() {
        let rays = draw(arb_ray(), 2000);
        assert!(rays.iter().all(Ray::is_valid));
        let comps = || {
            rays.iter()
                .flat_map(|r| [r.origin, r.dir])
                .flat_map(|v| v.to_array())
        };
        assert!(comps().any(|c| c.abs() > 1e7) && comps().any(|c| c != 0.0 && c.abs() < 1e-7));
        assert!(comps().any(|c| c != 0.0 && !c.is_normal()), "no denormals");
        assert!(comps().any(|c| c == 0.0 && c.is_sign_negative()), "no -0");
        assert!(rays.iter().any(|r| r.origin.x < 0.0) && rays.iter().any(|r| r.dir.y < 0.0));
        // Axis-aligned and unnormalised directions both occur.
        assert!(
            rays.iter()
                .any(|r| r.dir.to_array().iter().filter(|c| **c == 0.0).count() == 2)
        );
        assert!(rays.iter().any(|r| (r.dir.length() - 1.0).abs() > 0.5));
    }

    #[test]
    fn invalid_rays_are_invalid() {
        assert!(draw(arb_invalid_ray(), 500).iter().all(|r| !r.is_valid()));
    }

    #[test]
    fn unit_vectors_are_unit() {
        assert!(
            draw(arb_unit_vec3(), 500)
                .iter()
                .all(|v| (v.length() - 1.0).abs() < 1e-6)
        );
    }

    #[test]
    fn intervals_include_empty_and_positive() {
        let v = draw(arb_interval(), 500);
        assert!(v.iter().any(Interval::is_empty) && v.contains(&Interval::POSITIVE));
        assert!(v.iter().any(|i| i.min == i.max));
    }

    #[test]
    fn transforms_are_invertible_and_wide() {
        let v = draw(arb_transform(), 300);
        let p = Vec3A::new(0.3, -0.7, 0.2);
        for t in &v {
            let back = t.inverse().point(t.point(p));
            assert!(back.is_finite());
        }
        let det = |t: &Transform| t.matrix().matrix3.determinant().abs();
        assert!(v.iter().any(|t| det(t) > 1e6) && v.iter().any(|t| det(t) < 1e-6));
        assert!(
            v.iter().any(|t| t.matrix().matrix3.determinant() < 0.0),
            "no reflections"
        );
    }

    #[test]
    fn triangles_are_non_degenerate_and_include_slivers() {
        let v = draw(arb_triangle(), 1000);
        let ratio = |t: &Triangle| {
            let [a, b, c] = t.map(|p| p.as_dvec3());
            let area2 = (b - a).cross(c - a).length();
            let longest = (b - a).length().max((c - b).length()).max((a - c).length());
            area2 / (longest * longest)
        };
        assert!(v.iter().all(|t| ratio(t) > 0.0));
        assert!(v.iter().any(|t| ratio(t) < 1e-5), "no slivers");
        for t in draw(arb_degenerate_triangle(), 200) {
            let [a, b, c] = t.map(|p| p.as_dvec3());
            assert_eq!((b - a).cross(c - a), DVec3::ZERO, "{t:?}");
        }
    }

    #[test]
    fn meshes_are_valid_and_both_kinds_occur() {
        let v = draw(arb_mesh(200), 60);
        assert!(v.iter().any(|m| m.closed) && v.iter().any(|m| !m.closed));
        for m in &v {
            assert!(m.indices.len() <= 200 && !m.indices.is_empty());
            assert_eq!(
                m.closed,
                m.edges_are_shared_twice(),
                "flag disagrees with topology"
            );
            assert!(
                m.indices
                    .iter()
                    .flatten()
                    .all(|i| (*i as usize) < m.positions.len())
            );
        }
    }

    #[test]
    fn quadrics_are_symmetric_and_hold_their_surface() {
        let mut runner = TestRunner::deterministic();
        for _ in 0..100 {
            let q = arb_quadric().new_tree(&mut runner).unwrap().current();
            for i in 0..4 {
                for j in 0..4 {
                    assert_eq!(q.rows[4 * i + j], q.rows[4 * j + i]);
                }
            }
            assert!(!q.bounds.is_empty() && q.bounds.is_finite());
        }
    }

    #[test]
    fn spheres_stay_resolvable() {
        for s in draw(arb_sphere(), 500) {
            assert!(s.radius > 0.0 && s.center.abs().max_element() <= 1.01e3 * s.radius);
        }
    }
    use proptest::strategy::ValueTree;
}
