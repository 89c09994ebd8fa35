//! `raycast-mesh` owns triangle meshes: the triangle tests (watertight and Möller–Trumbore),
//! mesh data and its loaders (OBJ through `tobj`, glTF through `gltf`, PLY through
//! `ply-rs-bw`, each behind a feature), bounding volume hierarchies for any bounded primitive (built by our binned SAH
//! builder, or by `obvhs`'s PLOC) and specialised for triangles, the one top level that
//! every composite of objects is built on ([`TopLevel`]: items under a BVH, numbered by
//! [`raycast_core::PartTable`]), two-level instancing on it, and cheap bounding volumes (spheres, k-DOPs) that guard expensive objects. It depends on
//! `raycast-core` only.
//!
//! For OBJ files only, leave the glTF loader out:
//! `raycast-mesh = { version = "0.1", default-features = false, features = ["obj"] }`
//! (add `"parallel"` for multi-threaded builds and [`trace_batch`]).
//! [`InstanceSet::place`] places meshes you built yourself, [`LoadedFile::merged`] makes a
//! multi-object file one mesh, and [`trace_batch`] traces a slice of rays (for example a
//! [`raycast_core::Pinhole`]'s) into a slice of hits.
//!
//! ```
//! use raycast_core::{Interval, Intersect, Ray};
//! use raycast_core::glam::Vec3A;
//! use raycast_mesh::{BuildConfig, Layout, Mesh, MeshData, MeshOptions};
//!
//! // A closed tetrahedron, watertight test (the default), eight-wide BVH.
//! let data = MeshData {
//!     positions: vec![Vec3A::ZERO, Vec3A::X, Vec3A::Y, Vec3A::Z],
//!     indices: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
//!     ..Default::default()
//! };
//! let options = MeshOptions { build: BuildConfig::fast().with_layout(Layout::Wide), ..Default::default() };
//! let mesh = Mesh::new(data, options)?;
//! assert!(mesh.is_closed() && mesh.contains(Vec3A::splat(0.1)));
//!
//! let ray = Ray::new(Vec3A::new(0.2, 0.2, -1.0), Vec3A::Z);
//! let hit = mesh.intersect_surface(&ray, Interval::POSITIVE).unwrap();
//! assert_eq!(hit.prim, 0); // triangle 0 (z = 0), in the caller's order
//! assert!((hit.t - 1.0).abs() < 1e-6 && hit.normal.z < 0.0); // outward normal
//! # Ok::<(), raycast_mesh::MeshError>(())
//! ```

mod batch;
mod bvh;
pub mod bvolume;
mod data;
mod hugepage;
mod instance;
mod load;
mod mesh;
mod packed;
mod sample;
mod subdivide;
mod top;
mod triangle;

pub use batch::{BatchError, trace_batch};
pub use bvh::{
    BinAxes, BinnedOptions, BuildConfig, Builder, Bvh, Layout, PlocOptions, RefitError,
    WideConversion,
};
pub use data::{
    CameraProjection, GltfMaterial, LoadedCamera, LoadedFile, MeshData, MeshError, MeshInstance,
    MtlMaterial, PunctualKind, PunctualLight, SurfaceMaterial, TextureRef, TextureSource, UvOrigin,
};
pub use instance::{InstanceError, InstanceSet};
pub use load::load_file;
pub use mesh::{Mesh, MeshOptions};
pub use sample::TriangleLight;
pub use subdivide::subdivide;
pub use top::{TooManyParts, TopLevel};
pub use triangle::{
    PreparedRay, Triangle, barycentric_point, geometric_normal, intersect_moller_trumbore,
    intersect_triangle, intersect_watertight,
};

/// `f(0), f(1), …, f(n − 1)`, on rayon's threads with the `parallel` feature. The vector's
/// storage is advised for huge pages (see [`hugepage`]): first touching fresh memory in
/// 4 KiB pages costs several times more than in 2 MiB ones, and these vectors are the
/// build's largest.
/// Below this many elements the per-element build steps ([`map_indices`], [`for_each`],
/// [`extend_zeroed`]) stay on the calling thread even with the `parallel` feature: waking
/// rayon's workers costs more than a small mesh's whole build (the binned builder's own
/// thresholds are in `bvh/binned.rs`).
pub(crate) const PARALLEL_MIN: usize = 1 << 14;

#[cfg(feature = "parallel")]
pub(crate) fn map_indices<T: Send>(n: usize, f: impl Fn(usize) -> T + Sync + Send) -> Vec<T> {
    use rayon::prelude::*;
    let mut v = hugepage::vec_with_capacity(n);
    if n < PARALLEL_MIN {
        v.extend((0..n).map(f));
    } else {
        v.par_extend((0..n).into_par_iter().map(f));
    }
    v
}

/// `f(0), f(1), …, f(n − 1)`, on rayon's threads with the `parallel` feature. The vector's
/// storage is advised for huge pages (see [`hugepage`]).
#[cfg(not(feature = "parallel"))]
pub(crate) fn map_indices<T>(n: usize, f: impl Fn(usize) -> T) -> Vec<T> {
    let mut v = hugepage::vec_with_capacity(n);
    v.extend((0..n).map(f));
    v
}

/// `f(item)` for every item, on rayon's threads with the `parallel` feature.
#[cfg(feature = "parallel")]
pub(crate) fn for_each<T: Send>(items: Vec<T>, f: impl Fn(T) + Sync + Send) {
    use rayon::prelude::*;
    // `items` are a few large parts (see `packed.rs`): parallel only when there are several.
    if items.len() < 2 {
        items.into_iter().for_each(f);
    } else {
        items.into_par_iter().for_each(f);
    }
}

/// `f(item)` for every item, on rayon's threads with the `parallel` feature.
#[cfg(not(feature = "parallel"))]
pub(crate) fn for_each<T>(items: Vec<T>, f: impl Fn(T)) {
    items.into_iter().for_each(f);
}

/// The unit tests' stream of 64-bit draws: the testkit's seeded [`raycast_testkit::Rng`].
#[cfg(test)]
pub(crate) fn test_stream(seed: u64) -> impl FnMut() -> u64 {
    let mut rng = raycast_testkit::Rng::new(seed);
    move || rng.next_u64()
}
