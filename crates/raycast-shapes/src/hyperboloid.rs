//! Hyperboloid `(x/a)² + (y/b)² − (z/c)² = 1` of one sheet, or `= −1` of two sheets, for
//! `z_min ≤ z ≤ z_max`, `phi ≤ phi_max`, open: the normal is
//! `∇f = 2(x/a², y/b², −z/c²)` of `f = (x/a)² + (y/b)² − (z/c)² ∓ 1` as written: away from
//! the axis on one sheet, and on two sheets towards `z = 0` (out of each sheet's cup). The
//! diagonal [`QForm`](crate::quadric)
//! `M = diag(1/a², 1/b², −1/c²)`, `c = ∓1`.

use crate::ShapeError;
use crate::common::{Clip, axis_box, d3, positive3, z_range};
use crate::quadric::QForm;
use glam::{DVec3, Vec2, Vec3A};
use raycast_core::{Aabb, Accuracy, Hit, Intersect, Interval, Ray, SurfaceHit};

/// An open hyperboloid about the z axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hyperboloid {
    radii: Vec3A,
    sheets: u8,
    clip: Clip,
    form: QForm,
    accuracy: Accuracy,
}

impl Hyperboloid {
    /// The hyperboloid with `radii = (a, b, c)` (each `> 0`), `sheets` 1 or 2, kept from
    /// `z_min < z_max` and cut at `phi_max` degrees in `(0, 360]`.
    pub fn new(
        radii: Vec3A,
        sheets: u8,
        z_min: f32,
        z_max: f32,
        phi_max: f32,
    ) -> Result<Self, ShapeError> {
        let radii = positive3("radii", radii)?;
        if sheets != 1 && sheets != 2 {
            return Err(ShapeError::OutOfRange {
                name: "sheets",
                value: f32::from(sheets),
                why: "must be 1 or 2",
            });
        }
        let clip = Clip::new(z_range(z_min, z_max)?, phi_max)?;
        let r2 = d3(radii) * d3(radii);
        let k = DVec3::new(1.0 / r2.x, 1.0 / r2.y, -1.0 / r2.z);
        let form = QForm::diagonal(k, DVec3::ZERO, if sheets == 1 { -1.0 } else { 1.0 });
        Ok(Self {
            radii,
            sheets,
            clip,
            form,
            accuracy: Accuracy::default(),
        })
    }

    /// The hyperboloid of one sheet with `radii = (a, b, c)`, kept from `z_min < z_max`.
    pub fn one_sheet(radii: Vec3A, z_min: f32, z_max: f32) -> Result<Self, ShapeError> {
        Self::new(radii, 1, z_min, z_max, 360.0)
    }

    /// The hyperboloid of two sheets with `radii = (a, b, c)`, kept from `z_min < z_max`.
    pub fn two_sheets(radii: Vec3A, z_min: f32, z_max: f32) -> Result<Self, ShapeError> {
        Self::new(radii, 2, z_min, z_max, 360.0)
    }

    /// The same hyperboloid cut at `phi_max` degrees in `(0, 360]`.
    pub fn with_phi_max(mut self, phi_max: f32) -> Result<Self, ShapeError> {
        self.clip = Clip::new((self.clip.z_min, self.clip.z_max), phi_max)?;
        Ok(self)
    }

    crate::common::with_accuracy!("hyperboloid");
}

impl Intersect for Hyperboloid {
    fn bounds(&self) -> Aabb {
        // The widest ring in the z range: (x/a)² + (y/b)² = (z/c)² ± 1 at the largest |z|.
        let Clip { z_min, z_max, .. } = self.clip;
        let zm = f64::from(z_min.abs().max(z_max.abs())) / f64::from(self.radii.z);
        let s = if self.sheets == 1 {
            1.0 + zm * zm
        } else {
            (zm * zm - 1.0).max(0.0)
        };
        let (x, y) = (
            (f64::from(self.radii.x) * s.sqrt()) as f32,
            (f64::from(self.radii.y) * s.sqrt()) as f32,
        );
        axis_box(x, y, z_min, z_max)
    }

    #[inline]
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        self.form
            .first_hit(ray, range, self.accuracy, |p| self.clip.keep(p))
    }

    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        let b = self.bounds();
        let scale = f64::from(b.max.max_element().max(self.clip.z_min.abs()));
        let (p, mut s) = self.form.surface(ray, hit, scale);
        s.uv = Vec2::new(self.clip.u(p), self.clip.v(p.z));
        s
    }
}
