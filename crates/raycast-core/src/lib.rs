//! `raycast-core` owns the vocabulary every other raycast crate speaks: [`Ray`],
//! [`Interval`], the robust [`Aabb`] slab test, affine [`Transform`]s, floating-point error
//! helpers ([`gamma`], [`next_up`], [`offset_ray_origin`]), the two-stage hit records
//! ([`Hit`], [`SurfaceHit`], [`Crossing`]), the shared [`Accuracy`] presets, the root finders of
//! [`roots`] shared by the geometry crates, the sampling warps and the [`SampleShape`]
//! interface of area lights, and the
//! [`Intersect`] trait that every geometry crate implements (closest hit, any hit, all
//! boundary crossings, bounds, inside test), a [`Pinhole`] ray generator for tracing
//! an image's rays without a renderer, the lane-wise arithmetic of [`lanes`] in which the
//! warps, frames and ray-origin offsets are written once for one lane or many, and the instruction-set tokens of [`simd`] that the
//! SIMD kernels of the other crates take as proof that the CPU has what they run. It knows nothing of files, serde or threads.
//!
//! ```
//! use raycast_core::{Aabb, Hit, Interval, Intersect, NO_PRIM, Ray, SurfaceHit, Transform, gamma};
//! use glam::{Vec2, Vec3, Vec3A};
//!
//! /// The plane z = 0, normal +z.
//! struct Ground;
//!
//! impl Intersect for Ground {
//!     fn bounds(&self) -> Aabb { Aabb::INFINITE }
//!     fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
//!         let t = -ray.origin.z / ray.dir.z;
//!         range.contains(t).then(|| Hit::at(t))
//!     }
//!     fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
//!         let p = ray.at(hit.t);
//!         SurfaceHit {
//!             t: hit.t,
//!             p: Vec3A::new(p.x, p.y, 0.0),
//!             p_error: gamma(3) * p.abs() * Vec3A::new(1.0, 1.0, 0.0),
//!             normal: Vec3A::Z,
//!             shading_normal: Vec3A::Z,
//!             uv: Vec2::new(p.x, p.y),
//!             prim: NO_PRIM, part: 0,
//!         }
//!     }
//! }
//!
//! // Lift the ground to z = 2 and cast straight down from z = 5.
//! let lifted = Ground.transformed(Transform::translate(Vec3::new(0.0, 0.0, 2.0))?);
//! let ray = Ray::new(Vec3A::new(0.5, 0.5, 5.0), -Vec3A::Z);
//! let s = lifted.intersect_surface(&ray, Interval::POSITIVE).unwrap();
//! assert!((s.t - 3.0).abs() < 1e-6 && s.normal == Vec3A::Z);
//!
//! // A shadow ray leaving the hit never finds the ground again.
//! let up = s.spawn_ray(Vec3A::new(0.3, 0.0, 1.0));
//! assert!(!lifted.intersect_any(&up, Interval::POSITIVE));
//! # Ok::<(), raycast_core::TransformError>(())
//! ```

mod aabb;
mod accuracy;
mod float;
mod hit;
mod intersect;
mod interval;
pub mod lanes;
mod pinhole;
mod ray;
pub mod roots;
mod sampling;
pub mod simd;
mod transform;

pub use aabb::{Aabb, clip_slab};
pub use accuracy::Accuracy;
pub use float::{
    MACHINE_EPSILON, difference_of_products, gamma, gamma_f64, next_down, next_up,
    offset_ray_origin, offset_ray_origins,
};
pub use hit::{Crossing, Crossings, Hit, HitData, NO_PRIM, PartTable, SHADOW_EPSILON, SurfaceHit};
pub use intersect::{CrossingsError, Intersect, MAX_CROSSINGS, Solid, Transformed};
pub use interval::Interval;
pub use pinhole::{Pinhole, PinholeError};
pub use ray::Ray;
pub use sampling::{
    Frame, Frames, SampleShape, ShapeSample, UNIFORM_SPHERE_PDF, area_to_solid_angle,
    concentric_disk, cosine_hemisphere, cosine_hemispheres, power_heuristic, power_heuristics,
    sin_cos_turn, sin_cos_turns, uniform_cone, uniform_sphere, uniform_triangle,
};
// The one 64-bit mix of the workspace, shared by the renderer's sampler, the mesh builder's
// jitter and the testkit's seeds (one implementation of each numeric helper); public for
// those crates, not part of the API a user needs.
#[doc(hidden)]
pub use sampling::{mix64, splitmix64};
pub use transform::{Transform, TransformError};

/// glam, re-exported so users name the same vector types.
pub use glam;

#[cfg(test)]
mod tests;
