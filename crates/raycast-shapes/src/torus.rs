//! Torus about the z axis, `(x² + y² + z² + R² − r²)² − 4R²(x² + y²) = 0` (Hanrahan 1983;
//! pbrt-v3's torus), a closed solid with outward normals. Along the ray, with the origin
//! first moved to where the ray enters the torus's box (keeping the coefficients small for
//! far rays) and a unit direction, the quartic in `s` is
//! `s⁴ + 4b s³ + (4b² + 2k − 4R²(d_x² + d_y²)) s² + (4bk − 8R²(o_x d_x + o_y d_y)) s + k² − 4R²(o_x² + o_y²)`
//! with `b = o·d`, `k = |o|² + R² − r²`, in f64; its roots in the box are isolated by
//! [`poly`](crate::poly) (derivative sequence + Illinois) to a width set by the accuracy:
//! `Fast` 1e-4·r, `Robust` 1e-12·(R + r), `Exact` as `Robust` plus one Newton step on `f`
//! at the point. The hit point is projected onto the torus in closed form (nearest point of
//! the tube circle's sphere: `c + r·(p − c)/|p − c|`, `c = R·(x, y, 0)/ρ`), so its error is
//! the f32 rounding of its coordinates.

use crate::ShapeError;
use crate::common::{
    Roots, d3, first_hit, hit_at, hit_point, newton_step, phi_of, positive, round_point,
};
use glam::{DVec3, Vec2, Vec3A};
use raycast_core::roots::{Found, roots_in};
use raycast_core::{
    Aabb, Accuracy, Crossing, Crossings, CrossingsError, Hit, Intersect, Interval, NO_PRIM, Ray,
    SurfaceHit, gamma,
};

/// A ring torus: the tube of `minor_radius` around the circle of `major_radius` in the
/// `z = 0` plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Torus {
    major_radius: f32,
    minor_radius: f32,
    accuracy: Accuracy,
}

impl Torus {
    /// The torus with `0 < minor_radius ≤ major_radius` (a spindle torus, whose surface
    /// passes through itself, is refused).
    pub fn new(major_radius: f32, minor_radius: f32) -> Result<Self, ShapeError> {
        let major_radius = positive("major_radius", major_radius)?;
        let minor_radius = positive("minor_radius", minor_radius)?;
        if minor_radius > major_radius {
            return Err(ShapeError::OutOfRange {
                name: "minor_radius",
                value: minor_radius,
                why: "must not exceed major_radius (spindle tori are not supported)",
            });
        }
        Ok(Self {
            major_radius,
            minor_radius,
            accuracy: Accuracy::default(),
        })
    }

    crate::common::with_accuracy!("torus");

    /// `f(p)` in f64 (negative inside).
    #[inline]
    fn value(&self, p: DVec3) -> f64 {
        let (big, small) = (f64::from(self.major_radius), f64::from(self.minor_radius));
        let k = p.length_squared() + big * big - small * small;
        k * k - 4.0 * big * big * (p.x * p.x + p.y * p.y)
    }

    /// `∇f(p)`.
    #[inline]
    fn grad(&self, p: DVec3) -> DVec3 {
        let (big, small) = (f64::from(self.major_radius), f64::from(self.minor_radius));
        let k = p.length_squared() + big * big - small * small;
        4.0 * k * p - 8.0 * big * big * DVec3::new(p.x, p.y, 0.0)
    }

    /// Every root along `ray` within `range` (and a few ulps past its ends), ascending.
    fn roots(&self, ray: &Ray, range: Interval) -> Roots {
        let mut out = Roots::default();
        // `k` f32 ulps of `t` (`k·2⁻²³·|t|`, at least `2k` units of rounding `u = 2⁻²⁴`).
        let ulps = |k: f64, t: f32| k * f64::from(crate::common::ULP) * f64::from(t.abs());
        // Clip the box against the range widened by four ulps on both ends. The box's near
        // bound is not widened as its far bound is (`clip_slab`), so it may lie past the true
        // entry by its rounding, γ(3)·|t|: a root at the box's face, whose rounded t is the
        // end of a range cut at it (`[min, t]`), may sit just before that bound. The cut end
        // rounds by u, so the end must move by more than γ(3) + 2u: 8u does.
        let wide = Interval::new(
            (f64::from(range.min) - ulps(4.0, range.min)) as f32,
            (f64::from(range.max) + ulps(4.0, range.max)) as f32,
        );
        let Some(span) = self.bounds().intersect_ray(ray, wide) else {
            return out;
        };
        let (big, small) = (f64::from(self.major_radius), f64::from(self.minor_radius));
        // Move the origin to the box entry and use a unit direction: t = t_in + s/|d|.
        let len = d3(ray.dir).length();
        let d = d3(ray.dir) / len;
        // Two f32 ulps (4u ≥ γ(3)) wider on both ends of the span: the box's near bound may
        // lie past its true entry by γ(3)·|t|, and a root whose f64 value lies just outside
        // an f32 end of the range may still round into it (the caller checks the rounded t).
        let widen = |t: f32| ulps(2.0, t);
        let t_in = f64::from(span.min) - widen(span.min);
        let o = d3(ray.origin) + t_in * d3(ray.dir);
        let s_max = (f64::from(span.max) + widen(span.max) - t_in) * len;
        let (b, k) = (o.dot(d), o.length_squared() + big * big - small * small);
        let r4 = 4.0 * big * big;
        let c = [
            k * k - r4 * (o.x * o.x + o.y * o.y),
            4.0 * b * k - 2.0 * r4 * (o.x * d.x + o.y * d.y),
            4.0 * b * b + 2.0 * k - r4 * (d.x * d.x + d.y * d.y),
            4.0 * b,
            1.0,
        ];
        let tol = match self.accuracy {
            Accuracy::Fast => 1e-4 * small,
            _ => 1e-12 * (big + small),
        };
        let mut found = Found::default();
        roots_in(&c, 0.0, s_max, tol, &mut found);
        let (o0, d0) = (d3(ray.origin), d3(ray.dir));
        for &(s, _, _) in found.as_slice() {
            let mut t = t_in + s / len;
            if self.accuracy == Accuracy::Exact {
                let p = o0 + t * d0;
                t = newton_step(t, self.value(p), self.grad(p).dot(d0), tol / len);
            }
            out.push(t, 0);
        }
        out
    }
}

impl Intersect for Torus {
    fn bounds(&self) -> Aabb {
        let (xy, z) = (self.major_radius + self.minor_radius, self.minor_radius);
        let b = Vec3A::new(xy, xy, z);
        Aabb::new(-b, b).expand(gamma(4) * b)
    }

    #[inline]
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        first_hit(ray, range, || self.roots(ray, range))
    }

    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        // Project onto the torus: nearest point of the sphere of radius r about the nearest
        // point c of the core circle.
        let (big, small) = (f64::from(self.major_radius), f64::from(self.minor_radius));
        let q = hit_point(ray, hit);
        let rho = (q.x * q.x + q.y * q.y).sqrt();
        let axis = if rho > 0.0 {
            DVec3::new(q.x / rho, q.y / rho, 0.0)
        } else {
            DVec3::X
        };
        let c = big * axis;
        let n = (q - c).normalize_or(axis);
        let (p, p_error) = round_point(c + small * n, big + small);
        let normal = n.as_vec3a().normalize_or(Vec3A::Z);
        let u = phi_of(q.x, q.y) / std::f64::consts::TAU;
        let v = phi_of(n.dot(axis), n.z) / std::f64::consts::TAU;
        SurfaceHit {
            t: hit.t,
            p,
            p_error,
            normal,
            shading_normal: normal,
            uv: Vec2::new(u as f32, v as f32),
            prim: NO_PRIM,
            part: 0,
        }
    }

    fn is_closed(&self) -> bool {
        true
    }

    fn contains(&self, p: Vec3A) -> bool {
        self.value(d3(p)) <= 0.0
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
        let (o, d) = (d3(ray.origin), d3(ray.dir));
        for (t, _) in self.roots(ray, range).iter() {
            if range.contains(t as f32) {
                out.push(Crossing {
                    hit: hit_at(t, 0),
                    entering: self.grad(o + t * d).dot(d) < 0.0,
                });
            }
        }
        CrossingsError::check(out.len())
    }
}
