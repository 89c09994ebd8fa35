//! `raycast-fluid` will own fluid isosurfaces: SPH particles splatted onto a sparse density
//! grid, trilinear interpolation, exact ray/isosurface roots per cell with empty-space
//! skipping, and gradient normals, as a closed [`raycast_core::Intersect`] solid. It depends
//! on `raycast-core` only. Not built yet: see `ROADMAP.md` in the shared notes.
