//! `raycast-shapes` owns the analytic surfaces of raycast: planes, spheres, every quadric,
//! partial parametric shapes, implicit surfaces `f(p) = 0` and parametric surfaces `S(u, v)`,
//! each implementing [`raycast_core::Intersect`] in its canonical local frame. It depends on
//! `raycast-core` only.
//!
//! ```
//! use raycast_core::{Intersect, Interval, Ray, glam::Vec3A};
//! use raycast_shapes::Sphere;
//!
//! let s = Sphere::new(Vec3A::ZERO, 1.0).unwrap();
//! let hit = s.intersect_surface(&Ray::new(Vec3A::new(0.0, 0.0, -3.0), Vec3A::Z), Interval::POSITIVE).unwrap();
//! assert!((hit.t - 2.0).abs() < 1e-6 && hit.normal == -Vec3A::Z);
//! ```

mod error;
mod plane;
mod sphere;

pub use error::ShapeError;
pub use plane::Plane;
pub use sphere::Sphere;
