//! Infinite plane `n·(p − r) = 0`: `t = n·(r − o) / n·d`,
//! evaluated in f64 from the f32 inputs (products exact, three sums), so `t` is within
//! `γ64(8)` of the exact root; the hit point is projected back onto the plane in f64 and its
//! error is the f32 rounding of its coordinates (see `common::round_point`). A ray in the
//! plane (`n·d = 0`) gives a NaN or infinite `t`: a miss.

use crate::ShapeError;
use crate::common::{d3, finite3, hit_at, hit_point, round_point};
use glam::{Vec2, Vec3A};
use raycast_core::{Aabb, Hit, Intersect, Interval, NO_PRIM, Ray, SurfaceHit};

/// The plane through `point` with unit normal `normal`; an open surface whose normal is `normal`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    point: Vec3A,
    normal: Vec3A,
}

impl Plane {
    /// The plane through `point` with normal `normal` (normalised here).
    pub fn new(point: Vec3A, normal: Vec3A) -> Result<Self, ShapeError> {
        let point = finite3("point", point)?;
        let normal = finite3("normal", normal)?;
        let normal = normal
            .try_normalize()
            .ok_or(ShapeError::ZeroVector("normal"))?;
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
        if !ray.is_valid() || range.is_empty() {
            return None;
        }
        let n = d3(self.normal);
        let t = n.dot(d3(self.point) - d3(ray.origin)) / n.dot(d3(ray.dir));
        (t.is_finite() && range.contains(t as f32)).then(|| hit_at(t, 0))
    }

    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        // Project the ray point back onto the plane in f64.
        let (n, r) = (d3(self.normal), d3(self.point));
        let p0 = hit_point(ray, hit);
        let p64 = p0 - n * n.dot(p0 - r);
        let (p, p_error) = round_point(p64, p64.abs().max_element() + r.abs().max_element());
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
            part: 0,
        }
    }
}
