//! The Phong integrator: the Phong model of [`crate::material`] for every point, spot and
//! directional light whose shadow ray (any-hit query from the error-bounded offset origin,
//! pbrt-v4 §6.8.6) is free, plus ambient light. Non-Phong materials are shown by their Phong
//! counterpart (their base colour as ambient and diffuse reflectance); emitters add their
//! emission. Area lights and the environment do not light Phong surfaces here (only `path`
//! integrates them).

use super::emitted;
use crate::{Material, Phong, RayStats, SceneGeometry, World};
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
    stats: &mut RayStats,
) -> Vec3 {
    let v = -ray.dir.normalize_or_zero();
    let le = emitted(material, hit, v);
    if let Material::Emissive { .. } = material {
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
    let mut l = le + m.ambient * w.ambient;
    for light in &w.lights {
        let Some(inc) = light.incident(hit) else {
            continue;
        };
        let cos = ns.dot(inc.wi);
        if cos <= 0.0 || n.dot(inc.wi) <= 0.0 {
            continue;
        }
        stats.shadow += 1;
        if w.geometry.occluded(&inc.shadow, inc.range) {
            continue;
        }
        let r = 2.0 * cos * ns - inc.wi;
        let spec = if m.specular == Vec3::ZERO {
            0.0
        } else {
            r.dot(v).max(0.0).powf(m.shininess)
        };
        l += inc.li * (m.diffuse * cos + m.specular * spec);
    }
    l
}
