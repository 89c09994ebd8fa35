//! The integrators: how a camera ray becomes radiance. [`World::trace`] dispatches on
//! [`crate::Integrator`]; each integrator is a module of its own:
//! - `cast`, `normals`: debug views (`cast.rs`).
//! - `phong`: the Phong model for every point, spot, directional and area light whose
//!   shadow ray is free (`phong.rs`).
//! - `whitted`: Phong plus mirror reflection and Fresnel-weighted refraction (`whitted.rs`).
//! - `path`: unbiased path tracing with next-event estimation and MIS (`path.rs`).
//! - `wavefront`: the same path tracer run over a wave of paths at once, stage by stage
//!   (`wave.rs`).

mod cast;
mod path;
mod phong;
mod wave;
mod whitted;

pub(crate) use wave::Wave;

use crate::{AovSample, Material, ObjectId, RayStats, Sampler, SceneGeometry, World};
use glam::{Vec3, Vec3A};
use raycast_core::{Interval, NO_PRIM, Ray, SurfaceHit};

impl<G: SceneGeometry> World<G> {
    /// The radiance along the camera ray `ray` and the AOV record of its first hit. `t` in the
    /// record is a distance: the hit parameter times `|d|`. Random decisions draw from
    /// `sampler`; every ray cast (this primary one included) is counted in `stats`.
    #[must_use]
    pub fn trace(
        &self,
        ray: &Ray,
        sampler: &mut Sampler,
        stats: &mut RayStats,
    ) -> (Vec3, AovSample) {
        self.trace_with::<true>(ray, sampler, stats)
    }

    /// The radiance along the camera ray `ray` alone: [`World::trace`] without the AOV
    /// record (the same colour, from the same random numbers).
    #[must_use]
    pub fn radiance(&self, ray: &Ray, sampler: &mut Sampler, stats: &mut RayStats) -> Vec3 {
        self.trace_with::<false>(ray, sampler, stats).0
    }

    /// [`World::trace`]; with `AOV` false the record is [`AovSample::MISS`].
    #[inline(always)]
    pub(crate) fn trace_with<const AOV: bool>(
        &self,
        ray: &Ray,
        sampler: &mut Sampler,
        stats: &mut RayStats,
    ) -> (Vec3, AovSample) {
        stats.primary += 1;
        let first = self.geometry.closest(ray, Interval::POSITIVE);
        let aov = if AOV {
            self.aov_of(ray, first.as_ref())
        } else {
            AovSample::MISS
        };
        let colour = match self.integrator {
            crate::Integrator::Path
            | crate::Integrator::Wavefront
            | crate::Integrator::PathScalar => path::radiance(self, ray, first, sampler, stats),
            crate::Integrator::Whitted => whitted::radiance(self, ray, first, 0, sampler, stats),
            _ => match first {
                None => self.miss(ray.dir),
                Some((hit, id)) => {
                    let m = self.shading_material(id, &hit);
                    let m = &*m;
                    match self.integrator {
                        crate::Integrator::Normals => cast::normals(&hit),
                        crate::Integrator::Cast => cast::cast(ray, &hit, m),
                        _ => phong::shade(self, ray, &hit, m, sampler, stats),
                    }
                }
            },
        };
        (colour, aov)
    }

    /// The AOV record of camera ray `ray` whose closest hit is `first`.
    #[inline(always)]
    pub(crate) fn aov_of(&self, ray: &Ray, first: Option<&(SurfaceHit, ObjectId)>) -> AovSample {
        first.map_or(AovSample::MISS, |(hit, id)| AovSample {
            t: hit.t * ray.dir.length(),
            normal: hit.normal.into(),
            object_id: id.0 as i32,
            prim_id: if hit.prim == NO_PRIM {
                -1
            } else {
                i32::try_from(hit.prim).unwrap_or(i32::MAX)
            },
            albedo: self.shading_material(*id, hit).base_color(),
        })
    }

    /// Radiance of a ray that leaves the scene along `dir`.
    #[inline]
    pub(crate) fn miss(&self, dir: Vec3A) -> Vec3 {
        match &self.environment {
            None => self.background,
            Some(e) => e.radiance(dir.normalize_or_zero()),
        }
    }
}

/// Emission of `m` toward `wo` (unit, from the hit toward the viewer): only from the side
/// the geometric normal faces.
#[inline]
pub(crate) fn emitted(m: &Material, hit: &SurfaceHit, wo: Vec3A) -> Vec3 {
    let le = m.emission();
    if le != Vec3::ZERO && crate::emitter::emits_along(m.two_sided(), hit.normal, wo) {
        le
    } else {
        Vec3::ZERO
    }
}
