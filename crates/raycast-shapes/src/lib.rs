//! `raycast-shapes` owns the analytic surfaces of raycast: planes, spheres, every quadric,
//! partial parametric shapes, implicit surfaces `f(p) = 0` and parametric surfaces `S(u, v)`,
//! each implementing [`raycast_core::Intersect`] in its canonical local frame (placed in a
//! scene by [`raycast_core::Transformed`]), and [`Analytic`], the enum of all of them. It
//! depends on `raycast-core` only.
//!
//! ```
//! use raycast_core::{Accuracy, Intersect, Interval, Ray, glam::Vec3A};
//! use raycast_shapes::{Analytic, Sphere, Torus};
//!
//! let s = Sphere::new(Vec3A::ZERO, 1.0).unwrap();
//! let hit = s.intersect_surface(&Ray::new(Vec3A::new(0.0, 0.0, -3.0), Vec3A::Z), Interval::POSITIVE).unwrap();
//! assert!((hit.t - 2.0).abs() < 1e-6 && hit.normal == -Vec3A::Z);
//!
//! // Any shape behind one enum, with the accuracy it is solved with.
//! let ring: Analytic = Torus::new(1.0, 0.25).unwrap().with_accuracy(Accuracy::Exact).into();
//! let through = Ray::new(Vec3A::new(-5.0, 0.0, 0.0), Vec3A::X);
//! assert!((ring.intersect(&through, Interval::POSITIVE).unwrap().t - 3.75).abs() < 1e-6);
//! ```
//!
//! | shape | canonical definition (`f` as written; open shapes' normals are `∇f`) | solid |
//! |---|---|---|
//! | [`Plane`] | `n·(p − r) = 0` | no |
//! | [`Sphere`] | `‖p − c‖² = r²`, cut by `z_min ≤ z − c_z ≤ z_max`, `phi ≤ phi_max` | whole only |
//! | [`Ellipsoid`] | `(x/a)² + (y/b)² + (z/c)² = 1` | yes |
//! | [`Cylinder`] | `x² + y² = r²`, `z_min ≤ z ≤ z_max`, `phi ≤ phi_max`; `closed` adds caps | closed, 360° |
//! | [`Cone`] | `x² + y² = (r/h)²(h − z)²`, `0 ≤ z ≤ h` | no |
//! | [`Paraboloid`] | `z = z_max (x² + y²)/r²`, `z_min ≤ z ≤ z_max` | no |
//! | [`Hyperboloid`] | `(x/a)² + (y/b)² − (z/c)² = ±1` (1 or 2 sheets) | no |
//! | [`Disk`] | `z = h`, `r_i ≤ ρ ≤ r`, normal `+z` | no |
//! | [`Quad`] | `c + u e_u + v e_v`, `u, v ∈ [0, 1]`, normal `e_u × e_v` | no |
//! | [`Quadric`] | `pᵀQp = 0` in a box | no |
//! | [`Cuboid`] | `[min, max]` | yes |
//! | [`Torus`] | `(ρ − R)² + z² = r²` | yes |
//! | [`Implicit`] | `f(p) = 0` in a box | when `f > 0` on the box |
//! | [`Parametric`] | `S(u, v)` over a rectangle | no |
//!
//! `phi = atan2(y, x)` in `[0°, 360°)`; angles are given in degrees. Constructors validate
//! (NaN, infinities, non-positive sizes, empty ranges → [`ShapeError`]); queries with NaN
//! or infinite rays miss. Normals point out of solids and along `∇f` of the equation as
//! written (left side minus right side) for open shapes, never flipped toward the ray.
//!
//! **Accuracy.** Shapes with a trade take `with_accuracy` ([`Accuracy::Fast`]: textbook f32
//! quadratic, loose root tolerances; `Robust`, the default: stable quadratic on f64
//! coefficients with the *Ray Tracing Gems* ch. 7 shift of the origin, tight tolerances;
//! `Exact`: plus an f64 Newton step on `f` itself, or the `EXACT` presets of
//! [`ImplicitConfig`] and [`ParametricConfig`]). `cargo xtask tradeoff shapes` measures the trade.
//!
//! **Error bounds.** Every surface record's point is a surface point computed in f64 (by
//! re-projection for quadrics and the torus, by construction for disks, boxes and
//! parametric surfaces) and rounded to f32: `p_error` is that rounding, computed exactly,
//! plus small f64 and safety terms, plus for implicit surfaces the width of the root's
//! bracket. Rays leaving a hit through [`raycast_core::SurfaceHit::spawn_ray`] do not hit
//! the surface again (tested on 1e5 points per shape).
//!
//! **`Hit::data`** of these shapes is internal: `tag` names the part hit (cap, face),
//! `t_lo` keeps the f64 residual of `t` (`t_f64 = t + t_lo`) so the surface record rebuilds
//! the exact root. Pass hits back to `surface` unchanged; the surface parameters are in
//! [`raycast_core::SurfaceHit::uv`].
//!
//! **Constructors** follow one style (glam's and parry's): `new` takes everything, with
//! checks; named constructors give the common variants without positional flags or a
//! `360.0` (`Cylinder::closed(r, z0, z1)`, `Cylinder::open`, `Disk::circle(r, h)`,
//! `Hyperboloid::one_sheet`); options are `with_*` methods on `self`, `const fn` when they
//! cannot fail (`with_accuracy`) and returning `Result<Self, ShapeError>` when they check
//! their input (`with_phi_max(deg)`, `Disk::with_hole`, `Sphere::with_z_range`):
//!
//! ```
//! use raycast_shapes::{Cylinder, ShapeError};
//! # fn main() -> Result<(), ShapeError> {
//! let can = Cylinder::closed(1.0, 0.0, 2.0)?;
//! let half_pipe = Cylinder::open(1.0, 0.0, 2.0)?.with_phi_max(180.0)?;
//! assert_eq!(can, Cylinder::new(1.0, 0.0, 2.0, 360.0, true)?);
//! # let _ = half_pipe;
//! # Ok(())
//! # }
//! ```
//!
//! [`Accuracy::Fast`]: raycast_core::Accuracy::Fast

mod analytic;
mod common;
mod cone;
mod cuboid;
mod cylinder;
mod disk;
mod ellipsoid;
mod error;
mod expr;
mod hyperboloid;
mod implicit;
mod paraboloid;
mod parametric;
mod plane;
mod quad;
mod quadric;
mod sample;
mod sphere;
mod torus;

pub use analytic::Analytic;
pub use cone::Cone;
pub use cuboid::Cuboid;
pub use cylinder::Cylinder;
pub use disk::Disk;
pub use ellipsoid::Ellipsoid;
pub use error::ShapeError;
pub use hyperboloid::Hyperboloid;
pub use implicit::{Implicit, ImplicitConfig};
pub use paraboloid::Paraboloid;
pub use parametric::{Parametric, ParametricConfig};
pub use plane::Plane;
pub use quad::Quad;
pub use quadric::Quadric;
pub use sphere::Sphere;
pub use torus::Torus;
