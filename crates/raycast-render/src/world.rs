//! A renderable world: camera, geometry, materials, lights and which integrator shades it
//! (the integrators themselves are in [`crate::integrator`]).

use crate::{
    AreaLight, Camera, Environment, Light, Material, ObjectId, ObjectList, SceneGeometry, Texture,
};
use glam::Vec3;
use raycast_core::{NO_PRIM, SurfaceHit};
use std::borrow::Cow;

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
    /// Phong plus perfect mirror reflection and dielectric refraction, to `max_depth`.
    Whitted,
    /// Unbiased path tracing of the rendering equation, the render's paths run in waves:
    /// stage by stage over many paths at once (all camera rays, then at each bounce all
    /// shading, all shadow rays, all closest hits), the vertices on Lambert surfaces eight
    /// at a time in SIMD lanes. The same image, bit for bit, as [`Integrator::PathScalar`].
    /// [`World::trace`] of one ray traces that one path.
    Path,
    /// [`Integrator::Path`] by the name of its schedule.
    Wavefront,
    /// The path tracer one camera sample at a time, each ray cast when its path asks for
    /// it: the reference that [`Integrator::Path`]'s waves are held to, bit for bit.
    PathScalar,
}

/// Which strategies the path tracer combines: both with multiple importance sampling (the
/// default), or one alone (for tests: all three converge to the same image when every
/// light can be reached by both).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum PathMode {
    /// Next-event estimation and BSDF sampling, weighted by the power heuristic.
    #[default]
    Mis,
    /// Light sampling only (emitters hit by BSDF rays count only when light sampling cannot
    /// reach them: seen directly, after a delta bounce, or not sampleable).
    NeeOnly,
    /// BSDF sampling only (point and directional lights then contribute nothing).
    BsdfOnly,
}

/// Path length limits, counted as Mitsuba 3 counts them: `max_depth = 1` sees emitters
/// directly, `2` adds direct lighting, and so on (`u32::MAX`: no limit).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct PathSettings {
    /// Longest path, in vertices after the camera.
    pub max_depth: u32,
    /// Russian roulette starts once this many bounces are done.
    pub rr_depth: u32,
    /// Strategies combined.
    pub mode: PathMode,
}

impl PathSettings {
    /// The path tracer's estimator for an [`raycast_core::Accuracy`] preset: every preset
    /// combines both strategies by MIS (the estimator with the least noise per sample; the
    /// one-strategy modes are only for tests) and stops at `max_depth` 8; they differ in
    /// when Russian roulette starts, which is unbiased but adds noise to save time: `Fast`
    /// after 1 bounce, `Robust` (the default) after 5, `Exact` never (`rr_depth` =
    /// `max_depth`).
    #[must_use]
    pub const fn from_accuracy(accuracy: raycast_core::Accuracy) -> Self {
        let max_depth = 8;
        Self {
            max_depth,
            rr_depth: match accuracy {
                raycast_core::Accuracy::Fast => 1,
                raycast_core::Accuracy::Robust => 5,
                raycast_core::Accuracy::Exact => max_depth,
            },
            mode: PathMode::Mis,
        }
    }
}

impl Default for PathSettings {
    fn default() -> Self {
        Self {
            max_depth: 8,
            rr_depth: 5,
            mode: PathMode::Mis,
        }
    }
}

impl Integrator {
    /// Every integrator.
    pub const ALL: [Self; 7] = [
        Self::Phong,
        Self::Normals,
        Self::Cast,
        Self::Whitted,
        Self::Path,
        Self::Wavefront,
        Self::PathScalar,
    ];

    /// The lower-case name used in scene files.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Phong => "phong",
            Self::Normals => "normals",
            Self::Cast => "cast",
            Self::Whitted => "whitted",
            Self::Path => "path",
            Self::Wavefront => "wavefront",
            Self::PathScalar => "path_scalar",
        }
    }

    /// The integrator with that name.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|i| i.name() == name)
    }
}

/// A material's place in a [`World`]'s table ([`World::add_material`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct MaterialId(u32);

impl MaterialId {
    /// [`Material::DEFAULT`], the light grey matte: every world has it without adding it,
    /// and an object no material was set for uses it.
    pub const DEFAULT: Self = Self(u32::MAX);

    /// The position in [`World::materials`]; `None` for [`MaterialId::DEFAULT`].
    #[must_use]
    pub const fn index(self) -> Option<usize> {
        if self.0 == u32::MAX {
            None
        } else {
            Some(self.0 as usize)
        }
    }
}

/// Everything a render needs: camera, geometry, the material of each object, lights and
/// the integrator.
///
/// The settings are fields; the tables that refer to each other (materials, which object
/// and primitive takes which, the area lights with their radiance, the textures) are
/// filled through methods, which keep them consistent: [`World::add_material`],
/// [`World::set_material`], [`World::set_part_materials`], [`World::add_area_light`],
/// [`World::add_texture`]. `raycast-scene`'s `WorldBuilder` does all of it from objects and
/// their materials.
#[derive(Debug)]
pub struct World<G: SceneGeometry = ObjectList> {
    /// The camera.
    pub camera: Camera,
    /// The geometry; its object ids are the ids materials are set for.
    pub geometry: G,
    /// The materials ([`MaterialId`]s index it).
    pub(crate) materials: Vec<Material>,
    /// Per object id, an index into `materials` (objects past the end, or with an index
    /// past the end, use [`Material::DEFAULT`]).
    pub(crate) object_materials: Vec<u32>,
    /// Per object id, materials by primitive: `(first_prim, material)` ranges sorted by
    /// `first_prim`, each running to the next (a mesh file whose parts carry their own
    /// materials). An object with no ranges, or a hit before the first range or without a
    /// primitive id, uses its `object_materials` entry.
    pub(crate) prim_materials: Vec<Vec<(u32, u32)>>,
    /// The point, spot and directional lights.
    pub lights: Vec<Light>,
    /// Emissive shapes that light sampling can reach (objects with an emissive material and
    /// no entry here still glow, found by BSDF sampling alone).
    pub(crate) area_lights: Vec<AreaLight>,
    /// Images that materials look up by uv.
    pub(crate) textures: Vec<Texture>,
    /// Radiance of rays that hit nothing, when `environment` is `None`.
    pub background: Vec3,
    /// What rays that hit nothing see, and (for `path`) light from the sky; `None`: a
    /// constant `background`.
    pub environment: Option<Environment>,
    /// Path length limits for `whitted` and `path`.
    pub path: PathSettings,
    /// Ambient light, scaled by each material's ambient coefficient.
    pub ambient: Vec3,
    /// How primary rays are shaded.
    pub integrator: Integrator,
}

impl<G: SceneGeometry> World<G> {
    /// A world with no lights or materials, black background and no ambient light, shaded
    /// by [`Integrator::Phong`] until `integrator` is set (raycast-scene's `WorldBuilder`
    /// picks it as scene files do: `Path` once anything is not Phong or emits).
    #[must_use]
    pub const fn new(camera: Camera, geometry: G) -> Self {
        Self {
            camera,
            geometry,
            materials: Vec::new(),
            object_materials: Vec::new(),
            prim_materials: Vec::new(),
            lights: Vec::new(),
            area_lights: Vec::new(),
            textures: Vec::new(),
            background: Vec3::ZERO,
            environment: None,
            path: PathSettings {
                max_depth: 8,
                rr_depth: 5,
                mode: PathMode::Mis,
            },
            ambient: Vec3::ZERO,
            integrator: Integrator::Phong,
        }
    }

    /// Adds `material` to the table; objects take it by [`World::set_material`].
    pub fn add_material(&mut self, material: Material) -> MaterialId {
        self.materials.push(material);
        MaterialId(self.materials.len() as u32 - 1)
    }

    /// Adds `texture`; a material's `texture: Some(i)` names the `i` returned here.
    pub fn add_texture(&mut self, texture: Texture) -> u32 {
        self.textures.push(texture);
        self.textures.len() as u32 - 1
    }

    /// Object `id` takes `material` (where [`World::set_part_materials`] gives none).
    pub fn set_material(&mut self, id: ObjectId, material: MaterialId) {
        let k = id.0 as usize;
        if self.object_materials.len() <= k {
            self.object_materials.resize(k + 1, u32::MAX);
        }
        self.object_materials[k] = material.0;
    }

    /// Object `id`'s primitives take materials by range: `(first_prim, material)`, each
    /// running to the next `first_prim` (in any order; sorted here). Primitives before the
    /// first range, and hits without a primitive id, take the object's own material.
    pub fn set_part_materials(
        &mut self,
        id: ObjectId,
        ranges: impl IntoIterator<Item = (u32, MaterialId)>,
    ) {
        let k = id.0 as usize;
        if self.prim_materials.len() <= k {
            self.prim_materials.resize_with(k + 1, Vec::new);
        }
        let mut ranges: Vec<(u32, u32)> = ranges.into_iter().map(|(p, m)| (p, m.0)).collect();
        ranges.sort_by_key(|&(first, _)| first);
        self.prim_materials[k] = ranges;
    }

    /// Makes primitives `prims` of object `id` an area light that light sampling aims at
    /// through `shape` (their surface in world space). Its radiance is the emission of the
    /// material those primitives take (set it first), so the light and what rays see agree
    /// by construction. Returns false, adding nothing, when that material emits nothing or
    /// the shape has no area.
    pub fn add_area_light(
        &mut self,
        id: ObjectId,
        prims: std::ops::RangeInclusive<u32>,
        shape: std::sync::Arc<dyn raycast_core::SampleShape + Send + Sync>,
    ) -> bool {
        let m = self.material_at(id, *prims.start());
        let (radiance, two_sided) = (m.emission(), m.two_sided());
        if radiance == Vec3::ZERO || !(shape.area() > 0.0) {
            return false;
        }
        self.area_lights.push(AreaLight {
            object: id,
            prims,
            shape,
            radiance,
            two_sided,
        });
        true
    }

    /// The materials, in [`MaterialId`] order.
    #[must_use]
    pub fn materials(&self) -> &[Material] {
        &self.materials
    }

    /// The area lights.
    #[must_use]
    pub fn area_lights(&self) -> &[AreaLight] {
        &self.area_lights
    }

    /// The textures.
    #[must_use]
    pub fn textures(&self) -> &[Texture] {
        &self.textures
    }

    /// The material of object `id`.
    #[inline]
    #[must_use]
    pub fn material(&self, id: ObjectId) -> &Material {
        self.material_at(id, NO_PRIM)
    }

    /// The material of primitive `prim` of object `id` (see [`World::material_id`]).
    #[inline]
    #[must_use]
    pub fn material_at(&self, id: ObjectId, prim: u32) -> &Material {
        (self.material_id(id, prim).index())
            .and_then(|m| self.materials.get(m))
            .unwrap_or(&Material::DEFAULT)
    }

    /// Which material primitive `prim` of object `id` takes: its range's of
    /// [`World::set_part_materials`], else (before the first range, or for `NO_PRIM`) the
    /// object's of [`World::set_material`], else [`MaterialId::DEFAULT`].
    #[inline]
    #[must_use]
    pub fn material_id(&self, id: ObjectId, prim: u32) -> MaterialId {
        let ranges = self
            .prim_materials
            .get(id.0 as usize)
            .map_or(&[][..], Vec::as_slice);
        let i = ranges.partition_point(|&(first, _)| first <= prim);
        let m = match (prim == NO_PRIM, i.checked_sub(1)) {
            (false, Some(i)) => ranges[i].1,
            _ => (self.object_materials.get(id.0 as usize)).map_or(u32::MAX, |&m| m),
        };
        if (m as usize) < self.materials.len() {
            MaterialId(m)
        } else {
            MaterialId::DEFAULT
        }
    }

    /// The material at a hit with its texture looked up: what the BSDF evaluates. A
    /// texture's texel at the hit's uv ([`Texture::lookup`]) multiplies a Lambert or plastic
    /// albedo (clamped to 1) or a Phong material's ambient and diffuse coefficients; a texture
    /// index past the end leaves the material as it is.
    #[inline(always)]
    #[must_use]
    pub fn shading_material(&self, id: ObjectId, hit: &SurfaceHit) -> Cow<'_, Material> {
        let stored = self.material_at(id, hit.prim);
        // The untextured case only borrows: the stored material is 184 bytes, and copying
        // it per hit is what a renderer of untextured scenes would pay for textures.
        match stored.texture().and_then(|t| self.textures.get(t as usize)) {
            None => Cow::Borrowed(stored),
            Some(texture) => Cow::Owned(stored.textured(texture.lookup(hit.uv))),
        }
    }

    /// The area light that primitive `prim` of object `id` belongs to, if light sampling
    /// can reach it.
    #[inline]
    #[must_use]
    pub fn area_light_of(&self, id: ObjectId, prim: u32) -> Option<&AreaLight> {
        self.area_lights
            .iter()
            .find(|l| l.object == id && l.prims.contains(&prim))
    }

    /// True when every material is Phong and nothing emits: the scenes the `phong`
    /// integrator shows as they are meant; others want `path`.
    #[must_use]
    pub fn is_phong_only(&self) -> bool {
        self.area_lights.is_empty()
            && self
                .materials
                .iter()
                .all(|m| matches!(m, Material::Phong(_)))
    }
}
