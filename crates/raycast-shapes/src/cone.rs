//! Cone with apex `(0, 0, h)` and base radius `r` at `z = 0`:
//! `f = x² + y² − (r/h)²(h − z)² = 0` for `0 ≤ z ≤ h`, `phi ≤ phi_max` (notes, "Parametric
//! Surfaces, e.g., Disk, Cone"; pbrt-v4's cone), open. Expanded, `f` is the diagonal
//! [`QForm`](crate::quadric) `M = diag(1, 1, −k)`, `b = (0, 0, kh)`, `c = −kh²` with
//! `k = (r/h)²`; normals are `∇f` (away from the axis). At the apex `∇f = 0`: a ray through
//! it gets the hit and, lacking a normal, the reversed ray direction as one.

use crate::ShapeError;
use crate::common::{Roots, in_phi, padded, phi_of, positive};
use crate::quadric::QForm;
use glam::{DVec3, Vec2, Vec3A};
use raycast_core::{Aabb, Accuracy, Hit, Intersect, Interval, Ray, SurfaceHit};

/// An open cone about the z axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cone {
    radius: f32,
    height: f32,
    phi_max: f64,
    form: QForm,
    accuracy: Accuracy,
}

impl Cone {
    /// The cone of base `radius > 0` at `z = 0` and apex at `z = height > 0`, cut at
    /// `phi_max` degrees in `(0, 360]`.
    pub fn new(radius: f32, height: f32, phi_max: f32) -> Result<Self, ShapeError> {
        let radius = positive("radius", radius)?;
        let height = positive("height", height)?;
        let phi_max = crate::common::phi_max(phi_max)?;
        let h = f64::from(height);
        let k = (f64::from(radius) / h).powi(2);
        let form = QForm::diagonal(
            DVec3::new(1.0, 1.0, -k),
            DVec3::new(0.0, 0.0, k * h),
            -k * h * h,
        );
        Ok(Self {
            radius,
            height,
            phi_max,
            form,
            accuracy: Accuracy::default(),
        })
    }

    /// The same cone solved with `accuracy`.
    #[must_use]
    pub const fn with_accuracy(mut self, accuracy: Accuracy) -> Self {
        self.accuracy = accuracy;
        self
    }

    #[inline]
    fn keep(&self, p: DVec3) -> bool {
        let z = p.z as f32;
        z >= 0.0 && z <= self.height && in_phi(p.x, p.y, self.phi_max)
    }
}

impl Intersect for Cone {
    fn bounds(&self) -> Aabb {
        let r = self.radius;
        padded(Aabb::new(
            Vec3A::new(-r, -r, 0.0),
            Vec3A::new(r, r, self.height),
        ))
    }

    #[inline]
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        if !ray.is_valid() || range.is_empty() {
            return None;
        }
        let mut roots = Roots::default();
        self.form
            .roots(ray, self.accuracy, |p| self.keep(p), 0.0, &mut roots);
        roots.first_in(range)
    }

    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        let (p, mut s) = self
            .form
            .surface(ray, hit, f64::from(self.radius.max(self.height)));
        s.uv = Vec2::new(
            (phi_of(p.x, p.y) / self.phi_max) as f32,
            (p.z / f64::from(self.height)) as f32,
        );
        s
    }
}
