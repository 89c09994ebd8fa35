//! Disk at `z = h` with radius `r`, inner radius `r_i` and `phi ≤ phi_max` (pbrt-v4
//! §6.4): `t = (h − o_z)/d_z`, kept where
//! `r_i² ≤ x² + y² ≤ r²`. Open, normal `+z`. The plane's `t` is one f64 division of exact
//! f32 inputs; the point's `z` is set to `h` exactly, so its error is the f32 rounding of `x`
//! and `y` (and the smallest normal f32 on `z`, so rays leave it). A ray in the disk's plane
//! (`d_z = 0`) gives an infinite or NaN `t`: a miss.

use crate::ShapeError;
use crate::common::{
    Roots, axis_box, d3, finite, first_hit, hit_point, in_phi, phi_of, positive, round_point,
};
use glam::{Vec2, Vec3A};
use raycast_core::{Aabb, Hit, Intersect, Interval, NO_PRIM, Ray, SurfaceHit};

/// A flat annulus facing `+z`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Disk {
    pub(crate) radius: f32,
    pub(crate) inner_radius: f32,
    pub(crate) height: f32,
    /// In radians.
    pub(crate) phi_max: f64,
}

impl Disk {
    /// The disk of `radius > 0` with a hole of `0 ≤ inner_radius < radius`, at
    /// `z = height`, cut at `phi_max` degrees in `(0, 360]`.
    pub fn new(
        radius: f32,
        inner_radius: f32,
        height: f32,
        phi_max: f32,
    ) -> Result<Self, ShapeError> {
        let radius = positive("radius", radius)?;
        let inner_radius = finite("inner_radius", inner_radius)?;
        if !(0.0..radius).contains(&inner_radius) {
            return Err(ShapeError::OutOfRange {
                name: "inner_radius",
                value: inner_radius,
                why: "must lie in [0, radius)",
            });
        }
        let height = finite("height", height)?;
        let phi_max = crate::common::phi_max(phi_max)?;
        Ok(Self {
            radius,
            inner_radius,
            height,
            phi_max,
        })
    }

    /// The full disk of `radius > 0` at `z = height` (no hole, a full turn).
    pub fn circle(radius: f32, height: f32) -> Result<Self, ShapeError> {
        Self::new(radius, 0.0, height, 360.0)
    }

    /// The same disk with a hole of `0 ≤ inner_radius < radius`.
    pub fn with_hole(self, inner_radius: f32) -> Result<Self, ShapeError> {
        let holed = Self::new(self.radius, inner_radius, self.height, 360.0)?;
        Ok(Self {
            phi_max: self.phi_max,
            ..holed
        })
    }

    /// The same disk cut at `phi_max` degrees in `(0, 360]`.
    pub fn with_phi_max(mut self, phi_max: f32) -> Result<Self, ShapeError> {
        self.phi_max = crate::common::phi_max(phi_max)?;
        Ok(self)
    }

    /// The root along `ray`, if it lies on the disk.
    #[inline]
    fn root(&self, ray: &Ray) -> Roots {
        let mut out = Roots::default();
        let (o, d) = (d3(ray.origin), d3(ray.dir));
        let t = (f64::from(self.height) - o.z) / d.z;
        let p = o + t * d;
        let rho2 = p.x * p.x + p.y * p.y;
        if rho2 <= f64::from(self.radius).powi(2)
            && rho2 >= f64::from(self.inner_radius).powi(2)
            && in_phi(p.x, p.y, self.phi_max)
        {
            out.push(t, 0);
        }
        out
    }
}

impl Intersect for Disk {
    fn bounds(&self) -> Aabb {
        let r = self.radius;
        axis_box(r, r, self.height, self.height)
    }

    #[inline]
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        first_hit(ray, range, || self.root(ray))
    }

    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        let mut p64 = hit_point(ray, hit);
        p64.z = f64::from(self.height);
        let (p, p_error) = round_point(p64, f64::from(self.radius.max(self.height.abs())));
        let rho = (p64.x * p64.x + p64.y * p64.y).sqrt();
        let (r, ri) = (f64::from(self.radius), f64::from(self.inner_radius));
        let uv = Vec2::new(
            (phi_of(p64.x, p64.y) / self.phi_max) as f32,
            ((r - rho) / (r - ri)) as f32,
        );
        SurfaceHit {
            t: hit.t,
            p,
            p_error,
            normal: Vec3A::Z,
            shading_normal: Vec3A::Z,
            uv,
            prim: NO_PRIM,
            part: 0,
        }
    }
}
