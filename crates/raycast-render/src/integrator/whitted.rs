//! Whitted ray tracing (Whitted 1980): Phong shading from
//! the point, spot, directional and area lights at diffuse surfaces, perfect mirror reflection, and
//! at glass both the reflected and the refracted ray weighted by the exact Fresnel
//! reflectance (total internal reflection sends everything back), with Beer–Lambert
//! absorption along segments inside glass. A path stops at `max_depth` vertices, counted as
//! the path tracer counts them: at depth `d` (0 for the camera ray's hit) local lighting and
//! new rays need `d + 1 < max_depth`; emission is always seen.
//!
//! The microfacet and layered kinds are traced in their smooth limit (`α → 0`), the one
//! Whitted's model can follow: a conductor, smooth or rough, is a mirror of reflectance
//! `F(cos θ)·s` (black from the back when one-sided); rough glass is the smooth glass of its
//! index; thin glass sends the share `2R/(1 + R)` back and the rest straight on; a plastic,
//! smooth or rough, is its diffuse base shaded as Phong's diffuse colour plus the coating's
//! mirror reflection of weight `F(cos θ)·s` (one-sided ones black from the back).

use super::{emitted, phong};
use crate::material::{fresnel_dielectric, reflect, refract};
use crate::{
    Material, ObjectId, Plastic, RayStats, RoughConductor, RoughGlass, RoughPlastic, Sampler,
    SceneGeometry, World,
};
use glam::Vec3;
use raycast_core::{Interval, Ray, SurfaceHit};

/// The radiance along `ray` whose closest hit is `hit`, at path depth `depth`.
pub(super) fn radiance<G: SceneGeometry>(
    w: &World<G>,
    ray: &Ray,
    hit: Option<(SurfaceHit, ObjectId)>,
    depth: u32,
    sampler: &mut Sampler,
    stats: &mut RayStats,
) -> Vec3 {
    let Some((hit, id)) = hit else {
        return w.miss(ray.dir);
    };
    let m = w.shading_material(id, &hit);
    let m = &*m;
    let wo = -ray.dir.normalize_or_zero();
    let le = emitted(m, &hit, wo);
    if depth.saturating_add(1) >= w.path.max_depth {
        return le;
    }
    let follow = |dir, weight: Vec3, sampler: &mut Sampler, stats: &mut RayStats| -> Vec3 {
        if weight.max_element() <= 0.0 {
            return Vec3::ZERO;
        }
        let next = hit.spawn_ray(dir);
        stats.secondary += 1;
        let h = w.geometry.closest(&next, Interval::POSITIVE);
        // Beer–Lambert over a segment that runs inside glass (leaving through a back face).
        let absorb = match (&m, &h) {
            (Material::Glass { absorption, .. }, Some((h2, _)))
                if *absorption != Vec3::ZERO && h2.normal.dot(next.dir) > 0.0 =>
            {
                let d = h2.t * next.dir.length();
                (-*absorption * d).exp()
            }
            _ => Vec3::ONE,
        };
        weight * absorb * radiance(w, &next, h, depth + 1, sampler, stats)
    };
    match *m {
        Material::Mirror { reflectance } => {
            le + follow(reflect(wo, hit.shading_normal), reflectance, sampler, stats)
        }
        Material::Conductor(c) | Material::RoughConductor(RoughConductor { conductor: c, .. }) => {
            let cos = hit.shading_normal.dot(wo);
            if cos < 0.0 && !c.two_sided {
                return le;
            }
            let r = c.reflectance(cos.abs());
            le + follow(reflect(wo, hit.shading_normal), r, sampler, stats)
        }
        Material::ThinGlass(t) => {
            let r = t.reflectance(hit.shading_normal.dot(wo));
            let back = follow(
                reflect(wo, hit.shading_normal),
                Vec3::splat(r),
                sampler,
                stats,
            );
            le + back + follow(-wo, Vec3::splat(1.0 - r), sampler, stats)
        }
        Material::Plastic(Plastic { coating: c })
        | Material::RoughPlastic(RoughPlastic { coating: c, .. }) => {
            let cos = hit.shading_normal.dot(wo);
            if cos < 0.0 && !c.two_sided {
                return le;
            }
            let f = fresnel_dielectric(cos.abs(), c.ior);
            let spec = follow(
                reflect(wo, hit.shading_normal),
                c.specular * f,
                sampler,
                stats,
            );
            spec + phong::shade(w, ray, &hit, m, sampler, stats)
        }
        Material::Glass { ior, .. } | Material::RoughGlass(RoughGlass { ior, .. }) => {
            // The normal on the side of the viewer; η relative to that side.
            let outside = hit.normal.dot(wo) > 0.0;
            let n = if outside { hit.normal } else { -hit.normal };
            let etap = if outside { ior } else { 1.0 / ior };
            let f = fresnel_dielectric(n.dot(wo), etap);
            let mut l = le + follow(reflect(wo, n), Vec3::splat(f), sampler, stats);
            if let Some(t) = refract(wo, n, etap) {
                let weight = Vec3::splat((1.0 - f) / (etap * etap));
                l += follow(t, weight, sampler, stats);
            }
            l
        }
        Material::Emissive { .. } => le,
        _ => phong::shade(w, ray, &hit, m, sampler, stats),
    }
}
