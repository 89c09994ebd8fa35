//! Triangles as area lights: [`TriangleLight`] holds world-space triangles (a mesh's, or the
//! emissive part of one, placed by its transforms) and samples them uniformly by area
//! (pbrt-v4 §6.5.4): a triangle picked from the discrete area CDF, a point on it by the
//! square-root warp. The density per area is `1 / A_total` everywhere on the set. A quad is
//! two triangles.

use crate::Mesh;
use glam::{Vec2, Vec3A};
use raycast_core::{SampleShape, ShapeSample, Transform, uniform_triangle};

/// Triangles sampled uniformly by total area.
#[derive(Clone, Debug, Default)]
pub struct TriangleLight {
    tris: Vec<[Vec3A; 3]>,
    /// Each triangle's unit normal (zero for a degenerate one), computed once.
    normals: Vec<Vec3A>,
    /// Running area sums, `cdf[i]` = area of triangles `0..=i`.
    cdf: Vec<f32>,
    area: f32,
}

impl TriangleLight {
    /// The set of `triangles` (world space); degenerate ones are kept but never chosen.
    #[must_use]
    pub fn new(triangles: impl IntoIterator<Item = [Vec3A; 3]>) -> Self {
        let tris: Vec<[Vec3A; 3]> = triangles.into_iter().collect();
        let mut sum = 0.0f64;
        let cdf = tris
            .iter()
            .map(|t| {
                let a = 0.5 * (t[1] - t[0]).cross(t[2] - t[0]).length();
                sum += f64::from(if a.is_finite() { a } else { 0.0 });
                sum as f32
            })
            .collect();
        let normals = tris
            .iter()
            .map(|t| (t[1] - t[0]).cross(t[2] - t[0]).normalize_or_zero())
            .collect();
        Self {
            tris,
            normals,
            cdf,
            area: sum as f32,
        }
    }

    /// The triangles `prims` of `mesh` (every one when `None`), placed by `transform`.
    #[must_use]
    pub fn from_mesh(mesh: &Mesh, transform: &Transform, prims: Option<&[u32]>) -> Self {
        let data = mesh.data();
        let tri = |i: usize| {
            let [a, b, c] = data.indices[i];
            [a, b, c].map(|v| transform.point(data.positions[v as usize]))
        };
        match prims {
            None => Self::new((0..data.indices.len()).map(tri)),
            Some(p) => Self::new(p.iter().map(|&i| tri(i as usize))),
        }
    }

    /// Number of triangles.
    #[must_use]
    pub fn len(&self) -> usize {
        self.tris.len()
    }

    /// True when the set holds no triangle.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.tris.is_empty()
    }

    /// The triangles.
    #[must_use]
    pub fn triangles(&self) -> &[[Vec3A; 3]] {
        &self.tris
    }
}

impl SampleShape for TriangleLight {
    fn area(&self) -> f32 {
        self.area
    }

    fn sample_area(&self, u: Vec2) -> Option<ShapeSample> {
        if !(self.area > 0.0) {
            return None;
        }
        // Pick a triangle by area, then reuse what is left of u.x for the point.
        let target = u.x * self.area;
        let i = self
            .cdf
            .partition_point(|&c| c <= target)
            .min(self.tris.len() - 1);
        let lo = if i == 0 { 0.0 } else { self.cdf[i - 1] };
        let width = self.cdf[i] - lo;
        let ux = if width > 0.0 {
            ((target - lo) / width).clamp(0.0, 1.0 - f32::EPSILON / 2.0)
        } else {
            0.5
        };
        let [a, b, c] = self.tris[i];
        let bary = uniform_triangle(Vec2::new(ux, u.y));
        let n = self.normals[i];
        if n == Vec3A::ZERO {
            return None;
        }
        Some(ShapeSample {
            p: a * bary.x + b * bary.y + c * (1.0 - bary.x - bary.y),
            n,
            pdf: 1.0 / self.area,
        })
    }

    fn pdf_area(&self, _p: Vec3A, _n: Vec3A) -> f32 {
        if self.area > 0.0 {
            1.0 / self.area
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_are_spread_by_area() {
        // A unit square (two triangles) and a triangle of area 2 beside it.
        let l = TriangleLight::new([
            [Vec3A::ZERO, Vec3A::X, Vec3A::new(1.0, 1.0, 0.0)],
            [Vec3A::ZERO, Vec3A::new(1.0, 1.0, 0.0), Vec3A::Y],
            [
                Vec3A::new(5.0, 0.0, 0.0),
                Vec3A::new(7.0, 0.0, 0.0),
                Vec3A::new(5.0, 2.0, 0.0),
            ],
        ]);
        assert!((l.area() - 3.0).abs() < 1e-6);
        let (mut far, n) = (0, 64);
        for i in 0..n {
            for j in 0..n {
                let u = Vec2::new((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32);
                let s = l.sample_area(u).unwrap();
                assert_eq!(s.n, Vec3A::Z);
                assert_eq!(s.pdf, 1.0 / 3.0);
                assert!(s.p.z == 0.0 && s.p.x >= 0.0 && s.p.y >= 0.0);
                if s.p.x >= 5.0 {
                    far += 1;
                }
            }
        }
        // Two thirds of the area, two thirds of the samples (stratified u: exact up to a row).
        assert!(
            (f64::from(far) / f64::from(n * n) - 2.0 / 3.0).abs() < 1.0 / 64.0,
            "{far}"
        );
        assert!(TriangleLight::new([]).sample_area(Vec2::ZERO).is_none());
    }
}
