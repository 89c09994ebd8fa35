//! The Phong integrator: the Phong model of [`crate::material`] for every point, spot and
//! directional light whose shadow ray (any-hit query from the error-bounded offset origin,
//! pbrt-v4 §6.8.6) is free, plus ambient light. Non-Phong materials are shown by their Phong
//! counterpart (their base colour as ambient and diffuse reflectance: a conductor's
//! normal-incidence reflectance, a plastic's base, white for glass), one-sided ones black
//! from the back; emitters add their emission. Area lights light Phong surfaces too: each one is sampled once per camera
//! sample by solid angle, its radiance weighted by the same Phong terms over the sample's
//! pdf (so `kd · ∫ Le cos dω`, as a point light gives `kd · I cos / d²`). The environment
//! does not light Phong surfaces (only `path` integrates it).

use super::emitted;
use crate::{Material, Phong, RayStats, Sampler, SceneGeometry, World};
use glam::Vec3;
use raycast_core::{Ray, SurfaceHit};

/// The Phong coefficients a material is shaded with.
#[inline]
pub(super) fn phong_of(m: &Material) -> Phong {
    match *m {
        Material::Phong(p) => p,
        _ => {
            let c = m.base_color();
            Phong {
                ambient: c,
                diffuse: c,
                specular: Vec3::ZERO,
                shininess: 1.0,
                texture: None,
            }
        }
    }
}

/// Ambient + Σ lights of the Phong model at `hit`, plus emission.
pub(super) fn shade<G: SceneGeometry>(
    w: &World<G>,
    ray: &Ray,
    hit: &SurfaceHit,
    material: &Material,
    sampler: &mut Sampler,
    stats: &mut RayStats,
) -> Vec3 {
    let v = -ray.dir.normalize_or_zero();
    let le = emitted(material, hit, v);
    // Emitters, and one-sided materials seen from the back, reflect nothing.
    if matches!(material, Material::Emissive { .. })
        || (!material.two_sided() && hit.shading_normal.dot(v) < 0.0)
    {
        return le;
    }
    let m = phong_of(material);
    // Both normals turned toward the viewer: light must arrive on the seen side.
    let n = hit.facing(ray.dir);
    let ns = if hit.shading_normal.dot(n) < 0.0 {
        -hit.shading_normal
    } else {
        hit.shading_normal
    };
    // The Phong terms for light arriving along `wi` (unit), if it arrives on the seen side.
    let terms = |wi: glam::Vec3A| -> Option<Vec3> {
        let cos = ns.dot(wi);
        if cos <= 0.0 || n.dot(wi) <= 0.0 {
            return None;
        }
        let r = 2.0 * cos * ns - wi;
        let spec = if m.specular == Vec3::ZERO {
            0.0
        } else {
            r.dot(v).max(0.0).powf(m.shininess)
        };
        Some(m.diffuse * cos + m.specular * spec)
    };
    let mut l = le + m.ambient * w.ambient;
    for light in &w.lights {
        let Some(inc) = light.incident(hit) else {
            continue;
        };
        let Some(f) = terms(inc.wi) else { continue };
        stats.shadow += 1;
        if !w.geometry.occluded(&inc.shadow, inc.range) {
            l += inc.li * f;
        }
    }
    for light in &w.area_lights {
        let u = sampler.next_2d();
        let Some(s) = light.shape.sample_solid_angle(hit.p, u) else {
            continue;
        };
        let to = s.p - hit.p;
        let wi = to.normalize_or_zero();
        // The light leaves its point toward this one (a side that emits).
        if !(s.pdf > 0.0) || !light.emits_along(s.n, -wi) {
            continue;
        }
        let Some(f) = terms(wi) else { continue };
        stats.shadow += 1;
        let (shadow, range) = hit.spawn_ray_to(s.p);
        if !w.geometry.occluded(&shadow, range) {
            l += light.radiance * f / s.pdf;
        }
    }
    l
}
