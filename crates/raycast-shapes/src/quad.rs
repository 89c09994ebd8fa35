//! Parallelogram `c + u·e_u + v·e_v`, `u, v ∈ [0, 1]` (a rectangle when the edges are
//! perpendicular; Mitsuba 3's `rectangle`, Cycles' quad light): the plane's
//! `t = n·(c − o) / n·d` in f64 from the f32 inputs, as for [`crate::Plane`], then
//! `u = (p − c)·a_u`, `v = (p − c)·a_v` with the dual edges
//! `a_u = (e_v × n) / ((e_u × e_v)·n)`, `a_v = (n × e_u) / ((e_u × e_v)·n)` kept in f64, so
//! `p − c = u·e_u + v·e_v` holds for any point of the plane. Open, one-sided in its normal
//! only: `n = e_u × e_v / |e_u × e_v|` (counter-clockwise edges face the viewer). A ray in
//! the quad's plane gives a NaN or infinite `t`: a miss.

use crate::ShapeError;
use crate::common::{d3, finite3, hit_at, hit_point, round_point};
use glam::{DVec3, Vec2, Vec3A};
use raycast_core::{Aabb, Hit, Intersect, Interval, NO_PRIM, Ray, SurfaceHit};

/// A flat parallelogram with one corner at `corner` and edges `edge_u`, `edge_v`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quad {
    corner: Vec3A,
    edge_u: Vec3A,
    edge_v: Vec3A,
    normal: Vec3A,
    /// The normal `e_u × e_v` in f64: unnormalised for the plane test, and unit (to f64
    /// rounding, not the f32 `normal`'s) to project hit points onto the plane.
    n64: DVec3,
    unit64: DVec3,
    /// The dual edges: `u = (p − c)·dual_u`.
    dual_u: DVec3,
    dual_v: DVec3,
    area: f32,
    /// `1 / area` (zero when the area underflows f32): the sampling density.
    inv_area: f32,
}

impl Quad {
    /// The parallelogram with a corner at `corner` and edges `edge_u`, `edge_v` leaving it
    /// (finite and not parallel).
    pub fn new(corner: Vec3A, edge_u: Vec3A, edge_v: Vec3A) -> Result<Self, ShapeError> {
        let corner = finite3("corner", corner)?;
        let edge_u = finite3("edge_u", edge_u)?;
        let edge_v = finite3("edge_v", edge_v)?;
        let (eu, ev) = (d3(edge_u), d3(edge_v));
        if eu == DVec3::ZERO {
            return Err(ShapeError::ZeroVector("edge_u"));
        }
        let n64 = eu.cross(ev);
        let len2 = n64.length_squared();
        // Parallel (or zero) edges span no area; so do edges whose cross product the f32
        // normal cannot represent.
        let normal = (n64 / len2.sqrt()).as_vec3a();
        if !(len2 > 0.0) || !normal.is_finite() || normal == Vec3A::ZERO {
            return Err(ShapeError::OutOfRange {
                name: "edge_v",
                value: edge_v.length(),
                why: "must not be parallel to `edge_u` (the quad would have no area)",
            });
        }
        Ok(Self {
            corner,
            edge_u,
            edge_v,
            normal,
            n64,
            unit64: n64 / len2.sqrt(),
            dual_u: ev.cross(n64) / len2,
            dual_v: n64.cross(eu) / len2,
            area: len2.sqrt() as f32,
            inv_area: if len2.sqrt() as f32 > 0.0 {
                (1.0 / len2.sqrt()) as f32
            } else {
                0.0
            },
        })
    }

    /// The corner `uv = (0, 0)` lies at.
    #[must_use]
    pub const fn corner(&self) -> Vec3A {
        self.corner
    }

    /// The edges from the corner: `(e_u, e_v)`.
    #[must_use]
    pub const fn edges(&self) -> (Vec3A, Vec3A) {
        (self.edge_u, self.edge_v)
    }

    /// The unit normal `e_u × e_v / |e_u × e_v|`.
    #[must_use]
    pub const fn normal(&self) -> Vec3A {
        self.normal
    }

    /// The area `|e_u × e_v|`.
    #[must_use]
    pub const fn area(&self) -> f32 {
        self.area
    }

    /// `1 / area`, the density of a point chosen uniformly by area; zero when the area
    /// underflows f32 (such a quad cannot be sampled).
    #[must_use]
    pub const fn inv_area(&self) -> f32 {
        self.inv_area
    }

    /// The surface parameters of a point `p` of the quad's plane.
    #[inline]
    fn uv_of(&self, p: DVec3) -> (f64, f64) {
        let q = p - d3(self.corner);
        (q.dot(self.dual_u), q.dot(self.dual_v))
    }
}

impl Intersect for Quad {
    fn bounds(&self) -> Aabb {
        let c = self.corner;
        let (u, v) = (c + self.edge_u, c + self.edge_v);
        let far = u + self.edge_v;
        Aabb::new(c.min(u).min(v).min(far), c.max(u).max(v).max(far))
    }

    #[inline]
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        if !ray.is_valid() || range.is_empty() {
            return None;
        }
        let o = d3(ray.origin);
        let d = d3(ray.dir);
        let t = self.n64.dot(d3(self.corner) - o) / self.n64.dot(d);
        if !(t.is_finite() && range.contains(t as f32)) {
            return None;
        }
        let (u, v) = self.uv_of(o + t * d);
        ((0.0..=1.0).contains(&u) && (0.0..=1.0).contains(&v)).then(|| Hit {
            // Reported early: the surface record takes them from here.
            uv: Vec2::new(u as f32, v as f32),
            ..hit_at(t, 0)
        })
    }

    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        // Project the ray point back onto the plane in f64, as the plane does.
        let (n, c) = (self.unit64, d3(self.corner));
        let p0 = hit_point(ray, hit);
        let p64 = p0 - n * n.dot(p0 - c);
        let (p, p_error) = round_point(p64, p64.abs().max_element() + c.abs().max_element());
        SurfaceHit {
            t: hit.t,
            p,
            p_error,
            normal: self.normal,
            shading_normal: self.normal,
            uv: hit.uv,
            prim: NO_PRIM,
            part: 0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f32, y: f32, z: f32) -> Vec3A {
        Vec3A::new(x, y, z)
    }

    #[test]
    fn bad_edges_are_errors_naming_the_edge() {
        let c = Vec3A::ZERO;
        assert_eq!(
            Quad::new(c, Vec3A::ZERO, Vec3A::Y),
            Err(ShapeError::ZeroVector("edge_u"))
        );
        let e = Quad::new(c, Vec3A::X, 2.0 * Vec3A::X).unwrap_err();
        assert_eq!(e.parameter(), Some("edge_v"));
        assert_eq!(
            Quad::new(v(f32::NAN, 0.0, 0.0), Vec3A::X, Vec3A::Y),
            Err(ShapeError::NotFinite("corner"))
        );
        // Edges too short for an f32 normal's cross product still give a unit normal.
        let tiny = Quad::new(c, 1e-30 * Vec3A::X, 1e-30 * Vec3A::Y).unwrap();
        assert_eq!(tiny.normal(), Vec3A::Z);
    }

    #[test]
    fn a_slanted_parallelogram_is_hit_inside_only() {
        // Corner (1, 1, 1), edges (2, 0, 0) and (1, 1, 0): a parallelogram at z = 1.
        let q = Quad::new(v(1.0, 1.0, 1.0), v(2.0, 0.0, 0.0), v(1.0, 1.0, 0.0)).unwrap();
        assert_eq!(q.normal(), Vec3A::Z);
        assert_eq!(q.area(), 2.0);
        let down = |x: f32, y: f32| Ray::new(v(x, y, 5.0), -Vec3A::Z);
        let h = q
            .intersect_surface(&down(2.5, 1.5), Interval::POSITIVE)
            .unwrap();
        assert_eq!((h.t, h.p), (4.0, v(2.5, 1.5, 1.0)));
        assert!((h.uv - Vec2::new(0.5, 0.5)).abs().max_element() < 1e-6);
        // Inside its bounding box but outside the slanted edge.
        assert!(q.intersect(&down(1.2, 1.9), Interval::POSITIVE).is_none());
        // Beyond the far edge, and in the plane.
        assert!(q.intersect(&down(4.2, 1.5), Interval::POSITIVE).is_none());
        let grazing = Ray::new(v(0.0, 1.5, 1.0), Vec3A::X);
        assert!(q.intersect(&grazing, Interval::POSITIVE).is_none());
        // The range is honoured.
        assert!(
            q.intersect(&down(2.5, 1.5), Interval::new(0.0, 3.9))
                .is_none()
        );
    }

    /// Far out and tiny: the centre is hit, a point just past an edge (by 1e-3 of the edge,
    /// or 4 ulps of the position where that is more) is not, from rays of any length.
    #[test]
    fn huge_offsets_and_tiny_sizes_keep_the_edges() {
        for (at, size) in [(1e6, 1.0), (0.0, 1e-4), (-3e4, 1e-2), (1.0, 1e4)] {
            let c = Vec3A::splat(at);
            let q = Quad::new(c, v(size, 0.0, 0.0), v(0.0, size, 0.0)).unwrap();
            let past = (1e-3f32).max(4.0 * f32::EPSILON * at.abs() / size);
            for len in [1e-3, 1.0, 1e3] {
                let down =
                    |x: f32, y: f32| Ray::new(c + v(x * size, y * size, size), v(0.0, 0.0, -len));
                // The centre as f32 can place it, in units of the edge.
                let r = down(0.5, 0.5);
                let want = ((r.origin - c).as_dvec3() / f64::from(size)).truncate();
                let h = q.intersect_surface(&r, Interval::POSITIVE).unwrap();
                assert!(
                    (h.uv.as_dvec2() - want).abs().max_element() < 1e-3,
                    "{h:?} {want}"
                );
                assert!(
                    q.intersect(&down(1.0 + past, 0.5), Interval::POSITIVE)
                        .is_none()
                );
                assert!(q.intersect(&down(0.5, -past), Interval::POSITIVE).is_none());
            }
        }
    }
}
