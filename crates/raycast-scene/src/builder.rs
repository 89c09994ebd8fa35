//! Scenes built in code: [`WorldBuilder`] takes objects with their materials and makes the
//! [`World`] a scene file would make of the same things (the scene compiler builds every
//! world through it): objects under the top-level BVH of [`Geometry`], an emissive object
//! that light sampling can aim at made an area light with the radiance of its material
//! (stated once), and the integrator picked by the scene files' rule when none is set.

use crate::geometry::{Geometry, Object, Placed};
use glam::Vec3;
use raycast_core::Transform;
use raycast_render::{
    Camera, Environment, Integrator, Light, Material, MaterialId, ObjectId, PathSettings, Texture,
    World,
};
use std::ops::Range;

/// Builds a [`World`] over a [`Geometry`] from objects and their materials.
///
/// - [`WorldBuilder::object`] adds an object with its material and returns its id (ids
///   count from 0 in the order objects are added: the `object_id` AOV);
/// - an object whose material emits becomes an area light when light sampling can aim at
///   it (a whole sphere, a disk, a quad, a cuboid, a mesh, placed by any transform), its
///   radiance the material's;
/// - without [`WorldBuilder::integrator`], the world renders with `phong` when every
///   material is Phong and nothing emits, else with `path` (the scene files' rule);
/// - the defaults are [`World::new`]'s: black background, no ambient light, no lights.
///
/// ```
/// use raycast_render::{Camera, Integrator, Material};
/// use raycast_scene::WorldBuilder;
/// use raycast_shapes::{Quad, Sphere};
/// use raycast_core::glam::{Vec3, Vec3A};
///
/// let camera = Camera::perspective(Vec3A::new(0.0, 1.0, 5.0), Vec3A::ZERO, Vec3A::Y, 40.0)?;
/// let mut b = WorldBuilder::new(camera);
/// let glass = b.material(Material::glass(1.5, Vec3::ZERO)?);
/// let lamp = b.material(Material::emissive(Vec3::splat(10.0))?);
/// let ball = b.object(Sphere::new(Vec3A::ZERO, 1.0)?, glass);
/// b.object(Quad::new(Vec3A::new(-0.5, 3.0, -0.5), Vec3A::Z, Vec3A::X)?, lamp);
/// let world = b.build();
/// assert_eq!(ball.0, 0);
/// assert_eq!(world.area_lights().len(), 1);
/// assert_eq!(world.area_lights()[0].radiance, Vec3::splat(10.0));
/// assert_eq!(world.integrator, Integrator::Path);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct WorldBuilder {
    world: World<Geometry>,
    entries: Vec<Placed>,
    objects: u32,
    integrator: Option<Integrator>,
}

impl std::fmt::Debug for WorldBuilder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WorldBuilder")
            .field("objects", &self.objects)
            .field("entries", &self.entries.len())
            .field("materials", &self.world.materials().len())
            .field("area_lights", &self.world.area_lights().len())
            .finish_non_exhaustive()
    }
}

impl WorldBuilder {
    /// An empty world seen by `camera`.
    #[must_use]
    pub fn new(camera: Camera) -> Self {
        Self {
            world: World::new(camera, Geometry::default()),
            entries: Vec::new(),
            objects: 0,
            integrator: None,
        }
    }

    /// Adds `material`; objects take it by its id.
    pub fn material(&mut self, material: Material) -> MaterialId {
        self.world.add_material(material)
    }

    /// Adds `texture`; a material's `texture: Some(i)` names the `i` returned here.
    pub fn texture(&mut self, texture: Texture) -> u32 {
        self.world.add_texture(texture)
    }

    /// Adds `object` with `material` (an area light when it emits and can be sampled).
    pub fn object(&mut self, object: impl Into<Object>, material: MaterialId) -> ObjectId {
        self.add(vec![(object.into(), None)], material, Vec::new())
    }

    /// Adds `object` placed by `transform`, with `material`.
    pub fn placed(
        &mut self,
        object: impl Into<Object>,
        transform: Transform,
        material: MaterialId,
    ) -> ObjectId {
        let object = object.into().placed(transform);
        self.add(vec![(object, None)], material, Vec::new())
    }

    /// Adds one object made of several members, each with its own material (a compound
    /// object: one `object_id`); the members number their primitives one after another
    /// (`prim_id`), in order.
    pub fn group(&mut self, members: impl IntoIterator<Item = (Object, MaterialId)>) -> ObjectId {
        let (mut list, mut parts, mut next) = (Vec::new(), Vec::new(), 0u32);
        for (object, material) in members {
            parts.push((next, material));
            let count = object.prim_count();
            list.push((object, Some(next)));
            next = next.saturating_add(count);
        }
        self.add(list, MaterialId::DEFAULT, parts)
    }

    /// Adds one object of `members` (each with its first primitive id when the object has
    /// several; `None` for a lone member), taking `material` where `parts` (`(first_prim,
    /// material)` ranges over the object's primitives, see [`World::set_part_materials`])
    /// gives none. Each member's emissive ranges that light sampling can aim at become
    /// area lights.
    pub(crate) fn add(
        &mut self,
        members: Vec<(Object, Option<u32>)>,
        material: MaterialId,
        parts: Vec<(u32, MaterialId)>,
    ) -> ObjectId {
        let id = ObjectId(self.objects);
        self.objects += 1;
        self.world.set_material(id, material);
        if !parts.is_empty() {
            self.world.set_part_materials(id, parts.iter().copied());
        }
        for (object, first_prim) in members {
            self.area_lights(id, &object, first_prim, material, &parts);
            self.entries.push(Placed {
                id,
                first_prim,
                object,
            });
        }
        id
    }

    /// The area lights of `object`, a member of object `id` whose primitives start at
    /// `first` (`None`: the object's only member): each range of its primitives whose
    /// material emits, when the member's kind can be sampled.
    fn area_lights(
        &mut self,
        id: ObjectId,
        object: &Object,
        first: Option<u32>,
        material: MaterialId,
        parts: &[(u32, MaterialId)],
    ) {
        let base = first.unwrap_or(0);
        let count = object.prim_count();
        let emits = |m: MaterialId| {
            m.index()
                .and_then(|i| self.world.materials().get(i))
                .is_some_and(|m| m.emission() != Vec3::ZERO)
        };
        // The member's primitives as ranges of one material each, local to the member.
        let mut ranges: Vec<(Range<u32>, MaterialId)> = Vec::new();
        let mut at = (0, material);
        for &(p, m) in parts {
            if p <= base {
                at = (0, m);
            } else if p < base.saturating_add(count) {
                ranges.push((at.0..p - base, at.1));
                at = (p - base, m);
            }
        }
        ranges.push((at.0..count, at.1));
        let mut lights = Vec::new();
        for (local, m) in ranges {
            if local.is_empty() || !emits(m) {
                continue;
            }
            let Some(shape) = object.light_sampler(local.clone()) else {
                continue;
            };
            // An analytic object of its own reports hits without a primitive id, which
            // belong to the light whose range holds `NO_PRIM`.
            let prims = match (first, object.is_analytic()) {
                (None, true) => 0..=u32::MAX,
                _ => base + local.start..=base + local.end - 1,
            };
            lights.push((prims, shape));
        }
        for (prims, shape) in lights {
            self.world.add_area_light(id, prims, shape);
        }
    }

    /// Adds a point, spot or directional light.
    pub fn light(&mut self, light: Light) -> &mut Self {
        self.world.lights.push(light);
        self
    }

    /// What rays that leave the scene see (and, for `path`, light from every direction).
    pub fn environment(&mut self, environment: Environment) -> &mut Self {
        self.world.environment = Some(environment);
        self
    }

    /// The radiance of rays that hit nothing when there is no environment.
    pub fn background(&mut self, radiance: Vec3) -> &mut Self {
        self.world.background = radiance;
        self
    }

    /// Ambient light, scaled by each Phong material's ambient coefficient.
    pub fn ambient(&mut self, radiance: Vec3) -> &mut Self {
        self.world.ambient = radiance;
        self
    }

    /// Path length limits for `whitted` and `path`.
    pub fn path(&mut self, path: PathSettings) -> &mut Self {
        self.world.path = path;
        self
    }

    /// The integrator, over the scene files' rule.
    pub fn integrator(&mut self, integrator: Integrator) -> &mut Self {
        self.integrator = Some(integrator);
        self
    }

    /// The number of objects added.
    #[must_use]
    pub const fn len(&self) -> usize {
        self.objects as usize
    }

    /// True when no object was added.
    #[must_use]
    pub const fn is_empty(&self) -> bool {
        self.objects == 0
    }

    /// The world: the objects under their top-level BVH, and the integrator by the rule.
    #[must_use]
    pub fn build(self) -> World<Geometry> {
        let mut world = self.world;
        world.geometry = Geometry::from_entries(self.entries);
        world.integrator = self.integrator.unwrap_or(if world.is_phong_only() {
            Integrator::Phong
        } else {
            Integrator::Path
        });
        world
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3A;
    use raycast_mesh::{Mesh, MeshData, MeshOptions};
    use raycast_render::{Camera, Phong, SceneGeometry};
    use raycast_shapes::{Disk, Quad, Sphere};
    use std::sync::Arc;

    fn builder() -> WorldBuilder {
        WorldBuilder::new(Camera::perspective(Vec3A::Z * 5.0, Vec3A::ZERO, Vec3A::Y, 40.0).unwrap())
    }

    fn lamp(b: &mut WorldBuilder, r: f32) -> MaterialId {
        b.material(Material::emissive(Vec3::splat(r)).unwrap())
    }

    /// Two triangles: the unit square in z = 0 (area 1), facing +z.
    fn square() -> Arc<Mesh> {
        let data = MeshData {
            positions: vec![Vec3A::ZERO, Vec3A::X, Vec3A::new(1.0, 1.0, 0.0), Vec3A::Y],
            indices: vec![[0, 1, 2], [0, 2, 3]],
            ..Default::default()
        };
        Arc::new(Mesh::new(data, MeshOptions::default()).unwrap())
    }

    #[test]
    fn the_integrator_follows_the_files_rule_unless_set() {
        let phong =
            Material::Phong(Phong::new(Vec3::ZERO, Vec3::splat(0.5), Vec3::ZERO, 1.0).unwrap());
        let mut b = builder();
        let m = b.material(phong);
        b.object(Sphere::new(Vec3A::ZERO, 1.0).unwrap(), m);
        assert_eq!(b.build().integrator, Integrator::Phong);
        let mut b = builder();
        let m = b.material(Material::glass(1.5, Vec3::ZERO).unwrap());
        b.object(Sphere::new(Vec3A::ZERO, 1.0).unwrap(), m);
        assert_eq!(b.build().integrator, Integrator::Path);
        let mut b = builder();
        b.integrator(Integrator::Whitted);
        let m = b.material(Material::glass(1.5, Vec3::ZERO).unwrap());
        b.object(Sphere::new(Vec3A::ZERO, 1.0).unwrap(), m);
        assert_eq!(b.build().integrator, Integrator::Whitted);
    }

    #[test]
    fn emissive_objects_that_can_be_sampled_become_lights_with_their_materials_radiance() {
        let mut b = builder();
        let (l3, l5) = (lamp(&mut b, 3.0), lamp(&mut b, 5.0));
        let matte = b.material(Material::lambert(Vec3::splat(0.5)).unwrap());
        let disk = b.object(Disk::new(1.0, 0.0, 0.0, 360.0).unwrap(), l3);
        let cut = Sphere::partial(Vec3A::ZERO, 1.0, -0.5, 0.5, 360.0).unwrap();
        b.object(cut, l3); // glows, not sampled
        b.object(Sphere::new(Vec3A::X * 4.0, 1.0).unwrap(), matte);
        let t = Transform::scale(Vec3::splat(2.0)).unwrap();
        let quad = Quad::new(Vec3A::ZERO, Vec3A::X, Vec3A::Y).unwrap();
        let placed = b.placed(quad, t, l5);
        let w = b.build();
        let lights = w.area_lights();
        assert_eq!(lights.len(), 2);
        assert_eq!(
            (lights[0].object, lights[0].radiance),
            (disk, Vec3::splat(3.0))
        );
        assert_eq!(
            (lights[1].object, lights[1].radiance),
            (placed, Vec3::splat(5.0))
        );
        assert!((lights[0].shape.area() - std::f32::consts::PI).abs() < 1e-5);
        // Placed by a scale of 2: four times the area, and where the object is.
        assert!((lights[1].shape.area() - 4.0).abs() < 1e-5);
        let s = lights[1]
            .shape
            .sample_area(glam::Vec2::new(0.75, 0.75))
            .unwrap();
        assert!((s.p - Vec3A::new(1.5, 1.5, 0.0)).length() < 1e-5);
        // Hits without a primitive id (analytic shapes) belong to the whole-object light.
        assert!(lights[0].prims.contains(&raycast_core::NO_PRIM));
    }

    #[test]
    fn a_mesh_lights_only_its_emissive_ranges_and_group_members_number_on() {
        let mut b = builder();
        let (l2, matte) = (
            lamp(&mut b, 2.0),
            b.material(Material::lambert(Vec3::ONE * 0.5).unwrap()),
        );
        // Triangle 0 matte, triangle 1 emissive.
        let mesh = b.add(
            vec![(Object::from(square()), None)],
            matte,
            vec![(0, matte), (1, l2)],
        );
        let w_lights = |b: WorldBuilder| b.build();
        let mut g = builder();
        let (gl, gm) = (
            lamp(&mut g, 2.0),
            g.material(Material::lambert(Vec3::ONE * 0.5).unwrap()),
        );
        // A group: a matte sphere (prim 0), the square (prims 1, 2), an emissive disk (prim 3).
        let group = g.group([
            (Object::from(Sphere::new(Vec3A::X * 5.0, 0.5).unwrap()), gm),
            (Object::from(square()), gl),
            (Object::from(Disk::new(1.0, 0.0, 2.0, 360.0).unwrap()), gl),
        ]);
        let w = w_lights(b);
        assert_eq!(w.area_lights().len(), 1);
        let l = &w.area_lights()[0];
        assert_eq!((l.object, l.prims.clone()), (mesh, 1..=1));
        assert!(
            (l.shape.area() - 0.5).abs() < 1e-6,
            "one triangle of the two"
        );
        let w = g.build();
        let lights = w.area_lights();
        assert_eq!(lights.len(), 2);
        assert_eq!((lights[0].object, lights[0].prims.clone()), (group, 1..=2));
        assert!((lights[0].shape.area() - 1.0).abs() < 1e-6);
        assert_eq!(lights[1].prims, 3..=3);
        // The disk's hits carry its first primitive id, so they find its light.
        let ray = raycast_core::Ray::new(Vec3A::new(0.2, 0.2, 5.0), -Vec3A::Z);
        let (hit, id) = w
            .geometry
            .closest(&ray, raycast_core::Interval::POSITIVE)
            .unwrap();
        assert_eq!((id, hit.prim), (group, 3));
        assert!(w.area_light_of(id, hit.prim).is_some());
        assert_eq!(w.material_id(group, 0), gm);
        assert_eq!(w.material_id(group, 2), gl);
    }
}
