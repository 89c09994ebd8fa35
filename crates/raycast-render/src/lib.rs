//! `raycast-render` owns everything between geometry and pixels: cameras, the film with its
//! AOV planes, lights, materials, integrators, the tiled (optionally parallel) render loop
//! and image output (8-bit sRGB PNG; 32-bit float EXR with AOVs behind the `exr` feature).
//! It depends on `raycast-core` only: geometry arrives as [`raycast_core::Intersect`] objects
//! behind the [`SceneGeometry`] trait, so it never knows which shapes exist. It never prints;
//! progress goes to a callback.
//!
//! # Integrators
//! `cast` and `normals` are debug views; `phong` shades with the Phong model and shadow
//! rays; `whitted` adds mirror reflection and Fresnel-weighted refraction; `path` is an
//! unbiased path tracer (next-event estimation with the power heuristic, BSDF importance
//! sampling, Russian roulette, area lights and the environment). See [`material`] for the
//! BSDFs and [`emitter`] for area lights and the environment. `whitted` and `path` stop at
//! [`PathSettings::max_depth`], counted as Mitsuba 3 counts it.
//!
//! # Camera convention
//! Every test and every comparison with other renderers depends on it:
//! - `w = normalize(eye − look_at)`, `u = normalize(up × w)`, `v = w × u`.
//! - Pixel column `i` in `0..W`, row `j` in `0..H`, row 0 at the top.
//!   `sx = 2(i + 0.5)/W − 1`, `sy = 1 − 2(j + 0.5)/H`, `aspect = W/H`.
//! - Perspective with vertical field of view `fov_y` (degrees): `origin = eye`,
//!   `dir = normalize(sx·aspect·tan(fov_y/2)·u + sy·tan(fov_y/2)·v − w)`.
//! - Orthographic with full image height `height` (world units):
//!   `origin = eye + sx·aspect·(height/2)·u + sy·(height/2)·v`, `dir = −w`.
//! - Extra samples per pixel jitter inside the pixel (`i + ξ₁`, `j + ξ₂` in place of
//!   `i + 0.5`, `j + 0.5`, `ξ` uniform in `[0, 1)`); with `spp = 1` the ray goes through the
//!   pixel centre exactly. The first sample is always the centre, and the AOVs come from it.
//!
//! # Film, tone map and AOVs
//! The film holds linear RGB (the box-filtered mean of the samples). PNG output applies
//! [`ToneMap`]: `2^exposure` scale, the ACES filmic curve (or Reinhard), sRGB encoding.
//! EXR output writes `R`, `G`, `B` and, per requested [`Aov`]: `t` (distance along the unit
//! primary ray, `+inf` on a miss), `normal.X`/`normal.Y`/`normal.Z` (unit geometric normal,
//! world space, `0` on a miss), `object_id` (scene order, `-1` on a miss) and `prim_id`
//! (triangle index in a mesh, `-1` otherwise). Ids are stored as f32 channels holding the
//! integer exactly.
//!
//! # Determinism
//! Sample `k` of pixel `(i, j)` draws from a [`Sampler`] seeded with `(j·W + i, k, seed)`, so an image is
//! bit-identical for every thread count and tile size.
//!
//! ```
//! use raycast_core::glam::{Vec2, Vec3, Vec3A};
//! use raycast_core::{Aabb, Hit, Interval, Intersect, NO_PRIM, Ray, SurfaceHit, gamma};
//! use raycast_render::{Camera, Light, Material, ObjectList, Phong, RenderSettings, World, render};
//!
//! /// Any `Intersect` shape renders; here the unit sphere (shapes live in `raycast-shapes`).
//! struct Ball;
//! impl Intersect for Ball {
//!     fn bounds(&self) -> Aabb { Aabb::new(-Vec3A::ONE, Vec3A::ONE) }
//!     fn intersect(&self, r: &Ray, range: Interval) -> Option<Hit> {
//!         let (a, b, c) = (r.dir.length_squared(), r.origin.dot(r.dir), r.origin.length_squared() - 1.0);
//!         let disc = b * b - a * c;
//!         let t = (-b - disc.sqrt()) / a;
//!         (disc >= 0.0 && range.contains(t)).then(|| Hit::at(t))
//!     }
//!     fn surface(&self, r: &Ray, hit: &Hit) -> SurfaceHit {
//!         let n = r.at(hit.t).normalize();
//!         SurfaceHit { t: hit.t, p: n, p_error: Vec3A::splat(gamma(5)), normal: n,
//!                      shading_normal: n, uv: Vec2::ZERO, prim: NO_PRIM , part: 0}
//!     }
//! }
//!
//! let camera = Camera::perspective(Vec3A::new(0.0, 1.0, 5.0), Vec3A::ZERO, Vec3A::Y, 40.0).unwrap();
//! let mut objects = ObjectList::new();
//! objects.push(Box::new(Ball));
//! let mut world = World::new(camera, objects);
//! let red = Phong::new(Vec3::ZERO, Vec3::new(0.8, 0.1, 0.1), Vec3::splat(0.3), 40.0).unwrap();
//! world.materials.push(Material::Phong(red));
//! world.object_materials = vec![0];
//! world.lights.push(Light::point(Vec3A::new(4.0, 6.0, 4.0), Vec3::splat(60.0)).unwrap());
//!
//! let settings = RenderSettings { width: 32, height: 24, ..Default::default() };
//! let film = render(&world, &settings, &|_done, _total| {}).unwrap();
//! // The centre pixel sees the sphere at distance ≈ √26 − 1, lit red; the corner sees nothing.
//! let aov = film.aov(16, 12);
//! assert_eq!(aov.object_id, 0);
//! assert!((aov.t - (26f32.sqrt() - 1.0)).abs() < 0.05);
//! assert!(film.rgb(16, 12).x > film.rgb(16, 12).y);
//! assert_eq!(film.aov(0, 0).object_id, -1);
//! ```

mod camera;
pub mod emitter;
mod film;
mod geometry;
mod integrator;
mod light;
pub mod material;
mod render;
mod sampler;
mod stats;
mod world;

pub use camera::{Camera, CameraError, Projection};
pub use emitter::{AreaLight, EnvMap, Environment, Texture, TextureError};
pub use film::{Aov, AovSample, Curve, Film, ImageError, ToneMap, srgb_oetf};
pub use geometry::{DynShape, ObjectId, ObjectList, SceneGeometry};
pub use light::{Incident, Light, LightError};
pub use material::{BsdfSample, Material, MaterialError, Phong};
pub use render::{RenderError, RenderSettings, render};
pub use sampler::Sampler;
pub use stats::RayStats;
pub use world::{Integrator, PathMode, PathSettings, World};

#[cfg(test)]
mod light_tests;
#[cfg(test)]
mod tests;
