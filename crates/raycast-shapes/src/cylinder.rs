//! Cylinder `x² + y² = r²` about the z axis for `z_min ≤ z ≤ z_max` and `phi ≤ phi_max`
//! (pbrt-v4 §6.3), open, or closed by two
//! caps (disks at `z_min` and `z_max`) into a solid. The side is the diagonal
//! [`QForm`](crate::quadric) `M = diag(1, 1, 0)`, `c = −r²` (the `A = d_x² + d_y² = 0` of a ray
//! along the axis falls out of the stable form as a miss of the side); the caps solve
//! `t = (z_cap − o_z)/d_z` in f64. Side hits are re-projected radially (the gradient line is
//! radial), cap hits have `z = z_cap` exactly; on a closed cylinder both are kept a few ulps
//! off the rims (so a ray spawned inward from a rim never starts on the other face); the
//! error bound counts the f32 rounding and that move.

use crate::ShapeError;
use crate::common::{
    BOTTOM, CappedSolid, Clip, Roots, SIDE, TOP, axis_box, d3, first_hit, hit_point, in_phi, inset,
    inside_rim, positive, round_point, z_range,
};
use crate::quadric::QForm;
use glam::{DVec3, Vec2, Vec3A};
use raycast_core::{
    Aabb, Accuracy, Crossings, CrossingsError, Hit, Intersect, Interval, NO_PRIM, Ray, SurfaceHit,
};

/// A cylinder about the z axis; normals point away from the axis (and out of the caps).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cylinder {
    radius: f32,
    clip: Clip,
    closed: bool,
    form: QForm,
    accuracy: Accuracy,
}

impl Cylinder {
    /// The cylinder of `radius > 0` from `z_min` to `z_max` (`z_min < z_max`), cut at
    /// `phi_max` degrees in `(0, 360]`; `closed` adds the two caps (cut at `phi_max` too; the
    /// shape is a closed solid only for `phi_max = 360`).
    pub fn new(
        radius: f32,
        z_min: f32,
        z_max: f32,
        phi_max: f32,
        closed: bool,
    ) -> Result<Self, ShapeError> {
        let radius = positive("radius", radius)?;
        let clip = Clip::new(z_range(z_min, z_max)?, phi_max)?;
        let form = QForm::diagonal(
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::ZERO,
            -f64::from(radius).powi(2),
        );
        Ok(Self {
            radius,
            clip,
            closed,
            form,
            accuracy: Accuracy::default(),
        })
    }

    /// The open tube of `radius > 0` from `z_min` to `z_max`, a full turn.
    pub fn open(radius: f32, z_min: f32, z_max: f32) -> Result<Self, ShapeError> {
        Self::new(radius, z_min, z_max, 360.0, false)
    }

    /// The solid cylinder of `radius > 0` from `z_min` to `z_max`, closed by two caps.
    pub fn closed(radius: f32, z_min: f32, z_max: f32) -> Result<Self, ShapeError> {
        Self::new(radius, z_min, z_max, 360.0, true)
    }

    /// The same cylinder cut at `phi_max` degrees in `(0, 360]` (a closed one is then no
    /// longer a solid).
    pub fn with_phi_max(mut self, phi_max: f32) -> Result<Self, ShapeError> {
        self.clip = Clip::new((self.clip.z_min, self.clip.z_max), phi_max)?;
        Ok(self)
    }

    crate::common::with_accuracy!("cylinder");

    /// What the solid answers (see [`CappedSolid`]).
    fn solid(&self) -> CappedSolid<'_> {
        CappedSolid {
            clip: &self.clip,
            form: &self.form,
            closed: self.closed,
            outward: 1.0,
        }
    }

    /// Side and cap roots along `ray`, ascending.
    #[inline]
    fn roots(&self, ray: &Ray) -> Roots {
        let mut out = Roots::default();
        self.form
            .roots(ray, self.accuracy, |p| self.clip.keep(p), SIDE, &mut out);
        if self.closed {
            let (o, d) = (d3(ray.origin), d3(ray.dir));
            let r2 = f64::from(self.radius).powi(2);
            for (z, part) in [(self.clip.z_min, BOTTOM), (self.clip.z_max, TOP)] {
                let t = (f64::from(z) - o.z) / d.z;
                let p = o + t * d;
                if p.x * p.x + p.y * p.y <= r2 && in_phi(p.x, p.y, self.clip.phi_max) {
                    out.push(t, part);
                }
            }
        }
        out
    }
}

impl Intersect for Cylinder {
    fn bounds(&self) -> Aabb {
        let r = self.radius;
        axis_box(r, r, self.clip.z_min, self.clip.z_max)
    }

    #[inline]
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        first_hit(ray, range, || self.roots(ray))
    }

    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        let Clip { z_min, z_max, .. } = self.clip;
        let scale = f64::from(self.radius.max(z_min.abs()).max(z_max.abs()));
        if hit.data.tag == SIDE {
            let (p, mut s) = self.form.surface(ray, hit, scale);
            if self.closed {
                // Off the rims by a few ulps, as the caps' points are (see below).
                let (z, moved) = inset(s.p.z, z_min, z_max);
                s.p.z = z;
                s.p_error.z += moved;
            }
            s.uv = Vec2::new(self.clip.u(p), self.clip.v(p.z));
            return s;
        }
        // A cap: z is exact, x and y come from the f64 ray point.
        let (z, normal) = if hit.data.tag == BOTTOM {
            (z_min, -Vec3A::Z)
        } else {
            (z_max, Vec3A::Z)
        };
        let mut p64 = hit_point(ray, hit);
        p64.z = f64::from(z);
        let (mut p, mut p_error) = round_point(p64, scale);
        inside_rim(&mut p, &mut p_error, f64::from(self.radius));
        let rho = (p64.x * p64.x + p64.y * p64.y).sqrt() / f64::from(self.radius);
        SurfaceHit {
            t: hit.t,
            p,
            p_error,
            normal,
            shading_normal: normal,
            uv: Vec2::new(self.clip.u(p64), rho as f32),
            prim: NO_PRIM,
            part: 0,
        }
    }

    fn is_closed(&self) -> bool {
        self.solid().is_closed()
    }

    fn contains(&self, p: Vec3A) -> bool {
        self.solid().contains(p)
    }

    fn crossings(
        &self,
        ray: &Ray,
        range: Interval,
        out: &mut Crossings,
    ) -> Result<(), CrossingsError> {
        self.solid().crossings(&self.roots(ray), ray, range, out)
    }
}
