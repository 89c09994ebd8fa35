//! Ray/triangle intersection in two variants.
//!
//! Both solve `o + t·d = (1 − b1 − b2)·p0 + b1·p1 + b2·p2` for `(t, b1, b2)`.
//!
//! - [`intersect_watertight`] (the default, [`Accuracy::Robust`] and [`Accuracy::Exact`]):
//!   Woop, Benthin and Wald 2013, "Watertight Ray/Triangle Intersection" (JCGT 2(1)). The
//!   vertices are translated to the ray origin, permuted so that the largest direction
//!   component becomes `z`, and sheared so that the ray is the `+z` axis. The 2D edge
//!   functions `U = Cx·By − Cy·Bx` (and cyclic) then decide inside/outside; a shared edge
//!   yields the same function value up to sign in both triangles, so no ray slips between
//!   them. When an edge function rounds to exactly zero it is re-evaluated in f64 (the
//!   products of f32 are exact there). `t = (U·Az + V·Bz + W·Cz) / (U + V + W)`.
//! - [`intersect_moller_trumbore`] ([`Accuracy::Fast`]): Möller and Trumbore 1997, Cramer's
//!   rule with `e1 = p1 − p0`, `e2 = p2 − p0`, `s = o − p0`:
//!   `det = e1·(d×e2)`, `b1 = s·(d×e2)/det`, `b2 = d·(s×e1)/det`, `t = e2·(s×e1)/det`.
//!   Faster, but rays through an edge may miss both neighbours.
//!
//! Both are written once, generic over a `Lanes` type: `f32` for one triangle, `glam::Vec4` for
//! the four triangles of a leaf group (`crate::packed`), with the same operations in the
//! same order (no FMA), so a lane's answer is bit for bit the one-triangle answer.
//!
//! # The conservative `t` bound
//! A hit must not be reported when rounding alone could have put it in front of the origin
//! (this is what keeps a ray spawned from a surface from re-hitting it). pbrt-v4 bounds the
//! error of `t` with a sum that mixes the sheared `z` (units of `t`) with the spatial `x, y`
//! extents, so its bound changes when `d` is scaled. Here every term carries its units.
//! With `(mx, my, mz) = max over vertices of |S|·|p − o|` (`S` the shear: `mx` bounds
//! `|p_kx − o_kx| + |Sx·(p_kz − o_kz)|`, a length; `mz` bounds the sheared `z`, in units of
//! `t`), each sheared `x` has error `≤ γ(5)·mx` (and `y` likewise), so each edge function has
//! error `δE ≤ γ(26)·mx·my` (two products of perturbed factors, one subtraction, with
//! margin for second-order terms), the numerator `T = ΣE·z` has `δT ≤ (2γ(4)·ΣE + 3δE)·mz`
//! and the determinant `δdet ≤ γ(3)·ΣE + 3δE`, so
//! `δt = (δT + |t|·δdet)/|det| + γ(2)·|t|`, all in units of `t`.
//!
//! The guard is needed only when the triangle straddles the origin's sheared `z = 0` plane:
//! rounding never changes the sign of `p_kz − o_kz` (a correctly rounded difference is zero
//! only when exact) nor of its product with `Sz`, so when all three sheared `z` are
//! positive, `t`, a convex combination of them, is truly positive. Otherwise a hit needs
//! `t > δt` (when the range starts at or after 0). Scaling `d` by `s` scales `mz`, `t` and `δt` alike
//! by `1/s`: the test is direction-scale invariant.
use std::ops::{Add, BitAnd, BitOr, Div, Mul, Not, Sub};

use glam::{BVec4A, Vec2, Vec3A, Vec4};
use raycast_core::{Aabb, Accuracy, Hit, Intersect, Interval, Ray, SurfaceHit, gamma};

/// A ray with everything the triangle tests and the BVH slab tests precompute once.
#[derive(Clone, Copy, Debug)]
pub struct PreparedRay {
    /// The ray itself.
    pub ray: Ray,
    /// `1/d` per component (`±inf` for zero components, never clamped).
    pub inv_dir: Vec3A,
    /// The permutation `(kx, ky, kz)`: `kz` is the axis of the largest `|d|` component.
    pub(crate) perm: [usize; 3],
    /// The shear constants `(Sx, Sy, Sz) = (d_kx/d_kz, d_ky/d_kz, 1/d_kz)`.
    pub(crate) shear_k: Vec3A,
    /// True when the ray can be used at all (finite, non-zero direction).
    valid: bool,
}

impl PreparedRay {
    /// Precomputes the permutation, the shear and `1/d` (Woop et al. 2013, §3).
    #[inline]
    #[must_use]
    pub fn new(ray: &Ray) -> Self {
        Self::with_inv_dir(ray, ray.inv_dir())
    }

    /// [`PreparedRay::new`] with `1/d` already computed (`inv_dir` must be `ray.inv_dir()`).
    #[inline]
    pub(crate) fn with_inv_dir(ray: &Ray, inv_dir: Vec3A) -> Self {
        let d = ray.dir.to_array();
        // Permute so the largest |d| component is z; swap x and y when d_z < 0 to keep
        // the winding.
        let a = ray.dir.abs();
        let kz = if a.x >= a.y && a.x >= a.z {
            0
        } else if a.y >= a.z {
            1
        } else {
            2
        };
        let (mut kx, mut ky) = ((kz + 1) % 3, (kz + 2) % 3);
        if d[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        // The three quotients in one vector division (each lane correctly rounded, as
        // three scalar divisions would be).
        let shear_k = Vec3A::new(d[kx], d[ky], 1.0) / Vec3A::splat(d[kz]);
        let valid = ray.is_valid() && shear_k.is_finite();
        Self {
            ray: *ray,
            inv_dir,
            perm: [kx, ky, kz],
            shear_k,
            valid,
        }
    }

    /// True when the ray is finite with a non-zero direction.
    #[inline]
    #[must_use]
    pub const fn is_valid(&self) -> bool {
        self.valid
    }
}

/// Arithmetic shared by the one-triangle tests (`f32`) and the leaf tests that run four
/// triangles at once (`Vec4`, one triangle per lane). Both run the same operations in the
/// same order (no FMA), so every lane gives bit for bit what the one-triangle test gives.
pub(crate) trait Lanes:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self>
{
    /// One flag per lane.
    type Mask: Copy
        + BitAnd<Output = Self::Mask>
        + BitOr<Output = Self::Mask>
        + Not<Output = Self::Mask>;
    fn splat(x: f32) -> Self;
    fn lt(self, rhs: Self) -> Self::Mask;
    fn le(self, rhs: Self) -> Self::Mask;
    fn eq(self, rhs: Self) -> Self::Mask;
    fn abs(self) -> Self;
    fn max(self, rhs: Self) -> Self;
    fn finite(self) -> Self::Mask;
    fn any(mask: Self::Mask) -> bool;
}

impl Lanes for f32 {
    type Mask = bool;
    #[inline(always)]
    fn splat(x: f32) -> Self {
        x
    }
    #[inline(always)]
    fn lt(self, rhs: Self) -> bool {
        self < rhs
    }
    #[inline(always)]
    fn le(self, rhs: Self) -> bool {
        self <= rhs
    }
    #[inline(always)]
    fn eq(self, rhs: Self) -> bool {
        self == rhs
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f32::abs(self)
    }
    #[inline(always)]
    fn max(self, rhs: Self) -> Self {
        f32::max(self, rhs)
    }
    #[inline(always)]
    fn finite(self) -> bool {
        self.is_finite()
    }
    #[inline(always)]
    fn any(mask: bool) -> bool {
        mask
    }
}

impl Lanes for Vec4 {
    type Mask = BVec4A;
    #[inline(always)]
    fn splat(x: f32) -> Self {
        Vec4::splat(x)
    }
    #[inline(always)]
    fn lt(self, rhs: Self) -> BVec4A {
        self.cmplt(rhs)
    }
    #[inline(always)]
    fn le(self, rhs: Self) -> BVec4A {
        self.cmple(rhs)
    }
    #[inline(always)]
    fn eq(self, rhs: Self) -> BVec4A {
        self.cmpeq(rhs)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Vec4::abs(self)
    }
    #[inline(always)]
    fn max(self, rhs: Self) -> Self {
        Vec4::max(self, rhs)
    }
    #[inline(always)]
    fn finite(self) -> BVec4A {
        self.is_finite_mask()
    }
    #[inline(always)]
    fn any(mask: BVec4A) -> bool {
        mask.any()
    }
}

/// Three coordinates per lane.
pub(crate) type V3<L> = [L; 3];

#[inline(always)]
fn sub3<L: Lanes>(a: V3<L>, b: V3<L>) -> V3<L> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline(always)]
fn dot3<L: Lanes>(a: V3<L>, b: V3<L>) -> L {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline(always)]
fn cross3<L: Lanes>(a: V3<L>, b: V3<L>) -> V3<L> {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The ray of the watertight test in lane form: the permuted origin `(o_kx, o_ky, o_kz)`
/// and the shear constants `(Sx, Sy, Sz)`.
#[derive(Clone, Copy)]
pub(crate) struct ShearedRay<L> {
    o: V3<L>,
    s: V3<L>,
}

impl PreparedRay {
    /// The watertight test's constants, broadcast to `L`.
    #[inline(always)]
    pub(crate) fn sheared<L: Lanes>(&self) -> ShearedRay<L> {
        let o = self.ray.origin.to_array();
        let [kx, ky, kz] = self.perm;
        let s = self.shear_k;
        ShearedRay {
            o: [L::splat(o[kx]), L::splat(o[ky]), L::splat(o[kz])],
            s: [L::splat(s.x), L::splat(s.y), L::splat(s.z)],
        }
    }
}

/// The first stage of the watertight test: the vertices relative to the origin (`d`,
/// permuted), sheared (`v`), and the edge functions `e = (U, V, W)`.
#[derive(Clone, Copy)]
pub(crate) struct Edges<L> {
    d: [V3<L>; 3],
    v: [V3<L>; 3],
    pub e: V3<L>,
}

/// Translates, permutes and shears the vertices `q` (already permuted: `q[k] = (p_kx, p_ky,
/// p_kz)`) and evaluates the edge functions.
#[inline(always)]
pub(crate) fn watertight_edges<L: Lanes>(r: &ShearedRay<L>, q: [V3<L>; 3]) -> Edges<L> {
    let d = [sub3(q[0], r.o), sub3(q[1], r.o), sub3(q[2], r.o)];
    let shear = |p: V3<L>| [p[0] - r.s[0] * p[2], p[1] - r.s[1] * p[2], r.s[2] * p[2]];
    let [a, b, c] = [shear(d[0]), shear(d[1]), shear(d[2])];
    let v = [a, b, c];
    let e = [
        c[0] * b[1] - c[1] * b[0],
        a[0] * c[1] - a[1] * c[0],
        b[0] * a[1] - b[1] * a[0],
    ];
    Edges { d, v, e }
}

/// `a·b − c·d` in f64 (the products of f32 are exact), rounded back to f32.
#[inline]
fn edge_f64(ax: f32, by: f32, ay: f32, bx: f32) -> f32 {
    (f64::from(ax) * f64::from(by) - f64::from(ay) * f64::from(bx)) as f32
}

impl Edges<f32> {
    /// True when an edge function rounded to exactly zero.
    #[inline(always)]
    fn has_zero(&self) -> bool {
        self.e.contains(&0.0)
    }

    /// Re-evaluates the edge functions in f64.
    #[inline(never)]
    fn exact(&mut self) {
        let [a, b, c] = self.v;
        self.e = [
            edge_f64(c[0], b[1], c[1], b[0]),
            edge_f64(a[0], c[1], a[1], c[0]),
            edge_f64(b[0], a[1], b[1], a[0]),
        ];
    }
}

/// Lanes hit (`mask`), with their `t` and barycentrics `(b1, b2)`.
#[derive(Clone, Copy)]
pub(crate) struct LaneHits<L: Lanes> {
    pub mask: L::Mask,
    pub t: L,
    pub b1: L,
    pub b2: L,
}

/// The sign test of the watertight test: the lanes whose edge functions do not have mixed
/// signs and whose determinant `U + V + W` is finite and non-zero. Only these can hit, so
/// a caller may skip [`watertight_finish`] when there are none.
#[inline(always)]
pub(crate) fn watertight_inside<L: Lanes>(x: &Edges<L>) -> L::Mask {
    let zero = L::splat(0.0);
    let [u, v, w] = x.e;
    // Mixed signs: the ray passes outside an edge.
    let neg = u.lt(zero) | v.lt(zero) | w.lt(zero);
    let pos = zero.lt(u) | zero.lt(v) | zero.lt(w);
    let det = u + v + w;
    // Zero determinant (degenerate in the ray's view) or NaN: never a hit.
    !(neg & pos) & !det.eq(zero) & det.finite()
}

/// The second stage of the watertight test, for the lanes `inside` (from
/// [`watertight_inside`]): `t` and its range, and the behind-the-origin guard (module docs)
/// when `guard` (the range starts at or after 0).
#[inline(always)]
pub(crate) fn watertight_finish<L: Lanes>(
    r: &ShearedRay<L>,
    x: &Edges<L>,
    inside: L::Mask,
    min: L,
    max: L,
    guard: bool,
) -> LaneHits<L> {
    let zero = L::splat(0.0);
    let [u, v, w] = x.e;
    let det = u + v + w;
    let mut mask = inside;
    // Scaled distance and the hit parameter.
    let [a, b, c] = x.v;
    let tn = u * a[2] + v * b[2] + w * c[2];
    let inv_det = L::splat(1.0) / det;
    let t = tn * inv_det;
    mask = mask & min.le(t) & t.le(max);
    // Exact when every sheared z is positive; otherwise the conservative bound on the
    // rounding error of t, in units of t.
    let ahead = zero.lt(a[2]) & zero.lt(b[2]) & zero.lt(c[2]);
    if guard && L::any(mask & !ahead) {
        let s = [r.s[0].abs(), r.s[1].abs(), r.s[2].abs()];
        let bound = |p: V3<L>| {
            let pz = p[2].abs();
            [p[0].abs() + s[0] * pz, p[1].abs() + s[1] * pz, s[2] * pz]
        };
        let max3 = |p: V3<L>, q: V3<L>| [p[0].max(q[0]), p[1].max(q[1]), p[2].max(q[2])];
        let m = max3(max3(bound(x.d[0]), bound(x.d[1])), bound(x.d[2]));
        let de = L::splat(gamma(26)) * m[0] * m[1];
        let mz = L::splat(1.0 + gamma(3)) * m[2];
        let se = u.abs() + v.abs() + w.abs();
        let three_de = L::splat(3.0) * de;
        let dt_num = (L::splat(2.0 * gamma(4)) * se + three_de) * mz;
        let ddet = L::splat(gamma(3)) * se + three_de;
        let dt = L::splat(1.0 + gamma(2))
            * ((dt_num + t.abs() * ddet) * inv_det.abs() + L::splat(gamma(2)) * t.abs());
        mask = mask & (ahead | dt.lt(t));
    }
    LaneHits {
        mask,
        t,
        b1: v * inv_det,
        b2: w * inv_det,
    }
}

/// The watertight test of Woop, Benthin and Wald 2013 with the direction-scale invariant
/// `t` bound of the module docs. Returns `(t, (b1, b2))` for `t` in `range`; never hits a
/// degenerate (zero-area in the ray's view) or non-finite triangle.
#[inline]
#[must_use]
pub fn intersect_watertight(
    r: &PreparedRay,
    p: &[Vec3A; 3],
    range: Interval,
) -> Option<(f32, Vec2)> {
    if !r.valid {
        return None;
    }
    let s = r.sheared::<f32>();
    let [kx, ky, kz] = r.perm;
    let q = [0, 1, 2].map(|k| [p[k][kx], p[k][ky], p[k][kz]]);
    let mut x = watertight_edges(&s, q);
    // Re-evaluate exactly-zero edge functions in f64.
    if x.has_zero() {
        x.exact();
    }
    let inside = watertight_inside(&x);
    if !inside {
        return None;
    }
    let h = watertight_finish(&s, &x, inside, range.min, range.max, range.min >= 0.0);
    h.mask.then(|| (h.t, Vec2::new(h.b1, h.b2)))
}

/// The Möller–Trumbore test in lane form (no epsilon: only an exactly zero determinant is
/// rejected).
#[inline(always)]
pub(crate) fn moller_trumbore_lanes<L: Lanes>(
    o: V3<L>,
    d: V3<L>,
    p: [V3<L>; 3],
    min: L,
    max: L,
) -> LaneHits<L> {
    let (zero, one) = (L::splat(0.0), L::splat(1.0));
    let e1 = sub3(p[1], p[0]);
    let e2 = sub3(p[2], p[0]);
    let pv = cross3(d, e2);
    let det = dot3(e1, pv);
    let inv = one / det;
    let s = sub3(o, p[0]);
    let b1 = dot3(s, pv) * inv;
    let q = cross3(s, e1);
    let b2 = dot3(d, q) * inv;
    let t = dot3(e2, q) * inv;
    let mask = !det.eq(zero)
        & det.finite()
        & zero.le(b1)
        & b1.le(one)
        & zero.le(b2)
        & (b1 + b2).le(one)
        & min.le(t)
        & t.le(max);
    LaneHits { mask, t, b1, b2 }
}

/// The Möller–Trumbore test (no epsilon: only an exactly zero determinant is rejected).
/// Returns `(t, (b1, b2))` for `t` in `range`.
#[inline]
#[must_use]
pub fn intersect_moller_trumbore(
    ray: &Ray,
    p: &[Vec3A; 3],
    range: Interval,
) -> Option<(f32, Vec2)> {
    let h = moller_trumbore_lanes(
        ray.origin.to_array(),
        ray.dir.to_array(),
        p.map(|v| v.to_array()),
        range.min,
        range.max,
    );
    h.mask.then(|| (h.t, Vec2::new(h.b1, h.b2)))
}

/// The test `accuracy` selects: Möller–Trumbore for `Fast`, watertight otherwise.
#[inline]
#[must_use]
pub fn intersect_triangle(
    r: &PreparedRay,
    p: &[Vec3A; 3],
    range: Interval,
    accuracy: Accuracy,
) -> Option<(f32, Vec2)> {
    match accuracy {
        Accuracy::Fast => intersect_moller_trumbore(&r.ray, p, range),
        Accuracy::Robust | Accuracy::Exact => intersect_watertight(r, p, range),
    }
}

/// The unit geometric normal `(p1 − p0) × (p2 − p0)`, or `+z` for a degenerate triangle.
#[inline]
#[must_use]
pub fn geometric_normal(p: &[Vec3A; 3]) -> Vec3A {
    // In f64: the edge differences and the cross product of f32 inputs are then exact up to
    // one rounding each, so needles and slivers get their true plane, not an f32 cancellation.
    let (a, b, c) = (p[0].as_dvec3(), p[1].as_dvec3(), p[2].as_dvec3());
    let n = (b - a).cross(c - a);
    // Rescale first so that tiny and huge triangles normalise without under/overflow: by
    // the power of two that brings the largest component into [1, 2), which is exact, so
    // the f32 rounding and normalisation that follow are the only errors (a few ulps, at
    // the cost of one f32 square root and division instead of f64 ones).
    let s = n.abs().max_element();
    if s > 0.0 && s.is_finite() {
        let exponent = (s.to_bits() >> 52) & 0x7ff;
        // `s` is a normal f64 (f32 inputs' products are far from the subnormal range),
        // so 2^-(exponent - 1023) is too.
        let scale = f64::from_bits((2046 - exponent) << 52);
        (n * scale).as_vec3a().normalize()
    } else {
        Vec3A::Z
    }
}

/// The point at barycentrics `b = (b1, b2)` and its error bound
/// `γ(7)·(|b0·p0| + |b1·p1| + |b2·p2|)` (pbrt-v4 §6.8.5).
#[inline]
#[must_use]
pub fn barycentric_point(p: &[Vec3A; 3], b: Vec2) -> (Vec3A, Vec3A) {
    let b0 = 1.0 - b.x - b.y;
    let (q0, q1, q2) = (b0 * p[0], b.x * p[1], b.y * p[2]);
    let point = q0 + q1 + q2;
    let err = gamma(7) * (q0.abs() + q1.abs() + q2.abs());
    (point, err)
}

/// A single triangle as a shape (the mesh-free form, handy for tests and small scenes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Triangle {
    /// The vertices.
    pub p: [Vec3A; 3],
    /// Which test to run.
    pub accuracy: Accuracy,
}

impl Triangle {
    /// The triangle `p0 p1 p2` with the watertight test.
    #[inline]
    #[must_use]
    pub const fn new(p0: Vec3A, p1: Vec3A, p2: Vec3A) -> Self {
        Self {
            p: [p0, p1, p2],
            accuracy: Accuracy::Robust,
        }
    }

    /// The same triangle with another test.
    #[inline]
    #[must_use]
    pub const fn with_accuracy(self, accuracy: Accuracy) -> Self {
        Self { accuracy, ..self }
    }
}

impl Intersect for Triangle {
    #[inline]
    fn bounds(&self) -> Aabb {
        Aabb::from_points(self.p)
    }

    #[inline]
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        let r = PreparedRay::new(ray);
        intersect_triangle(&r, &self.p, range, self.accuracy).map(|(t, uv)| Hit::with_uv(t, uv))
    }

    fn surface(&self, _ray: &Ray, hit: &Hit) -> SurfaceHit {
        let (p, p_error) = barycentric_point(&self.p, hit.uv);
        let n = geometric_normal(&self.p);
        SurfaceHit {
            t: hit.t,
            p,
            p_error,
            normal: n,
            shading_normal: n,
            uv: hit.uv,
            prim: hit.prim,
            part: 0,
        }
    }
}
