//! `raycast-fluid` owns fluid isosurfaces rendered straight from SPH particles, with no
//! surface mesh: particle readers ([`read_particles`]: legacy VTK, BGEO, PLY, `x y z`
//! text), density mapping onto a sparse grid ([`DensityGrid`]: cubic spline kernel, rest or
//! SPH volumes, parallel and deterministic, the blocks the surface cannot reach stored as
//! value-less tiles), a three-level Amanatides–Woo walk that skips
//! blocks and sub-blocks whose value range excludes the iso value (empty blocks by whole
//! cubes of them, from a distance field; sub-blocks and cells by one bit mask per block),
//! exact first roots of the trilinear
//! field per cell ([`Method`], after Marmitt et al. 2004), gradient normals, and [`Fluid`],
//! a closed [`raycast_core::Intersect`] solid (inside: density above iso) that takes part
//! in CSG and casts shadows. It depends on `raycast-core` only (plus `flate2` for BGEO's
//! gzip and, behind the `parallel` feature, rayon).
//!
//! ```
//! use raycast_core::{Intersect, Interval, Ray, glam::{Vec3, Vec3A}};
//! use raycast_fluid::{Fluid, FluidParams};
//!
//! // One particle of radius 0.1: a sphere of radius 1.2444·r at iso 0.6.
//! let f = Fluid::from_particles(&[Vec3::ZERO], &FluidParams::new(0.1)).unwrap();
//! let hit = f.intersect(&Ray::new(Vec3A::new(-1.0, 0.0, 0.0), Vec3A::X), Interval::POSITIVE).unwrap();
//! assert!((1.0 - hit.t - 0.12444).abs() < 2e-3);
//! ```
//!
//! **Field and units.** The grid stores `ρ(x)/ρ₀ = Σ_j V_j W(|x − x_j|, h)` (the iso value
//! is then the fraction of the rest density), at the points of the lattice `s·ℤ³` with
//! `s = cell_size·r`, anchored at the world origin. See [`grid`](DensityGrid) for the
//! kernel, the volumes, the sparse blocks and why the result is the same for any thread
//! count.
//!
//! **Surface.** Inside a cell the field is trilinear in the corner values; along a ray it
//! is a cubic in `t`. Each cell is parameterised locally (`u ∈ [0, 1]` from entry to exit,
//! the entry point in the cell's own coordinates), in f64. [`Method::Marmitt`], the
//! default, never misses a sign change of that cubic; the others trade accuracy for speed
//! and their misses are counted in the benches. Normals point out of the fluid, against the
//! field's gradient: the cell's analytic trilinear gradient, or with `smooth_normals` the
//! trilinear interpolation of central differences at the grid points (continuous across
//! cell faces). A zero gradient falls back to the other gradient, then to `−d` (back along
//! the ray); never NaN. `p_error` bounds the root's bracket, the f64 arithmetic and the
//! f32 rounding; with [`Method::Linear`] and [`Method::Neubauer`] the bracket is the
//! regula falsi interval (the whole cell for one linear step).
//!
//! **Readers.** Hand-written, each a hundred lines: only positions are needed, and a
//! reader of our own reports the exact byte offset (binary) or line (text) of every
//! truncation or malformation and never panics, which the tests check on every cut in the
//! first 300 bytes of the real frames and 200 cuts through their data. Considered and not taken: `vtkio` (0.6 pulls nom 3 and
//! quick-xml, 0.7 is a release candidate; neither reports byte offsets), `ply-rs` /
//! `ply-rs-bw` (a parser generator for a header we read in forty lines). BGEO's gzip goes
//! through `flate2`, already in the workspace's lock file.
//!
//! **Agreement with splashsurf.** Particle densities and grid values match splashsurf's
//! own (pysplashsurf 0.14.1.0, figures and script under `assets/fluid/`) to 1e-4 relative
//! in the tests (3.6e-6 measured).
//!
//! **Traversal.** [`dda`] walks a unit lattice in f64 with exact boundary times; the block
//! level walks the same ray scaled by 1/8 and the sub-block level (2³ cells) by 1/2, both
//! exact, so block, sub-block and cell boundaries agree bit for bit. A block's distance
//! field (Chebyshev, in blocks, to the nearest block that can hold the surface) lets the
//! block level jump over the cube of empty blocks around a block four or more blocks away
//! ([`dda::walk_skip`]), resuming exactly where the plain walk would be; each block that can hold the surface keeps one
//! bit per cell (its corner range holds the iso value), so the sub-block and cell tests
//! read 64 bytes a block instead of the sub-block ranges and the corner values. Zero direction components, rays in faces, along edges and through vertices
//! give no NaN, no gaps and no repeated cell.

mod cell;
pub mod dda;
mod error;
mod fluid;
mod grid;
mod read;

pub use cell::{CellRoot, Method};
// The per-cell cubic and its root finders, public for the crate's integration tests (which
// check them against f64 references); the walk is the API.
#[doc(hidden)]
pub use cell::{U_TOL, all_roots, cell_cubic, eval, first_root};
pub use error::{FluidError, ReadError};
pub use fluid::{Fluid, FluidLoadError, FluidParams, WalkStats};
pub use grid::{
    BLOCK, BuildMemory, CubicSpline, DensityGrid, GridStats, SUB, Volume, profile, sph_volumes,
    trilinear,
};
pub use read::{Format, parse_particles, read_particles};
