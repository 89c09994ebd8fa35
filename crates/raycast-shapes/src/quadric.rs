//! General quadric `pᵀQp = 0` for homogeneous `p = (x, y, z, 1)` and a symmetric 4×4 `Q`
//! (Hanrahan, "Ray-surface intersection", in Glassner, *An Introduction
//! to Ray Tracing*, 1989), clipped to a box. Every other quadric of this crate is one of
//! these in its canonical frame and shares [`QForm`].
//!
//! With `Q = [[M, b], [bᵀ, c]]`, `f(p) = pᵀMp + 2b·p + c` and along the ray `o + t·d`:
//! `A t² + 2H t + C = 0` with `A = dᵀMd`, `H = d·(Mo + b)`, `C = f(o)`; the normal is
//! `∇f = 2(Mp + b)`.
//!
//! | `Accuracy` | roots |
//! |---|---|
//! | `Fast` | f32 coefficients, textbook `(−H ± √(H² − AC)) / A` |
//! | `Robust` | origin moved to the line's closest approach to the local origin (RTG ch. 7), f64 coefficients of the f32 ray (products of f32 are exact in f64), stable `q = −(H + sign(H)√Δ)`, `t = q/A, C/q` |
//! | `Exact` | `Robust`, then one f64 Newton step on `f(o + t·d)` itself (not on the expanded polynomial) |
//!
//! The surface record re-projects `o + t·d` onto the surface along `∇f` in f64 (the line
//! `p + s∇f` meets a quadric in a quadratic in `s`, solved exactly), so the hit point is a
//! surface point up to the f32 rounding of its coordinates, which [`round_point`] bounds.

use crate::ShapeError;
use crate::common::{
    Roots, d3, hit_point, newton_step, quadratic_naive, quadratic_stable, round_point,
};
use glam::{DMat3, DVec3, Mat3A, Vec2, Vec3A};
use raycast_core::{
    Aabb, Accuracy, Crossing, Crossings, Hit, Intersect, Interval, NO_PRIM, Ray, SurfaceHit,
};

/// The quadratic form `f(p) = pᵀMp + 2b·p + c`, kept in f64 and f32.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct QForm {
    m: DMat3,
    b: DVec3,
    c: f64,
    m32: Mat3A,
    b32: Vec3A,
    c32: f32,
}

impl QForm {
    /// The form with symmetric `m`, linear part `b` (half the linear coefficients) and `c`.
    pub(crate) fn new(m: DMat3, b: DVec3, c: f64) -> Self {
        Self {
            m,
            b,
            c,
            m32: Mat3A::from(m.as_mat3()),
            b32: b.as_vec3a(),
            c32: c as f32,
        }
    }

    /// The diagonal form `k·p² + 2b·p + c`.
    pub(crate) fn diagonal(k: DVec3, b: DVec3, c: f64) -> Self {
        Self::new(DMat3::from_diagonal(k), b, c)
    }

    /// `f(p)`.
    #[inline]
    pub(crate) fn value(&self, p: DVec3) -> f64 {
        p.dot(self.m * p + 2.0 * self.b) + self.c
    }

    /// `∇f(p) = 2(Mp + b)`.
    #[inline]
    pub(crate) fn grad(&self, p: DVec3) -> DVec3 {
        2.0 * (self.m * p + self.b)
    }

    /// Whether `f` is negative between the two roots of a ray along `d` (the ray's quadratic
    /// `a s² + 2h s + c` is, for `a = dᵀMd > 0`), or `None` when the sign of `a` is lost in
    /// rounding. Unlike `∇f·d` at a root, this holds at a tangent touch (a double root),
    /// where the gradient is perpendicular to the ray and its sign is noise. The margin
    /// `10⁻¹²·|d|ᵀ|M||d|` is far above the f64 rounding of `a` (`γ₆₄(6)` of that, about
    /// `7·10⁻¹⁶`); below it the roots are far apart and `∇f·d` decides each of them.
    #[inline]
    pub(crate) fn negative_between(&self, d: DVec3) -> Option<bool> {
        let a = d.dot(self.m * d);
        let abs = DMat3::from_cols(
            self.m.x_axis.abs(),
            self.m.y_axis.abs(),
            self.m.z_axis.abs(),
        );
        let da = d.abs();
        (a.abs() > 1e-12 * da.dot(abs * da)).then_some(a > 0.0)
    }

    /// The 16 entries of `Q`, row-major.
    pub(crate) fn rows(&self) -> [f32; 16] {
        let (m, b) = (self.m.as_mat3(), self.b.as_vec3());
        let c = m.to_cols_array_2d();
        [
            c[0][0],
            c[1][0],
            c[2][0],
            b.x, //
            c[0][1],
            c[1][1],
            c[2][1],
            b.y, //
            c[0][2],
            c[1][2],
            c[2][2],
            b.z, //
            b.x,
            b.y,
            b.z,
            self.c as f32,
        ]
    }

    /// The first hit along `ray` in `range` whose point passes `keep` (a miss for an invalid
    /// ray or an empty range): the `intersect` of a clipped quadric.
    #[inline]
    pub(crate) fn first_hit(
        &self,
        ray: &Ray,
        range: Interval,
        accuracy: Accuracy,
        keep: impl Fn(DVec3) -> bool,
    ) -> Option<Hit> {
        crate::common::first_hit(ray, range, || {
            let mut roots = Roots::default();
            self.roots(ray, accuracy, keep, 0, &mut roots);
            roots
        })
    }

    /// Pushes the roots `t` along `ray` whose point passes `keep`, tagged with `part`.
    #[inline]
    pub(crate) fn roots(
        &self,
        ray: &Ray,
        accuracy: Accuracy,
        keep: impl Fn(DVec3) -> bool,
        part: u32,
        out: &mut Roots,
    ) {
        let (o, d) = (d3(ray.origin), d3(ray.dir));
        let keep_t = |t: f64| keep(o + t * d).then_some(part);
        if accuracy == Accuracy::Fast {
            // Compute the f32 coefficients and solve by the textbook formula.
            let mo = self.m32 * ray.origin;
            let a = ray.dir.dot(self.m32 * ray.dir);
            let h = ray.dir.dot(mo + self.b32);
            let c = ray.origin.dot(mo + 2.0 * self.b32) + self.c32;
            quadratic_naive(a, h, c, keep_t, out);
            return;
        }
        // Move the origin to the line's closest approach to the local origin (Ray Tracing
        // Gems ch. 7's trick for far spheres, for any quadric about the origin): the
        // coefficients are then of the size of the shape, not of the ray's distance, and
        // H² − AC does not cancel. t = t_c + s.
        let t_c = -o.dot(d) / d.length_squared();
        let os = o + t_c * d;
        // Compute the f64 coefficients and the discriminant H² − AC.
        let mo = self.m * os;
        let a = d.dot(self.m * d);
        let h = d.dot(mo + self.b);
        let c = os.dot(mo + 2.0 * self.b) + self.c;
        let Some((s0, s1)) = quadratic_stable(a, h, c, h * h - a * c) else {
            return;
        };
        for t in [t_c + s0, t_c + s1] {
            let t = if accuracy == Accuracy::Exact {
                // Refine on f(o + t·d), whose value near the root has no cancellation.
                let p = o + t * d;
                newton_step(
                    t,
                    self.value(p),
                    self.grad(p).dot(d),
                    1e-3 * t.abs() + 1e-300,
                )
            } else {
                t
            };
            if let Some(p) = keep_t(t) {
                out.push(t, p);
            }
        }
    }

    /// `p` moved onto `f = 0` along `∇f(p)`: `f(p + s∇f) = f + s|∇f|² + s²∇fᵀM∇f` is a
    /// quadratic in `s`, whose root nearest 0 is `f / q` in the stable form.
    #[inline]
    pub(crate) fn project(&self, p: DVec3) -> DVec3 {
        let g = self.grad(p);
        let (a, h, c) = (g.dot(self.m * g), 0.5 * g.length_squared(), self.value(p));
        match quadratic_stable(a, h, c, h * h - a * c) {
            // c/q is the root nearest 0 (q has the larger magnitude).
            Some((_, s)) if s.is_finite() => p + s * g,
            _ => p,
        }
    }

    /// The surface record at `hit`: the point projected onto the surface, its error bound
    /// (`scale` bounds the coordinates the f64 arithmetic handled), the unit gradient.
    pub(crate) fn surface(&self, ray: &Ray, hit: &Hit, scale: f64) -> (DVec3, SurfaceHit) {
        let p64 = self.project(hit_point(ray, hit));
        let (p, p_error) = round_point(p64, scale.max(p64.abs().max_element()));
        let g = self.grad(p64).normalize_or_zero().as_vec3a();
        // A zero gradient (a cone's apex) has no normal: fall back to the ray's reverse.
        let normal = if g == Vec3A::ZERO {
            -ray.dir.normalize_or(Vec3A::Z)
        } else {
            g
        };
        let s = SurfaceHit {
            t: hit.t,
            p,
            p_error,
            normal,
            shading_normal: normal,
            uv: Vec2::ZERO,
            prim: NO_PRIM,
            part: 0,
        };
        (p64, s)
    }

    /// Crossings of a closed quadric solid (inside `f < 0`) from its sorted roots: of two
    /// roots, the first enters when `f` is negative between them
    /// ([`QForm::negative_between`]) and the second does the opposite; otherwise entering
    /// where the gradient (outward) opposes the ray.
    pub(crate) fn crossings(&self, ray: &Ray, roots: &Roots, range: Interval, out: &mut Crossings) {
        let (o, d) = (d3(ray.origin), d3(ray.dir));
        let pair = self
            .negative_between(d)
            .filter(|_| roots.iter().count() == 2);
        for (i, (t, part)) in roots.iter().enumerate() {
            if range.contains(t as f32) {
                let entering = match pair {
                    Some(first) => first == (i == 0),
                    None => self.grad(o + t * d).dot(d) < 0.0,
                };
                out.push(Crossing {
                    hit: crate::common::hit_at(t, part),
                    entering,
                });
            }
        }
    }
}

/// A quadric `pᵀQp = 0` clipped to a box: an open surface whose normal is `∇f` of
/// `f(p) = pᵀQp` as given (so `Q` and `−Q` face opposite ways).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quadric {
    form: QForm,
    bounds: Aabb,
    accuracy: Accuracy,
}

impl Quadric {
    /// The quadric with symmetric 4×4 matrix `rows` (row-major; symmetric to a relative
    /// `1e-6`, then symmetrised), clipped to the finite, non-empty box `bounds`.
    pub fn new(rows: [f32; 16], bounds: Aabb) -> Result<Self, ShapeError> {
        if rows.iter().any(|v| !v.is_finite()) {
            return Err(ShapeError::NotFinite("matrix"));
        }
        if !bounds.is_finite() {
            return Err(ShapeError::NotFinite("bounds"));
        }
        if bounds.is_empty() {
            return Err(ShapeError::OutOfRange {
                name: "bounds",
                value: bounds.min.x,
                why: "min must not exceed max",
            });
        }
        let q = |i: usize, j: usize| f64::from(rows[4 * i + j]);
        let big = rows.iter().fold(0.0f32, |m, v| m.max(v.abs()));
        if big == 0.0 {
            return Err(ShapeError::ZeroVector("matrix"));
        }
        for i in 0..4 {
            for j in 0..i {
                if (q(i, j) - q(j, i)).abs() > 1e-6 * f64::from(big) {
                    return Err(ShapeError::OutOfRange {
                        name: "matrix",
                        value: rows[4 * i + j],
                        why: "must be symmetric (row-major 4×4, entry (i, j) = entry (j, i))",
                    });
                }
            }
        }
        let s = |i: usize, j: usize| 0.5 * (q(i, j) + q(j, i));
        let m = DMat3::from_cols_array_2d(&[
            [s(0, 0), s(1, 0), s(2, 0)],
            [s(0, 1), s(1, 1), s(2, 1)],
            [s(0, 2), s(1, 2), s(2, 2)],
        ]);
        let form = QForm::new(m, DVec3::new(s(0, 3), s(1, 3), s(2, 3)), s(3, 3));
        Ok(Self {
            form,
            bounds,
            accuracy: Accuracy::default(),
        })
    }

    crate::common::with_accuracy!("quadric");

    /// The 16 entries of `Q`, row-major.
    #[must_use]
    pub fn rows(&self) -> [f32; 16] {
        self.form.rows()
    }

    /// `f(p) = pᵀQp` in f64.
    #[must_use]
    pub fn value(&self, p: Vec3A) -> f64 {
        self.form.value(d3(p))
    }

    #[inline]
    fn in_bounds(&self, p: DVec3) -> bool {
        let (lo, hi) = (d3(self.bounds.min), d3(self.bounds.max));
        p.cmpge(lo).all() && p.cmple(hi).all()
    }
}

impl Intersect for Quadric {
    fn bounds(&self) -> Aabb {
        self.bounds
    }

    #[inline]
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        self.form
            .first_hit(ray, range, self.accuracy, |p| self.in_bounds(p))
    }

    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        let scale = d3(self.bounds.min)
            .abs()
            .max(d3(self.bounds.max).abs())
            .max_element();
        let (p, mut s) = self.form.surface(ray, hit, scale);
        // The projection may round a point on the clipping box just outside it: clamp, and
        // count the move in the error bound.
        let (lo, hi) = (self.bounds.min, self.bounds.max);
        let pc = s.p.clamp(lo, hi);
        s.p_error += (pc - s.p).abs();
        s.p = pc;
        let (lo, e) = (
            d3(lo),
            d3(self.bounds.extent()).max(DVec3::splat(f64::MIN_POSITIVE)),
        );
        let uv = (p - lo) / e;
        s.uv = Vec2::new(uv.x as f32, uv.z as f32);
        s
    }
}
