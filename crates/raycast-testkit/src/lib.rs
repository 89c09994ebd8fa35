//! `raycast-testkit` owns the property tests of ray intersections: proptest strategies for
//! rays, intervals, transforms and shape parameters ([`strategy`]), a conformance suite that
//! checks any [`raycast_core::Intersect`] implementation against the f64 implicit function
//! of its surface ([`check_conformance`]), f64 reference intersections for every built-in
//! shape and for meshes ([`oracle`]), and the machinery of the extremes suite
//! ([`extremes`]), and the one seeded generator of the workspace's tests, benches and
//! examples ([`Rng`], PCG64). It depends on `raycast-core`, proptest and `rand_pcg` only, so
//! every geometry crate can dev-depend on it.
//!
//! # User's guide: property-test your own shape
//!
//! Implement [`Conformance`] (the shape, its implicit function `f(p)` in f64 — negative
//! inside a closed solid — and a way to pick points on it), then call
//! [`check_conformance`]. Every check of [`Check`] runs as a proptest seeded by proptest's
//! variable ([`Seeding`]: `PROPTEST_RNG_SEED` when set, `PROPTEST_RNG_SEED=fresh` for new
//! cases, else the seed CI pins); a failure comes back as the minimal case with the exact bit patterns of
//! the ray, the interval and the shape, and the `PROPTEST_RNG_SEED=…` that replays it
//! ([`replay`] runs one such case again, for a regression test). The [`Summary`] of a passing
//! run lists every check that ran, with its hits, and every check or part of one that did
//! not, with the reason ([`Config::skip`], [`Config::waive`], or an open shape's closed-shape
//! checks).
//!
//! ```
//! use raycast_core::glam::{DVec3, Vec2, Vec3A};
//! use raycast_core::{Aabb, Hit, Intersect, Interval, NO_PRIM, Ray, SurfaceHit, gamma};
//! use raycast_testkit::{Config, Conformance, check_conformance};
//!
//! /// The plane z = 0 with normal +z (your shape).
//! #[derive(Debug)]
//! struct Ground;
//!
//! impl Intersect for Ground {
//!     fn bounds(&self) -> Aabb { Aabb::INFINITE }
//!     fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
//!         let t = -ray.origin.z / ray.dir.z;
//!         (ray.is_valid() && t.is_finite() && range.contains(t)).then(|| Hit::at(t))
//!     }
//!     fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
//!         let p = ray.at(hit.t) * Vec3A::new(1.0, 1.0, 0.0);
//!         // The rounding of o + t·d; nonzero along z too, so spawned rays leave the plane.
//!         let p_error = gamma(3) * (ray.origin.abs() + (hit.t * ray.dir).abs());
//!         SurfaceHit { t: hit.t, p, p_error, normal: Vec3A::Z, shading_normal: Vec3A::Z, uv: Vec2::ZERO, prim: NO_PRIM , part: 0}
//!     }
//! }
//!
//! // The test: one trait, one call.
//! impl Conformance for Ground {
//!     type Shape = Self;
//!     fn shape(&self) -> &Self { self }
//!     fn implicit(&self, p: DVec3) -> f64 { p.z }
//!     fn gradient(&self, _p: DVec3) -> DVec3 { DVec3::Z }
//!     fn sample_surface(&self, uv: Vec2) -> Vec3A { Vec3A::new(uv.x - 0.5, uv.y - 0.5, 0.0) }
//! }
//!
//! let summary = check_conformance(&Ground, &Config::quick()).unwrap();
//! assert!(summary.hits(raycast_testkit::Check::OnSurface) > 0);
//! ```
//!
//! ## The README's example
//!
//! The snippet of the workspace README ("Property-testing your own shape"), with the ball's
//! own methods hidden; `tests/readme.rs` keeps the two the same.
//!
//! <!-- README snippet: begin -->
//! ```
//! use raycast_core::Intersect;
//! use raycast_core::glam::{DVec3, Vec2, Vec3A};
//! use raycast_testkit::{Config, Conformance, check_conformance};
//! # use raycast_core::{Aabb, Hit, Interval, NO_PRIM, Ray, SurfaceHit, gamma};
//! # #[derive(Debug)]
//! # struct Ball { r: f32 }
//!
//! // `Ball { r: f32 }` is your shape (with `Debug`). The suite needs its `Intersect` impl and,
//! // for a closed solid, these two: a shape that leaves out `is_closed` (the trait's default
//! // is `false`) is taken for an open surface, and the suite rejects that claim when the
//! // implicit function below encloses a solid.
//! impl Intersect for Ball {
//!     // `bounds`, `intersect` and `surface` are yours (`examples/custom_shape.rs` has a ball's).
//! #     fn bounds(&self) -> Aabb { Aabb::new(Vec3A::splat(-self.r), Vec3A::splat(self.r)) }
//! #     fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
//! #         if !ray.is_valid() { return None; }
//! #         let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
//! #         let (a, b) = (d.length_squared(), -o.dot(d));
//! #         let l = o + (b / a) * d;
//! #         let r = f64::from(self.r);
//! #         let disc = a * (r - l.length()) * (r + l.length());
//! #         if !(disc >= 0.0) { return None; }
//! #         let q = b + disc.sqrt().copysign(b);
//! #         let (t0, t1) = ((o.length_squared() - r * r) / q, q / a);
//! #         let ts = [t0.min(t1) as f32, t0.max(t1) as f32];
//! #         ts.into_iter().find(|t| range.contains(*t)).map(Hit::at)
//! #     }
//! #     fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
//! #         let q = (ray.origin.as_dvec3() + f64::from(hit.t) * ray.dir.as_dvec3()).normalize();
//! #         let (p, n) = ((q * f64::from(self.r)).as_vec3a(), q.as_vec3a());
//! #         SurfaceHit { t: hit.t, p, p_error: gamma(4) * p.abs(), normal: n, shading_normal: n,
//! #             uv: Vec2::ZERO, prim: NO_PRIM, part: 0 }
//! #     }
//!     fn is_closed(&self) -> bool { true }
//!     fn contains(&self, p: Vec3A) -> bool { p.length_squared() <= self.r * self.r }
//! }
//!
//! impl Conformance for Ball {
//!     type Shape = Self;
//!     fn shape(&self) -> &Self { self }
//!     // The implicit function in f64, negative inside a closed shape.
//!     fn implicit(&self, p: DVec3) -> f64 { p.length_squared() - f64::from(self.r).powi(2) }
//!     // A point on the surface for uv in [0, 1]².
//!     fn sample_surface(&self, uv: Vec2) -> Vec3A {
//!         raycast_testkit::params::unit_from_uv(uv).as_vec3a() * self.r
//!     }
//! }
//!
//! #[test]
//! fn ball_conforms() {
//!     // On failure: the minimal case of each failing check and the PROPTEST_RNG_SEED that
//!     // replays it. The summary lists what ran, what was skipped and why.
//!     let summary = check_conformance(&Ball { r: 2.5 }, &Config::default()).unwrap();
//!     assert!(summary.thin(1.0 / 8.0).is_empty(), "{summary}"); // every check saw hits
//! }
//! # // `#[test]` functions are left out of a doctest: the same call, run.
//! # fn main() {
//! #     let summary = check_conformance(&Ball { r: 2.5 }, &Config::default()).unwrap();
//! #     assert!(summary.thin(1.0 / 8.0).is_empty(), "{summary}");
//! #     assert!(summary.ran(raycast_testkit::Check::Inside));
//! # }
//! ```
//! <!-- README snippet: end -->
//!
//! `examples/custom_shape.rs` in the workspace root does the same for a sphere
//! (`cargo run --example custom_shape`). Built-in shapes run the same suite in
//! `raycast-shapes/tests/conformance.rs` and `raycast-mesh/tests/conformance.rs`.
//!
//! # What is checked, and how strictly
//!
//! See [`Check`] for the list and [`conformance`] for the tolerances: a hit point must lie
//! within its own stated `p_error` of the surface (to first order in f64), `o + t·d` within
//! that plus `1e-5` of the magnitudes involved ([`Config::t_tolerance`]), normals within
//! `1e-3` rad of the gradient. The stated `p_error` itself is held to a ceiling,
//! `4·γ(16)·(|o| + |p| + size)` by default ([`ErrorCeiling`]), so a shape cannot pass by
//! over-stating it; shapes that honestly need more say so in [`Config::error_ceiling`].
//! Parts of checks can be waived ([`Waiver`]) more narrowly than skipping the check. The
//! closest-hit check compares with a dense-sampling f64 reference (or an exact oracle the
//! implementor supplies) over 12 000 rays, enough to catch a shape that loses one hit in a
//! thousand. [`Summary::thin`] lists the checks that saw too few hits to prove anything.
//!
//! The suite's own tests (`tests/broken.rs`) run it on deliberately broken shapes, one or
//! more per check, and assert that each is caught by the check meant for it: a NaN-passing
//! interval test (`invalid_rays`), a hit outside the interval (`interval`), `t × (1 + 1e-4)`
//! and a point 1 % of the radius off with a 3 % bound stated (`on_surface`), a half ball that
//! forgets its cut, with conservative bounds, and a slanted quad that tests its plane's
//! point against its bounding box (`kept`, and `closest_hit`: their stray hits come before
//! the first kept crossing), an unnormalised or flipped normal (`normals`, which says
//! "flipped"), bounds that miss part of the surface (`bounds`), an any-hit that forgets the
//! interval (`any_hit`), one hit in a thousand dropped (`closest_hit`), crossings that do not
//! alternate (`crossings`), a solid whose rays from inside never leave and a closed capsule
//! that forgets `is_closed()` (`inside`), a self-hit after the offset and wrong-side offsets
//! that [`Waiver::Crease`] may not hide (`self_hit`), and an answer that flips with the last
//! bit of the ray and an in-plane world hit across a gap between two coplanar faces
//! (`transform`, which excuses one elsewhere on the face the ray runs along).
//!
//! # Strategies
//!
//! [`strategy::arb_ray`] samples origins and directions as `±10^uniform(-8, 8)` per
//! component with zeros, `-0`, denormals, exactly axis-aligned and near-axis directions and
//! unnormalised lengths mixed in; [`strategy::arb_transform`] rotations with non-uniform
//! scales over `10^±4` (reflections included) and translations over `10^±8`. Shape
//! strategies ([`strategy::arb_sphere`], [`strategy::arb_quadric`],
//! [`strategy::arb_triangle`], [`strategy::arb_mesh`]) produce plain parameters
//! ([`params`]) that the tested crate turns into its own types; CSG trees of spheres and
//! boxes come the same way ([`csg::CsgParams`] with its min/max f64 implicit function,
//! [`csg::arb_csg`]), and particle sets for fluids are in [`fluid`] (the fluid crate
//! supplies their implicit function).
//!
//! # The extremes suite
//!
//! `cargo xtask extremes` runs `cargo test -p raycast --test extremes -- --nocapture`, which
//! prints one row per named case and one column per [`raycast_core::Accuracy`] preset
//! (`✓` holds, `~` not promised by that preset, `✗` a broken guarantee — which fails the
//! test). The table below is generated from the suite (`cargo xtask extremes --write`), and
//! the same test fails when it differs from what the suite prints:
//!
//! <!-- extremes table: generated by `cargo xtask extremes --write` -->
//! | case | guaranteed | fast | robust | exact |
//! |---|---|---|---|---|
//! | box: ray in the plane of a zero-thickness box | fast+ | ✓ hit, err 0.0e0 | ✓ hit, err 0.0e0 | ✓ hit, err 0.0e0 |
//! | box: zero-thickness box seen face-on | fast+ | ✓ hit, err 0.0e0 | ✓ hit, err 0.0e0 | ✓ hit, err 0.0e0 |
//! | box: zero-volume box (a point) hit exactly | fast+ | ✓ hit, err 0.0e0 | ✓ hit, err 0.0e0 | ✓ hit, err 0.0e0 |
//! | box: ±0 direction components, origin on a slab plane | fast+ | ✓ on plane true, beside false | ✓ on plane true, beside false | ✓ on plane true, beside false |
//! | box: denormal direction components | fast+ | ✓ hit, err 0.0e0 | ✓ hit, err 0.0e0 | ✓ hit, err 0.0e0 |
//! | box: all-denormal direction | fast+ | ✓ Some("inf") | ✓ Some("inf") | ✓ Some("inf") |
//! | box: coordinates near 1e30 | fast+ | ✓ hit, err 1.5e-8 | ✓ hit, err 1.5e-8 | ✓ hit, err 1.5e-8 |
//! | box: coordinates near 1e-30 | fast+ | ✓ hit, err 3.2e-9 | ✓ hit, err 3.2e-9 | ✓ hit, err 3.2e-9 |
//! | box: f32::MAX box from inside | fast+ | ✓ entered at t = 0 | ✓ entered at t = 0 | ✓ entered at t = 0 |
//! | offset: spawn origin escapes the error box at 1e30 and 1e-30 | fast+ | ✓ moved ≥ p_error | ✓ moved ≥ p_error | ✓ moved ≥ p_error |
//! | sphere r = 1 at 1e1, ray 0.5 off centre | robust+ | ✓ hit, err 4.3e-7 | ✓ hit, err 4.3e-7 | ✓ hit, err 4.3e-7 |
//! | sphere r = 1 at 1e2, ray 0.5 off centre | robust+ | ✓ hit, err 2.4e-6 | ✓ hit, err 2.4e-6 | ✓ hit, err 2.4e-6 |
//! | sphere r = 1 at 1e3, ray 0.5 off centre | robust+ | ✓ hit, err 2.4e-6 | ✓ hit, err 2.4e-6 | ✓ hit, err 2.4e-6 |
//! | sphere r = 1 at 1e4, ray 0.5 off centre | robust+ | ~ hit, err 8.7e-1 | ✓ hit, err 1.9e-4 | ✓ hit, err 1.9e-4 |
//! | sphere r = 1 at 1e5, ray 0.5 off centre | robust+ | ~ hit, err 8.7e-1 | ✓ hit, err 1.2e-3 | ✓ hit, err 1.2e-3 |
//! | sphere r = 1 at 1e6, ray 0.5 off centre | robust+ | ~ hit, err 8.7e-1 | ✓ hit, err 9.0e-3 | ✓ hit, err 9.0e-3 |
//! | sphere r = 1 at 1e7, ray 0.5 off centre | robust+ | ✓ hit, err 8.7e-1 | ✓ hit, err 1.3e-1 | ✓ hit, err 1.3e-1 |
//! | sphere r = 1e-4 at distance 1 | robust+ | ~ hit, err 8.7e-5 | ✓ hit, err 3.0e-9 | ✓ hit, err 3.0e-9 |
//! | sphere r = 1e-6 at distance 1 | robust+ | ~ hit, err 8.7e-7 | ✓ hit, err 2.8e-8 | ✓ hit, err 2.8e-8 |
//! | sphere r = 1e-25 at 1e-20 (r² underflows in f32) | robust+ | ~ hit, err 1.0e-25 | ✓ hit, err 1.7e-28 | ✓ hit, err 1.7e-28 |
//! | origin 1e-3 above a sphere of radius 1e6 | robust+ | ~ hit, err 1.0e-3 | ✓ hit, err 1.3e-11 | ✓ hit, err 1.3e-11 |
//! | origin 1e-3 above a sphere r = 1 at 1e7 (f32 ulp there is 1) | info | ~ origin x − 1e7 = 1, t = Some(0.0) | ~ origin x − 1e7 = 1, t = Some(0.0) | ~ origin x − 1e7 = 1, t = Some(0.0) |
//! | same, in camera-relative coordinates | robust+ | ✓ hit, err 0.0e0 | ✓ hit, err 0.0e0 | ✓ hit, err 0.0e0 |
//! | grazing sphere 1e-7 inside tangency | robust+ | ✓ hit, err 4.9e-4 | ✓ hit, err 1.5e-11 | ✓ hit, err 1.5e-11 |
//! | grazing sphere 1e-7 outside tangency | robust+ | ~ hit at 5e0 | ✓ miss | ✓ miss |
//! | sphere at 1e30, radius 1e29 | robust+ | ~ miss | ✓ hit, err 1.5e-8 | ✓ hit, err 1.5e-8 |
//! | sphere at 3e-30, radius 1e-30 | robust+ | ~ hit, err 5.0e-1 | ✓ hit, err 0.0e0 | ✓ hit, err 0.0e0 |
//! | sphere: denormal and ±0 direction components | fast+ | ✓ [Ok(Some(4.0)), Ok(Some(4.0)), Ok(Some(4.0))] | ✓ [Ok(Some(4.0)), Ok(Some(4.0)), Ok(Some(4.0))] | ✓ [Ok(Some(4.0)), Ok(Some(4.0)), Ok(Some(4.0))] |
//! | sphere: tiny direction length 1e-30 | robust+ | ~ miss | ✓ hit, err 1.5e-8 | ✓ hit, err 1.5e-8 |
//! | origin exactly on a sphere, pointing in | robust+ | ✓ Ok(Some(0.0)) | ✓ Ok(Some(0.0)) | ✓ Ok(Some(0.0)) |
//! | half sphere (z ≤ 0) seen through its open top | robust+ | ✓ hit, err 5.1e-7 | ✓ hit, err 3.6e-8 | ✓ hit, err 3.6e-8 |
//! | sphere with phi_max = 90 seen through the cut | robust+ | ✓ hit, err 1.0e-7 | ✓ hit, err 1.0e-7 | ✓ hit, err 1.0e-7 |
//! | half cylinder (phi_max = 180) seen through the open side | robust+ | ✓ hit, err 4.8e-8 | ✓ hit, err 4.8e-8 | ✓ hit, err 4.8e-8 |
//! | annulus: a ray through the hole of a disk misses | fast+ | ✓ hole None, ring Some(3.0) | ✓ hole None, ring Some(3.0) | ✓ hole None, ring Some(3.0) |
//! | disk: ray in the disk's plane is a clean miss | fast+ | ✓ Ok(None) | ✓ Ok(None) | ✓ Ok(None) |
//! | cylinder silhouette, 2 ulps (2.4e-7) outside | robust+ | ~ hit at 5e0 | ✓ miss | ✓ miss |
//! | cylinder: ray along the axis is a clean miss | fast+ | ✓ no hit, no NaN | ✓ no hit, no NaN | ✓ no hit, no NaN |
//! | cone silhouette, 2 ulps outside and inside | robust+ | ~ outside: hit at 5e0, inside: hit, err 6.0e-4 | ✓ outside: miss, inside: hit, err 6.6e-8 | ✓ outside: miss, inside: hit, err 6.6e-8 |
//! | cone: ray down the axis hits the apex at t = 3 | fast+ | ✓ hit, err 0.0e0 | ✓ hit, err 0.0e0 | ✓ hit, err 0.0e0 |
//! | plane: origin exactly on it | robust+ | ✓ Ok(Some(0.0)) | ✓ Ok(Some(0.0)) | ✓ Ok(Some(0.0)) |
//! | cuboid: zero thickness is rejected or a clean result | fast+ | ✓ rejected at construction | ✓ rejected at construction | ✓ rejected at construction |
//! | cuboid: ray in the plane of a face | robust+ | ✓ Ok(Some(1.0)) | ✓ Ok(Some(1.0)) | ✓ Ok(Some(1.0)) |
//! | quad: ray in the quad's plane is a clean miss | fast+ | ✓ Ok(None), Ok(None) | ✓ Ok(None), Ok(None) | ✓ Ok(None), Ok(None) |
//! | quad: 1e-6 inside the Cornell light's corners and edges hit, 1e-6 outside missed | fast+ | ✓ 8 of 8 inside hit at t = 0.99, 0 of 8 outside hit | ✓ 8 of 8 inside hit at t = 0.99, 0 of 8 outside hit | ✓ 8 of 8 inside hit at t = 0.99, 0 of 8 outside hit |
//! | quad: edge 1e-3 at 1e6 (under an f32 ulp there): its corner hit, 4 ulps past an edge missed | fast+ | ✓ corner Some(1.0), past the edge None | ✓ corner Some(1.0), past the edge None | ✓ corner Some(1.0), past the edge None |
//! | quad: denormal and ±0 direction components | fast+ | ✓ [Ok(Some(0.99)), Ok(Some(0.99)), Ok(Some(0.99))] | ✓ [Ok(Some(0.99)), Ok(Some(0.99)), Ok(Some(0.99))] | ✓ [Ok(Some(0.99)), Ok(Some(0.99)), Ok(Some(0.99))] |
//! | closed mesh ×1e0 at 0e0: rays through every vertex and edge | robust+ | ~ 16 leaks of 450 | ✓ 0 leaks of 450 | ✓ 0 leaks of 450 |
//! | closed mesh ×1e-4 at 0e0: rays through every vertex and edge | robust+ | ~ 16 leaks of 450 | ✓ 0 leaks of 450 | ✓ 0 leaks of 450 |
//! | closed mesh ×1e2 at 1e5: rays through every vertex and edge | robust+ | ~ 24 leaks of 450 | ✓ 0 leaks of 450 | ✓ 0 leaks of 450 |
//! | closed mesh ×1e0 at 1e7: rays through every vertex and edge | robust+ | ✓ 0 leaks of 450 | ✓ 0 leaks of 450 | ✓ 0 leaks of 450 |
//! | closed mesh: crossings through every vertex and edge alternate | robust+ | ~ 80 of 450 not enter-then-exit | ✓ 0 of 450 not enter-then-exit | ✓ 0 of 450 not enter-then-exit |
//! | degenerate triangles never hit | fast+ | ✓ 0 hits | ✓ 0 hits | ✓ 0 hits |
//! | triangle: ray through a vertex, zero/denormal direction parts, hits at t = 1 | robust+ | ✓ hit, err 0.0e0 | ✓ hit, err 0.0e0 | ✓ hit, err 0.0e0 |
//! | BVH of 0 primitives: clean miss | fast+ | ✓ 0 primitives visited | ✓ 0 primitives visited | ✓ 0 primitives visited |
//! | mesh of 1 triangle | fast+ | ✓ hit, err 0.0e0 | ✓ hit, err 0.0e0 | ✓ hit, err 0.0e0 |
//! | mesh of 10 000 identical triangles | fast+ | ✓ t Some(2.0), prim one of them | ✓ t Some(2.0), prim one of them | ✓ t Some(2.0), prim one of them |
//! | closed mesh at scale 1e15: 16 rays against brute force | robust+ | ~ 16 of 16 differ | ✓ 0 of 16 differ | ✓ 0 of 16 differ |
//! | closed mesh at scale 1e-15: 16 rays against brute force | robust+ | ~ 16 of 16 differ | ✓ 0 of 16 differ | ✓ 0 of 16 differ |
//! | closed mesh at scale 1e30: 16 rays against brute force | info | ~ 16 of 16 differ | ~ 16 of 16 differ | ~ 16 of 16 differ |
//! | closed mesh at scale 1e-30: 16 rays against brute force | info | ~ 16 of 16 differ | ~ 16 of 16 differ | ~ 16 of 16 differ |
//! | csg: grazing ray along an edge of cube − sphere | fast+ | ✓ edge ok true, next to it ok true | ✓ edge ok true, next to it ok true | ✓ edge ok true, next to it ok true |
//! | csg: rays exactly through coincident faces | fast+ | ✓ 0 of 800 rays see a coincident face | ✓ 0 of 800 rays see a coincident face | ✓ 0 of 800 rays see a coincident face |
//! | csg: a tree 64 levels deep | fast+ | ✓ row true, parts true | ✓ row true, parts true | ✓ row true, parts true |
//! | csg: touching union at 1e5 | fast+ | ✓ 0 of 5 rays stop at the seam | ✓ 0 of 5 rays stop at the seam | ✓ 0 of 5 rays stop at the seam |
//! | csg: NaN and zero-direction rays miss | fast+ | ✓ 0 of 4 report something | ✓ 0 of 4 report something | ✓ 0 of 4 report something |
//! <!-- end of the extremes table -->

#![allow(
    clippy::test_attr_in_doctest,
    reason = "the README's example shows a `#[test]` as a user writes it; its hidden `main` runs the same call"
)]

pub mod conformance;
pub mod csg;
pub mod extremes;
pub mod fluid;
pub mod oracle;
pub mod params;
pub mod report;
pub mod rng;
pub mod strategy;

pub use conformance::{
    Check, Config, Conformance, DEFAULT_RUN_SEED, ErrorCeiling, Failure, Failures, Replay, Seeding,
    Skipped, Summary, Waiver, check_conformance, replay,
};
pub use csg::{CsgLeaf, CsgOp, CsgParams, arb_csg};
pub use fluid::tank_frame;
pub use params::{MeshParams, QuadricKind, QuadricParams, SphereParams, Triangle};
pub use rng::Rng;
pub use strategy::{
    arb_direction, arb_interval, arb_invalid_ray, arb_mesh, arb_quadric, arb_ray, arb_sphere,
    arb_transform, arb_triangle, arb_unit_vec3, samples,
};
