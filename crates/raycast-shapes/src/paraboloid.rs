//! Paraboloid `z = z_max (x² + y²) / r²` for `z_min ≤ z ≤ z_max`, `phi ≤ phi_max`
//! (pbrt-v4's paraboloid), open: the normal is `∇f` of `f = z − z_max(x² + y²)/r²` (the
//! equation as written, left minus right), which points into the bowl, towards `+z` on the
//! axis. `f` is the diagonal [`QForm`](crate::quadric) `M = diag(−k, −k, 0)`, `b = (0, 0, ½)`,
//! `k = z_max / r²`; a ray along the axis (`A = 0`) is the linear case of the stable form.

use crate::ShapeError;
use crate::common::{Clip, axis_box, positive, z_range};
use crate::quadric::QForm;
use glam::{DVec3, Vec2};
use raycast_core::{Aabb, Accuracy, Hit, Intersect, Interval, Ray, SurfaceHit};

/// An open paraboloid about the z axis, opening towards `+z`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Paraboloid {
    radius: f32,
    clip: Clip,
    form: QForm,
    accuracy: Accuracy,
}

impl Paraboloid {
    /// The paraboloid of `radius > 0` at its rim `z = z_max > 0`, kept from
    /// `0 ≤ z_min < z_max`, cut at `phi_max` degrees in `(0, 360]`.
    pub fn new(radius: f32, z_min: f32, z_max: f32, phi_max: f32) -> Result<Self, ShapeError> {
        let radius = positive("radius", radius)?;
        let z_max = positive("z_max", z_max)?;
        let (z_min, z_max) = z_range(z_min, z_max)?;
        if z_min < 0.0 {
            return Err(ShapeError::OutOfRange {
                name: "z_min",
                value: z_min,
                why: "must be ≥ 0 (the paraboloid lies in z ≥ 0)",
            });
        }
        let clip = Clip::new((z_min, z_max), phi_max)?;
        let k = f64::from(z_max) / f64::from(radius).powi(2);
        let form = QForm::diagonal(DVec3::new(-k, -k, 0.0), DVec3::new(0.0, 0.0, 0.5), 0.0);
        Ok(Self {
            radius,
            clip,
            form,
            accuracy: Accuracy::default(),
        })
    }

    crate::common::with_accuracy!("paraboloid");
}

impl Intersect for Paraboloid {
    fn bounds(&self) -> Aabb {
        let r = self.radius;
        axis_box(r, r, self.clip.z_min, self.clip.z_max)
    }

    #[inline]
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        self.form
            .first_hit(ray, range, self.accuracy, |p| self.clip.keep(p))
    }

    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        let (p, mut s) = self
            .form
            .surface(ray, hit, f64::from(self.radius.max(self.clip.z_max)));
        s.uv = Vec2::new(self.clip.u(p), self.clip.v(p.z));
        s
    }
}
