//! Sampling: the warps from the unit square that every light-transport crate shares
//! (pbrt-v4 §A.5: uniform sphere and cone, Shirley–Chiu concentric disk, Malley's cosine
//! hemisphere, uniform triangle), an orthonormal [`Frame`] around a normal (Duff et al.
//! 2017, "Building an Orthonormal Basis, Revisited"), and the interface shapes implement to
//! be area lights, [`SampleShape`], after pbrt-v4's `Shape::Sample`/`Shape::PDF` (§6.1):
//! a point chosen by area, or by solid angle as seen from a reference point, with the
//! density of that choice in the same measure.
//!
//! Densities are per unit area (`*_area`) or per unit solid angle at the reference point
//! (`*_solid_angle`); the two are related by `p_ω = p_A · d² / |cos θ_l|`, `d` the distance
//! and `θ_l` the angle between the light's normal and the direction back to the reference.

use crate::Transformed;
use crate::lanes::{Lanes, V3};
use glam::{Vec2, Vec3A};
use std::f32::consts::{FRAC_PI_2, FRAC_PI_4, PI};

/// A point on the unit sphere, uniform by area (pbrt-v4 §A.5.2); density `1 / 4π`.
#[inline]
#[must_use]
pub fn uniform_sphere(u: Vec2) -> Vec3A {
    let z = 1.0 - 2.0 * u.x;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let (s, c) = sin_cos_turn(u.y);
    Vec3A::new(r * c, r * s, z)
}

/// A direction in the cone of half-angle `acos(cos_max)` around +z, uniform in solid angle;
/// density `1 / (2π(1 − cos_max))`.
#[inline]
#[must_use]
pub fn uniform_cone(u: Vec2, cos_max: f32) -> Vec3A {
    let cos = 1.0 - u.x * (1.0 - cos_max);
    let sin = (1.0 - cos * cos).max(0.0).sqrt();
    let (s, c) = sin_cos_turn(u.y);
    Vec3A::new(sin * c, sin * s, cos)
}

/// `(sin 2πu, cos 2πu)`: the sine and cosine of `u ≥ 0` turns, as sampling draws azimuths
/// (`u ∈ [0, 1)`). The quadrant is `⌊4u⌋` and the place in it `4u − ⌊4u⌋`, both exact for
/// `u ≥ 0` (not below: shift a negative `u` by whole or half turns first); within the
/// quadrant the octant polynomials ([`sin_cos_octants`]) of the angle to the nearer axis,
/// swapped past the middle. No call and no general argument reduction, within 3 ulp of
/// the true values on `[0, 1]` (a test holds it against f64).
#[inline]
#[must_use]
pub fn sin_cos_turn(u: f32) -> (f32, f32) {
    let (s, c) = sin_cos_turns(Lanes::<1>([u]));
    (s.0[0], c.0[0])
}

/// [`sin_cos_turn`] of each lane.
#[inline(always)]
#[must_use]
pub fn sin_cos_turns<const N: usize>(u: Lanes<N>) -> (Lanes<N>, Lanes<N>) {
    let x = 4.0 * u;
    // ⌊·⌋ of values ≥ 0 by truncation (`cvttps2dq` on any x86-64, where `floor` needs
    // SSE4.1 or a call).
    let q = x.trunc_nonnegative();
    // The place within the quadrant, in [0, 1), and the quadrant, 0 to 3.
    let r = x - q;
    let q = q - 4.0 * (0.25 * q).trunc_nonnegative();
    let near = r.le(0.5);
    let (s0, c0) = sin_cos_octants(Lanes::select(near, r, 1.0 - r) * FRAC_PI_2);
    // Past the quadrant's middle the angle is π/2 less the one taken.
    let (s, c) = (Lanes::select(near, s0, c0), Lanes::select(near, c0, s0));
    // Turned by q quarter turns: (s, c), (c, −s), (−s, −c), (−c, s).
    let odd = q.eq(1.0) | q.eq(3.0);
    let (s, c) = (Lanes::select(odd, c, s), Lanes::select(odd, s, c));
    (
        Lanes::select(q.ge(2.0), -s, s),
        Lanes::select(q.eq(1.0) | q.eq(2.0), -c, c),
    )
}

/// `(sin x, cos x)` by [`sin_cos_octants`] in one lane, for the tests.
#[cfg(test)]
pub(crate) fn tests_sin_cos_octant(x: f32) -> (f32, f32) {
    let (s, c) = sin_cos_octants(Lanes::<1>([x]));
    (s.0[0], c.0[0])
}

/// `(sin x, cos x)` of each lane, for `|x| ≤ π/4`, by Cephes' minimax polynomials (Moshier
/// 1989, `sinf.c` and `cosf.c`: degree 7 and 8), within 2 ulp there; no argument reduction,
/// so no call and no branch, where a general `sin_cos` reduces arguments of any size.
#[inline(always)]
fn sin_cos_octants<const N: usize>(x: Lanes<N>) -> (Lanes<N>, Lanes<N>) {
    let z = x * x;
    let sin = ((-1.951_529_6e-4 * z + 8.332_161e-3) * z - 1.666_665_5e-1) * z * x + x;
    let cos = ((2.443_315_7e-5 * z - 1.388_731_6e-3) * z + 4.166_664_6e-2) * z * z - 0.5 * z + 1.0;
    (sin, cos)
}

/// A point on the unit disk, uniform by area, by Shirley and Chiu's concentric map (pbrt-v4
/// §A.5.1), which keeps strata compact. Its angle is `π/4·(y/x)` or `π/2 − π/4·(x/y)`,
/// within an octant of an axis, so Cephes' octant polynomials (`sin_cos_octants`) give its sine and cosine.
#[inline]
#[must_use]
pub fn concentric_disk(u: Vec2) -> Vec2 {
    let (r, dir) = concentric_polar(u);
    r * dir
}

/// [`concentric_disk`] as `(r, ω)`: the point is `r·ω`, `|r|` its radius (the larger of
/// `|2u − 1|`'s coordinates), `ω` a unit vector.
#[inline]
fn concentric_polar(u: Vec2) -> (f32, Vec2) {
    let (r, x, y) = concentric_polars(Lanes::<1>([u.x]), Lanes([u.y]));
    (r.0[0], Vec2::new(x.0[0], y.0[0]))
}

/// [`concentric_polar`] of each lane, as `(r, ω_x, ω_y)`; branch-free: each lane takes the
/// octant polynomial of its own axis.
#[inline(always)]
fn concentric_polars<const N: usize>(ux: Lanes<N>, uy: Lanes<N>) -> (Lanes<N>, Lanes<N>, Lanes<N>) {
    let (ox, oy) = (2.0 * ux - 1.0, 2.0 * uy - 1.0);
    let centre = ox.eq(0.0) & oy.eq(0.0);
    // Within π/4 of the x axis the angle is π/4·(y/x); else π/2 − π/4·(x/y), whose sine and
    // cosine are the cosine and sine of π/4·(x/y).
    let x_axis = ox.abs().gt(oy.abs());
    let (num, den) = (Lanes::select(x_axis, oy, ox), Lanes::select(x_axis, ox, oy));
    let (s, c) = sin_cos_octants(FRAC_PI_4 * (num / den));
    let r = Lanes::select(x_axis, ox, oy);
    let (wx, wy) = (Lanes::select(x_axis, c, s), Lanes::select(x_axis, s, c));
    (
        Lanes::select(centre, 0.0.into(), r),
        Lanes::select(centre, 1.0.into(), wx),
        Lanes::select(centre, 0.0.into(), wy),
    )
}

/// A direction on the +z hemisphere with density `cos θ / π` (Malley's method: the disk
/// sample lifted onto the hemisphere). The height `√(1 − r²)` comes from the disk radius
/// alone, so its root runs alongside the angle's division and polynomial rather than after
/// them (a path's bounces are one chain of dependent operations).
#[inline]
#[must_use]
pub fn cosine_hemisphere(u: Vec2) -> Vec3A {
    cosine_hemispheres(Lanes::<1>([u.x]), Lanes([u.y])).get(0)
}

/// [`cosine_hemisphere`] of each lane of `(u_x, u_y)`.
#[inline(always)]
#[must_use]
pub fn cosine_hemispheres<const N: usize>(ux: Lanes<N>, uy: Lanes<N>) -> V3<N> {
    let (r, wx, wy) = concentric_polars(ux, uy);
    let z = (1.0 - r * r).max(0.0).sqrt();
    V3::new(r * wx, r * wy, z)
}

/// Barycentric coordinates `(b0, b1)` of a point uniform by area on a triangle (the
/// square-root map of pbrt-v4 §6.5.4); the third is `1 − b0 − b1`.
#[inline]
#[must_use]
pub fn uniform_triangle(u: Vec2) -> Vec2 {
    let s = u.x.sqrt();
    Vec2::new(1.0 - s, u.y * s)
}

/// The power heuristic with β = 2 (Veach 1997, §9.2.4) for a sample drawn from the strategy
/// of density `f` combined with one of density `g`.
#[inline]
#[must_use]
pub fn power_heuristic(f: f32, g: f32) -> f32 {
    power_heuristics(Lanes::<1>([f]), Lanes([g])).0[0]
}

/// [`power_heuristic`] of each lane.
#[inline(always)]
#[must_use]
pub fn power_heuristics<const N: usize>(f: Lanes<N>, g: Lanes<N>) -> Lanes<N> {
    let (f2, g2) = (f * f, g * g);
    let sum = f2 + g2;
    let w = Lanes::select(sum.gt(0.0), f2 / sum, 0.0.into());
    Lanes::select(f2.eq(f32::INFINITY), 1.0.into(), w)
}

/// The density of [`uniform_sphere`].
pub const UNIFORM_SPHERE_PDF: f32 = 1.0 / (4.0 * PI);

/// An orthonormal basis whose `z` is a given unit vector.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// First tangent.
    pub x: Vec3A,
    /// Second tangent.
    pub y: Vec3A,
    /// The normal.
    pub z: Vec3A,
}

impl Frame {
    /// The frame around unit `n`, branch-free and continuous except across `n.z = 0` (Duff et
    /// al. 2017, listing 3).
    #[inline]
    #[must_use]
    pub fn from_z(n: Vec3A) -> Self {
        let f = Frames::<1>::from_z(n.into());
        Self {
            x: f.x.into(),
            y: f.y.into(),
            z: n,
        }
    }

    /// World direction of local `v`.
    #[inline]
    #[must_use]
    pub fn to_world(&self, v: Vec3A) -> Vec3A {
        self.x * v.x + self.y * v.y + self.z * v.z
    }

    /// Local coordinates of world `v`.
    #[inline]
    #[must_use]
    pub fn to_local(&self, v: Vec3A) -> Vec3A {
        Vec3A::new(v.dot(self.x), v.dot(self.y), v.dot(self.z))
    }
}

/// [`Frame`]s of `N` lanes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frames<const N: usize> {
    /// First tangents.
    pub x: V3<N>,
    /// Second tangents.
    pub y: V3<N>,
    /// The normals.
    pub z: V3<N>,
}

impl<const N: usize> Frames<N> {
    /// [`Frame::from_z`] of each lane.
    #[inline(always)]
    #[must_use]
    pub fn from_z(n: V3<N>) -> Self {
        let sign = Lanes::splat(1.0).copysign(n.z);
        let a = -1.0 / (sign + n.z);
        let b = n.x * n.y * a;
        Self {
            x: V3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
            y: V3::new(b, sign + n.y * n.y * a, -n.y),
            z: n,
        }
    }

    /// [`Frame::to_world`] of each lane.
    #[inline(always)]
    #[must_use]
    pub fn to_world(&self, v: V3<N>) -> V3<N> {
        self.x.scale(v.x) + self.y.scale(v.y) + self.z.scale(v.z)
    }

    /// [`Frame::to_local`] of each lane.
    #[inline(always)]
    #[must_use]
    pub fn to_local(&self, v: V3<N>) -> V3<N> {
        V3::new(v.dot(self.x), v.dot(self.y), v.dot(self.z))
    }
}

/// A point chosen on a shape: where, its unit outward (geometric) normal, and the density of
/// the choice (per area or per solid angle, as the method that returned it says).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShapeSample {
    /// The point.
    pub p: Vec3A,
    /// Unit geometric normal at `p`, the same way the shape's hits report it.
    pub n: Vec3A,
    /// Density of choosing `p`.
    pub pdf: f32,
}

/// Converts a density per area at `p` (normal `n`) into one per solid angle at `reference`;
/// zero when the direction grazes the surface or the points coincide.
#[inline]
#[must_use]
pub fn area_to_solid_angle(pdf_area: f32, reference: Vec3A, p: Vec3A, n: Vec3A) -> f32 {
    let to = p - reference;
    let d2 = to.length_squared();
    let dot = n.dot(to).abs();
    if !(d2 > 0.0 && dot > 0.0) {
        return 0.0;
    }
    // d² / cos θ with 1 / cos θ = d / |n·(p − r)|: one root and one division, and no
    // intermediate larger than the result.
    pdf_area * d2 * (d2.sqrt() / dot)
}

/// A surface that can be sampled: what an area light needs of its shape (pbrt-v4 §6.1,
/// `Shape::Sample` and `Shape::PDF`). Samples come from `u` in `[0, 1)²`; every method returning
/// a sample has a `pdf_*` counterpart giving the same density for a point found otherwise
/// (by a ray hitting the shape), which multiple importance sampling needs.
pub trait SampleShape {
    /// Surface area.
    fn area(&self) -> f32;

    /// A point by area; [`ShapeSample::pdf`] is per unit area. `None` when the shape cannot
    /// be sampled (zero area).
    fn sample_area(&self, u: Vec2) -> Option<ShapeSample>;

    /// The density per area with which [`SampleShape::sample_area`] picks the surface point
    /// `p` of normal `n`.
    fn pdf_area(&self, p: Vec3A, n: Vec3A) -> f32;

    /// A point as seen from `reference`; [`ShapeSample::pdf`] is per unit solid angle at
    /// `reference`. The default converts [`SampleShape::sample_area`]; shapes with a better
    /// strategy (a sphere's cone of directions) override this and
    /// [`SampleShape::pdf_solid_angle`] together.
    fn sample_solid_angle(&self, reference: Vec3A, u: Vec2) -> Option<ShapeSample> {
        let s = self.sample_area(u)?;
        let pdf = area_to_solid_angle(s.pdf, reference, s.p, s.n);
        (pdf > 0.0 && pdf.is_finite()).then_some(ShapeSample { pdf, ..s })
    }

    /// The density per solid angle at `reference` with which
    /// [`SampleShape::sample_solid_angle`] picks the surface point `p` of normal `n`.
    fn pdf_solid_angle(&self, reference: Vec3A, p: Vec3A, n: Vec3A) -> f32 {
        area_to_solid_angle(self.pdf_area(p, n), reference, p, n)
    }
}

impl<S: SampleShape + ?Sized> SampleShape for std::sync::Arc<S> {
    fn area(&self) -> f32 {
        (**self).area()
    }
    fn sample_area(&self, u: Vec2) -> Option<ShapeSample> {
        (**self).sample_area(u)
    }
    fn pdf_area(&self, p: Vec3A, n: Vec3A) -> f32 {
        (**self).pdf_area(p, n)
    }
    fn sample_solid_angle(&self, reference: Vec3A, u: Vec2) -> Option<ShapeSample> {
        (**self).sample_solid_angle(reference, u)
    }
    fn pdf_solid_angle(&self, reference: Vec3A, p: Vec3A, n: Vec3A) -> f32 {
        (**self).pdf_solid_angle(reference, p, n)
    }
}

impl<S: SampleShape> Transformed<S> {
    /// How much the transform stretches area at a local surface point of unit normal `n`:
    /// `dA_world = |det M| · |M⁻ᵀ n| · dA_local` (Nanson's formula).
    #[inline]
    fn area_scale(&self, n_local: Vec3A) -> f32 {
        let m = self.transform.matrix().matrix3;
        m.determinant().abs() * self.transform.normal(n_local).length()
    }
}

/// A placed shape samples in its local frame and maps the point out; the density per area is
/// divided by the local stretch of area, so it stays exact under any affine map (a sphere
/// scaled into an ellipsoid is no longer sampled uniformly, but with a known density).
impl<S: SampleShape> SampleShape for Transformed<S> {
    fn area(&self) -> f32 {
        // Exact for similarity transforms; otherwise the area of the local shape scaled by
        // the stretch at its +z normal, an estimate used only to weigh lights.
        self.shape.area() * self.area_scale(Vec3A::Z)
    }

    fn sample_area(&self, u: Vec2) -> Option<ShapeSample> {
        let s = self.shape.sample_area(u)?;
        let scale = self.area_scale(s.n);
        let n = self.transform.normal(s.n).try_normalize()?;
        let pdf = s.pdf / scale;
        (pdf.is_finite() && pdf > 0.0).then_some(ShapeSample {
            p: self.transform.point(s.p),
            n,
            pdf,
        })
    }

    fn pdf_area(&self, p: Vec3A, n: Vec3A) -> f32 {
        let inv = self.transform.inverse();
        let n_local = inv.normal(n).normalize_or_zero();
        self.shape.pdf_area(inv.point(p), n_local) / self.area_scale(n_local)
    }
}

/// SplitMix64's finaliser (Steele, Lea and Flood, "Fast splittable pseudorandom number
/// generators", OOPSLA 2014): a bijective 64-bit mix, so nearby inputs give unrelated
/// outputs. The one hash behind every seeded stream and deterministic jitter here.
#[inline]
#[must_use]
pub const fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The `i`-th output of SplitMix64 seeded with 0: [`mix64`] of `i` steps of the golden
/// ratio increment, a well-spread 64-bit hash of an index.
#[inline]
#[must_use]
pub const fn splitmix64(i: u64) -> u64 {
    mix64(i.wrapping_add(0x9e37_79b9_7f4a_7c15))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f32::consts::TAU;

    #[test]
    fn sin_cos_octant_is_within_two_ulps_of_f64() {
        let sin_cos_octant = tests_sin_cos_octant;
        let n = 200_000;
        for i in -n..=n {
            let x = FRAC_PI_4 * i as f32 / n as f32;
            let (s, c) = sin_cos_octant(x);
            let (ws, wc) = f64::from(x).sin_cos();
            // One ulp of the value, or of 2⁻²⁴ near zero (where the sine is x itself).
            let ulp = |w: f64| w.abs().max(1.0 / 16_777_216.0) * f64::from(f32::EPSILON);
            assert!(
                (f64::from(s) - ws).abs() <= 2.0 * ulp(ws),
                "sin {x}: {s} vs {ws}"
            );
            assert!(
                (f64::from(c) - wc).abs() <= 2.0 * ulp(wc),
                "cos {x}: {c} vs {wc}"
            );
        }
        assert_eq!(sin_cos_octant(0.0), (0.0, 1.0));
    }

    #[test]
    fn sin_cos_turn_is_within_three_ulps_of_f64() {
        let n = 400_000;
        for i in 0..=n + n / 4 {
            let u = i as f32 / n as f32;
            let (s, c) = sin_cos_turn(u);
            let (ws, wc) = (std::f64::consts::TAU * f64::from(u)).sin_cos();
            let ulp = |w: f64| w.abs().max(1.0 / 16_777_216.0) * f64::from(f32::EPSILON);
            assert!(
                (f64::from(s) - ws).abs() <= 3.0 * ulp(ws),
                "sin {u}: {s} vs {ws}"
            );
            assert!(
                (f64::from(c) - wc).abs() <= 3.0 * ulp(wc),
                "cos {u}: {c} vs {wc}"
            );
        }
        // The quarter turns are exact (either zero).
        let quarters: [(f32, (f32, f32)); 5] = [
            (0.0, (0.0, 1.0)),
            (0.25, (1.0, 0.0)),
            (0.5, (0.0, -1.0)),
            (0.75, (-1.0, 0.0)),
            (1.0, (0.0, 1.0)),
        ];
        for (u, want) in quarters {
            assert_eq!(sin_cos_turn(u), want, "{u}");
        }
    }

    #[test]
    fn concentric_disk_keeps_the_unit_disk_and_the_axes() {
        // The map's fixed points: the middles of the square's edges go to the circle's axes.
        assert_eq!(concentric_disk(Vec2::new(1.0, 0.5)), Vec2::new(1.0, 0.0));
        assert_eq!(concentric_disk(Vec2::new(0.5, 1.0)), Vec2::new(0.0, 1.0));
        assert_eq!(concentric_disk(Vec2::new(0.5, 0.5)), Vec2::ZERO);
        let n = 64;
        for i in 0..n {
            for j in 0..n {
                let u = Vec2::new(i as f32 / n as f32, j as f32 / n as f32);
                let d = concentric_disk(u);
                // The ring of radius max(|2u − 1|) (the square's ring maps to the circle's).
                let r = (2.0 * u - Vec2::ONE).abs().max_element();
                assert!((d.length() - r).abs() < 1e-6, "{u} → {d}");
            }
        }
    }

    #[test]
    fn splitmix64_matches_the_reference_stream() {
        // The first outputs of Vigna's reference `splitmix64.c` seeded with 0.
        assert_eq!(splitmix64(0), 0xe220_a839_7b1d_cdaf);
        assert_eq!(splitmix64(0x9e37_79b9_7f4a_7c15), 0x6e78_9e6a_a1b9_65f4);
    }

    #[test]
    fn warps_land_where_they_should() {
        for i in 0..64 {
            for j in 0..64 {
                let u = Vec2::new(i as f32 / 64.0, j as f32 / 64.0);
                assert!((uniform_sphere(u).length() - 1.0).abs() < 1e-5);
                let h = cosine_hemisphere(u);
                assert!((h.length() - 1.0).abs() < 1e-5 && h.z >= 0.0);
                assert!(concentric_disk(u).length() <= 1.0 + 1e-6);
                let c = uniform_cone(u, 0.8);
                assert!(c.z >= 0.8 - 1e-6 && (c.length() - 1.0).abs() < 1e-5);
                let b = uniform_triangle(u);
                assert!(b.x >= 0.0 && b.y >= 0.0 && b.x + b.y <= 1.0 + 1e-6);
            }
        }
    }

    #[test]
    fn frames_are_orthonormal() {
        for i in 0..200 {
            let n = uniform_sphere(Vec2::new(
                (i as f32 + 0.5) / 200.0,
                (i * 37 % 200) as f32 / 200.0,
            ));
            let f = Frame::from_z(n);
            for (a, b) in [(f.x, f.y), (f.y, f.z), (f.x, f.z)] {
                assert!(a.dot(b).abs() < 1e-5);
            }
            assert!((f.x.cross(f.y) - f.z).length() < 1e-5);
            let v = Vec3A::new(0.3, -0.2, 0.9);
            assert!((f.to_local(f.to_world(v)) - v).length() < 1e-5);
        }
    }

    #[test]
    fn power_heuristic_weights_sum_to_one() {
        for (f, g) in [(1.0, 3.0), (0.2, 0.0), (5.0, 5.0)] {
            assert!((power_heuristic(f, g) + power_heuristic(g, f) - 1.0).abs() < 1e-6);
        }
        assert_eq!(power_heuristic(f32::INFINITY, 1.0), 1.0);
        assert_eq!(power_heuristic(0.0, 0.0), 0.0);
    }

    /// The `n × n` midpoints of the unit square's cells: a deterministic, stratified input,
    /// so a measure-preserving warp puts equal counts in equal-measure bins up to the cells
    /// that straddle a bin's edge (a few per cent at the sizes used here).
    fn grid(n: u32) -> impl Iterator<Item = Vec2> {
        (0..n * n).map(move |k| Vec2::new((k % n) as f32 + 0.5, (k / n) as f32 + 0.5) / n as f32)
    }

    /// Counts of `points` (mapped to `[0, 1)²` by `bin`) in a `bins × bins` histogram, each
    /// compared with its share of equal measure: the largest relative deviation.
    fn worst_bin(points: impl Iterator<Item = Vec2>, bins: usize) -> f64 {
        let mut counts = vec![0u32; bins * bins];
        let mut total = 0u32;
        for b in points {
            let (i, j) = ((b.x * bins as f32) as usize, (b.y * bins as f32) as usize);
            counts[i.min(bins - 1) * bins + j.min(bins - 1)] += 1;
            total += 1;
        }
        let expected = f64::from(total) / (bins * bins) as f64;
        counts
            .iter()
            .map(|&c| (f64::from(c) - expected).abs() / expected)
            .fold(0.0, f64::max)
    }

    /// `(z, φ)` of a unit direction, as `[0, 1)²` coordinates of the measure each warp is
    /// uniform in: `z` mapped from `[z_lo, 1]`, the azimuth from `[−π, π)`.
    fn height_azimuth(v: Vec3A, z_lo: f32) -> Vec2 {
        Vec2::new((v.z - z_lo) / (1.0 - z_lo), (v.y.atan2(v.x) + PI) / TAU)
    }

    #[test]
    fn warps_are_uniform_in_their_measure() {
        // Archimedes: a direction uniform on the sphere (or in a cone) has height and
        // azimuth independent and uniform; a point uniform on the disk has r² and angle
        // uniform; Malley's lift makes a cosine-weighted direction's z² uniform; a uniform
        // triangle point, seen in the square's coordinates (1 − b0 = √u, b1 / (1 − b0)), is
        // uniform in (r², t). 512² stratified points in 8² bins: 4,096 a bin, and every
        // bin within 6 % of its share (a wrong constant or operator in a warp moves whole
        // rows of bins by far more; the cells straddling a bin's edge move a bin by a few
        // per cent at most, the most in the disk's thinnest outer ring).
        let n = 512;
        type Warp = Box<dyn Fn(Vec2) -> Vec2>;
        let cases: [(&str, Warp); 5] = [
            (
                "sphere",
                Box::new(|u| height_azimuth(uniform_sphere(u), -1.0)),
            ),
            (
                "cone",
                Box::new(|u| height_azimuth(uniform_cone(u, 0.3), 0.3)),
            ),
            (
                "disk",
                Box::new(|u| {
                    let d = concentric_disk(u);
                    Vec2::new(d.length_squared(), (d.y.atan2(d.x) + PI) / TAU)
                }),
            ),
            (
                "cosine",
                Box::new(|u| {
                    let h = cosine_hemisphere(u);
                    Vec2::new(h.z * h.z, (h.y.atan2(h.x) + PI) / TAU)
                }),
            ),
            (
                "triangle",
                Box::new(|u| {
                    let b = uniform_triangle(u);
                    let s = 1.0 - b.x;
                    Vec2::new(s * s, if s > 0.0 { b.y / s } else { 0.0 })
                }),
            ),
        ];
        for (name, warp) in cases {
            let worst = worst_bin(grid(n).map(&*warp), 8);
            assert!(
                worst < 0.06,
                "{name}: a bin is {:.1} % off its share",
                100.0 * worst
            );
        }
    }

    #[test]
    fn warps_have_the_moments_of_their_densities() {
        // Means over the stratified grid against the densities' closed forms: the sphere's
        // E[z²] = 1/3 and E[x²] = 1/3; the cone's E[z] = (1 + cos_max)/2; the cosine lobe's
        // E[z] = 2/3; the disk's E[x²] = 1/4; the triangle's mean barycentrics 1/3.
        let n = 128;
        let mean = |f: &dyn Fn(Vec2) -> f32| {
            grid(n).map(|u| f64::from(f(u))).sum::<f64>() / f64::from(n * n)
        };
        let close = |name: &str, got: f64, want: f64| {
            assert!((got - want).abs() < 2e-3, "{name}: {got} against {want}");
        };
        close(
            "sphere z²",
            mean(&|u| uniform_sphere(u).z.powi(2)),
            1.0 / 3.0,
        );
        close(
            "sphere x²",
            mean(&|u| uniform_sphere(u).x.powi(2)),
            1.0 / 3.0,
        );
        close("sphere z", mean(&|u| uniform_sphere(u).z), 0.0);
        // Its density integrates to one over the sphere's 4π.
        close(
            "sphere density",
            f64::from(UNIFORM_SPHERE_PDF * 4.0 * PI),
            1.0,
        );
        close("cone z", mean(&|u| uniform_cone(u, 0.3).z), 0.65);
        close("cone x²", mean(&|u| uniform_cone(u, 0.3).x.powi(2)), {
            // (1 − E[z²]) / 2 with E[z²] = (1 + c + c²)/3 over z uniform in [c, 1].
            (1.0 - (1.0 + 0.3 + 0.09) / 3.0) / 2.0
        });
        close("cosine z", mean(&|u| cosine_hemisphere(u).z), 2.0 / 3.0);
        close("disk x²", mean(&|u| concentric_disk(u).x.powi(2)), 0.25);
        close(
            "disk x²y²",
            mean(&|u| (concentric_disk(u).x * concentric_disk(u).y).powi(2)),
            1.0 / 24.0,
        );
        close("triangle b0", mean(&|u| uniform_triangle(u).x), 1.0 / 3.0);
        close("triangle b1", mean(&|u| uniform_triangle(u).y), 1.0 / 3.0);
    }

    #[test]
    fn power_heuristic_has_its_values() {
        // f² / (f² + g²): Veach's β = 2.
        assert_eq!(power_heuristic(1.0, 1.0), 0.5);
        assert!((power_heuristic(2.0, 1.0) - 0.8).abs() < 1e-6);
        assert!((power_heuristic(1.0, 3.0) - 0.1).abs() < 1e-6);
        assert_eq!(power_heuristic(1.0, 0.0), 1.0);
    }

    #[test]
    fn area_to_solid_angle_is_distance_squared_over_cosine() {
        let r = Vec3A::new(1.0, 2.0, 3.0);
        // 3 away, facing the reference: p_ω = p_A · 9.
        let p = r + Vec3A::new(0.0, 0.0, 3.0);
        assert!((area_to_solid_angle(2.0, r, p, -Vec3A::Z) - 18.0).abs() < 1e-4);
        // The normal tilted 60° from the direction back (cos θ = 1/2), either side.
        let n = Vec3A::new(3f32.sqrt() / 2.0, 0.0, 0.5);
        assert!((area_to_solid_angle(2.0, r, p, n) - 36.0).abs() < 1e-3);
        assert!((area_to_solid_angle(2.0, r, p, -n) - 36.0).abs() < 1e-3);
        // Grazing, and coincident points: no density.
        assert_eq!(area_to_solid_angle(2.0, r, p, Vec3A::X), 0.0);
        assert_eq!(area_to_solid_angle(2.0, r, r, Vec3A::Z), 0.0);
    }

    /// The unit square `[0, 1]² × {0}` facing +z, sampled uniformly by area (density 1):
    /// the smallest shape through which the trait's provided methods, the `Arc` forwarding
    /// and the placed shape's density can be checked against closed forms.
    #[derive(Clone, Copy)]
    struct Square;

    impl SampleShape for Square {
        fn area(&self) -> f32 {
            1.0
        }
        fn sample_area(&self, u: Vec2) -> Option<ShapeSample> {
            Some(ShapeSample {
                p: Vec3A::new(u.x, u.y, 0.0),
                n: Vec3A::Z,
                pdf: 1.0,
            })
        }
        fn pdf_area(&self, p: Vec3A, _n: Vec3A) -> f32 {
            let inside = (0.0..=1.0).contains(&p.x) && (0.0..=1.0).contains(&p.y);
            if inside && p.z.abs() < 1e-5 { 1.0 } else { 0.0 }
        }
    }

    #[test]
    fn solid_angle_sampling_by_area_has_the_converted_density() {
        // From a point 2 above the square's corner region, each sample's density per solid
        // angle is d² / cos θ (density per area 1), and the provided `pdf_solid_angle` gives
        // the same for the same point; the `Arc` forwards all five methods unchanged.
        let r = Vec3A::new(0.25, 0.5, 2.0);
        let arc: std::sync::Arc<dyn SampleShape> = std::sync::Arc::new(Square);
        assert_eq!(arc.area(), 1.0);
        for u in grid(8) {
            let s = Square.sample_solid_angle(r, u).unwrap();
            let to = s.p - r;
            let want = to.length_squared() * to.length() / to.z.abs();
            assert!(
                (s.pdf - want).abs() <= 1e-5 * want,
                "{u}: {} against {want}",
                s.pdf
            );
            assert_eq!(Square.pdf_solid_angle(r, s.p, s.n), s.pdf);
            assert_eq!(arc.sample_solid_angle(r, u), Some(s));
            assert_eq!(arc.pdf_solid_angle(r, s.p, s.n), s.pdf);
            assert_eq!(arc.sample_area(u), Square.sample_area(u));
            assert_eq!(arc.pdf_area(s.p, s.n), 1.0);
        }
        // Seen edge-on the square has no solid angle to sample.
        assert_eq!(
            Square.sample_solid_angle(Vec3A::new(2.0, 0.5, 0.0), Vec2::splat(0.5)),
            None
        );
    }

    #[test]
    fn a_placed_shape_samples_with_its_stretched_density() {
        // Scaled by (2, 3, 4), then turned 90° about x and moved: area 6 (the stretch along
        // the normal changes the volume, not the area), so the density per area is 1/6
        // everywhere, the normal is the turned +z, and every sample lies on the placed square
        // and is found again by `pdf_area`, also through an `Arc`.
        let t = crate::Transform::try_from_srt(
            glam::Vec3::new(2.0, 3.0, 4.0),
            glam::Vec3::new(90.0, 0.0, 0.0),
            glam::Vec3::new(1.0, -2.0, 0.5),
        )
        .unwrap();
        let placed = Transformed {
            shape: Square,
            transform: t,
        };
        assert!((placed.area() - 6.0).abs() < 1e-5);
        let shared = std::sync::Arc::new(placed);
        assert!((shared.area() - 6.0).abs() < 1e-5);
        let n_world = t.normal(Vec3A::Z).normalize();
        for u in grid(8) {
            let s = placed.sample_area(u).unwrap();
            assert!((s.pdf - 1.0 / 6.0).abs() < 1e-6, "{}", s.pdf);
            assert!((s.n - n_world).length() < 1e-5);
            assert!((s.p - t.point(Vec3A::new(u.x, u.y, 0.0))).length() < 1e-5);
            assert!((placed.pdf_area(s.p, s.n) - 1.0 / 6.0).abs() < 1e-6);
            assert!((shared.pdf_area(s.p, s.n) - 1.0 / 6.0).abs() < 1e-6);
        }
        // A point off the placed square has no density.
        assert_eq!(
            placed.pdf_area(t.point(Vec3A::new(3.0, 0.5, 0.0)), n_world),
            0.0
        );
    }
}
