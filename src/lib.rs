//! `raycast` is the facade of the raycast toolkit: it re-exports each focused crate behind a
//! feature, and a [`prelude`] with what a first render needs. Pick the crates you need
//! directly (`raycast-core`, `raycast-shapes`, …) or take them all from here.
//!
//! ```
//! use raycast::prelude::*;
//!
//! let ray = Ray::new(Vec3A::new(0.0, 0.0, -5.0), Vec3A::Z);
//! let b = Aabb::new(Vec3A::splat(-1.0), Vec3A::ONE);
//! assert_eq!(b.intersect_ray(&ray, Interval::POSITIVE).map(|i| i.min), Some(4.0));
//! ```
//!
//! Axes: the analytic shapes are z-up in their own frames (cylinders, cones and the other
//! quadrics run along z, `phi` is measured in the xy plane), as in pbrt-v4; cameras (`up`
//! defaults to `+y`), environment maps and scenes are y-up, as in Mitsuba. A transform (a
//! rotation of −90° about x) stands a shape up in a scene.

pub use raycast_core as core;

/// The analytic shapes: planes, spheres, quadrics, disks, quads, cuboids, tori, implicit and
/// parametric surfaces.
#[cfg(feature = "shapes")]
pub use raycast_shapes as shapes;

/// Triangle meshes, loaders and BVHs.
#[cfg(feature = "mesh")]
pub use raycast_mesh as mesh;

/// Constructive solid geometry: union, intersection and difference of closed solids.
#[cfg(feature = "csg")]
pub use raycast_csg as csg;

/// Fluid isosurfaces.
#[cfg(feature = "fluid")]
pub use raycast_fluid as fluid;

/// Cameras, film, shading and image output.
#[cfg(feature = "render")]
pub use raycast_render as render;

/// The scene description format.
#[cfg(feature = "scene")]
pub use raycast_scene as scene;

/// The names a first render needs: rays and boxes, the shapes, meshes, CSG of mixed kinds
/// (`Csg<Solid>`), fluids, and a world built in code ([`WorldBuilder`](raycast_scene::WorldBuilder):
/// materials, lights, an environment, the integrator) rendered to a PNG.
pub mod prelude {
    pub use raycast_core::glam::{Vec2, Vec3, Vec3A};
    pub use raycast_core::{
        Aabb, Accuracy, Hit, Intersect, Interval, Ray, Solid, SurfaceHit, Transform,
    };
    #[cfg(feature = "csg")]
    pub use raycast_csg::{Csg, Op};
    #[cfg(feature = "fluid")]
    pub use raycast_fluid::{Fluid, FluidParams};
    #[cfg(feature = "mesh")]
    pub use raycast_mesh::{BuildConfig, InstanceSet, Mesh, MeshOptions, load_file};
    #[cfg(feature = "render")]
    pub use raycast_render::{
        AreaLight, Camera, Environment, Film, Integrator, Light, Material, MaterialId, ObjectId,
        PathSettings, RenderSettings, ToneMap, World, render,
    };
    #[cfg(feature = "scene")]
    pub use raycast_scene::{Geometry, Scene, WorldBuilder};
    #[cfg(feature = "shapes")]
    pub use raycast_shapes::{Analytic, Cone, Cuboid, Cylinder, Disk, Plane, Quad, Sphere, Torus};
}
