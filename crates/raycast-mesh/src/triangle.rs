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
use glam::{Mat3A, Vec2, Vec3A};
use raycast_core::{Aabb, Accuracy, Hit, Intersect, Interval, NO_PRIM, Ray, SurfaceHit, gamma};

/// A ray with everything the triangle tests and the BVH slab tests precompute once.
#[derive(Clone, Copy, Debug)]
pub struct PreparedRay {
    /// The ray itself.
    pub ray: Ray,
    /// `1/d` per component (`±inf` for zero components, never clamped).
    pub inv_dir: Vec3A,
    /// Rows `(e_kx − Sx·e_kz, e_ky − Sy·e_kz, Sz·e_kz)` of the shear, as a matrix applied to
    /// `p − o`: each row has at most two non-zero entries, so the products with zeros are
    /// exact and the result is bit-identical to the paper's scalar form.
    shear: Mat3A,
    /// `|shear|` entrywise: `|shear|·|p − o|` bounds the magnitudes the rounding acts on.
    abs_shear: Mat3A,
    /// True when the ray can be used at all (finite, non-zero direction).
    valid: bool,
}

impl PreparedRay {
    /// Precomputes the permutation, the shear and `1/d` (Woop et al. 2013, §3).
    #[inline]
    #[must_use]
    pub fn new(ray: &Ray) -> Self {
        let d = ray.dir;
        let valid = ray.is_valid();
        // Permute so the largest |d| component is z; swap x and y when d_z < 0 to keep
        // the winding.
        let a = d.abs();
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
        let (sx, sy, sz) = (d[kx] / d[kz], d[ky] / d[kz], 1.0 / d[kz]);
        let mut rx = Vec3A::ZERO;
        let mut ry = Vec3A::ZERO;
        let mut rz = Vec3A::ZERO;
        rx[kx] = 1.0;
        rx[kz] = -sx;
        ry[ky] = 1.0;
        ry[kz] = -sy;
        rz[kz] = sz;
        let valid = valid && sx.is_finite() && sy.is_finite() && sz.is_finite();
        let shear = Mat3A::from_cols(rx, ry, rz).transpose();
        let abs_shear =
            Mat3A::from_cols(shear.x_axis.abs(), shear.y_axis.abs(), shear.z_axis.abs());
        Self {
            ray: *ray,
            inv_dir: ray.inv_dir(),
            shear,
            abs_shear,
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

/// `a·b − c·d` in f64 (the products of f32 are exact), rounded back to f32.
#[inline]
fn edge_f64(ax: f32, by: f32, ay: f32, bx: f32) -> f32 {
    (f64::from(ax) * f64::from(by) - f64::from(ay) * f64::from(bx)) as f32
}

/// The watertight test of Woop, Benthin and Wald 2013 with the direction-scale invariant
/// `t` bound of the module docs. Returns `(t, (b1, b2))` for `t` in `range`; never hits a
/// degenerate (zero-area in the ray's view) or non-finite triangle.
#[inline(always)]
#[must_use]
pub fn intersect_watertight(
    r: &PreparedRay,
    p: &[Vec3A; 3],
    range: Interval,
) -> Option<(f32, Vec2)> {
    // Translate to the ray origin, permute and shear (one matrix per vertex).
    let o = r.ray.origin;
    let (a0, b0, c0) = (p[0] - o, p[1] - o, p[2] - o);
    let (a, b, c) = (r.shear * a0, r.shear * b0, r.shear * c0);
    // Scaled barycentric edge functions.
    let mut u = c.x * b.y - c.y * b.x;
    let mut v = a.x * c.y - a.y * c.x;
    let mut w = b.x * a.y - b.y * a.x;
    // Re-evaluate exactly-zero edge functions in f64.
    if u == 0.0 || v == 0.0 || w == 0.0 {
        u = edge_f64(c.x, b.y, c.y, b.x);
        v = edge_f64(a.x, c.y, a.y, c.x);
        w = edge_f64(b.x, a.y, b.y, a.x);
    }
    // Mixed signs: the ray passes outside an edge.
    if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
        return None;
    }
    let det = u + v + w;
    // Zero determinant (degenerate in the ray's view) or NaN: never a hit.
    if !(det != 0.0 && det.is_finite() && r.valid) {
        return None;
    }
    // Scaled distance and the hit parameter.
    let tn = u * a.z + v * b.z + w * c.z;
    let inv_det = 1.0 / det;
    let t = tn * inv_det;
    if !range.contains(t) {
        return None;
    }
    // Behind-the-origin guard (module docs): exact when every sheared z is positive,
    // otherwise the conservative bound on the rounding error of t, in units of t.
    if range.min >= 0.0 && !(a.z > 0.0 && b.z > 0.0 && c.z > 0.0) {
        let m = (r.abs_shear * a0.abs())
            .max(r.abs_shear * b0.abs())
            .max(r.abs_shear * c0.abs());
        let de = gamma(26) * m.x * m.y;
        let mz = (1.0 + gamma(3)) * m.z;
        let se = u.abs() + v.abs() + w.abs();
        let dt_num = (2.0 * gamma(4) * se + 3.0 * de) * mz;
        let ddet = gamma(3) * se + 3.0 * de;
        let dt =
            (1.0 + gamma(2)) * ((dt_num + t.abs() * ddet) * inv_det.abs() + gamma(2) * t.abs());
        if !(t > dt) {
            return None;
        }
    }
    Some((t, Vec2::new(v * inv_det, w * inv_det)))
}

/// The Möller–Trumbore test (no epsilon: only an exactly zero determinant is rejected).
/// Returns `(t, (b1, b2))` for `t` in `range`.
#[inline(always)]
#[must_use]
pub fn intersect_moller_trumbore(
    ray: &Ray,
    p: &[Vec3A; 3],
    range: Interval,
) -> Option<(f32, Vec2)> {
    let e1 = p[1] - p[0];
    let e2 = p[2] - p[0];
    let pv = ray.dir.cross(e2);
    let det = e1.dot(pv);
    if !(det != 0.0 && det.is_finite()) {
        return None;
    }
    let inv = 1.0 / det;
    let s = ray.origin - p[0];
    let b1 = s.dot(pv) * inv;
    if !(0.0..=1.0).contains(&b1) {
        return None;
    }
    let q = s.cross(e1);
    let b2 = ray.dir.dot(q) * inv;
    if !(b2 >= 0.0 && b1 + b2 <= 1.0) {
        return None;
    }
    let t = e2.dot(q) * inv;
    range.contains(t).then_some((t, Vec2::new(b1, b2)))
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
    // Rescale first so that tiny and huge triangles normalise without under/overflow.
    let s = n.abs().max_element();
    if s > 0.0 && s.is_finite() {
        (n / s).normalize().as_vec3a()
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
        intersect_triangle(&r, &self.p, range, self.accuracy).map(|(t, uv)| Hit {
            t,
            uv,
            prim: NO_PRIM,
        })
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
        }
    }
}
