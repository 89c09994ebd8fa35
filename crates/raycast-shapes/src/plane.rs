//! Infinite plane `n·(p − r) = 0` (notes, "Implicit Surfaces"): `t = n·(r − o) / n·d`.

use crate::ShapeError;
use raycast_core::{Aabb, Hit, Interval, Intersect, NO_PRIM, Ray, SurfaceHit, gamma};
use glam::{Vec2, Vec3A};

/// The plane through `point` with unit normal `normal`; an open surface whose normal is `normal`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    point: Vec3A,
    normal: Vec3A,
}

impl Plane {
    /// The plane through `point` with normal `normal` (normalised here).
    pub fn new(point: Vec3A, normal: Vec3A) -> Result<Self, ShapeError> {
        if !point.is_finite() {
            return Err(ShapeError::NotFinite("point"));
        }
        if !normal.is_finite() {
            return Err(ShapeError::NotFinite("normal"));
        }
        let normal = normal.try_normalize().ok_or(ShapeError::ZeroVector("normal"))?;
        Ok(Self { point, normal })
    }

    /// A point on the plane.
    #[must_use]
    pub const fn point(&self) -> Vec3A {
        self.point
    }

    /// The unit normal.
    #[must_use]
    pub const fn normal(&self) -> Vec3A {
        self.normal
    }
}

impl Intersect for Plane {
    fn bounds(&self) -> Aabb {
        Aabb::INFINITE
    }

    #[inline]
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        if !ray.is_valid() {
            return None;
        }
        let denom = self.normal.dot(ray.dir);
        let t = self.normal.dot(self.point - ray.origin) / denom;
        (t.is_finite() && range.contains(t)).then(|| Hit::at(t))
    }

    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        // Project the ray point back onto the plane; what remains is the rounding of the
        // projection (a few ulps of the coordinates).
        let p0 = ray.at(hit.t);
        let p = p0 - self.normal * self.normal.dot(p0 - self.point);
        let p_error = gamma(7) * (p.abs() + self.point.abs());
        let tangent = self.normal.any_orthonormal_vector();
        let bitangent = self.normal.cross(tangent);
        let d = p - self.point;
        SurfaceHit {
            t: hit.t,
            p,
            p_error,
            normal: self.normal,
            shading_normal: self.normal,
            uv: Vec2::new(d.dot(tangent), d.dot(bitangent)),
            prim: NO_PRIM,
        }
    }
}
