//! Cone with apex `(0, 0, h)` and base radius `r` at `z = 0`:
//! `f = x² + y² − (r/h)²(h − z)² = 0` for `z_min ≤ z ≤ z_max` (default `0 ≤ z ≤ h`; a
//! frustum below), `phi ≤ phi_max` (pbrt-v4's cone), open, or closed by caps (disks at
//! `z_min` and, for a frustum, at `z_max`) into a solid, as the cylinder is. Expanded, `f` is the diagonal
//! [`QForm`](crate::quadric) `M = diag(1, 1, −k)`, `b = (0, 0, kh)`, `c = −kh²` with
//! `k = (r/h)²`; normals are `∇f` (away from the axis, out of the solid). At the apex
//! `∇f = 0`: a ray through it gets the hit and, lacking a normal, the reversed ray direction
//! as one. Caps solve `t = (z_cap − o_z)/d_z` in f64, with `z = z_cap` exact at the hit. On a
//! closed cone, side points are kept a few ulps off the capped rims and cap points a few
//! ulps inside them (as the cylinder's), the move counted in the error bound.

use crate::ShapeError;
use crate::common::{
    BOTTOM, CappedSolid, Clip, Roots, SIDE, TOP, axis_box, d3, first_hit, hit_point, in_phi,
    inset_capped, inside_rim, positive, round_point, z_range,
};
use crate::quadric::QForm;
use glam::{DVec3, Vec2, Vec3A};
use raycast_core::{
    Aabb, Accuracy, Crossings, CrossingsError, Hit, Intersect, Interval, NO_PRIM, Ray, SurfaceHit,
};

/// A cone (or frustum) about the z axis, open or capped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cone {
    radius: f32,
    height: f32,
    clip: Clip,
    closed: bool,
    form: QForm,
    accuracy: Accuracy,
}

impl Cone {
    /// The open cone of base `radius > 0` at `z = 0` and apex at `z = height > 0`, cut at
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
            closed: false,
            form,
            accuracy: Accuracy::default(),
        })
    }

    /// The solid cone of base `radius > 0` at `z = 0` and apex at `z = height > 0`, closed
    /// by its base disk: `Cone::closed(1.0, 2.0)?.z_range(0.0, 1.0)?` is a closed frustum.
    pub fn closed(radius: f32, height: f32) -> Result<Self, ShapeError> {
        Ok(Self::new(radius, height, 360.0)?.caps(true))
    }

    /// The open cone of [`Cone::new`] without a cut (`phi_max = 360`).
    pub fn open(radius: f32, height: f32) -> Result<Self, ShapeError> {
        Self::new(radius, height, 360.0)
    }

    /// Keeps `z_min ≤ z ≤ z_max` of the cone, `0 ≤ z_min < z_max ≤ height` (a frustum when
    /// `z_max < height`; a closed frustum gets a top cap too).
    pub fn z_range(self, z_min: f32, z_max: f32) -> Result<Self, ShapeError> {
        let (z_min, z_max) = z_range(z_min, z_max)?;
        if z_min < 0.0 || z_max > self.height {
            return Err(ShapeError::OutOfRange {
                name: if z_min < 0.0 { "z_min" } else { "z_max" },
                value: if z_min < 0.0 { z_min } else { z_max },
                why: "the cone's z range must lie in [0, height]",
            });
        }
        let clip = Clip::new((z_min, z_max), 360.0)?;
        Ok(Self {
            clip: Clip {
                phi_max: self.clip.phi_max,
                ..clip
            },
            ..self
        })
    }

    /// Cut at `phi_max` degrees in `(0, 360]` (a cut cone is not a closed solid, caps or not).
    pub fn phi_max(self, phi_max: f32) -> Result<Self, ShapeError> {
        let clip = Clip::new((self.clip.z_min, self.clip.z_max), phi_max)?;
        Ok(Self { clip, ..self })
    }

    /// With (`true`) or without the caps.
    #[must_use]
    pub const fn caps(self, closed: bool) -> Self {
        Self { closed, ..self }
    }

    crate::common::with_accuracy!("cone");

    /// The radius of the cone's cross-section at height `z`.
    #[inline]
    fn radius_at(&self, z: f32) -> f64 {
        f64::from(self.radius) * (f64::from(self.height) - f64::from(z)) / f64::from(self.height)
    }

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
            for (z, part) in [(self.clip.z_min, BOTTOM), (self.clip.z_max, TOP)] {
                let r = self.radius_at(z);
                if r <= 0.0 {
                    continue; // the apex: no cap
                }
                let t = (f64::from(z) - o.z) / d.z;
                let p = o + t * d;
                if p.x * p.x + p.y * p.y <= r * r && in_phi(p.x, p.y, self.clip.phi_max) {
                    out.push(t, part);
                }
            }
        }
        out
    }
}

impl Intersect for Cone {
    fn bounds(&self) -> Aabb {
        let r = self.radius_at(self.clip.z_min) as f32;
        axis_box(r, r, self.clip.z_min, self.clip.z_max)
    }

    #[inline]
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        first_hit(ray, range, || self.roots(ray))
    }

    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        let scale = f64::from(self.radius.max(self.height));
        let Clip { z_min, z_max, .. } = self.clip;
        if hit.data.tag == SIDE {
            let (p, mut s) = self.form.surface(ray, hit, scale);
            if self.closed {
                // Off the rims of the caps by a few ulps, as the cylinder's side points are.
                let caps = (self.radius_at(z_min) > 0.0, self.radius_at(z_max) > 0.0);
                let (z, moved) = inset_capped(s.p.z, z_min, z_max, caps);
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
        // Inside the rim, as the cylinder's cap points are: the side narrows above the base
        // (and widens below a frustum's top), so a point within the rim, spawned inward,
        // starts inside the solid.
        inside_rim(&mut p, &mut p_error, self.radius_at(z));
        let rho = (p64.x * p64.x + p64.y * p64.y).sqrt() / self.radius_at(z);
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
