//! Paraboloid `z = z_max (x² + y²) / r²` for `z_min ≤ z ≤ z_max`, `phi ≤ phi_max`
//! (pbrt-v4's paraboloid), open, or closed into a solid by a cap at `z_max` (and one at
//! `z_min` when `z_min > 0`). Open, the normal is `∇f` of `f = z − z_max(x² + y²)/r²` (the
//! equation as written, left minus right), which points into the bowl, towards `+z` on the
//! axis; closed, the solid is the bowl's inside `f ≥ 0` and the side's normal is `−∇f`, out of
//! it. `f` is the diagonal [`QForm`](crate::quadric) `M = diag(−k, −k, 0)`, `b = (0, 0, ½)`,
//! `k = z_max / r²`; a ray along the axis (`A = 0`) is the linear case of the stable form.
//! Caps solve `t = (z_cap − o_z)/d_z` in f64, with `z = z_cap` exact at the hit. Closed,
//! side points are kept a few ulps off the capped rims and cap points a few ulps inside
//! them (as the cylinder's), the move counted in the error bound.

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

/// A paraboloid about the z axis, opening towards `+z`, open or capped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Paraboloid {
    radius: f32,
    clip: Clip,
    closed: bool,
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
            closed: false,
            form,
            accuracy: Accuracy::default(),
        })
    }

    /// The solid bowl of `radius > 0` at its rim `z = z_max > 0`, from the vertex up,
    /// closed by the disk at `z_max`: `Paraboloid::closed(1.0, 2.0)?.phi_max(…)` and
    /// [`Paraboloid::new`]'s other parameters as for the open one.
    pub fn closed(radius: f32, z_max: f32) -> Result<Self, ShapeError> {
        Ok(Self::new(radius, 0.0, z_max, 360.0)?.caps(true))
    }

    /// The open paraboloid from the vertex to the rim, without a cut.
    pub fn open(radius: f32, z_max: f32) -> Result<Self, ShapeError> {
        Self::new(radius, 0.0, z_max, 360.0)
    }

    /// Cut at `phi_max` degrees in `(0, 360]` (a cut paraboloid is not a closed solid).
    pub fn phi_max(self, phi_max: f32) -> Result<Self, ShapeError> {
        let clip = Clip::new((self.clip.z_min, self.clip.z_max), phi_max)?;
        Ok(Self { clip, ..self })
    }

    /// With (`true`) or without the caps.
    #[must_use]
    pub const fn caps(self, closed: bool) -> Self {
        Self { closed, ..self }
    }

    crate::common::with_accuracy!("paraboloid");

    /// `ρ²` of the cross-section at height `z`: `z·r²/z_max`.
    #[inline]
    fn rho2_at(&self, z: f32) -> f64 {
        f64::from(z) * f64::from(self.radius).powi(2) / f64::from(self.clip.z_max)
    }

    /// What the solid answers (see [`CappedSolid`]).
    fn solid(&self) -> CappedSolid<'_> {
        // The outward normal is −∇f when closed; open surfaces follow ∇f.
        CappedSolid {
            clip: &self.clip,
            form: &self.form,
            closed: self.closed,
            outward: if self.closed { -1.0 } else { 1.0 },
        }
    }

    /// Side and cap roots along `ray`, ascending.
    #[inline]
    fn roots(&self, ray: &Ray) -> Roots {
        let mut out = Roots::default();
        // With `z_min = 0` the surface has no lower cut: a root at the vertex whose z rounds
        // just below 0 is kept.
        let keep = |p: DVec3| {
            let z = p.z as f32;
            (self.clip.z_min <= 0.0 || z >= self.clip.z_min)
                && z <= self.clip.z_max
                && in_phi(p.x, p.y, self.clip.phi_max)
        };
        self.form.roots(ray, self.accuracy, keep, SIDE, &mut out);
        if self.closed {
            let (o, d) = (d3(ray.origin), d3(ray.dir));
            for (z, part) in [(self.clip.z_min, BOTTOM), (self.clip.z_max, TOP)] {
                let r2 = self.rho2_at(z);
                if r2 <= 0.0 {
                    continue; // the vertex: no cap
                }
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

impl Intersect for Paraboloid {
    fn bounds(&self) -> Aabb {
        let r = self.radius;
        axis_box(r, r, self.clip.z_min, self.clip.z_max)
    }

    #[inline]
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        first_hit(ray, range, || self.roots(ray))
    }

    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        let scale = f64::from(self.radius.max(self.clip.z_max));
        if hit.data.tag == SIDE {
            let (p, mut s) = self.form.surface(ray, hit, scale);
            s.uv = Vec2::new(self.clip.u(p), self.clip.v(p.z));
            if self.closed {
                // Off the rims of the caps by a few ulps, as the cylinder's side points are
                // (the vertex, `z_min = 0`, has no cap).
                let (z_min, z_max) = (self.clip.z_min, self.clip.z_max);
                let caps = (self.rho2_at(z_min) > 0.0, true);
                let (z, moved) = inset_capped(s.p.z, z_min, z_max, caps);
                s.p.z = z;
                s.p_error.z += moved;
                // Out of the solid bowl.
                s.normal = -s.normal;
                s.shading_normal = -s.shading_normal;
            }
            return s;
        }
        // A cap: z is exact, x and y come from the f64 ray point.
        let (z, normal) = if hit.data.tag == BOTTOM {
            (self.clip.z_min, -Vec3A::Z)
        } else {
            (self.clip.z_max, Vec3A::Z)
        };
        let mut p64 = hit_point(ray, hit);
        p64.z = f64::from(z);
        let (mut p, mut p_error) = round_point(p64, scale);
        // Inside the rim, as the cylinder's cap points are: the bowl widens above the lower
        // cap and narrows below the upper one, so a point within the rim, spawned inward,
        // starts inside the solid.
        inside_rim(&mut p, &mut p_error, self.rho2_at(z).sqrt());
        let rho = ((p64.x * p64.x + p64.y * p64.y) / self.rho2_at(z)).sqrt();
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
