//! `raycast-render` owns everything between geometry and pixels: cameras, the film with its
//! AOV planes, lights, materials, integrators, the tiled (optionally parallel) render loop
//! and image output (8-bit sRGB PNG; 32-bit float EXR with AOVs behind the `exr` feature).
//! It depends on `raycast-core`, and on `raycast-mesh` for the one top level of boxes over
//! objects ([`ObjectList`] is its `TopLevel`): geometry arrives as
//! [`raycast_core::Intersect`] objects behind the [`SceneGeometry`] trait, so it never knows
//! which shapes exist. It never prints; progress goes to a callback.
//!
//! # Integrators
//! `cast` and `normals` are debug views; `phong` shades with the Phong model and shadow
//! rays; `whitted` adds mirror reflection and Fresnel-weighted refraction; `path` is an
//! unbiased path tracer (next-event estimation with the power heuristic, BSDF importance
//! sampling, Russian roulette, area lights and the environment) whose render runs its
//! paths in waves, stage by stage, the Lambert vertices eight at a time in SIMD lanes
//! (`wavefront` is the same); `path_scalar` traces the same paths one at a time, the
//! reference the waves give bit for bit. See [`Material`] for the BSDFs and the next
//! section for area lights and the environment. `whitted` and the path tracer stop at
//! [`PathSettings::max_depth`], counted as Mitsuba 3 counts it.
//!
//! # Area lights and the environment
//! Lights with extent: [`AreaLight`]s (emissive shapes sampled through
//! [`raycast_core::SampleShape`]) and the [`Environment`] that rays leaving the scene see —
//! constant radiance, or an image map importance-sampled by a piecewise-constant 2D
//! distribution (pbrt-v4 §A.5.3 and §12.5.2) — and [`Texture`], an RGB image looked up by
//! surface uv.
//!
//! A map has one of two [`EnvLayout`]s. Equirectangular (`y` up): a direction `d` maps to
//! `u = ½ + atan2(d.x, −d.z)/2π`, `v = acos(d.y)/π` (row 0 is the zenith, the image centre
//! looks along `−z`). Equal-area (pbrt-v4's image infinite light, `z` up): a square image
//! under Clarberg's octahedral map ([`equal_area_square_to_sphere`]), its centre `+z`, its
//! corners `−z`, every texel the same solid angle. Map texels are linear RGB times `scale`,
//! looked up unfiltered (the texel a direction falls in).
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
//! - Samples inside the pixel replace `i + 0.5`, `j + 0.5` by `i + x`, `j + y`: with
//!   `spp = 1` the ray goes through the pixel centre exactly; with more, `(x, y)` is
//!   stratified over the pixel (`nx × ny = spp` strata, one jittered sample each) and then
//!   warped by the pixel [`Filter`] (box: unchanged; Gaussian: σ = 0.5 pixel around the
//!   centre, truncated at 1.5 pixels); see *Sampling, filters, time limits and determinism* below.
//!
//! # Film, tone map and AOVs
//! The film holds linear RGB, the mean of each pixel's samples (the filter is applied by
//! importance sampling, so each pixel stays independent of its neighbours), over a
//! [`Window`] of the image: all of it, or the crop [`RenderSettings::crop`] names. PNG
//! output applies [`ToneMap`]: `2^exposure` scale, the ACES filmic curve (or Reinhard),
//! sRGB encoding. EXR output writes `R`, `G`, `B` and, per requested [`Aov`]: `t`
//! (distance along the unit primary ray through the pixel centre, `+inf` on a miss),
//! `normal.X`/`normal.Y`/`normal.Z` (unit geometric normal there, world space, `0` on a
//! miss), `object_id` (scene order, `-1` on a miss), `prim_id` (triangle index in a mesh,
//! `-1` otherwise), `albedo.R`/`albedo.G`/`albedo.B` (the mean over the pixel's samples of
//! the albedo of the first surface hit, `0` where they miss) and `samples` (the camera
//! samples the pixel got: `spp`, or fewer under a time limit). Ids and counts are stored as
//! f32 channels holding the integer exactly. A cropped EXR has the window as its data
//! window and the whole image as its display window; [`merge_exr`] assembles such windows.
//! Images are written by strips of rows as the render finishes them ([`render_to`],
//! [`write_image`]; EXR scan lines in increasing line order, so an image's bytes depend
//! only on its pixels), to a temporary file beside the target that is renamed into place
//! when whole (`write_atomically`).
//!
//! # Sampling, filters, time limits and determinism
//! Sample `k` of pixel `(i, j)` draws every number it uses from its own [`Sampler`] stream,
//! seeded by the pixel's index `j·W + i` in the *full* image, `k` and the seed; each
//! pixel sums its samples in the order `k = 0, 1, …`. A pixel's value therefore depends on
//! nothing but its coordinates: the image is bit-identical for any thread count, tile size,
//! tile order, crop window or pass schedule, which is what lets windows rendered on
//! different machines merge into the single-machine image ([`merge_films`]).
//!
//! With `spp = 1` the one ray goes through the pixel centre. With more, the pixel is cut
//! into `nx × ny = spp` strata (`nx` the largest divisor of `spp` not above `√spp`) and
//! each sample is jittered uniformly inside its own stratum (stratified sampling, pbrt-v4
//! §8.5). Sample `k` takes stratum `k·step mod spp`, `step` the integer nearest `0.618·spp`
//! that is coprime with it, so that the first samples of a pixel (all a time-limited
//! render may get) already spread over it.
//!
//! The [`Filter`] is applied by filter importance sampling (pbrt-v4 §8.8, image reconstruction): the stratified
//! point in `[0, 1)²` is warped so that sample positions are distributed as the filter,
//! and the pixel value is the plain mean of its samples. The box filter is the identity
//! warp over the pixel; the Gaussian is `exp(−r²/2σ²)` with `σ = 0.5` pixel, truncated
//! to a disk of radius `3σ = 1.5` pixels around the centre, sampled by inverting its
//! radial distribution in closed form, `r = σ·√(−2 ln(1 − ξ₁(1 − e^{−R²/2σ²})))`,
//! `φ = 2πξ₂` (the polar Box–Muller construction). Because every sample belongs to one
//! pixel, pixels stay independent (no splatting into neighbours).
//!
//! With [`RenderSettings::samples`] `= Some((a, b))` a render takes only samples `a..b` of
//! each pixel's `spp` (a sample split: the same samples, with the same strata and random
//! streams, as those indices of the whole render), and the EXR carries the range
//! ([`SampleSplit`]) and the `samples` channel; [`merge_exr`] combines splits by their
//! counts, within [`split_bound`] of the whole render ([`split_bound`] says why not bit
//! for bit).
//!
//! `t`, `normal`, `object_id` and `prim_id` come from the ray through the pixel centre
//! (with `spp > 1` one extra closest-hit query per pixel, counted as a primary ray),
//! `albedo` is the mean over the pixel's samples, and `samples` counts them.
//!
//! With [`RenderSettings::time_limit`] the render runs progressive passes over the whole
//! image (samples `0`, `1`, `2..4`, `4..8`, … at most 16 per pass) and starts no tile of
//! a pass after the budget is spent; the film then holds what was done, and
//! [`Film::samples`] says how many samples each pixel got (`0` leaves a pixel black).
//! A pass schedule changes no value: a render that finishes within its limit equals the
//! one without a limit bit for bit.
//!
//! ```
//! use raycast_core::glam::{Vec2, Vec3, Vec3A};
//! use raycast_core::{Aabb, Hit, Interval, Intersect, NO_PRIM, Ray, SurfaceHit, gamma};
//! use raycast_render::{Camera, Light, Material, ObjectId, ObjectList, Phong, RenderSettings, World, render};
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
//! objects.push(Ball);
//! let mut world = World::new(camera, objects);
//! let red = Phong::new(Vec3::ZERO, Vec3::new(0.8, 0.1, 0.1), Vec3::splat(0.3), 40.0).unwrap();
//! let red = world.add_material(Material::Phong(red));
//! world.set_material(ObjectId(0), red);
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
mod emitter;
mod film;
mod geometry;
mod integrator;
mod light;
mod material;
mod merge;
mod render;
mod sampler;
mod stats;
mod stream;
mod world;

pub use camera::{Camera, CameraError, Projection};
pub use emitter::{
    AreaLight, EnvLayout, EnvMap, Environment, Texture, TextureError, equal_area_sphere_to_square,
    equal_area_square_to_sphere,
};
pub use film::{Aov, AovSample, Curve, Film, ImageError, ToneMap, Window};
pub use geometry::{ObjectId, ObjectList, SceneGeometry};
pub use light::{Incident, Light, LightError, SpotFalloff};
pub use material::{
    BsdfSample, Coating, Conductor, Distribution, METALS, MIN_ALPHA, Material, MaterialError,
    Microfacet, Phong, Plastic, RoughConductor, RoughGlass, RoughPlastic, TRANSMITTANCE_RES,
    ThinGlass, fresnel_complex, fresnel_conductor, fresnel_dielectric, fresnel_diffuse_reflectance,
    metal, reflect, refract,
};
#[cfg(feature = "exr")]
pub use merge::merge_exr;
pub use merge::{MergeError, Merged, merge_films, split_bound};
pub use render::{
    Filter, Progress, RenderError, RenderSettings, RenderSummary, Rendered, Strata, render,
    render_to, render_with,
};
pub use sampler::Sampler;
pub use stats::RayStats;
#[cfg(feature = "exr")]
pub use stream::ExrRows;
pub use stream::{ExrInfo, ImageSpec, SampleSplit, StripSink, write_image};
pub use world::{Integrator, MaterialId, PathMode, PathSettings, World};

#[cfg(test)]
mod bsdf_tests;
#[cfg(test)]
mod emitter_tests;
#[cfg(test)]
mod light_tests;
#[cfg(test)]
mod render_tests;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod transport_tests;
#[cfg(test)]
mod wave_tests;
