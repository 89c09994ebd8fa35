//! The expensive test object of the bounding-volume tests and of the tradeoff report
//! (`examples/tradeoff`, which includes this file): measurement support, not library API.

use glam::Vec3A;
use raycast_core::{Aabb, Accuracy, Hit, Intersect, Interval, Ray, SurfaceHit};
use raycast_mesh::bvolume::{BoundingSphere, Volume};

/// A compound of `n` small spheres strung
/// along a diagonal (a rotated, elongated object that axis-aligned volumes fit badly),
/// tested one by one. A test object for volumes: its hits come from the conservative
/// sphere clip, so `t` may lie a few ulps before the exact entry.
#[derive(Clone, Debug)]
pub struct SphereChain {
    centers: Vec<Vec3A>,
    radius: f32,
}

impl SphereChain {
    /// `n` spheres of `radius` evenly spaced from `from` to `to`.
    #[must_use]
    pub fn new(from: Vec3A, to: Vec3A, n: usize, radius: f32) -> Self {
        let step = if n > 1 {
            (to - from) / (n - 1) as f32
        } else {
            Vec3A::ZERO
        };
        Self {
            centers: (0..n).map(|i| from + step * i as f32).collect(),
            radius: radius.abs(),
        }
    }

    /// The corners of every sphere's box: each sphere lies in its box, so any convex
    /// volume holding these points holds the chain.
    #[must_use]
    pub fn hull_points(&self) -> Vec<Vec3A> {
        self.centers
            .iter()
            .flat_map(|&c| Aabb::new(c - self.radius, c + self.radius).corners())
            .collect()
    }
}

impl Intersect for SphereChain {
    fn bounds(&self) -> Aabb {
        Aabb::from_points(self.hull_points())
    }

    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        let mut best: Option<Hit> = None;
        let mut range = range;
        for (i, &c) in self.centers.iter().enumerate() {
            let s = BoundingSphere {
                center: c,
                radius: self.radius,
                accuracy: Accuracy::Robust,
            };
            // The clip's entry is within rounding of the exact entry point.
            if let Some(span) = s.clip(ray, range) {
                let t = if span.min > range.min {
                    span.min
                } else {
                    span.max
                };
                if range.contains(t) {
                    best = Some(Hit {
                        prim: i as u32,
                        ..Hit::at(t)
                    });
                    range = range.with_max(t);
                }
            }
        }
        best
    }

    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        let p = ray.at(hit.t);
        let c = self.centers.get(hit.prim as usize).copied().unwrap_or(p);
        let n = (p - c).normalize_or(Vec3A::Z);
        SurfaceHit {
            t: hit.t,
            p,
            p_error: raycast_core::gamma(5) * (p.abs() + self.radius),
            normal: n,
            shading_normal: n,
            uv: hit.uv,
            prim: hit.prim,
            part: 0,
        }
    }
}
