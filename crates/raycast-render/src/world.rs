//! A renderable world and the integrators that shade a primary ray in it.
//!
//! `phong` evaluates the Phong model of [`crate::material`] for every light whose shadow ray
//! (any-hit query from the error-bounded offset origin, pbrt-v4 §6.8.6) is free; `normals`
//! shows the geometric normal as `½(n + 1)`; `cast` shows the diffuse colour scaled by
//! `|n·d|` (a head-light, no shadows): the plain ray-casting view of a scene.

use crate::{
    AovSample, Camera, Light, Material, ObjectId, ObjectList, RayStats, Sampler, SceneGeometry,
};
use glam::{Vec3, Vec3A};
use raycast_core::{Interval, NO_PRIM, Ray};

/// How a primary ray becomes a colour.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Integrator {
    /// Ambient + diffuse + specular from every visible light (the default).
    #[default]
    Phong,
    /// Geometric normal mapped to colour, `½(n + 1)`.
    Normals,
    /// Diffuse colour times `|n·d|`, no lights, no shadows.
    Cast,
}

impl Integrator {
    /// Every integrator.
    pub const ALL: [Self; 3] = [Self::Phong, Self::Normals, Self::Cast];

    /// The lower-case name used in scene files.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Phong => "phong",
            Self::Normals => "normals",
            Self::Cast => "cast",
        }
    }

    /// The integrator with that name.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|i| i.name() == name)
    }
}

/// Everything a render needs: camera, geometry, the material of each object, lights and
/// the integrator.
#[derive(Debug)]
pub struct World<G: SceneGeometry = ObjectList> {
    /// The camera.
    pub camera: Camera,
    /// The geometry; object ids index `object_materials`.
    pub geometry: G,
    /// The materials.
    pub materials: Vec<Material>,
    /// Per object id, an index into `materials` (objects past the end, or with an index
    /// past the end, use [`Material::DEFAULT`]).
    pub object_materials: Vec<u32>,
    /// Per object id, materials by primitive: `(first_prim, material)` ranges sorted by
    /// `first_prim`, each running to the next (a mesh file whose parts carry their own
    /// materials). An object with no ranges, or a hit before the first range or without a
    /// primitive id, uses its `object_materials` entry.
    pub prim_materials: Vec<Vec<(u32, u32)>>,
    /// The lights.
    pub lights: Vec<Light>,
    /// Radiance of rays that hit nothing.
    pub background: Vec3,
    /// Ambient light, scaled by each material's ambient coefficient.
    pub ambient: Vec3,
    /// How primary rays are shaded.
    pub integrator: Integrator,
}

impl<G: SceneGeometry> World<G> {
    /// A world with no lights or materials, black background and no ambient light.
    #[must_use]
    pub const fn new(camera: Camera, geometry: G) -> Self {
        Self {
            camera,
            geometry,
            materials: Vec::new(),
            object_materials: Vec::new(),
            prim_materials: Vec::new(),
            lights: Vec::new(),
            background: Vec3::ZERO,
            ambient: Vec3::ZERO,
            integrator: Integrator::Phong,
        }
    }

    /// The material of object `id`.
    #[inline]
    #[must_use]
    pub fn material(&self, id: ObjectId) -> &Material {
        self.object_materials
            .get(id.0 as usize)
            .and_then(|&m| self.materials.get(m as usize))
            .unwrap_or(&Material::DEFAULT)
    }

    /// The material of primitive `prim` of object `id` (see [`World::prim_materials`]).
    #[inline]
    #[must_use]
    pub fn material_at(&self, id: ObjectId, prim: u32) -> &Material {
        let ranges = self
            .prim_materials
            .get(id.0 as usize)
            .map_or(&[][..], Vec::as_slice);
        let i = ranges.partition_point(|&(first, _)| first <= prim);
        match (prim == NO_PRIM, i.checked_sub(1)) {
            (false, Some(i)) => self
                .materials
                .get(ranges[i].1 as usize)
                .unwrap_or(&Material::DEFAULT),
            _ => self.material(id),
        }
    }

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
        let _ = sampler;
        stats.primary += 1;
        let Some((hit, id)) = self.geometry.closest(ray, Interval::POSITIVE) else {
            return (self.background, AovSample::MISS);
        };
        let material = self.material_at(id, hit.prim);
        let aov = AovSample {
            t: hit.t * ray.dir.length(),
            normal: hit.normal.into(),
            object_id: id.0 as i32,
            prim_id: if hit.prim == NO_PRIM {
                -1
            } else {
                i32::try_from(hit.prim).unwrap_or(i32::MAX)
            },
            albedo: material.base_color(),
        };
        let colour = match self.integrator {
            Integrator::Normals => (0.5 * (hit.normal + Vec3A::ONE)).into(),
            Integrator::Cast => {
                let cos = hit.normal.dot(ray.dir.normalize_or_zero()).abs();
                material.base_color() * cos
            }
            Integrator::Phong => self.phong(ray, &hit, material, stats),
        };
        (colour, aov)
    }

    fn phong(
        &self,
        ray: &Ray,
        hit: &raycast_core::SurfaceHit,
        material: &Material,
        stats: &mut RayStats,
    ) -> Vec3 {
        let Material::Phong(m) = material;
        // Both normals turned toward the viewer: light must arrive on the seen side.
        let n = hit.facing(ray.dir);
        let ns = if hit.shading_normal.dot(n) < 0.0 {
            -hit.shading_normal
        } else {
            hit.shading_normal
        };
        let v = -ray.dir.normalize_or_zero();
        let mut l = m.ambient * self.ambient;
        for light in &self.lights {
            let Some(inc) = light.incident(hit) else {
                continue;
            };
            let cos = ns.dot(inc.wi);
            if cos <= 0.0 || n.dot(inc.wi) <= 0.0 {
                continue;
            }
            stats.shadow += 1;
            if self.geometry.occluded(&inc.shadow, inc.range) {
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
}
