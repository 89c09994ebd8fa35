//! Sphere `|p − c|² = r²` (pbrt-v4 §6.2), optionally partial:
//! kept where `z_min ≤ z − c_z ≤ z_max` and `phi = atan2(y − c_y, x − c_x) ≤ phi_max`.
//!
//! With `f = o − c`, the ray gives `a t² + 2h t + C = 0`, `a = d·d`, `h = f·d`,
//! `C = |f|² − r²`. `Robust` takes the discriminant of Haines et al., *Ray Tracing Gems*
//! ch. 7: `h² − aC = a(r² − |f − (h/a)d|²)`, the squared distance from the centre to the
//! line subtracted from `r²`, with no cancellation of the huge `h²` and `aC` of a far
//! sphere; `f`, `h` and `l = f − (h/a)d` are evaluated in f64 (the f32 products are exact
//! there), so the line's distance is right to ~1e-16 of `|f|` and a radius-1 sphere at 1e7 is
//! still hit. Then the stable `q = −(h + sign(h)√Δ)`, `t = q/a`, `C/q`.
//!
//! **Bound on `t` (`Robust`).** Every quantity above is an f64 sum of a few exact products,
//! relative error ≤ `γ64(8)` of `|f|²` or `|f||d|`, so the roots are within `γ64(16)·(|f|+r)/|d|`
//! of the exact roots of the f32 inputs; the f32 `t` adds its own rounding, `ε|t|`, and the
//! residual is kept in [`Hit::uv`]`.y`. Altogether `|t − t*| ≤ ε|t| + γ64(16)(|f| + r)/|d|`:
//! one f32 ulp for the far spheres at 1e6 and 1e7 and the small sphere of radius 1e-4.
//! `Fast` (textbook, f32) loses the far sphere at 1e6 entirely (see the tradeoff table).
//!
//! **Hit point.** The surface record puts `o + t·d` (f64, with the stored residual) onto the
//! sphere radially, `c + r(q/|q|)`, so the only error left is the f32 rounding of its
//! coordinates (`p_error` is that rounding, computed exactly, plus `γ64(64)(|c| + r)`).

use crate::ShapeError;
use crate::common::{
    Clip, Roots, d3, first_hit, hit_point, newton_step, quadratic_naive, quadratic_stable,
    round_point,
};
use glam::{DVec3, Vec2, Vec3A};
use raycast_core::{
    Aabb, Accuracy, Crossing, Crossings, CrossingsError, Hit, Intersect, Interval, NO_PRIM, Ray,
    SurfaceHit, gamma,
};
use std::f64::consts::TAU;

/// A sphere, whole (a closed solid with outward normals) or partial (an open surface whose
/// normal still points away from the centre).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    center: Vec3A,
    radius: f32,
    clip: Clip,
    accuracy: Accuracy,
}

impl Sphere {
    /// The whole sphere with `center` and `radius > 0`.
    pub fn new(center: Vec3A, radius: f32) -> Result<Self, ShapeError> {
        Self::partial(center, radius, -radius, radius, 360.0)
    }

    /// The part of the sphere with `z_min ≤ z − c_z ≤ z_max` (clamped to `[−r, r]`, must
    /// leave a non-empty range) and `phi ≤ phi_max` degrees, `phi_max` in `(0, 360]`.
    pub fn partial(
        center: Vec3A,
        radius: f32,
        z_min: f32,
        z_max: f32,
        phi_max: f32,
    ) -> Result<Self, ShapeError> {
        let center = crate::common::finite3("center", center)?;
        let radius = crate::common::positive("radius", radius)?;
        let (z_min, z_max) = crate::common::z_range(z_min, z_max)?;
        let (z_min, z_max) = (z_min.max(-radius), z_max.min(radius));
        if z_min >= z_max {
            return Err(ShapeError::OutOfRange {
                name: "z_min",
                value: z_min,
                why: "z range misses the sphere",
            });
        }
        let clip = Clip::new((z_min, z_max), phi_max)?;
        Ok(Self {
            center,
            radius,
            clip,
            accuracy: Accuracy::default(),
        })
    }

    /// The same sphere kept where `z_min ≤ z − c_z ≤ z_max` (clamped to `[−r, r]`), with its
    /// `phi` cut unchanged.
    pub fn with_z_range(self, z_min: f32, z_max: f32) -> Result<Self, ShapeError> {
        let cut = Self::partial(self.center, self.radius, z_min, z_max, 360.0)?;
        Ok(Self {
            clip: Clip {
                phi_max: self.clip.phi_max,
                ..cut.clip
            },
            ..self
        })
    }

    /// The same sphere cut at `phi_max` degrees in `(0, 360]`, its z range unchanged.
    pub fn with_phi_max(mut self, phi_max: f32) -> Result<Self, ShapeError> {
        self.clip = Clip::new((self.clip.z_min, self.clip.z_max), phi_max)?;
        Ok(self)
    }

    crate::common::with_accuracy!("sphere");

    /// Centre.
    #[must_use]
    pub const fn center(&self) -> Vec3A {
        self.center
    }

    /// Radius.
    #[must_use]
    pub const fn radius(&self) -> f32 {
        self.radius
    }

    /// True when a z range or `phi_max` cuts part of the sphere away.
    #[must_use]
    pub fn is_partial(&self) -> bool {
        self.clip.z_min > -self.radius || self.clip.z_max < self.radius || self.clip.phi_max < TAU
    }

    /// Every root along `ray` that lies on the kept part, ascending.
    #[inline]
    fn roots(&self, ray: &Ray) -> Roots {
        let mut out = Roots::default();
        let c = d3(self.center);
        let (o, d) = (d3(ray.origin), d3(ray.dir));
        let keep = |t: f64| self.clip.keep(o + t * d - c).then_some(0);
        let r = f64::from(self.radius);
        if self.accuracy == Accuracy::Fast {
            // Textbook quadratic in f32.
            let f = ray.origin - self.center;
            let (a, h) = (ray.dir.length_squared(), f.dot(ray.dir));
            quadratic_naive(
                a,
                h,
                f.length_squared() - self.radius * self.radius,
                keep,
                &mut out,
            );
            return out;
        }
        // Compute the discriminant from the centre's distance to the line (RTG ch. 7).
        let f = o - c;
        let (a, h) = (d.length_squared(), f.dot(d));
        let l = f - (h / a) * d;
        let disc = a * (r - l.length()) * (r + l.length());
        let Some((t0, t1)) = quadratic_stable(a, h, f.length_squared() - r * r, disc) else {
            return out;
        };
        for t in [t0, t1] {
            let t = if self.accuracy == Accuracy::Exact {
                // Refine on |o + t·d − c|² − r² evaluated at the point.
                let q = f + t * d;
                newton_step(
                    t,
                    (q.length() - r) * (q.length() + r),
                    2.0 * q.dot(d),
                    1e-3 * t.abs() + 1e-300,
                )
            } else {
                t
            };
            if let Some(p) = keep(t) {
                out.push(t, p);
            }
        }
        out
    }
}

impl Intersect for Sphere {
    fn bounds(&self) -> Aabb {
        let (r, c) = (self.radius, self.center);
        let b = Aabb::new(
            Vec3A::new(c.x - r, c.y - r, c.z + self.clip.z_min),
            Vec3A::new(c.x + r, c.y + r, c.z + self.clip.z_max),
        );
        b.expand(gamma(4) * (c.abs() + r))
    }

    #[inline]
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        first_hit(ray, range, || self.roots(ray))
    }

    #[inline]
    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        // Refine the hit point by re-projecting it radially onto the sphere.
        let c = d3(self.center);
        let r = f64::from(self.radius);
        let q = hit_point(ray, hit) - c;
        let len = q.length();
        let n = if len > 0.0 {
            q / len
        } else {
            -d3(ray.dir).normalize_or(DVec3::Z)
        };
        let (p, p_error) = round_point(c + r * n, c.abs().max_element() + r);
        let normal = n.as_vec3a().normalize_or(Vec3A::Z);
        SurfaceHit {
            t: hit.t,
            p,
            p_error,
            normal,
            shading_normal: normal,
            uv: Vec2::new(self.clip.u(n), self.clip.v(r * n.z)),
            prim: NO_PRIM,
            part: 0,
        }
    }

    fn is_closed(&self) -> bool {
        !self.is_partial()
    }

    fn contains(&self, p: Vec3A) -> bool {
        !self.is_partial()
            && (d3(p) - d3(self.center)).length_squared() <= f64::from(self.radius).powi(2)
    }

    fn crossings(
        &self,
        ray: &Ray,
        range: Interval,
        out: &mut Crossings,
    ) -> Result<(), CrossingsError> {
        if !ray.is_valid() || range.is_empty() {
            return Ok(());
        }
        let (o, d, c) = (d3(ray.origin), d3(ray.dir), d3(self.center));
        let roots = self.roots(ray);
        // Two roots of one quadratic alternate: the first enters, the second leaves (at a
        // tangent touch the gradient's sign would be noise); one root alone (a partial
        // sphere's cut) follows the gradient.
        let pair = roots.len() == 2;
        for (i, (t, _)) in roots.iter().enumerate() {
            if range.contains(t as f32) {
                let entering = if pair {
                    i == 0
                } else {
                    (o + t * d - c).dot(d) < 0.0
                };
                out.push(Crossing {
                    hit: crate::common::hit_at(t, 0),
                    entering,
                });
            }
        }
        CrossingsError::check(out.len())
    }
}
