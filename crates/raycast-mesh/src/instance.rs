//! Two-level acceleration (pbrt-v4 §7.1.5, "Object Instancing"): each mesh keeps its own
//! bottom-level BVH, built once; instances (a mesh and a local → world transform) sit in a
//! top-level BVH over their world boxes. A ray enters an instance by the inverse transform
//! without renormalising `d`, so `t` is the same in both spaces and the closest-hit range
//! shrinks across instances. Moving instances refits the top level only.
use std::sync::Arc;

use glam::Vec3A;
use raycast_core::{
    Aabb, Crossings, CrossingsError, Hit, Intersect, Interval, Ray, SurfaceHit, Transform,
    Transformed,
};

use crate::bvh::BuildConfig;
use crate::{Mesh, MeshInstance, TopLevel};

/// Why an instance set cannot be built.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum InstanceError {
    /// An instance names a mesh that is not in the set.
    #[error("instance {instance} uses mesh {mesh}, but there are only {count} meshes")]
    NoSuchMesh {
        /// The instance index.
        instance: usize,
        /// The mesh index it names.
        mesh: usize,
        /// Number of meshes.
        count: usize,
    },
    /// An instance index past the end.
    #[error("instance {instance} does not exist: there are {count} instances")]
    NoSuchInstance {
        /// The index asked for.
        instance: usize,
        /// Number of instances.
        count: usize,
    },
    /// More than `u32::MAX` triangles over all instances: global primitive ids would not fit.
    #[error("instances hold more than 2^32 - 1 triangles in total")]
    TooManyPrimitives,
}

/// Meshes placed many times, with a top-level BVH over the instances (a [`TopLevel`] whose
/// items are the placed meshes).
///
/// As an [`Intersect`] shape (a composite, see [`Hit`]), a hit's `part` is the instance
/// index (each mesh owns one part) and its `prim` the triangle index within that
/// instance's mesh. The surface record's `prim` is the global id: [`InstanceSet::first_prim`]
/// of the instance plus the triangle index ([`InstanceSet::locate`] splits it again), and
/// its `part` the instance.
#[derive(Clone, Debug)]
pub struct InstanceSet {
    meshes: Vec<Arc<Mesh>>,
    instances: Vec<MeshInstance>,
    first_prim: Vec<u32>,
    /// Item `i` is instance `i`: `meshes[instances[i].mesh]` under `instances[i].transform`.
    top: TopLevel<Transformed<Arc<Mesh>>>,
}

impl InstanceSet {
    /// Places `meshes` by `instances` (each naming a mesh by index, as a loader's
    /// [`LoadedFile`](crate::LoadedFile) does, or [`MeshInstance::new`]) and builds the top
    /// level. [`InstanceSet::place`] takes `(mesh, transform)` pairs instead.
    pub fn new(
        meshes: Vec<Arc<Mesh>>,
        instances: Vec<MeshInstance>,
        config: &BuildConfig,
    ) -> Result<Self, InstanceError> {
        let mut first_prim = Vec::with_capacity(instances.len());
        let mut total: u32 = 0;
        for (instance, inst) in instances.iter().enumerate() {
            let Some(mesh) = meshes.get(inst.mesh) else {
                return Err(InstanceError::NoSuchMesh {
                    instance,
                    mesh: inst.mesh,
                    count: meshes.len(),
                });
            };
            first_prim.push(total);
            let n = u32::try_from(mesh.triangle_count())
                .map_err(|_| InstanceError::TooManyPrimitives)?;
            total = total
                .checked_add(n)
                .ok_or(InstanceError::TooManyPrimitives)?;
        }
        let items = instances
            .iter()
            .map(|i| Arc::clone(&meshes[i.mesh]).transformed(i.transform))
            .collect();
        // Each mesh owns one part, and there are fewer instances than triangles.
        let top =
            TopLevel::with_config(items, config).map_err(|_| InstanceError::TooManyPrimitives)?;
        Ok(Self {
            meshes,
            instances,
            first_prim,
            top,
        })
    }

    /// Places meshes you built yourself: each `(mesh, transform)` is one instance, and a mesh
    /// given several times (the same `Arc`) is stored once and shares its BVH.
    ///
    /// ```
    /// use std::sync::Arc;
    /// use raycast_core::{Interval, Intersect, Ray, Transform, glam::Vec3A};
    /// use raycast_mesh::{BuildConfig, InstanceSet, Mesh, MeshData, MeshOptions};
    ///
    /// let tri = MeshData {
    ///     positions: vec![Vec3A::ZERO, Vec3A::X, Vec3A::Y],
    ///     indices: vec![[0, 1, 2]],
    ///     ..Default::default()
    /// };
    /// let mesh = Arc::new(Mesh::new(tri, MeshOptions::default())?);
    /// let set = InstanceSet::place(
    ///     [
    ///         (mesh.clone(), Transform::IDENTITY),
    ///         (mesh, Transform::translate(Vec3A::new(5.0, 0.0, 0.0))?),
    ///     ],
    ///     &BuildConfig::default(),
    /// )?;
    /// assert_eq!((set.meshes().len(), set.instances().len()), (1, 2));
    /// let ray = Ray::new(Vec3A::new(5.2, 0.2, -1.0), Vec3A::Z);
    /// assert_eq!(set.intersect(&ray, Interval::POSITIVE).unwrap().part, 1);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn place(
        placed: impl IntoIterator<Item = (Arc<Mesh>, Transform)>,
        config: &BuildConfig,
    ) -> Result<Self, InstanceError> {
        let mut meshes: Vec<Arc<Mesh>> = Vec::new();
        let mut instances = Vec::new();
        for (mesh, transform) in placed {
            let k = match meshes.iter().position(|m| Arc::ptr_eq(m, &mesh)) {
                Some(k) => k,
                None => {
                    meshes.push(mesh);
                    meshes.len() - 1
                }
            };
            instances.push(MeshInstance::new(k, transform));
        }
        Self::new(meshes, instances, config)
    }

    /// The instances.
    #[inline]
    #[must_use]
    pub fn instances(&self) -> &[MeshInstance] {
        &self.instances
    }

    /// The meshes.
    #[inline]
    #[must_use]
    pub fn meshes(&self) -> &[Arc<Mesh>] {
        &self.meshes
    }

    /// The global id of instance `i`'s triangle 0.
    #[inline]
    #[must_use]
    pub fn first_prim(&self, instance: usize) -> u32 {
        self.first_prim[instance]
    }

    /// `(instance, triangle)` of a global primitive id.
    #[must_use]
    pub fn locate(&self, prim: u32) -> (usize, u32) {
        let i = self
            .first_prim
            .partition_point(|&f| f <= prim)
            .saturating_sub(1);
        (i, prim - self.first_prim[i])
    }

    /// Moves instance `i` and refits the top level (bottom levels are untouched).
    pub fn set_transform(
        &mut self,
        instance: usize,
        transform: Transform,
    ) -> Result<(), InstanceError> {
        let count = self.instances.len();
        let Some(inst) = self.instances.get_mut(instance) else {
            return Err(InstanceError::NoSuchInstance { instance, count });
        };
        inst.transform = transform;
        self.top
            .modify(|items| items[instance].transform = transform)
            .map_err(|_| InstanceError::TooManyPrimitives)
    }

    /// Rebuilds the top level from scratch (after large motions, where a refit degrades).
    pub fn rebuild(&mut self) {
        self.top.rebuild();
    }

    /// The closest hit and the instance it belongs to (`prim` is the mesh's triangle index).
    #[inline]
    #[must_use]
    pub fn intersect_instance(&self, ray: &Ray, range: Interval) -> Option<(usize, Hit)> {
        self.top.closest(ray, range)
    }
}

impl Intersect for InstanceSet {
    #[inline]
    fn bounds(&self) -> Aabb {
        self.top.bounds()
    }

    #[inline]
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        self.top.intersect(ray, range)
    }

    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        let s = self.top.surface(ray, hit);
        let first = self.first_prim.get(hit.part as usize).copied().unwrap_or(0);
        SurfaceHit {
            prim: first + hit.prim,
            ..s
        }
    }

    #[inline]
    fn parts(&self) -> u32 {
        self.top.parts()
    }

    #[inline]
    fn intersect_any(&self, ray: &Ray, range: Interval) -> bool {
        self.top.any(ray, range)
    }

    /// Closed when every instanced mesh is: the solid is the union of the instances.
    fn is_closed(&self) -> bool {
        self.top.is_closed()
    }

    /// The crossings of the union of the instances (see [`TopLevel`]'s): `part` is the
    /// instance.
    fn crossings(
        &self,
        ray: &Ray,
        range: Interval,
        out: &mut Crossings,
    ) -> Result<(), CrossingsError> {
        self.top.crossings(ray, range, out)
    }

    fn contains(&self, p: Vec3A) -> bool {
        self.top.contains(p)
    }
}
