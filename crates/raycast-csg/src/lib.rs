//! `raycast-csg` owns constructive solid geometry: union, intersection and difference of
//! closed solids, n-ary union and intersection, nested to any depth, by merging the sorted
//! boundary-crossing lists that every closed [`raycast_core::Intersect`] shape reports
//! (Roth 1982, "Ray casting for modeling solids"). A [`Csg`] node is itself an `Intersect`: it reports its
//! own crossings, an inside test, bounds, and forwards `surface` to the leaf that made the
//! hit through [`raycast_core::Hit::part`]. It depends on `raycast-core` only.
//!
//! # How a ray is answered
//! Each child reports its crossings along the whole line of the ray inside its own bounds
//! (from where the ray enters the child's box up to the end of the query range), so the
//! child's inside state before its first crossing is known: outside. The node merges the
//! children's lists one after another ([`merge`]), keeping the Boolean of the children's
//! states, and reports a crossing wherever that Boolean changes. The closest hit is the
//! first reported crossing in the query range; a ray that starts inside the result (a
//! camera in a hollow) sees the exit as its first crossing.
//!
//! # The coincident-face rule
//! Crossings of the children whose `t` lie within the coincidence tolerance of one another
//! ([`Tolerance`]: `γ(8)` relative to the magnitudes of the ray) are **one event**: every
//! child's state is updated for the whole group first, and the result reports a crossing
//! only if its own state differs after the group from before it. So, whatever the ray:
//! - touching solids union without a seam (`A` exits and `B` enters at the same `t`: the
//!   union stays inside, no crossing);
//! - a flush cut removes the face (`A − B` with a face of `B` in a face of `A`: at that
//!   `t` the result stays outside);
//! - `A ∪ A = A`, `A ∩ A = A` and `A − A = ∅` exactly.
//!
//! The decision never depends on which child's `t` rounded lower, so there is no speckle
//! of alternating hits across such a face. Features thinner than the tolerance (about
//! `5e-7` of `|o|/|d| + t`) vanish.
//!
//! When a group changes the result, the reported hit is the first crossing in the group
//! (lowest `t`, then lowest child index) that moves the result the same way: an entry of a
//! kept child or an exit of a subtracted one for an entry of the result.
//!
//! # Surface records
//! A surface of the result that comes from a subtracted solid has its normal flipped, so it
//! points out of the result (into the cutter's former inside); nested differences flip once
//! per subtracted level they are under. `part` and `prim` name the leaf (depth-first, see
//! [`Csg`]). The point and its error bound are the leaf's own, except where another child
//! crosses the ray within the coincidence tolerance of the hit: there the result's true
//! boundary may be that child's point, and the bound grows by the tolerance.
//!
//! # Lists that cannot be completed
//! A child whose crossing list would exceed [`raycast_core::MAX_CROSSINGS`] makes the
//! node's [`Intersect::crossings`](raycast_core::Intersect::crossings) an error. A closest-hit
//! or any-hit query has no error channel: it reports a miss and counts the ray
//! ([`Csg::incomplete_rays`], or the shared [`IncompleteRays`] handle), so a renderer's caller
//! can refuse the image (the `raycast` CLI does).
//!
//! # Cost
//! No allocation per ray: the crossing lists are [`raycast_core::Crossings`], inline for
//! eight crossings and spilling to the heap only when longer. A node skips a child whose
//! bounds the ray misses; an intersection or a difference stops as soon as its result is
//! empty along the ray. A node keeps the bounds of its result: the union of the children's
//! for a union, their overlap for an intersection, the left side's for a difference.
//!
//! ```
//! use raycast_core::{Aabb, Intersect, Interval, Ray, glam::Vec3A};
//! use raycast_csg::Csg;
//! # use raycast_core::{Crossing, Crossings, CrossingsError, Hit, SurfaceHit, NO_PRIM};
//! # /// A ball of radius r at the origin.
//! # struct Ball(f32);
//! # impl Intersect for Ball {
//! #     fn bounds(&self) -> Aabb { Aabb::new(Vec3A::splat(-self.0), Vec3A::splat(self.0)) }
//! #     fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
//! #         let (a, b, c) = (ray.dir.dot(ray.dir), ray.origin.dot(ray.dir), ray.origin.dot(ray.origin) - self.0 * self.0);
//! #         let disc = b * b - a * c;
//! #         if !(disc >= 0.0) { return None; }
//! #         [(-b - disc.sqrt()) / a, (-b + disc.sqrt()) / a].into_iter().find(|t| range.contains(*t)).map(Hit::at)
//! #     }
//! #     fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
//! #         let p = ray.at(hit.t);
//! #         SurfaceHit { t: hit.t, p, p_error: Vec3A::splat(1e-5), normal: p.normalize(), shading_normal: p.normalize(), uv: Default::default(), prim: NO_PRIM, part: 0 }
//! #     }
//! #     fn is_closed(&self) -> bool { true }
//! #     fn contains(&self, p: Vec3A) -> bool { p.length() <= self.0 }
//! # }
//! // A shell: the ball of radius 2 minus the ball of radius 1.
//! let shell = Csg::difference(Ball(2.0), Ball(1.0)).unwrap();
//! assert!(shell.contains(Vec3A::new(1.5, 0.0, 0.0)) && !shell.contains(Vec3A::ZERO));
//! // From the centre the first boundary is the inner sphere; its normal points inward.
//! let ray = Ray::new(Vec3A::ZERO, Vec3A::X);
//! let s = shell.intersect_surface(&ray, Interval::POSITIVE).unwrap();
//! assert!((s.t - 1.0).abs() < 1e-5 && s.normal.x < -0.99);
//! // An open operand is refused.
//! # struct Sheet;
//! # impl Intersect for Sheet {
//! #     fn bounds(&self) -> Aabb { Aabb::INFINITE }
//! #     fn intersect(&self, _: &Ray, _: Interval) -> Option<Hit> { None }
//! #     fn surface(&self, _: &Ray, _: &Hit) -> SurfaceHit { unreachable!() }
//! # }
//! assert!(Csg::<Box<dyn Intersect>>::union(Box::new(Ball(1.0)), Box::new(Sheet)).is_err());
//! ```

mod merge;
mod node;

pub use merge::{Tolerance, merge, starts_inside};
pub use node::{Csg, CsgError, IncompleteRays, Op};
