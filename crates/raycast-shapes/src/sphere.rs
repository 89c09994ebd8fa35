//! Sphere `|p − c|² = r²` (notes, "Quadrics - Sphere"), solved with the numerically stable
//! quadratic of Haines et al., *Ray Tracing Gems* ch. 7.

use crate::ShapeError;
use raycast_core::{Aabb, Hit, Interval, Intersect, NO_PRIM, Ray, SurfaceHit, gamma};
use glam::{Vec2, Vec3A};

/// A full sphere; a closed solid with outward normals.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    center: Vec3A,
    radius: f32,
}

impl Sphere {
    /// The sphere with `center` and `radius > 0`.
    pub fn new(center: Vec3A, radius: f32) -> Result<Self, ShapeError> {
        if !center.is_finite() {
            return Err(ShapeError::NotFinite("center"));
        }
        if !radius.is_finite() {
            return Err(ShapeError::NotFinite("radius"));
        }
        if radius <= 0.0 {
            return Err(ShapeError::NotPositive("radius", radius));
        }
        Ok(Self { center, radius })
    }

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

    /// Both roots `t0 ≤ t1` of the ray/sphere quadratic, or `None` when the ray misses.
    #[inline]
    fn roots(&self, ray: &Ray) -> Option<(f32, f32)> {
        // Ray Tracing Gems ch. 7: with f = o − c, b' = −f·d, the discriminant is
        // r² − |f − (f·d̂)d̂|², which has no catastrophic cancellation for far spheres.
        let f = ray.origin - self.center;
        let a = ray.dir.length_squared();
        let b = -f.dot(ray.dir);
        let l = f + (b / a) * ray.dir;
        let disc = a * (self.radius * self.radius - l.length_squared());
        if !(disc >= 0.0) {
            return None;
        }
        let c = f.length_squared() - self.radius * self.radius;
        let q = b + disc.sqrt().copysign(b);
        let (t0, t1) = (c / q, q / a);
        Some(if t0 <= t1 { (t0, t1) } else { (t1, t0) })
    }
}

impl Intersect for Sphere {
    fn bounds(&self) -> Aabb {
        Aabb::new(self.center - self.radius, self.center + self.radius)
    }

    #[inline]
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        if !ray.is_valid() {
            return None;
        }
        let (t0, t1) = self.roots(ray)?;
        [t0, t1].into_iter().find(|t| range.contains(*t)).map(Hit::at)
    }

    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        // Refine the hit point by re-projecting it onto the sphere (pbrt-v4 §6.8.5):
        // the error is then γ(5)·|p − c| per component, independent of t.
        let d = ray.at(hit.t) - self.center;
        let d = d * (self.radius / d.length());
        let p = self.center + d;
        let p_error = gamma(5) * d.abs() + gamma(1) * p.abs();
        let n = d / self.radius;
        let phi = n.y.atan2(n.x).rem_euclid(std::f32::consts::TAU);
        SurfaceHit {
            t: hit.t,
            p,
            p_error,
            normal: n,
            shading_normal: n,
            uv: Vec2::new(phi / std::f32::consts::TAU, n.z.clamp(-1.0, 1.0).acos() / std::f32::consts::PI),
            prim: NO_PRIM,
        }
    }

    fn is_closed(&self) -> bool {
        true
    }

    fn contains(&self, p: Vec3A) -> bool {
        (p - self.center).length_squared() <= self.radius * self.radius
    }
}
