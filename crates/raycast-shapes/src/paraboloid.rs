//! Paraboloid `z = z_max (x² + y²) / r²` for `z_min ≤ z ≤ z_max`, `phi ≤ phi_max`
//! (pbrt-v4's paraboloid), open: the normal is `∇f` of `f = z − z_max(x² + y²)/r²` (the
//! equation as written, left minus right), which points into the bowl, towards `+z` on the
//! axis. `f` is the diagonal [`QForm`](crate::quadric) `M = diag(−k, −k, 0)`, `b = (0, 0, ½)`,
//! `k = z_max / r²`; a ray along the axis (`A = 0`) is the linear case of the stable form.

use crate::ShapeError;
use crate::common::{Roots, in_phi, padded, phi_of, positive};
use crate::quadric::QForm;
use glam::{DVec3, Vec2, Vec3A};
use raycast_core::{Aabb, Accuracy, Hit, Intersect, Interval, Ray, SurfaceHit};

/// An open paraboloid about the z axis, opening towards `+z`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Paraboloid {
    radius: f32,
    z_min: f32,
    z_max: f32,
    phi_max: f64,
    form: QForm,
    accuracy: Accuracy,
}

impl Paraboloid {
    /// The paraboloid of `radius > 0` at its rim `z = z_max > 0`, kept from
    /// `0 ≤ z_min < z_max`, cut at `phi_max` degrees in `(0, 360]`.
    pub fn new(radius: f32, z_min: f32, z_max: f32, phi_max: f32) -> Result<Self, ShapeError> {
        let radius = positive("radius", radius)?;
        let z_max = positive("z_max", z_max)?;
        let (z_min, z_max) = crate::common::z_range(z_min, z_max)?;
        if z_min < 0.0 {
            return Err(ShapeError::OutOfRange {
                name: "z_min",
                value: z_min,
                why: "must be ≥ 0 (the paraboloid lies in z ≥ 0)",
            });
        }
        let phi_max = crate::common::phi_max(phi_max)?;
        let k = f64::from(z_max) / f64::from(radius).powi(2);
        let form = QForm::diagonal(DVec3::new(-k, -k, 0.0), DVec3::new(0.0, 0.0, 0.5), 0.0);
        Ok(Self {
            radius,
            z_min,
            z_max,
            phi_max,
            form,
            accuracy: Accuracy::default(),
        })
    }

    /// The same paraboloid solved with `accuracy`.
    #[must_use]
    pub const fn with_accuracy(mut self, accuracy: Accuracy) -> Self {
        self.accuracy = accuracy;
        self
    }

    #[inline]
    fn keep(&self, p: DVec3) -> bool {
        let z = p.z as f32;
        z >= self.z_min && z <= self.z_max && in_phi(p.x, p.y, self.phi_max)
    }
}

impl Intersect for Paraboloid {
    fn bounds(&self) -> Aabb {
        let r = self.radius;
        padded(Aabb::new(
            Vec3A::new(-r, -r, self.z_min),
            Vec3A::new(r, r, self.z_max),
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
            .surface(ray, hit, f64::from(self.radius.max(self.z_max)));
        let v = (p.z - f64::from(self.z_min)) / f64::from(self.z_max - self.z_min);
        s.uv = Vec2::new((phi_of(p.x, p.y) / self.phi_max) as f32, v as f32);
        s
    }
}
