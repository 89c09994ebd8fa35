//! Cone with apex `(0, 0, h)` and base radius `r` at `z = 0`:
//! `f = x² + y² − (r/h)²(h − z)² = 0` for `0 ≤ z ≤ h`, `phi ≤ phi_max` (notes, "Parametric
//! Surfaces, e.g., Disk, Cone"; pbrt-v4's cone), open. Expanded, `f` is the diagonal
//! [`QForm`](crate::quadric) `M = diag(1, 1, −k)`, `b = (0, 0, kh)`, `c = −kh²` with
//! `k = (r/h)²`; normals are `∇f` (away from the axis). At the apex `∇f = 0`: a ray through
//! it gets the hit and, lacking a normal, the reversed ray direction as one.

use crate::ShapeError;
use crate::common::{Clip, axis_box, positive};
use crate::quadric::QForm;
use glam::{DVec3, Vec2};
use raycast_core::{Aabb, Accuracy, Hit, Intersect, Interval, Ray, SurfaceHit};

/// An open cone about the z axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cone {
    radius: f32,
    height: f32,
    clip: Clip,
    form: QForm,
    accuracy: Accuracy,
}

impl Cone {
    /// The cone of base `radius > 0` at `z = 0` and apex at `z = height > 0`, cut at
    /// `phi_max` degrees in `(0, 360]`.
    pub fn new(radius: f32, height: f32, phi_max: f32) -> Result<Self, ShapeError> {
        let radius = positive("radius", radius)?;
        let height = positive("height", height)?;
        let clip = Clip::new((0.0, height), phi_max)?;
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
            clip,
            form,
            accuracy: Accuracy::default(),
        })
    }

    crate::common::with_accuracy!("cone");
}

impl Intersect for Cone {
    fn bounds(&self) -> Aabb {
        let r = self.radius;
        axis_box(r, r, 0.0, self.height)
    }

    #[inline]
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        self.form
            .first_hit(ray, range, self.accuracy, |p| self.clip.keep(p))
    }

    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        let (p, mut s) = self
            .form
            .surface(ray, hit, f64::from(self.radius.max(self.height)));
        s.uv = Vec2::new(self.clip.u(p), self.clip.v(p.z));
        s
    }
}
