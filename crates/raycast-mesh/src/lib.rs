//! `raycast-mesh` owns triangle meshes: the triangle tests (watertight and Möller–Trumbore),
//! mesh data and its loaders (OBJ through `tobj`, glTF through `gltf`, each behind a
//! feature), bounding volume hierarchies built on `obvhs` for any bounded primitive and
//! specialised for triangles, two-level instancing, and cheap bounding volumes (spheres,
//! k-DOPs) that guard expensive objects. It depends on `raycast-core` only.

pub mod bvolume;
mod data;
pub mod load;

pub use data::{LoadedCamera, LoadedFile, MeshData, MeshError, MeshInstance, SurfaceMaterial};
