//! Plain shape parameters produced by the strategies, with their f64 implicit functions.
//!
//! The testkit cannot depend on `raycast-shapes` or `raycast-mesh` (they dev-depend on it),
//! so shapes are described here by their parameters; a test builds the real shape from them
//! and compares it with the f64 functions below and the oracles in [`crate::oracle`].
//! Sphere: `f = |p − c|² − r²`; quadric: `f = [p 1] Q [p 1]ᵀ`; mesh: distance to the
//! nearest triangle (Ericson, *Real-Time Collision Detection* §5.1.5), signed by the
//! parity of an f64 ray cast for closed meshes.

use crate::report::{bits, bits3};
use glam::{DMat4, DVec3, DVec4, Vec2, Vec3A};
use raycast_core::Aabb;
use std::fmt;

/// A triangle by its three vertices.
pub type Triangle = [Vec3A; 3];

/// A sphere: centre and radius.
#[derive(Clone, Copy, PartialEq)]
pub struct SphereParams {
    /// Centre.
    pub center: Vec3A,
    /// Radius (> 0).
    pub radius: f32,
}

impl SphereParams {
    /// `|p − c|² − r²`: negative inside.
    #[inline]
    #[must_use]
    pub fn implicit(&self, p: DVec3) -> f64 {
        let r = f64::from(self.radius);
        (p - self.center.as_dvec3()).length_squared() - r * r
    }

    /// `2(p − c)`.
    #[inline]
    #[must_use]
    pub fn gradient(&self, p: DVec3) -> DVec3 {
        2.0 * (p - self.center.as_dvec3())
    }

    /// The surface point at spherical parameters `uv ∈ [0,1]²` (`φ = 2πu`, `cos θ = 1 − 2v`).
    #[must_use]
    pub fn surface_point(&self, uv: Vec2) -> Vec3A {
        (self.center.as_dvec3() + f64::from(self.radius) * unit_from_uv(uv)).as_vec3a()
    }
}

/// The unit vector at spherical parameters `uv ∈ [0,1]²`.
#[must_use]
pub fn unit_from_uv(uv: Vec2) -> DVec3 {
    let phi = std::f64::consts::TAU * f64::from(uv.x);
    let z = 1.0 - 2.0 * f64::from(uv.y);
    let s = (1.0 - z * z).max(0.0).sqrt();
    DVec3::new(s * phi.cos(), s * phi.sin(), z)
}

impl fmt::Debug for SphereParams {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "SphereParams {{ center: {}, radius: {} }}",
            bits3(self.center),
            bits(self.radius)
        )
    }
}

/// Which canonical quadric a [`QuadricParams`] was made from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QuadricKind {
    /// `(x/a)² + (y/b)² + (z/c)² = 1`.
    Ellipsoid,
    /// `(x/a)² + (y/b)² − (z/c)² = 1`.
    Hyperboloid1,
    /// `(x/a)² + (y/b)² − (z/c)² = −1`.
    Hyperboloid2,
    /// `(x/a)² + (y/b)² = (z/c)²`.
    Cone,
    /// `(x/a)² + (y/b)² = 1`.
    Cylinder,
    /// `(x/a)² + (y/b)² = z`.
    Paraboloid,
}

/// A quadric `[p 1] Q [p 1]ᵀ = 0` with `Q` symmetric (16 numbers, row-major), clipped to `bounds`.
#[derive(Clone, Copy, PartialEq)]
pub struct QuadricParams {
    /// What it was made from.
    pub kind: QuadricKind,
    /// `Q`, row-major, symmetric.
    pub rows: [f32; 16],
    /// The clip box.
    pub bounds: Aabb,
}

impl QuadricParams {
    /// `Q` in f64.
    #[must_use]
    pub fn matrix(&self) -> DMat4 {
        DMat4::from_cols_array(&self.rows.map(f64::from)).transpose()
    }

    /// `[p 1] Q [p 1]ᵀ` (negative inside ellipsoids).
    #[must_use]
    pub fn implicit(&self, p: DVec3) -> f64 {
        let h = DVec4::new(p.x, p.y, p.z, 1.0);
        h.dot(self.matrix() * h)
    }

    /// `2 (Q [p 1]ᵀ).xyz`.
    #[must_use]
    pub fn gradient(&self, p: DVec3) -> DVec3 {
        2.0 * (self.matrix() * DVec4::new(p.x, p.y, p.z, 1.0)).truncate()
    }

    /// A point of the clipped surface: the first root along a line from the box centre in
    /// the direction given by `uv`, else along the same direction from near each corner of
    /// the box in turn, else the box centre.
    #[must_use]
    pub fn surface_point(&self, uv: Vec2) -> Vec3A {
        let c = self.bounds.center().as_dvec3();
        let half = self.bounds.extent().as_dvec3() * 0.5;
        let dir = unit_from_uv(uv);
        let keep = |p: DVec3| self.bounds.contains(p.as_vec3a());
        // From the centre first; where that ray finds no kept point (a sheet that fills a
        // corner of the box only), from points 0.9 of the way to each corner, so the aim
        // still lands on the surface.
        (0..9)
            .find_map(|k: u32| {
                let o = if k == 0 {
                    c
                } else {
                    let s = |bit: u32| if (k - 1) & bit == 0 { -0.9 } else { 0.9 };
                    c + DVec3::new(s(1), s(2), s(4)) * half
                };
                let ray = raycast_core::Ray::new(o.as_vec3a(), dir.as_vec3a());
                crate::oracle::quadric_roots(&self.matrix(), &ray)
                    .into_iter()
                    .map(|t| o + t * dir.as_vec3a().as_dvec3())
                    .find(|p| keep(*p))
            })
            .map_or(c.as_vec3a(), DVec3::as_vec3a)
    }
}

impl fmt::Debug for QuadricParams {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "QuadricParams {{ kind: {:?}, rows: [", self.kind)?;
        for (i, v) in self.rows.iter().enumerate() {
            write!(f, "{}{}", if i > 0 { ", " } else { "" }, bits(*v))?;
        }
        write!(
            f,
            "], bounds: {} .. {} }}",
            bits3(self.bounds.min),
            bits3(self.bounds.max)
        )
    }
}

/// An indexed triangle mesh in plain form.
#[derive(Clone, PartialEq)]
pub struct MeshParams {
    /// Vertex positions.
    pub positions: Vec<Vec3A>,
    /// Triangles as vertex indices (counter-clockwise seen from outside for closed meshes).
    pub indices: Vec<[u32; 3]>,
    /// True when every edge is shared by exactly two triangles.
    pub closed: bool,
}

impl fmt::Debug for MeshParams {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "MeshParams {{ closed: {}, positions: [", self.closed)?;
        for (i, p) in self.positions.iter().enumerate() {
            write!(f, "{}{}", if i > 0 { ", " } else { "" }, bits3(*p))?;
        }
        write!(f, "], indices: {:?} }}", self.indices)
    }
}

/// SplitMix64 of `x`: a deterministic hash for reproducible jitter.
pub(crate) use raycast_core::splitmix64 as mix;

/// A number in `[-1, 1)` from a hash.
fn unit_hash(x: u64) -> f64 {
    (mix(x) >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

impl MeshParams {
    /// An octahedron subdivided `level` times, projected to the unit sphere, each vertex then
    /// pushed radially by a factor in `1 ± jitter` (jitter < 1). Star-shaped about the
    /// origin, so closed and free of self-intersections; `8·4^level` triangles.
    #[must_use]
    pub fn star_sphere(level: u32, seed: u64, jitter: f64) -> Self {
        let mut pos: Vec<DVec3> = vec![
            DVec3::X,
            -DVec3::X,
            DVec3::Y,
            -DVec3::Y,
            DVec3::Z,
            -DVec3::Z,
        ];
        let mut tris: Vec<[u32; 3]> = vec![
            [0, 2, 4],
            [2, 1, 4],
            [1, 3, 4],
            [3, 0, 4],
            [2, 0, 5],
            [1, 2, 5],
            [3, 1, 5],
            [0, 3, 5],
        ];
        for _ in 0..level {
            let mut mid = std::collections::HashMap::new();
            let mut midpoint = |a: u32, b: u32, pos: &mut Vec<DVec3>| {
                *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                    pos.push(((pos[a as usize] + pos[b as usize]) * 0.5).normalize());
                    (pos.len() - 1) as u32
                })
            };
            let mut next = Vec::with_capacity(tris.len() * 4);
            for [a, b, c] in tris {
                let (ab, bc, ca) = (
                    midpoint(a, b, &mut pos),
                    midpoint(b, c, &mut pos),
                    midpoint(c, a, &mut pos),
                );
                next.extend([[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
            }
            tris = next;
        }
        let positions = pos
            .iter()
            .enumerate()
            .map(|(i, p)| (*p * (1.0 + jitter * unit_hash(seed ^ ((i as u64) << 1)))).as_vec3a())
            .collect();
        Self {
            positions,
            indices: tris,
            closed: true,
        }
    }

    /// Removes the triangles whose centroid has `z > z_min` (opening a cap); updates `closed`.
    pub fn remove_cap(&mut self, z_min: f32) {
        let pos = &self.positions;
        self.indices
            .retain(|t| t.iter().map(|i| pos[*i as usize].z).sum::<f32>() / 3.0 <= z_min);
        self.closed = self.edges_are_shared_twice();
    }

    /// A `grid × grid` height field over `[-1, 1]²` with heights in `±0.3` (open).
    #[must_use]
    pub fn height_field(grid: usize, seed: u64) -> Self {
        let g = grid.max(1);
        let mut positions = Vec::with_capacity((g + 1) * (g + 1));
        for j in 0..=g {
            for i in 0..=g {
                let (x, y) = (
                    2.0 * i as f64 / g as f64 - 1.0,
                    2.0 * j as f64 / g as f64 - 1.0,
                );
                let z =
                    0.3 * unit_hash(seed ^ ((j * (g + 1) + i) as u64).wrapping_mul(0x1000_0001));
                positions.push(DVec3::new(x, y, z).as_vec3a());
            }
        }
        let at = |i: usize, j: usize| (j * (g + 1) + i) as u32;
        let mut indices = Vec::with_capacity(2 * g * g);
        for j in 0..g {
            for i in 0..g {
                indices.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
                indices.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
            }
        }
        Self {
            positions,
            indices,
            closed: false,
        }
    }

    /// The mesh scaled by `scale` about the origin, then moved by `offset`.
    #[must_use]
    pub fn place(mut self, scale: f32, offset: Vec3A) -> Self {
        for p in &mut self.positions {
            *p = (p.as_dvec3() * f64::from(scale) + offset.as_dvec3()).as_vec3a();
        }
        self
    }

    /// Triangle `i`'s vertices.
    #[inline]
    #[must_use]
    pub fn triangle(&self, i: usize) -> Triangle {
        self.indices[i].map(|v| self.positions[v as usize])
    }

    /// The box holding every vertex.
    #[must_use]
    pub fn bounds(&self) -> Aabb {
        Aabb::from_points(self.positions.iter().copied())
    }

    /// True when every edge is used by exactly two triangles, once in each direction.
    #[must_use]
    pub fn edges_are_shared_twice(&self) -> bool {
        let mut count = std::collections::HashMap::new();
        for t in &self.indices {
            for k in 0..3 {
                *count.entry((t[k], t[(k + 1) % 3])).or_insert(0u32) += 1;
            }
        }
        !self.indices.is_empty()
            && count
                .iter()
                .all(|(&(a, b), &n)| n == 1 && count.get(&(b, a)) == Some(&1))
    }

    /// The nearest triangle to `p` and the distance to it (f64, brute force).
    #[must_use]
    pub fn nearest(&self, p: DVec3) -> Option<(f64, usize)> {
        (0..self.indices.len())
            .map(|i| (closest_on_triangle(p, &self.triangle(i)).distance(p), i))
            .min_by(|a, b| a.0.total_cmp(&b.0))
    }

    /// Unit normal `(p1 − p0) × (p2 − p0)` of triangle `i` (zero when degenerate).
    #[must_use]
    pub fn normal(&self, i: usize) -> DVec3 {
        let [a, b, c] = self.triangle(i).map(|v| v.as_dvec3());
        (b - a).cross(c - a).normalize_or_zero()
    }

    /// True when `p` is inside the closed mesh: parity of an f64 ray cast in a direction
    /// no test geometry is aligned with.
    #[must_use]
    pub fn contains(&self, p: DVec3) -> bool {
        let d = DVec3::new(0.577_215_664_9, 0.313_029_995_6, 0.759_014_182_3);
        let n = (0..self.indices.len())
            .filter(|&i| {
                crate::oracle::triangle_f64(&self.triangle(i).map(|v| v.as_dvec3()), p, d)
                    .is_some_and(|h| h.0 > 0.0)
            })
            .count();
        n % 2 == 1
    }

    /// The distance to the surface, negative inside a closed mesh; for open meshes signed by
    /// the side of the nearest triangle's plane.
    #[must_use]
    pub fn implicit(&self, p: DVec3) -> f64 {
        let Some((dist, i)) = self.nearest(p) else {
            return f64::INFINITY;
        };
        if self.closed {
            if self.contains(p) { -dist } else { dist }
        } else {
            let q = self.positions[self.indices[i][0] as usize].as_dvec3();
            if self.normal(i).dot(p - q) < 0.0 {
                -dist
            } else {
                dist
            }
        }
    }

    /// The normal of the nearest triangle (the gradient of [`MeshParams::implicit`] on faces).
    #[must_use]
    pub fn gradient(&self, p: DVec3) -> DVec3 {
        self.nearest(p).map_or(DVec3::ZERO, |(_, i)| self.normal(i))
    }

    /// A point inside triangle `uv.x · count` at barycentrics from `uv.y` (aim targets).
    #[must_use]
    pub fn surface_point(&self, uv: Vec2) -> Vec3A {
        let n = self.indices.len();
        let i = ((uv.x * n as f32) as usize).min(n - 1);
        let [a, b, c] = self.triangle(i).map(|v| v.as_dvec3());
        let (s, t) = (f64::from(uv.y).sqrt(), f64::from(uv.x * n as f32).fract());
        (a * (1.0 - s) + b * (s * (1.0 - t)) + c * (s * t)).as_vec3a()
    }
}

/// The closest point to `p` on triangle `t` (Ericson §5.1.5), in f64.
#[must_use]
pub fn closest_on_triangle(p: DVec3, t: &Triangle) -> DVec3 {
    let [a, b, c] = t.map(|v| v.as_dvec3());
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = va + vb + vc;
    if denom == 0.0 {
        // Degenerate triangle: the nearest of its edges' endpoints is close enough.
        return [a, b, c]
            .into_iter()
            .min_by(|x, y| x.distance(p).total_cmp(&y.distance(p)))
            .unwrap_or(a);
    }
    a + ab * (vb / denom) + ac * (vc / denom)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn star_sphere_is_closed_and_contains_its_centre() {
        for level in 0..3 {
            let m = MeshParams::star_sphere(level, 3, 0.3);
            assert_eq!(m.indices.len(), 8 << (2 * level));
            assert!(m.closed && m.edges_are_shared_twice());
            assert!(m.contains(DVec3::ZERO) && !m.contains(DVec3::splat(2.0)));
            assert!(m.implicit(DVec3::ZERO) < 0.0 && m.implicit(DVec3::new(0.0, 0.0, 3.0)) > 0.0);
            // Outward orientation: the normal of the face nearest +z points up.
            assert!(m.gradient(DVec3::new(0.0, 0.0, 5.0)).z > 0.0);
        }
        let mut open = MeshParams::star_sphere(1, 3, 0.3);
        open.remove_cap(0.2);
        assert!(!open.closed && open.indices.len() < 32);
        assert!(!MeshParams::height_field(3, 1).edges_are_shared_twice());
    }

    #[test]
    fn closest_point_regions() {
        let t = [Vec3A::ZERO, Vec3A::X, Vec3A::Y];
        assert!(
            closest_on_triangle(DVec3::new(0.2, 0.2, 1.0), &t).distance(DVec3::new(0.2, 0.2, 0.0))
                < 1e-15
        );
        assert_eq!(
            closest_on_triangle(DVec3::new(-1.0, -1.0, 0.0), &t),
            DVec3::ZERO
        );
        assert_eq!(
            closest_on_triangle(DVec3::new(0.5, -1.0, 0.0), &t),
            DVec3::new(0.5, 0.0, 0.0)
        );
        assert_eq!(
            closest_on_triangle(DVec3::new(1.0, 1.0, 0.0), &t),
            DVec3::new(0.5, 0.5, 0.0)
        );
    }

    #[test]
    fn implicit_functions_vanish_on_their_surfaces() {
        let s = SphereParams {
            center: Vec3A::new(1.0, 2.0, 3.0),
            radius: 2.0,
        };
        let p = s.surface_point(Vec2::new(0.3, 0.7)).as_dvec3();
        assert!(s.implicit(p).abs() < 1e-5 && s.gradient(p).dot(p - s.center.as_dvec3()) > 0.0);
        let q = QuadricParams {
            kind: QuadricKind::Ellipsoid,
            rows: [
                1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -4.0,
            ],
            bounds: Aabb::new(Vec3A::splat(-3.0), Vec3A::splat(3.0)),
        };
        let p = q.surface_point(Vec2::new(0.1, 0.4)).as_dvec3();
        assert!((p.length() - 2.0).abs() < 1e-6, "{p}");
        assert!(
            q.implicit(DVec3::ZERO) < 0.0 && (q.gradient(p).normalize() - p / 2.0).length() < 1e-6
        );
    }
}
