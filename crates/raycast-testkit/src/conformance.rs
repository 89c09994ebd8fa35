//! The conformance suite: every property of the [`Intersect`] contract, checked by
//! proptest against the f64 implicit function of the surface.
//!
//! A hit point `p` with error bound `e` is accepted when the true surface can pass through
//! its error box: to first order, `|f(p)| ≤ (1 + 10⁻³)·Σᵢ |∂ᵢf(p)|·eᵢ` (pbrt-v4 §6.8's
//! meaning of `p_error`, evaluated in f64; the `10⁻³` covers the second-order term), or `f`
//! changes sign over the box's corners and face centres (boxes large against the
//! curvature). The ray parameter is checked separately, because a shape may re-project `p`
//! onto its surface: the f64 point `o + t·d` must lie within `|e| + τ·(|o| + |t·d| + |p|)`
//! of the surface, its distance estimated as `|f|/|∇f|`, with `τ` = [`Config::t_tolerance`]
//! (the relative error allowed in `t`, in units of the magnitudes that enter the
//! computation). Normals must be unit and within [`Config::normal_tolerance`] radians of
//! `∇f` somewhere in the error box (at an edge either face's normal is right). Where the
//! error box is a visible part of the shape (f32 cannot resolve the point there, e.g. a unit
//! sphere translated to 1e6), only what is still meaningful is checked.
//!
//! The closest-hit check compares with [`Conformance::reference_roots`] and only counts a
//! reference crossing that f32 can see: inside the interval by the `t` margin, at more than
//! ~0.6° from tangent, more than `4·64ε·(|o| + size)` from the rim of the kept part, with the
//! ray's segments to neighbouring crossings reaching deeper than that, and still crossed by
//! the rays moved sideways by that much (an open mesh's edge or a fold seen edge-on, where
//! f32's rounding of the ray decides).
//!
//! # Self-hits at creases
//!
//! [`Check::SelfHit`] spawns a ray from a hit with [`SurfaceHit::spawn_ray`] and asks the
//! shape again. A hit within `4·|p_error|` (plus the `t` tolerance) of the origin is a
//! self-hit — the offset did not clear the face the ray left — unless it lies on another
//! face of a crease: its normal is turned by more than [`CREASE_ANGLE`] (3°) from the one
//! left, and, on a closed shape, it crosses that face the way the start allows (a ray
//! spawned into the solid may only leave it, one spawned out of it may only enter). A ray
//! from a box's corner that heads out through the adjacent face does exit there, at
//! `t ≈ 0`. A crease-safe shape keeps its hit points a few ulps off its edges (inside the
//! face, the move counted in `p_error`): the offset follows the normal of the face that was
//! hit only, so a point left exactly on an edge starts a ray meant to go into the solid on
//! the adjacent face's plane, where it may enter at `t = 0` — a real error, which the check
//! reports. How each built-in shape meets the check (each is run with no skip):
//! - cuboid edges and corners: a ray spawned inward that heads out through the adjacent
//!   face exits there at `t ≈ 0`, a crease crossing the check accepts; hit points stay 4
//!   ulps off the edges, so a ray spawned inward along the adjacent face's plane starts
//!   inside the face it left and cannot enter the neighbour at `t = 0`. E.g. from the
//!   corner `(2, −0.5, −2)` of `[−1, −0.5, −2]..[2, 0.5, 1]` along `(−0.0141, −0.0071, 0)`,
//!   off the `+x` face, the ray leaves through `−y` just past its origin;
//! - closed cylinder rims: the same for the side and the caps; cap points stay inside the
//!   rim and side points off the rims, so an inward ray never starts outside the side
//!   (where it would enter at `t ≈ 0`);
//! - closed cone and closed paraboloid rims (base, frustum top, bowl rim, a cut bowl's
//!   bottom): the same crease between the side and a cap, kept the same way (the apex and
//!   the vertex carry no cap and need nothing);
//! - disk edges, open cone rims and the cuts of partial shapes: open boundaries of one
//!   smooth surface, no crease; the offset along the one normal suffices (the plane is left
//!   by at least one ulp);
//! - mesh edges: the neighbouring triangle may be crossed at `t ≈ 0` (leaving at a convex
//!   edge, entering at a concave one); where the dihedral angle is small the offset clears
//!   both triangles. The same rule covers the re-hits at CSG seams;
//! - CSG seams: a hit within its spawn offset of the edge where another leaf's surface
//!   meets its own is offset along its own leaf's normal, which may cross the other leaf's
//!   surface (the spawned origin lands on the wrong side); a generic `Intersect` has no
//!   closest-point query to move the point off the edge, so CSG results waive those cases
//!   ([`Waiver::Crease`]) where the hit lies within `4·|p_error|` of both leaves' surfaces
//!   ([`Conformance::near_crease`], [`crate::CsgParams::near_seam`]), one to three cases
//!   over 48 random trees, and never more than [`crease_waiver_limit`] in a run.
//!
//! # Remaining exceptions of the built-in shapes
//!
//! Every built-in shape runs every check, at its test's counts and again at
//! [`Config::thorough`]'s (`raycast-shapes/tests/conformance.rs`,
//! `raycast-mesh/tests/conformance.rs`), except:
//! - an `Implicit` surface given as an f32 closure waives [`Waiver::Recut`] (its sign is
//!   noise within its rounding band, and a hit found by one marching grid can be lost when
//!   the range is cut; expression surfaces run all of `interval`), and holds its normals,
//!   central differences of the f32 closure, to 3e-3 rad ([`Config::normal_tolerance`]);
//! - needle and sliver triangles (aspect > 1e3) waive [`Waiver::RayPoint`] (the watertight
//!   `t` follows the ill-conditioned sheared plane), skip [`Check::Kept`] (a needle 1e-3
//!   wide at 2.5e4 is narrower than its points' f32 rounding, and slips between the samples
//!   of their error boxes), and run [`Check::Transform`] at the quick count on a fixed run
//!   seed (open: that needle gets a world hit whose local ray misses by more than the
//!   transform's rounding explains, at thorough's counts and at some fresh seeds);
//! - meshes waive [`Waiver::Crease`] next to edges (within `4·|p_error|` of two triangles:
//!   the offset along one triangle's normal may cross the neighbour's plane, as at a CSG
//!   seam);
//! - CSG trees (`raycast-csg/tests/csg.rs`, random trees of spheres and boxes) run every
//!   check at [`Config::quick`]'s counts (48 trees, every check hitting in every non-empty
//!   tree, an eighth of the cases over all trees), waive [`Waiver::Crease`] (above), and
//!   hold their error bounds to the default ceiling times the condition number of the root
//!   transform (a node's coincidence tolerance, which widens a record only where another
//!   child crosses the ray within it, is taken in the node's frame and stretched by it).
//!
//! # The kept part, and closed solids
//!
//! [`Check::Kept`] asks every hit's error box to meet the part [`Conformance::keeps`] keeps,
//! and [`Check::ClosestHit`] rejects a hit earlier than the first kept reference crossing
//! (beyond the `t` margin) unless it grazes the surface, lies at an end of the interval, or
//! `o + t·d` lies on the kept surface within the on-surface tolerance and the ray's rounding
//! (a crossing the sampled reference stepped over). A shape that says it is open loses
//! [`Check::Inside`] and the closed-shape part of [`Check::Crossings`]; the suite first
//! samples the implicit function on a grid over the region and fails `inside` when it
//! encloses a solid whose whole zero set is kept (the shape forgot `is_closed()`).
//!
//! # In-plane rays under a transform
//!
//! A ray in the plane of a planar face meets it along a segment; the transform's rounding
//! tilts the world ray across the face anywhere along it, so a world hit there can lie far
//! (in `t`) from the local one and still be right. [`Check::Transform`] accepts such a world
//! hit when it grazes its face and the local ray stays on the kept surface, within the
//! transform's rounding, from the local hit to it; a world hit across a gap (off the
//! surface, or in a cut-away part, between the two) is still rejected.
//!
//! # World normals
//!
//! [`Check::Transform`] takes the world normal back to local space (by `Mᵀ`) and asks it to
//! fit `∇f` somewhere in the world hit's error box taken back there: at its centre or a
//! corner, within the turn of `∇f` over the box, or at the local record the world one is
//! built from (the world ray taken to local space in f32, as `Transformed` does, and the
//! corners of that record's own error box) where that lies in the box. An anisotropic
//! transform makes the box long, and the gradient can turn across it faster than its
//! corners show: at a crease between a curved face and a flat one (a paraboloid's rim,
//! where the corners off the rim see the bowl's gradient turned by the bowl's curvature),
//! or around a cone's apex. A normal that fits nowhere in the box is still rejected.
//!
//! # Seeds
//!
//! Each check is its own proptest run, seeded from the run seed ([`Config::seeding`]:
//! `PROPTEST_RNG_SEED` when set, `fresh` for a new one, else CI's [`DEFAULT_RUN_SEED`]),
//! the stream ([`Config::seed`]) and the check, so
//! a failure shrinks to a minimal case of that check and is printed with the exact bit
//! patterns of the ray, the interval and the shape, Rust source that rebuilds the ray, and
//! the `PROPTEST_RNG_SEED=…` that replays the run ([`replay`] runs the one case). Nothing is
//! persisted to a file: a persisted case seed would replay against every shape of the
//! calling file.

use crate::oracle::{clip_box, implicit_roots, ray_f64};
use crate::report::{RayCase, bits, bits3, interval_source, ray_source, transform_source};
use crate::strategy::{
    arb_interval, arb_invalid_ray, arb_magnitude, arb_ray, arb_transform, arb_unit_vec3,
};
use glam::{DMat3, DVec3, Vec2, Vec3A};
use proptest::prelude::*;
use proptest::test_runner::{
    Config as ProptestConfig, RngSeed, TestCaseError, TestError, TestRunner,
};
use raycast_core::{
    Aabb, Crossings, Intersect, Interval, Ray, SurfaceHit, Transform, Transformed, next_up,
};
use std::cell::Cell;
use std::fmt;

/// What a shape under test tells the suite about itself: the shape, the implicit function
/// of its surface (in f64), and where its surface is (to aim rays at).
///
/// `implicit` is zero on the surface and, for closed shapes, negative inside; its gradient
/// gives the orientation the shape's normals must have (outward for closed shapes, along
/// the gradient of the defining function for open ones).
pub trait Conformance {
    /// The shape under test (often `Self`).
    type Shape: Intersect + fmt::Debug;

    /// The shape under test.
    fn shape(&self) -> &Self::Shape;

    /// `f(p)`: zero on the surface, negative inside closed solids.
    fn implicit(&self, p: DVec3) -> f64;

    /// A point on (or within rounding of) the surface for `uv ∈ [0, 1)²`. Only used to aim
    /// rays, so it need not be exact.
    fn sample_surface(&self, uv: Vec2) -> Vec3A;

    /// `∇f(p)`. The default takes central differences with a step of `1e-6·|p|`;
    /// give the analytic gradient where you have it.
    ///
    /// **Shapes with creases must implement it**: boxes, capped cylinders, CSG results and
    /// any `f` written as a `max`/`min` of pieces. Central differences across an edge
    /// average the two faces' gradients (a diagonal), so [`Check::Normals`] would reject a
    /// correct face normal there. Return the gradient of the piece that attains the `max`
    /// (ties to either): the check accepts either face's normal within the error box.
    fn gradient(&self, p: DVec3) -> DVec3 {
        let h = 1e-6 * p.abs().max_element().max(1e-150);
        let d = |e: DVec3| (self.implicit(p + e * h) - self.implicit(p - e * h)) / (2.0 * h);
        DVec3::new(d(DVec3::X), d(DVec3::Y), d(DVec3::Z))
    }

    /// Whether the part of the implicit surface at `p` belongs to the shape: partial shapes
    /// and clipped quadrics return false in their cut-away parts. Default: everywhere.
    fn keeps(&self, _p: DVec3) -> bool {
        true
    }

    /// Whether `p` lies within `reach` of a crease where independent parts of the shape
    /// meet: for a CSG result, the surface of a leaf other than the one `p` lies on
    /// ([`crate::CsgParams::near_seam`]). Only [`Waiver::Crease`] asks, and it excuses
    /// nothing where this is false (the default).
    fn near_crease(&self, _p: DVec3, _reach: f64) -> bool {
        false
    }

    /// A finite box around the interesting part of the surface (rays are aimed at its scale,
    /// the reference samples inside it). Default: the shape's bounds when finite, else the
    /// box of 64 surface samples, padded.
    fn region(&self) -> Aabb {
        let b = self.shape().bounds();
        if b.is_finite() && !b.is_empty() {
            return b;
        }
        let pts = (0..64).map(|i| {
            self.sample_surface(Vec2::new(
                (i % 8) as f32 / 8.0 + 0.06,
                (i / 8) as f32 / 8.0 + 0.06,
            ))
        });
        let b = Aabb::from_points(pts);
        b.expand(Vec3A::splat(b.extent().length().max(1e-30) * 0.05))
    }

    /// The reference: every t in `range` where the ray crosses the kept surface, ascending.
    /// Default: dense sampling of `f` over the ray's part inside [`region`](Conformance::region),
    /// `samples` steps, each sign change bisected in f64 ([`crate::oracle::implicit_roots`]).
    /// Override with an exact oracle (e.g. [`crate::oracle::mesh_all`]) where one exists.
    fn reference_roots(&self, ray: &Ray, range: Interval, samples: u32) -> Vec<f64> {
        let r = self.region();
        let pad = (r.extent().as_dvec3().length() * 1e-3).max(1e-300);
        let Some((t0, t1)) = clip_box(r.min.as_dvec3() - pad, r.max.as_dvec3() + pad, ray, range)
        else {
            return Vec::new();
        };
        let (o, d) = ray_f64(ray);
        implicit_roots(|p| self.implicit(p), ray, t0, t1, samples)
            .into_iter()
            .filter(|t| self.keeps(o + *t * d))
            .collect()
    }
}

/// The checks of the suite, in the order they run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Check {
    /// NaN, infinite and zero-direction rays, and empty or NaN intervals, miss.
    InvalidRays,
    /// `t` lies in the requested interval, and shrinking the interval to `[min, t]` keeps it.
    Interval,
    /// The hit point lies on the surface within its stated error bound, and so does `o + t·d`.
    OnSurface,
    /// The hit point, widened by its `p_error`, lies in the part of the implicit surface that
    /// [`Conformance::keeps`] keeps: a partial shape reports no hit in its cut.
    Kept,
    /// Normals are unit and point along the gradient of the implicit function.
    Normals,
    /// The bounds contain every hit.
    Bounds,
    /// `intersect_any` agrees with `intersect`.
    AnyHit,
    /// The closest hit is no later than the first clear crossing the f64 reference finds (no
    /// clear crossing is missed), and no earlier than the first crossing of the kept surface
    /// beyond the `t` margin (a hit in a cut-away part, or off the surface, is rejected).
    ClosestHit,
    /// Crossings are sorted, start at the closest hit, alternate enter/exit on closed shapes
    /// and agree with the inside test.
    Crossings,
    /// A ray that enters a closed shape leaves it again (at a later `t`, or at the same f32
    /// `t` where `crossings` lists the exit there: a ray clipping an edge or a rim), and
    /// rays from a point between entry and exit always hit, leaving it.
    Inside,
    /// Rays spawned from a hit with the error-bounded offset start on the right side and do
    /// not hit the surface again at `t ≈ 0`, except on another face of a crease, crossed
    /// the way the ray's start allows (see the module docs, "Self-hits at creases").
    SelfHit,
    /// The world-space cast through a [`Transform`] equals the transformed local cast, and its
    /// points and normals lie on the transformed surface.
    Transform,
}

impl Check {
    /// Every check.
    pub const ALL: [Self; 12] = [
        Self::InvalidRays,
        Self::Interval,
        Self::OnSurface,
        Self::Kept,
        Self::Normals,
        Self::Bounds,
        Self::AnyHit,
        Self::ClosestHit,
        Self::Crossings,
        Self::Inside,
        Self::SelfHit,
        Self::Transform,
    ];

    /// Short snake-case name.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::InvalidRays => "invalid_rays",
            Self::Interval => "interval",
            Self::OnSurface => "on_surface",
            Self::Kept => "kept",
            Self::Normals => "normals",
            Self::Bounds => "bounds",
            Self::AnyHit => "any_hit",
            Self::ClosestHit => "closest_hit",
            Self::Crossings => "crossings",
            Self::Inside => "inside",
            Self::SelfHit => "self_hit",
            Self::Transform => "transform",
        }
    }
}

/// The largest error bound a hit may state: `|p_error| ≤ k·γ(n)·(|o| + |p| + size)`, with
/// `γ(n)` the f32 bound on `n` roundings ([`raycast_core::gamma`], `nε/(1 − nε)`,
/// `ε = 2⁻²⁴`), `|o|` and `|p|` the distances of the ray's origin and the hit point from the
/// coordinate origin, and `size` the diagonal of [`Conformance::region`]. `|o|` is there
/// because a point computed as `o + t·d` honestly carries the rounding of `o` (the crate
/// docs' `Ground` does); shapes that re-project onto their surface state much less.
///
/// Without a ceiling a shape could pass every check by over-stating its bound: past a
/// visible part of the shape the on-surface test has nothing left to say, and the `o + t·d`,
/// bounds and self-hit tolerances all grow with the bound. The default,
/// [`ErrorCeiling::F32`], is `4·γ(16)`: up to 16 roundings of an f32 evaluation (pbrt-v4
/// §6.8's bounds for quadrics stay under `γ(7)` of the magnitudes involved, a transform adds
/// `γ(3)`s), times 4 for the conditioning a stable formulation leaves. The built-in shapes
/// state at most about `γ(1)` (`raycast-shapes/tests/conformance.rs` measures it); f32
/// implicit closures about `15·γ(1)`.
///
/// Raising it (or lifting it with `Config::error_ceiling = None`) is legitimate only where
/// the bound is honest and f32 really is that poor: f32 implicit closures whose sign is noise
/// over a wide band, needle and sliver triangles whose plane is ill-conditioned, iterative
/// solvers that stop at a tolerance. Say which in the test that does it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ErrorCeiling {
    /// The factor on `γ(n)`.
    pub k: f64,
    /// The number of f32 roundings.
    pub n: u32,
}

impl ErrorCeiling {
    /// `4·γ(16)`, the default (see the type's docs).
    pub const F32: Self = Self { k: 4.0, n: 16 };

    /// `k·γ(n)`, the ceiling's factor on `|o| + |p| + size`.
    #[must_use]
    pub fn factor(self) -> f64 {
        self.k * f64::from(raycast_core::gamma(self.n))
    }
}

/// A part of a check that a shape may be excused from, narrower than skipping the whole
/// check: the rest of the check still runs. Say why where you use one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Waiver {
    /// `t` is not held to the surface: [`Check::OnSurface`] does not hold the f64 point
    /// `o + t·d` to `p_error` plus [`Config::t_tolerance`], [`Check::ClosestHit`] does not
    /// reject a hit whose `t` comes before the first kept reference crossing, and
    /// [`Check::Transform`] neither compares the world `t` with the local one nor checks
    /// `o_w + t·d_w`. The hit record's
    /// own point, its finiteness and its error ceiling are still checked, in both. For shapes
    /// whose `t` is ill-conditioned while the point is not (needle and sliver triangles: the
    /// watertight test's `t` follows the sheared plane).
    RayPoint,
    /// [`Check::Interval`] does not ask that the hit be found again when the interval is cut
    /// to `[min, t]` or started just after `t`; that `t` lies in the interval is still
    /// checked. For searches whose answer depends on where they start (an f32 closure
    /// marched on a grid that the cut moves).
    Recut,
    /// [`Check::SelfHit`] does not count a case whose spawned origin lands on the wrong
    /// side of the shape's implicit function when the hit lies within `4·|p_error|` of a
    /// crease between independent parts ([`Conformance::near_crease`]); every other case is
    /// checked as before, the re-hit test included, the check still needs its minimum share
    /// of cases, and it fails when the waiver excuses more than [`crease_waiver_limit`] of
    /// them ([`Summary::waived`] counts them). For composites whose creases join
    /// independent parts (CSG results, the triangles of a mesh): a hit within its own spawn
    /// offset of the edge where another part's surface meets it is offset along the one
    /// part's normal, which may cross the other part's surface, and no generic `Intersect`
    /// offers the closest-point query that would move the point off the edge.
    Crease,
}

/// Where a run's seed comes from ([`Config::seeding`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Seeding {
    /// proptest's variable: the value of `PROPTEST_RNG_SEED` when it is set (a decimal
    /// `u64`; `fresh` draws a new seed from the operating system's randomness; any other
    /// text is hashed, so it pins the cases too), else [`DEFAULT_RUN_SEED`], the seed
    /// `cargo xtask ci` pins. A plain `cargo test` thus runs the cases CI judged, and
    /// `PROPTEST_RNG_SEED=fresh cargo test` explores new ones. A failure prints the value
    /// that replays it.
    Proptest,
    /// Always this run seed, whatever the environment: the same cases on every run.
    Fixed(u64),
}

/// The run seed of [`Seeding::Proptest`] when `PROPTEST_RNG_SEED` is unset: the one
/// `cargo xtask ci` sets (a fixed default keeps a user's `cargo test` on the cases a landing
/// was judged on; fresh cases are asked for by name).
pub const DEFAULT_RUN_SEED: u64 = 20_261_218;

impl Seeding {
    /// The run seed: `PROPTEST_RNG_SEED`'s (a fresh one for `fresh`), the default, or the
    /// fixed one.
    #[must_use]
    pub fn run_seed(self) -> u64 {
        match self {
            Self::Fixed(seed) => seed,
            Self::Proptest => match std::env::var(PROPTEST_RNG_SEED) {
                Ok(text) if text.trim() == "fresh" => {
                    use std::hash::{BuildHasher, Hasher};
                    // `RandomState` is keyed from the operating system's randomness.
                    let mut h = std::collections::hash_map::RandomState::new().build_hasher();
                    h.write_u64(0x5eed);
                    h.finish()
                }
                Ok(text) => text.trim().parse().unwrap_or_else(|_| {
                    // FNV-1a of the text: pinned, if not by a number.
                    text.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
                        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
                    })
                }),
                Err(_) => DEFAULT_RUN_SEED,
            },
        }
    }
}

/// The environment variable proptest reads its seed from.
pub const PROPTEST_RNG_SEED: &str = "PROPTEST_RNG_SEED";

/// The most cases of a check's run that [`Waiver::Crease`] may excuse: one in 32, and at
/// least one. Random CSG trees meet about one such case in eighty trees of 64 cases; a run
/// that needs more is hiding a fault behind the waiver.
#[must_use]
pub const fn crease_waiver_limit(cases: u32) -> u32 {
    let n = cases / 32;
    if n == 0 { 1 } else { n }
}

/// Case counts, seeds and tolerances of a run. Presets: [`Config::default`],
/// [`Config::quick`], [`Config::thorough`].
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    /// Which stream of cases the run draws, mixed with the run seed of [`Config::seeding`]:
    /// a test that runs the suite on several shapes gives each its own
    /// ([`Config::with_seed`]); the same stream and run seed give the same cases.
    pub seed: u64,
    /// Where the run seed comes from: [`Seeding::Proptest`] by default.
    pub seeding: Seeding,
    /// Cases per check.
    pub cases: u32,
    /// Cases of [`Check::ClosestHit`], which must be large enough to catch rare lost hits.
    pub hit_cases: u32,
    /// Relative error allowed in `t`, in units of `|o| + |t·d| + |p|` (see the module docs).
    pub t_tolerance: f64,
    /// Largest angle (radians) between a normal and the gradient.
    pub normal_tolerance: f64,
    /// Factor on every stated `p_error` (1 = take the shape at its word).
    pub error_scale: f64,
    /// The largest `p_error` believed ([`ErrorCeiling`]); `None` lifts the ceiling (say why).
    pub error_ceiling: Option<ErrorCeiling>,
    /// Samples per ray of the default dense-sampling reference.
    pub reference_samples: u32,
    /// Checks to skip (say why where you use it).
    pub skip: Vec<Check>,
    /// Parts of checks waived (say why where you use it): narrower than [`Config::skip`].
    pub waive: Vec<Waiver>,
}

impl Default for Config {
    /// 256 cases per check, 12 000 for the closest-hit check.
    fn default() -> Self {
        Self {
            seed: 0x5eed_0005,
            seeding: Seeding::Proptest,
            cases: 256,
            hit_cases: 12_000,
            t_tolerance: 1e-5,
            normal_tolerance: 1e-3,
            error_scale: 1.0,
            error_ceiling: Some(ErrorCeiling::F32),
            reference_samples: 96,
            skip: Vec::new(),
            waive: Vec::new(),
        }
    }
}

impl Config {
    /// 64 cases per check, 2048 closest-hit cases: for expensive shapes.
    #[must_use]
    pub fn quick() -> Self {
        Self {
            cases: 64,
            hit_cases: 2048,
            reference_samples: 48,
            ..Self::default()
        }
    }

    /// 2048 cases per check, 50 000 closest-hit cases.
    #[must_use]
    pub fn thorough() -> Self {
        Self {
            cases: 2048,
            hit_cases: 50_000,
            reference_samples: 256,
            ..Self::default()
        }
    }

    /// The same configuration drawing another stream of cases ([`Config::seed`]).
    #[must_use]
    pub fn with_seed(self, seed: u64) -> Self {
        Self { seed, ..self }
    }

    /// The same configuration with the run seed fixed, whatever `PROPTEST_RNG_SEED` says.
    #[must_use]
    pub fn with_fixed_run_seed(self, run_seed: u64) -> Self {
        Self {
            seeding: Seeding::Fixed(run_seed),
            ..self
        }
    }

    /// The same configuration without `checks`.
    #[must_use]
    pub fn skipping(mut self, checks: &[Check]) -> Self {
        self.skip.extend_from_slice(checks);
        self
    }

    /// The same configuration running only `checks`.
    #[must_use]
    pub fn only(mut self, checks: &[Check]) -> Self {
        self.skip = Check::ALL
            .into_iter()
            .filter(|c| !checks.contains(c))
            .collect();
        self
    }

    /// The same configuration with the parts `waivers` of their checks waived.
    #[must_use]
    pub fn waiving(mut self, waivers: &[Waiver]) -> Self {
        self.waive.extend_from_slice(waivers);
        self
    }

    /// The same configuration with another error ceiling (`None` lifts it).
    #[must_use]
    pub fn with_error_ceiling(self, error_ceiling: Option<ErrorCeiling>) -> Self {
        Self {
            error_ceiling,
            ..self
        }
    }
}

/// One check that failed, with its minimal case.
#[derive(Clone, PartialEq)]
pub struct Failure {
    /// Which check.
    pub check: Check,
    /// The stream of cases ([`Config::seed`]).
    pub seed: u64,
    /// The run seed ([`Config::seeding`]); with the same stream it replays the case.
    pub run_seed: u64,
    /// Whether the run seed came from proptest's mechanism (`PROPTEST_RNG_SEED` replays it)
    /// rather than [`Seeding::Fixed`].
    pub from_proptest: bool,
    /// What went wrong.
    pub message: String,
    /// The minimal case after shrinking, with exact bit patterns (empty for a finding about
    /// the shape as a whole).
    pub case: String,
    /// The shape under test (`Debug`).
    pub shape: String,
}

/// What the aimed cases' `extra` is, said once per report rather than under every case.
const EXTRA_NOTE: &str = "`extra` is a random unit vector: self_hit and inside build the spawned ray's direction from it, the other checks ignore it";

impl Failure {
    /// How to replay the run: the environment variable, or the fixed seed.
    #[must_use]
    pub fn replay(&self) -> String {
        if self.from_proptest {
            format!(
                "{PROPTEST_RNG_SEED}={} replays it (stream {:#x}, `Config::seed`)",
                self.run_seed, self.seed
            )
        } else {
            format!(
                "run seed {} (`Seeding::Fixed`), stream {:#x} (`Config::seed`)",
                self.run_seed, self.seed
            )
        }
    }

    /// The check, the message and the case, without the shape and the notes a report gives
    /// once.
    fn body(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "conformance check `{}` failed:", self.check.name())?;
        writeln!(f, "  {}", self.message)?;
        if !self.case.is_empty() {
            writeln!(f, "  minimal case: {}", self.case)?;
        }
        Ok(())
    }
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.body(f)?;
        writeln!(f, "  {}", self.replay())?;
        if self.case.contains("extra:") {
            writeln!(f, "  ({EXTRA_NOTE})")?;
        }
        write!(f, "  shape: {}", self.shape)
    }
}

impl fmt::Debug for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(self, f)
    }
}

/// Every check that failed in a run.
#[derive(Clone, PartialEq)]
pub struct Failures(pub Vec<Failure>);

impl Failures {
    /// True when `check` is among the failures.
    #[must_use]
    pub fn caught(&self, check: Check) -> bool {
        self.0.iter().any(|f| f.check == check)
    }

    /// The failure of `check`, if it failed.
    #[must_use]
    pub fn of(&self, check: Check) -> Option<&Failure> {
        self.0.iter().find(|f| f.check == check)
    }
}

impl fmt::Display for Failures {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "{} conformance check(s) failed", self.0.len())?;
        for x in &self.0 {
            x.body(f)?;
        }
        // What every failure of the run shares, once.
        if let Some(first) = self.0.first() {
            writeln!(f, "{}", first.replay())?;
            if self.0.iter().any(|x| x.case.contains("extra:")) {
                writeln!(f, "{EXTRA_NOTE}")?;
            }
            writeln!(f, "shape: {}", first.shape)?;
        }
        Ok(())
    }
}

impl fmt::Debug for Failures {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(self, f)
    }
}

impl std::error::Error for Failures {}

/// A check, or a part of one, that did not run, and why.
#[derive(Clone, Debug, PartialEq)]
pub struct Skipped {
    /// The check.
    pub check: Check,
    /// The part of it that did not run; empty when the whole check did not.
    pub part: &'static str,
    /// Why.
    pub reason: String,
}

/// What a passing run did: per check, the cases run and how many of them hit the shape;
/// what did not run and why; and how many cases each counted waiver excused.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Summary {
    /// `(check, cases, cases with a hit)`.
    pub checks: Vec<(Check, u32, u32)>,
    /// Every check or part of one that did not run, with its reason: [`Config::skip`],
    /// [`Config::waive`], and the closed-shape checks of a shape that says it is open.
    pub skipped: Vec<Skipped>,
    /// `(waiver, cases it excused)` for the waivers that excuse whole cases
    /// ([`Waiver::Crease`]).
    pub waived: Vec<(Waiver, u32)>,
    /// The run seed ([`Config::seeding`]).
    pub run_seed: u64,
}

impl Summary {
    /// Cases with a hit in `check` (0 when it did not run).
    #[must_use]
    pub fn hits(&self, check: Check) -> u32 {
        self.checks.iter().find(|c| c.0 == check).map_or(0, |c| c.2)
    }

    /// Whether `check` ran (in whole or in part).
    #[must_use]
    pub fn ran(&self, check: Check) -> bool {
        self.checks.iter().any(|c| c.0 == check)
    }

    /// Cases `waiver` excused (0 when it excused none or is not counted).
    #[must_use]
    pub fn waived(&self, waiver: Waiver) -> u32 {
        self.waived
            .iter()
            .find(|w| w.0 == waiver)
            .map_or(0, |w| w.1)
    }

    /// The checks that ran with fewer than `share` of their cases hitting the shape, as
    /// `(check, cases, hits)`; [`Check::InvalidRays`] (whose rays must all miss) is never
    /// listed. A check that sees no hits proves nothing: assert this is empty, so a
    /// mis-aimed strategy or a shape that misses everything cannot pass silently.
    #[must_use]
    pub fn thin(&self, share: f64) -> Vec<(Check, u32, u32)> {
        self.checks
            .iter()
            .filter(|(c, cases, hits)| {
                *c != Check::InvalidRays && f64::from(*hits) < share * f64::from(*cases)
            })
            .copied()
            .collect()
    }
}

impl fmt::Display for Summary {
    /// One line per check that ran, then one per part that did not, with its reason.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (check, cases, hits) in &self.checks {
            writeln!(
                f,
                "{:>12}: {cases:>6} cases, {hits:>6} with a hit",
                check.name()
            )?;
        }
        for s in &self.skipped {
            let what = if s.part.is_empty() {
                "skipped".to_string()
            } else {
                format!("skipped in part ({})", s.part)
            };
            writeln!(f, "{:>12}: {what}: {}", s.check.name(), s.reason)?;
        }
        for (w, n) in &self.waived {
            writeln!(f, "{:>12}: {w:?} excused {n} case(s)", "waived")?;
        }
        write!(f, "run seed {}", self.run_seed)
    }
}

/// Runs every check of the suite on `shape` (see [`Check`]); `Ok` with what ran, or every
/// failing check with its minimal case. `check_conformance(&s, &Config::default()).unwrap()`
/// prints the report on failure.
pub fn check_conformance<C: Conformance>(shape: &C, config: &Config) -> Result<Summary, Failures> {
    let ctx = Ctx::new(shape, config);
    let mut summary = Summary {
        run_seed: ctx.run_seed,
        ..Summary::default()
    };
    let mut failures = Vec::new();
    let closed = shape.shape().is_closed();
    for check in Check::ALL {
        if config.skip.contains(&check) {
            summary.skipped.push(Skipped {
                check,
                part: "",
                reason: "in Config::skip".into(),
            });
            continue;
        }
        if check == Check::Inside && !closed {
            // A shape that says it is open loses this check: make sure it is.
            match ctx.closed_solid_evidence() {
                Some(why) => failures.push(ctx.failure_of(check, why, String::new())),
                None => summary.skipped.push(Skipped {
                    check,
                    part: "",
                    reason: OPEN_REASON.into(),
                }),
            }
            continue;
        }
        if check == Check::Crossings && !closed {
            summary.skipped.push(Skipped {
                check,
                part: "enter/exit alternation and the inside probes",
                reason: OPEN_REASON.into(),
            });
        }
        for &(waiver, part) in WAIVED_PARTS {
            if waiver_check(waiver, check) && config.waive.contains(&waiver) {
                summary.skipped.push(Skipped {
                    check,
                    part,
                    reason: format!("waived by Config::waive (Waiver::{waiver:?})"),
                });
            }
        }
        match ctx.run(check) {
            Ok((cases, hits)) => summary.checks.push((check, cases, hits)),
            Err(f) => failures.push(f),
        }
        if check == Check::SelfHit && config.waive.contains(&Waiver::Crease) {
            let n = ctx.waived.get();
            summary.waived.push((Waiver::Crease, n));
            let most = crease_waiver_limit(config.cases);
            if n > most {
                failures.push(ctx.failure_of(
                    check,
                    format!(
                        "Waiver::Crease excused {n} of {} cases, more than the {most} it may (crease_waiver_limit): the spawned origins land on the wrong side of the surface too often to be creases",
                        config.cases
                    ),
                    String::new(),
                ));
            }
        }
    }
    if failures.is_empty() {
        Ok(summary)
    } else {
        Err(Failures(failures))
    }
}

/// One case of a check as a failure report prints it (its `as code:` part): for a
/// regression test that keeps a reported case, run by [`replay`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Replay {
    /// The ray (in the shape's space; for [`Check::Transform`], the local ray the world ray
    /// is made from).
    pub ray: Ray,
    /// The interval.
    pub range: Interval,
    /// The report's `extra`: [`Check::SelfHit`] and [`Check::Inside`] build the spawned ray's
    /// direction from it; the other checks ignore it.
    pub extra: Vec3A,
    /// The report's transform; [`Check::Transform`] needs one, the others ignore it.
    pub transform: Option<Transform>,
}

/// Runs the one case `case` of `check` on `shape`: `Ok` with whether it hit the shape, or
/// `Err` with the check's message. No shrinking, no other case.
pub fn replay<C: Conformance>(
    shape: &C,
    config: &Config,
    check: Check,
    case: &Replay,
) -> Result<bool, String> {
    let ctx = Ctx::new(shape, config);
    let aimed = AimCase {
        case: RayCase {
            ray: case.ray,
            range: case.range,
        },
        extra: case.extra,
    };
    let result = match check {
        Check::InvalidRays => ctx.invalid(&aimed.case),
        Check::Interval => ctx.interval(&aimed),
        Check::OnSurface => ctx.on_surface(&aimed),
        Check::Kept => ctx.kept(&aimed),
        Check::Normals => ctx.normals(&aimed),
        Check::Bounds => ctx.bounds(&aimed),
        Check::AnyHit => ctx.any_hit(&aimed),
        Check::ClosestHit => ctx.closest(&aimed),
        Check::Crossings => ctx.crossings(&aimed),
        Check::Inside => ctx.inside(&aimed),
        Check::SelfHit => ctx.self_hit(&aimed),
        Check::Transform => match &case.transform {
            Some(xf) => ctx.transform(&aimed, xf),
            None => return Err("Check::Transform replays a case with its transform".into()),
        },
    };
    result.map_err(|e| match e {
        TestCaseError::Fail(m) | TestCaseError::Reject(m) => m.message().to_string(),
    })
}

/// Why the closed-shape checks of an open shape do not run.
const OPEN_REASON: &str = "the shape says it is open (is_closed() is false), and the implicit function does not describe a closed solid it keeps whole";

/// The parts of checks each waiver lifts, as the summary names them.
const WAIVED_PARTS: &[(Waiver, &str)] = &[
    (
        Waiver::RayPoint,
        "o + t·d held to the surface (closest_hit: no hit before the first kept crossing)",
    ),
    (Waiver::Recut, "the hit found again in a cut interval"),
    (
        Waiver::Crease,
        "cases whose spawned origin lands behind the surface within a few p_error of a crease",
    ),
];

/// Whether `waiver` lifts a part of `check`.
fn waiver_check(waiver: Waiver, check: Check) -> bool {
    match waiver {
        Waiver::RayPoint => matches!(
            check,
            Check::OnSurface | Check::ClosestHit | Check::Transform
        ),
        Waiver::Recut => check == Check::Interval,
        Waiver::Crease => check == Check::SelfHit,
    }
}

/// The parameters of a ray aimed at the surface (what proptest shrinks).
#[derive(Clone, Copy, Debug)]
struct Aim {
    uv: Vec2,
    dir: Vec3A,
    dist_exp: f32,
    len_exp: f32,
    jitter: f32,
    jitter_dir: Vec3A,
    range_kind: u8,
    f0: f32,
    f1: f32,
}

fn arb_aim() -> impl Strategy<Value = Aim> {
    (
        (0.0f32..1.0, 0.0f32..1.0),
        arb_unit_vec3(),
        -2.0f32..3.0,
        -8.0f32..8.0,
        prop_oneof![3 => Just(0.0f32), 1 => arb_magnitude(-8.0, -0.5)],
        arb_unit_vec3(),
        0u8..8,
        0.0f32..2.0,
        0.0f32..2.0,
    )
        .prop_map(
            |((u, v), dir, dist_exp, len_exp, jitter, jitter_dir, range_kind, f0, f1)| Aim {
                uv: Vec2::new(u, v),
                dir,
                dist_exp,
                len_exp,
                jitter,
                jitter_dir,
                range_kind,
                f0,
                f1,
            },
        )
}

/// A ray aimed at the surface, with the interval to query.
#[derive(Clone, Copy)]
struct AimCase {
    case: RayCase,
    /// Random extra numbers for the check (directions of spawned rays and the like).
    extra: Vec3A,
}

impl fmt::Debug for AimCase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{:?}, extra: {}; as code: {}, {}",
            self.case,
            bits3(self.extra),
            ray_source(&self.case.ray),
            interval_source(&self.case.range)
        )
    }
}

/// An aimed case run under a transform ([`Check::Transform`]).
#[derive(Clone, Copy)]
struct XfCase(AimCase, Transform);

impl fmt::Debug for XfCase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{:?}; under the transform {:?}, as code: {}",
            self.0,
            self.1.matrix(),
            transform_source(&self.1)
        )
    }
}

struct Ctx<'a, C> {
    c: &'a C,
    cfg: &'a Config,
    size: f64,
    run_seed: u64,
    /// Cases [`Waiver::Crease`] excused in the current run of [`Check::SelfHit`].
    waived: Cell<u32>,
}

type CaseResult = Result<bool, TestCaseError>;

macro_rules! ensure {
    ($cond:expr, $($fmt:tt)*) => {
        if !$cond {
            return Err(TestCaseError::fail(format!($($fmt)*)));
        }
    };
}

fn len(v: Vec3A) -> f64 {
    v.as_dvec3().length()
}

/// The angle between two vectors, accurate for tiny angles.
fn angle(a: DVec3, b: DVec3) -> f64 {
    a.cross(b).length().atan2(a.dot(b))
}

/// The corner `k` (`0..8`) of the box `p ± e`.
fn corner(p: DVec3, e: DVec3, k: u32) -> DVec3 {
    let s = DVec3::new(
        if k & 1 == 0 { -1.0 } else { 1.0 },
        if k & 2 == 0 { -1.0 } else { 1.0 },
        if k & 4 == 0 { -1.0 } else { 1.0 },
    );
    p + s * e
}

/// Whether normal `n` agrees with the gradient somewhere in the error box `p ± e`: within
/// `tol` of `∇f` at the centre or a corner (edges of boxes and caps, where either face's
/// normal is right), at a `witness` point `w` or a corner of its own box `w ± e_w` that
/// lies in `p ± e` (a point the caller knows on the surface, where the gradient may turn
/// across the box faster than its corners show: a crease between a curved and a flat
/// face, a cone's apex), or within `tol` plus the turn of `∇f` over the box of `∇f(p)`
/// (curved surfaces with a large box). `Err` with the angle at `p`.
fn normal_fits(
    g: impl Fn(DVec3) -> DVec3,
    n: DVec3,
    p: DVec3,
    e: DVec3,
    tol: f64,
    witness: Option<(DVec3, DVec3)>,
) -> Result<(), f64> {
    let g0 = g(p);
    if !(g0.length() > 0.0 && g0.is_finite()) {
        return Ok(());
    }
    if let Some((w, ew)) = witness {
        let fits = |q: DVec3| {
            let gq = g(q);
            (q - p).abs().cmple(e).all()
                && gq.length() > 0.0
                && gq.is_finite()
                && angle(n, gq) <= tol
        };
        if fits(w) || (0..8).any(|k| fits(corner(w, ew, k))) {
            return Ok(());
        }
    }
    let a0 = angle(n, g0);
    let mut spread = 0.0f64;
    for k in 0..8 {
        let gk = g(corner(p, e, k));
        if gk.length() > 0.0 && gk.is_finite() {
            if angle(n, gk) <= tol {
                return Ok(());
            }
            spread = spread.max(angle(g0, gk));
        }
    }
    if a0 <= tol + spread { Ok(()) } else { Err(a0) }
}

impl<'a, C: Conformance> Ctx<'a, C> {
    fn new(c: &'a C, cfg: &'a Config) -> Self {
        let r = c.region();
        let size = r.extent().as_dvec3().length();
        let size = if size.is_finite() && size > 0.0 {
            size
        } else {
            1.0
        };
        Self {
            c,
            cfg,
            size,
            run_seed: cfg.seeding.run_seed(),
            waived: Cell::new(0),
        }
    }

    /// The shape's `Debug`, cut at 2000 characters (closures and parsed expressions can
    /// print pages).
    fn shape_text(&self) -> String {
        let mut text = format!("{:?}", self.c.shape());
        if let Some((cut, _)) = text.char_indices().nth(2000) {
            text.truncate(cut);
            text.push_str(" …");
        }
        text
    }

    fn runner(&self, check: Check, cases: u32) -> TestRunner {
        // The run seed, the stream and the check, mixed (splitmix64's finaliser) so that
        // nearby streams and checks draw unrelated cases.
        let z = raycast_core::mix64(
            self.run_seed
                ^ self.cfg.seed.wrapping_mul(0x9e37_79b9_7f4a_7c15)
                ^ (check as u64 + 1).wrapping_mul(0xd1b5_4a32_d192_ed03),
        );
        TestRunner::new(ProptestConfig {
            cases,
            // The run seed is printed instead (`Failure::replay`): a persisted case seed
            // would replay against every shape of the calling file.
            failure_persistence: None,
            rng_seed: RngSeed::Fixed(z),
            max_shrink_iters: 2048,
            ..ProptestConfig::default()
        })
    }

    fn run(&self, check: Check) -> Result<(u32, u32), Failure> {
        let hits = Cell::new(0u32);
        self.waived.set(0);
        let cases = if check == Check::ClosestHit {
            self.cfg.hit_cases
        } else {
            self.cfg.cases
        };
        let mut runner = self.runner(check, cases);
        let count = |r: CaseResult| {
            r.map(|hit| {
                if hit {
                    hits.set(hits.get() + 1);
                }
            })
        };
        let result = match check {
            Check::InvalidRays => {
                let strat = prop_oneof![
                    (arb_invalid_ray(), arb_interval())
                        .prop_map(|(ray, range)| RayCase { ray, range }),
                    (arb_ray(), arb_interval())
                        .prop_map(|(ray, range)| RayCase { ray, range })
                        .prop_filter("empty interval", |c| c.range.is_empty()),
                ];
                runner
                    .run(&strat, |c| count(self.invalid(&c)))
                    .map_err(|e| self.failure(check, e))
            }
            Check::Transform => {
                let strat = (self.aimed(), arb_transform()).prop_map(|(c, xf)| XfCase(c, xf));
                runner
                    .run(&strat, |XfCase(c, xf)| count(self.transform(&c, &xf)))
                    .map_err(|e| self.failure(check, e))
            }
            Check::AnyHit => {
                let random = (arb_ray(), arb_interval()).prop_map(|(ray, range)| AimCase {
                    case: RayCase { ray, range },
                    extra: Vec3A::X,
                });
                let strat = prop_oneof![3 => self.aimed(), 1 => random];
                runner
                    .run(&strat, |c| count(self.any_hit(&c)))
                    .map_err(|e| self.failure(check, e))
            }
            _ => {
                let f = |c: &AimCase| match check {
                    Check::Interval => self.interval(c),
                    Check::OnSurface => self.on_surface(c),
                    Check::Kept => self.kept(c),
                    Check::Normals => self.normals(c),
                    Check::Bounds => self.bounds(c),
                    Check::ClosestHit => self.closest(c),
                    Check::Crossings => self.crossings(c),
                    Check::Inside => self.inside(c),
                    _ => self.self_hit(c),
                };
                runner
                    .run(&self.aimed(), |c| count(f(&c)))
                    .map_err(|e| self.failure(check, e))
            }
        };
        result.map(|()| (cases, hits.get()))
    }

    fn failure<T: fmt::Debug>(&self, check: Check, e: TestError<T>) -> Failure {
        let (message, case) = match e {
            TestError::Fail(reason, value) => (reason.message().to_string(), format!("{value:?}")),
            TestError::Abort(reason) => (format!("aborted: {}", reason.message()), String::new()),
        };
        self.failure_of(check, message, case)
    }

    fn failure_of(&self, check: Check, message: String, case: String) -> Failure {
        Failure {
            check,
            seed: self.cfg.seed,
            run_seed: self.run_seed,
            from_proptest: self.cfg.seeding == Seeding::Proptest,
            message,
            case,
            shape: self.shape_text(),
        }
    }

    /// Aimed rays: at a surface sample (sometimes jittered off it), from `10^[-2, 3]` region
    /// sizes away, with direction lengths `10^[-8, 8]` and a mix of intervals around the target.
    fn aimed(&self) -> impl Strategy<Value = AimCase> + '_ {
        (arb_aim(), arb_unit_vec3()).prop_map(move |(a, extra)| self.aim(&a, extra))
    }

    fn aim(&self, a: &Aim, extra: Vec3A) -> AimCase {
        let target = self.c.sample_surface(a.uv).as_dvec3()
            + a.jitter_dir.as_dvec3() * (f64::from(a.jitter) * self.size);
        let dist = self.size * 10f64.powf(f64::from(a.dist_exp));
        let dir = a.dir.as_dvec3();
        let origin = target - dir * dist;
        let scale = 10f64.powf(f64::from(a.len_exp));
        let ray = Ray::new(origin.as_vec3a(), (dir * scale).as_vec3a());
        let tt = (dist / scale) as f32;
        let (lo, hi) = (a.f0.min(a.f1), a.f0.max(a.f1));
        let range = match a.range_kind {
            0..=2 => Interval::POSITIVE,
            3 => Interval::ALL,
            4 => Interval::up_to(tt * a.f1),
            5 => Interval::new(tt * a.f0, f32::INFINITY),
            _ => Interval::new(tt * lo, tt * hi),
        };
        AimCase {
            case: RayCase { ray, range },
            extra,
        }
    }

    /// `τ·(|o| + |t·d| + |p|)`: the distance along the ray that an error of `τ` in `t`, the
    /// rounding of the origin, and the shape's scale account for.
    fn slack(&self, ray: &Ray, t: f64, p: DVec3) -> f64 {
        self.cfg.t_tolerance * (len(ray.origin) + (t * ray.dir.as_dvec3()).length() + p.length())
    }

    /// `|f(p)|` against the first-order reach of `f` over the box `p ± e`; `Err` with the numbers.
    /// `unresolved`: the box is a visible part of the shape (f32 cannot place the point any
    /// better than that), so there is nothing to check.
    fn in_error_box(
        &self,
        f: impl Fn(DVec3) -> f64,
        g: impl Fn(DVec3) -> DVec3,
        p: DVec3,
        e: DVec3,
        unresolved: bool,
    ) -> Result<(), String> {
        let (fp, gp) = (f(p), g(p));
        // First order, with 1e-3 of slack for the second-order term over the (tiny) box and
        // 1e3 f64 ulps for the evaluation of f itself.
        let reach = (1.0 + 1e-3) * self.cfg.error_scale * gp.abs().dot(e)
            + 1e3 * f64::EPSILON * gp.length() * p.length();
        // Where the box is large against the curvature the first order is not enough: a sign
        // change of f over the box's corners and face centres proves the surface crosses it.
        let crosses = || {
            (0..27).any(|k| {
                let s = DVec3::new(
                    f64::from(k % 3) - 1.0,
                    f64::from(k / 3 % 3) - 1.0,
                    f64::from(k / 9) - 1.0,
                );
                f(p + s * e * self.cfg.error_scale) * fp <= 0.0
            })
        };
        if fp.abs() <= reach || crosses() || unresolved {
            Ok(())
        } else {
            let dist = fp.abs() / gp.length();
            Err(format!(
                "f(p) = {fp:e}, about {dist:e} from the surface, beyond the error box p ± [{:e}, {:e}, {:e}] (reach {reach:e})",
                e.x, e.y, e.z
            ))
        }
    }

    /// The distance from `q` to the surface, estimated to first order as `|f|/|∇f|`.
    fn distance(&self, q: DVec3) -> Option<f64> {
        let g = self.c.gradient(q).length();
        (g > 0.0 && g.is_finite()).then(|| self.c.implicit(q).abs() / g)
    }

    fn hit(&self, ray: &Ray, range: Interval) -> Option<SurfaceHit> {
        self.c.shape().intersect_surface(ray, range)
    }

    fn invalid(&self, c: &RayCase) -> CaseResult {
        let s = self.c.shape();
        let hit = s.intersect(&c.ray, c.range);
        ensure!(
            hit.is_none(),
            "an invalid ray or empty interval hit at t = {}",
            bits(hit.map_or(0.0, |h| h.t))
        );
        ensure!(
            !s.intersect_any(&c.ray, c.range),
            "intersect_any reports a hit for an invalid ray or empty interval"
        );
        let mut out = Crossings::new();
        let res = s.crossings(&c.ray, c.range, &mut out);
        ensure!(res.is_ok(), "crossings fails for an invalid ray: {res:?}");
        ensure!(
            out.is_empty(),
            "crossings reports {} crossings for an invalid ray or empty interval",
            out.len()
        );
        Ok(false)
    }

    fn interval(&self, c: &AimCase) -> CaseResult {
        let (ray, range) = (&c.case.ray, c.case.range);
        let s = self.c.shape();
        let Some(h) = s.intersect(ray, range) else {
            return Ok(false);
        };
        ensure!(
            range.contains(h.t),
            "hit at t = {} outside the requested interval",
            bits(h.t)
        );
        if self.cfg.waive.contains(&Waiver::Recut) {
            return Ok(true);
        }
        let shrunk = s.intersect(ray, range.with_max(h.t));
        ensure!(
            shrunk.is_some_and(|h2| h2.t <= h.t),
            "the hit at t = {} is lost when the interval is cut to [min, t] (got {:?})",
            bits(h.t),
            shrunk.map(|h| bits(h.t))
        );
        if h.t < range.max {
            let later = s.intersect(ray, range.with_min(next_up(h.t)));
            ensure!(
                later.is_none_or(|h2| h2.t > h.t),
                "with the interval starting after t = {}, a hit at t = {} is reported",
                bits(h.t),
                bits(later.map_or(0.0, |h| h.t))
            );
        }
        Ok(true)
    }

    fn on_surface(&self, c: &AimCase) -> CaseResult {
        let ray = &c.case.ray;
        let Some(s) = self.hit(ray, c.case.range) else {
            return Ok(false);
        };
        ensure!(
            s.p.is_finite() && s.p_error.is_finite() && s.p_error.cmpge(Vec3A::ZERO).all(),
            "non-finite or negative p = {}, p_error = {}",
            bits3(s.p),
            bits3(s.p_error)
        );
        let (p, e) = (s.p.as_dvec3(), s.p_error.as_dvec3());
        if let Some(ceiling) = self.cfg.error_ceiling {
            let most = ceiling.factor() * (len(ray.origin) + p.length() + self.size);
            ensure!(
                e.length() <= most,
                "p_error = {} (length {:e}) at p = {} exceeds the ceiling {}·γ({})·(|o| + |p| + size) = {most:e} (size {:e}); a shape that needs more says so in Config::error_ceiling",
                bits3(s.p_error),
                e.length(),
                bits3(s.p),
                ceiling.k,
                ceiling.n,
                self.size
            );
        }
        let unresolved = e.length() > 0.1 * self.size;
        if let Err(msg) = self.in_error_box(
            |q| self.c.implicit(q),
            |q| self.c.gradient(q),
            p,
            e,
            unresolved,
        ) {
            return Err(TestCaseError::fail(format!(
                "hit point p = {}: {msg}",
                bits3(s.p)
            )));
        }
        if self.cfg.waive.contains(&Waiver::RayPoint) {
            return Ok(true);
        }
        let (o, d) = ray_f64(ray);
        let q = o + f64::from(s.t) * d;
        if let Some(dist) = self.distance(q) {
            let allowed = self.cfg.error_scale * e.length() + self.slack(ray, s.t.into(), p);
            ensure!(
                dist <= allowed,
                "o + t·d at t = {} is {dist:e} from the surface, more than the {allowed:e} that p_error and t_tolerance allow",
                bits(s.t)
            );
        }
        Ok(true)
    }

    /// Whether [`Conformance::keeps`] keeps some point of the box `p ± e`: its centre, a
    /// corner or a face or edge centre (a kept half-space that meets the box holds a
    /// corner), else a point of a 17³ grid over it (a kept part narrower than the box, such
    /// as a needle triangle far out, where f32's rounding of `p` is wider than the needle;
    /// one narrower than a sixteenth of the box can still slip between the points).
    fn kept_within(&self, p: DVec3, e: DVec3) -> bool {
        let grid = |n: u32| {
            let h = f64::from(n - 1) / 2.0;
            (0..n * n * n).any(|k| {
                let s = DVec3::new(
                    f64::from(k % n) - h,
                    f64::from(k / n % n) - h,
                    f64::from(k / (n * n)) - h,
                ) / h;
                self.c.keeps(p + s * e)
            })
        };
        grid(3) || (e != DVec3::ZERO && grid(17))
    }

    fn kept(&self, c: &AimCase) -> CaseResult {
        let Some(s) = self.hit(&c.case.ray, c.case.range) else {
            return Ok(false);
        };
        let (p, e) = (s.p.as_dvec3(), s.p_error.as_dvec3() * self.cfg.error_scale);
        ensure!(
            !p.is_finite() || self.kept_within(p, e),
            "hit point p = {} lies in the part the shape cuts away: keeps() is false over its whole error box p ± {}",
            bits3(s.p),
            bits3(s.p_error)
        );
        Ok(true)
    }

    fn normals(&self, c: &AimCase) -> CaseResult {
        let Some(s) = self.hit(&c.case.ray, c.case.range) else {
            return Ok(false);
        };
        for (name, n) in [("normal", s.normal), ("shading normal", s.shading_normal)] {
            ensure!(
                (len(n) - 1.0).abs() <= 1e-5,
                "{name} {} has length {}",
                bits3(n),
                len(n)
            );
        }
        // Where the error box is a visible part of the shape, the point cannot say which way
        // the surface faces: only unit length is checked then.
        if len(s.p_error) <= 1e-2 * self.size {
            let (p, e) = (s.p.as_dvec3(), s.p_error.as_dvec3() * self.cfg.error_scale);
            if let Err(a) = normal_fits(
                |q| self.c.gradient(q),
                s.normal.as_dvec3(),
                p,
                e,
                self.cfg.normal_tolerance,
                None,
            ) {
                let g = self.c.gradient(p);
                return Err(TestCaseError::fail(format!(
                    "normal {} is {}{a:e} rad from the gradient direction {:?} at p = {}",
                    bits3(s.normal),
                    flipped(a, self.cfg.normal_tolerance),
                    g.normalize(),
                    bits3(s.p)
                )));
            }
        }
        Ok(true)
    }

    fn bounds(&self, c: &AimCase) -> CaseResult {
        let Some(s) = self.hit(&c.case.ray, c.case.range) else {
            return Ok(false);
        };
        let b = self.c.shape().bounds();
        ensure!(
            b.expand(s.p_error).contains(s.p),
            "hit point {} lies outside the bounds {} .. {}",
            bits3(s.p),
            bits3(b.min),
            bits3(b.max)
        );
        Ok(true)
    }

    fn any_hit(&self, c: &AimCase) -> CaseResult {
        let s = self.c.shape();
        let (closest, any) = (
            s.intersect(&c.case.ray, c.case.range),
            s.intersect_any(&c.case.ray, c.case.range),
        );
        ensure!(
            closest.is_some() == any,
            "intersect gives {:?} but intersect_any gives {any}",
            closest.map(|h| bits(h.t))
        );
        Ok(any)
    }

    /// The margin in `t` around a reference root at `t` for this ray.
    fn t_margin(&self, ray: &Ray, t: f64) -> f64 {
        let (o, d) = ray_f64(ray);
        4.0 * self.slack(ray, t, o + t * d) / d.length()
    }

    fn closest(&self, c: &AimCase) -> CaseResult {
        let (ray, range) = (&c.case.ray, c.case.range);
        let (o, d) = ray_f64(ray);
        let dn = d.normalize();
        // A reference root is clear when it lies inside the interval by a margin, the ray
        // crosses the surface at more than ~0.6° from tangent, away from the rim of the kept
        // part, and the ray's segments to the
        // neighbouring roots reach deeper than the rounding of the ray itself (64ε of the
        // magnitudes involved) — so f32 arithmetic can tell that the ray crosses there.
        let roots = self
            .c
            .reference_roots(ray, range, self.cfg.reference_samples);
        let blur = 64.0 * f64::from(f32::EPSILON) * (o.length() + self.size);
        let deep = |a: f64, b: f64| {
            self.distance(o + 0.5 * (a + b) * d)
                .is_none_or(|x| x >= 4.0 * blur)
        };
        // Away from the rim of the kept part (triangle edges, cuts of partial shapes) by more
        // than that rounding too: at the rim, missing the hit is within the rounding.
        let inland = |p: DVec3| {
            (0..6).all(|k| {
                let mut q = p;
                q[k % 3] += if k < 3 { 4.0 * blur } else { -4.0 * blur };
                self.c.keeps(q)
            })
        };
        let clear = (0..roots.len()).find(|&i| {
            let t = roots[i];
            let m = self.t_margin(ray, t);
            let g = self.c.gradient(o + t * d);
            t - m >= f64::from(range.min)
                && t + m <= f64::from(range.max)
                && (g.normalize().dot(dn)).abs() >= 1e-2
                && inland(o + t * d)
                && (i == 0 || deep(roots[i - 1], t))
                && roots.get(i + 1).is_none_or(|&u| deep(t, u))
        });
        let clear = clear.map(|i| roots[i]);
        let hit = self.c.shape().intersect(ray, range);
        // Before reporting a miss or a later hit, the crossing must survive moving the ray
        // sideways by 4·blur (the rounding f32 already puts on it): next to an edge of an
        // open mesh, or a fold between two triangles that the ray sees nearly edge-on, the
        // f64 ray crosses while a ray within its rounding does not, and the shape may answer
        // for either. Computed only on the failure path (it costs four reference calls).
        let clear = clear.filter(|&t| {
            hit.is_some_and(|h| f64::from(h.t) <= t + self.t_margin(ray, t))
                || self.survives_jitter(ray, range, t, 4.0 * blur)
        });
        if let Some(t) = clear {
            let Some(h) = hit else {
                return Err(TestCaseError::fail(format!(
                    "missed a hit: the f64 reference crosses the surface at t = {t:e}"
                )));
            };
            let m = self.t_margin(ray, t);
            ensure!(
                f64::from(h.t) <= t + m,
                "not the closest hit: t = {} but the f64 reference crosses the surface at t = {t:e} (margin {m:e})",
                bits(h.t)
            );
        }
        // No hit before the first crossing of the kept surface: an earlier hit lies in a
        // cut-away part or off the surface, unless the reference cannot see a crossing there
        // (`explains_early`). Only where the reference looks (inside the region).
        if let Some(h) = hit.filter(|_| !self.cfg.waive.contains(&Waiver::RayPoint)) {
            let th = f64::from(h.t);
            let early = roots
                .first()
                .is_none_or(|&t0| th < t0 - self.t_margin(ray, t0));
            if early && self.in_reference_region(o + th * d) && !self.explains_early(ray, range, &h)
            {
                return Err(TestCaseError::fail(format!(
                    "a hit before the first crossing of the kept surface: t = {} at o + t·d = {:?}, but the f64 reference's first kept crossing is {}",
                    bits(h.t),
                    o + th * d,
                    roots
                        .first()
                        .map_or("none".to_string(), |t| format!("at t = {t:e}"))
                )));
            }
        }
        Ok(hit.is_some())
    }

    /// Whether `q` lies in the box the default reference samples (the region, padded).
    fn in_reference_region(&self, q: DVec3) -> bool {
        let r = self.c.region();
        let pad = (r.extent().as_dvec3().length() * 1e-3).max(1e-300);
        q.cmpge(r.min.as_dvec3() - pad).all() && q.cmple(r.max.as_dvec3() + pad).all()
    }

    /// Why a hit earlier than every kept reference crossing may still be right: it lies at
    /// an end of the interval (the crossing just outside it), it grazes the surface (a touch
    /// is no sign change for the reference to find), or `o + t·d` lies on the kept surface
    /// within what the on-surface check allows it plus the rounding of the ray (`4·blur`, as
    /// for misses): a crossing the reference stepped over (two within one sample step, at
    /// a rim or a corner) or one at the rim of the kept part, where f32's rounding decides.
    fn explains_early(&self, ray: &Ray, range: Interval, h: &raycast_core::Hit) -> bool {
        let (o, d) = ray_f64(ray);
        let th = f64::from(h.t);
        let m = self.t_margin(ray, th);
        if th - m <= f64::from(range.min) || th + m >= f64::from(range.max) {
            return true;
        }
        let s = self.c.shape().surface(ray, h);
        if !(s.normal.as_dvec3().dot(d.normalize()).abs() >= 1e-2) {
            return true;
        }
        let q = o + th * d;
        let blur = 64.0 * f64::from(f32::EPSILON) * (o.length() + self.size);
        let tol = self.cfg.error_scale * len(s.p_error)
            + self.slack(ray, th, s.p.as_dvec3())
            + 4.0 * blur;
        self.distance(q).is_none_or(|x| x <= tol) && self.kept_within(q, DVec3::splat(tol))
    }

    /// True when each of the four rays moved sideways (perpendicular to `d`) by `shift`
    /// still crosses the surface near `t`: within `shift` over the sine of the crossing angle
    /// (at least 1e-2 for a clear crossing), plus the `t` margin.
    fn survives_jitter(&self, ray: &Ray, range: Interval, t: f64, shift: f64) -> bool {
        let (o, d) = ray_f64(ray);
        let dn = d.normalize();
        let (u, v) = (
            dn.any_orthonormal_vector(),
            dn.cross(dn.any_orthonormal_vector()),
        );
        let reach = shift / (1e-2 * d.length()) + self.t_margin(ray, t);
        [u, -u, v, -v].into_iter().all(|e| {
            let moved = Ray::new((o + shift * e).as_vec3a(), ray.dir);
            self.c
                .reference_roots(&moved, range, self.cfg.reference_samples)
                .iter()
                .any(|&s| (s - t).abs() <= reach)
        })
    }

    /// `Some(inside)` when `p` is clearly inside or outside (more than `1e-4` of the region
    /// size from the surface, to first order).
    fn clearly_inside(&self, p: DVec3) -> Option<bool> {
        let dist = self.distance(p)?;
        (dist > 1e-4 * self.size).then(|| self.c.implicit(p) < 0.0)
    }

    /// For a shape that says it is open: why its implicit function describes a closed solid
    /// it keeps whole, or `None`. Sampled on a 16³ grid over the region padded by 5 % of its
    /// size: `f` negative somewhere inside, positive all over the padded box's faces (the
    /// negative part is enclosed), and every sampled point of the zero set (bisected on the
    /// grid edges where `f` changes sign) kept by [`Conformance::keeps`]. An open surface
    /// fails one of the three: a plane's or an open cylinder's negative side reaches the
    /// faces, a partial shape's cut is not kept.
    fn closed_solid_evidence(&self) -> Option<String> {
        const N: usize = 16;
        let r = self.c.region();
        let pad = DVec3::splat(0.05 * self.size);
        let (lo, hi) = (r.min.as_dvec3() - pad, r.max.as_dvec3() + pad);
        if !(lo.is_finite() && hi.is_finite()) {
            return None;
        }
        let at = |i: usize, j: usize, k: usize| {
            lo + (hi - lo) * DVec3::new(i as f64, j as f64, k as f64) / N as f64
        };
        let idx = |i: usize, j: usize, k: usize| (k * (N + 1) + j) * (N + 1) + i;
        let mut f = vec![0.0; (N + 1).pow(3)];
        let mut negative = None;
        for k in 0..=N {
            for j in 0..=N {
                for i in 0..=N {
                    let v = self.c.implicit(at(i, j, k));
                    let face = [i, j, k].iter().any(|&x| x == 0 || x == N);
                    if face && !(v > 0.0) {
                        return None;
                    }
                    if v < 0.0 && negative.is_none() {
                        negative = Some(at(i, j, k));
                    }
                    f[idx(i, j, k)] = v;
                }
            }
        }
        let inside = negative?;
        let mut zeros = 0usize;
        for k in 0..=N {
            for j in 0..=N {
                for i in 0..=N {
                    for (di, dj, dk) in [(1, 0, 0), (0, 1, 0), (0, 0, 1)] {
                        let (i2, j2, k2) = (i + di, j + dj, k + dk);
                        if i2 > N || j2 > N || k2 > N {
                            continue;
                        }
                        let (fa, fb) = (f[idx(i, j, k)], f[idx(i2, j2, k2)]);
                        if (fa < 0.0) == (fb < 0.0) {
                            continue;
                        }
                        // Bisect to the zero set.
                        let (mut a, mut b) = (at(i, j, k), at(i2, j2, k2));
                        for _ in 0..40 {
                            let m = 0.5 * (a + b);
                            if (self.c.implicit(m) < 0.0) == (fa < 0.0) {
                                a = m;
                            } else {
                                b = m;
                            }
                        }
                        if !self.c.keeps(0.5 * (a + b)) {
                            return None;
                        }
                        zeros += 1;
                    }
                }
            }
        }
        Some(format!(
            "the shape says it is open (is_closed() is false), but its implicit function is negative inside the region (at {inside:?}), positive all around it, and keeps() keeps all {zeros} sampled points of its zero set: a closed solid that does not say so loses the inside check and the closed-shape part of crossings (and a Csg refuses it as an open operand); return true from Intersect::is_closed (and give Intersect::contains), or say in keeps() what is cut away"
        ))
    }

    fn crossings(&self, c: &AimCase) -> CaseResult {
        let (ray, range) = (&c.case.ray, c.case.range);
        let s = self.c.shape();
        let mut out = Crossings::new();
        let res = s.crossings(ray, range, &mut out);
        ensure!(res.is_ok(), "crossings fails: {res:?}");
        let hit = s.intersect(ray, range);
        ensure!(
            out.is_empty() == hit.is_none(),
            "intersect gives {:?} but crossings gives {} crossings",
            hit.map(|h| bits(h.t)),
            out.len()
        );
        let Some(h) = hit else { return Ok(false) };
        let first = out[0].hit.t;
        let m = self.t_margin(ray, h.t.into());
        ensure!(
            (f64::from(first) - f64::from(h.t)).abs() <= m,
            "the first crossing at t = {} is not the closest hit at t = {}",
            bits(first),
            bits(h.t)
        );
        for w in out.windows(2) {
            ensure!(
                w[0].hit.t <= w[1].hit.t,
                "crossings out of order: t = {} before t = {}",
                bits(w[0].hit.t),
                bits(w[1].hit.t)
            );
        }
        ensure!(
            out.iter().all(|x| range.contains(x.hit.t)),
            "a crossing lies outside the requested interval"
        );
        if !s.is_closed() {
            return Ok(true);
        }
        for w in out.windows(2) {
            ensure!(
                w[0].entering != w[1].entering,
                "two {} crossings in a row at t = {}, {}",
                if w[0].entering { "entering" } else { "leaving" },
                bits(w[0].hit.t),
                bits(w[1].hit.t)
            );
        }
        // Probe between, before and after the crossings: the inside test and the implicit
        // function must agree with the enter/exit flags.
        let (o, d) = ray_f64(ray);
        let ts: Vec<f64> = out.iter().map(|x| f64::from(x.hit.t)).collect();
        let span = self.size / d.length();
        let mut probes: Vec<(f64, bool)> = ts
            .windows(2)
            .zip(&out)
            .map(|(w, x)| (0.5 * (w[0] + w[1]), x.entering))
            .collect();
        // A ray grazing an edge enters and leaves at one point, and rounding may list the
        // two the other way round: an exit then an entry within the `t` margin at an end of
        // the list says nothing of the inside beyond that end, which is then not probed.
        let swapped = |i: usize, j: usize| {
            !out[i].entering
                && out[j].entering
                && (ts[j] - ts[i]).abs() <= self.t_margin(ray, ts[i])
        };
        let n = out.len();
        if !(n >= 2 && swapped(0, 1)) {
            let before = ts[0] - 0.5 * span.min(ts[0] - f64::from(range.min)).max(0.0);
            probes.push((before, !out[0].entering));
        }
        if !(n >= 2 && swapped(n - 2, n - 1)) {
            let after = ts[n - 1] + 0.5 * span.min(f64::from(range.max) - ts[n - 1]).max(0.0);
            probes.push((after, out[n - 1].entering));
        }
        for (t, inside) in probes {
            let p = o + t * d;
            if let Some(truth) = self.clearly_inside(p) {
                ensure!(
                    truth == inside,
                    "at t = {t:e} the crossings say {} but the implicit function says {}",
                    word(inside),
                    word(truth)
                );
                let pf = p.as_vec3a();
                if pf.as_dvec3().distance(p) < 1e-6 * self.size {
                    ensure!(
                        s.contains(pf) == truth,
                        "contains({}) = {} but the point is {}",
                        bits3(pf),
                        !truth,
                        word(truth)
                    );
                }
            }
        }
        Ok(true)
    }

    fn inside(&self, c: &AimCase) -> CaseResult {
        let ray = &c.case.ray;
        let s = self.c.shape();
        let Some(h0) = self.hit(ray, Interval::POSITIVE) else {
            return Ok(false);
        };
        // Entering, and at more than ~0.6° from tangent (as the closest-hit check's clear
        // crossings): a ray touching the surface (a double root, e.g. along the tangent plane
        // of a paraboloid's vertex) neither enters nor leaves, and its normal's sign against
        // the ray is rounding noise.
        if h0.normal.dot(ray.dir.normalize()) >= -1e-2 {
            return Ok(false);
        }
        let next = s.intersect(ray, Interval::new(next_up(h0.t), f32::INFINITY));
        if next.is_none() {
            // A ray that clips an edge or a rim may leave within the f32 rounding of the `t`
            // it entered at: its crossings then list the exit at that same `t`, and no point
            // lies between the two to start from.
            let mut at_once = Crossings::new();
            let leaves = s
                .crossings(ray, Interval::new(h0.t, h0.t), &mut at_once)
                .is_ok()
                && at_once.iter().any(|x| !x.entering);
            if leaves {
                return Ok(false);
            }
        }
        ensure!(
            next.is_some(),
            "the ray enters the closed shape at t = {} and never leaves it",
            bits(h0.t)
        );
        let t1 = next.map_or(0.0, |h| h.t);
        let (o, d) = ray_f64(ray);
        let m = (o + 0.5 * (f64::from(h0.t) + f64::from(t1)) * d).as_vec3a();
        if self.clearly_inside(m.as_dvec3()) != Some(true) {
            return Ok(false);
        }
        ensure!(
            s.contains(m),
            "contains({}) is false for a point inside",
            bits3(m)
        );
        let w = c.extra * 10f32.powf(3.0 * c.extra.x);
        let out = Ray::new(m, w);
        let hit = self.hit(&out, Interval::POSITIVE);
        let Some(hit) = hit else {
            return Err(TestCaseError::fail(format!(
                "a ray from the inside point {} along {} does not hit",
                bits3(m),
                bits3(w)
            )));
        };
        ensure!(
            hit.normal.dot(w.normalize()) > -1e-2,
            "the first hit from inside at t = {} is entering (normal {})",
            bits(hit.t),
            bits3(hit.normal)
        );
        Ok(true)
    }

    fn self_hit(&self, c: &AimCase) -> CaseResult {
        let ray = &c.case.ray;
        let Some(s) = self.hit(ray, c.case.range) else {
            return Ok(false);
        };
        // A direction at least ~11° from the tangent plane, to either side, of length 10^±4.
        let n = s.normal;
        let mut w = c.extra;
        if w.dot(n).abs() < 0.2 {
            w = (w + n * (0.5f32).copysign(w.dot(n))).normalize();
        }
        let w = w * 10f32.powf(4.0 * c.extra.y);
        let spawned = s.spawn_ray(w);
        let side = if w.dot(n) > 0.0 { 1.0 } else { -1.0 };
        let fo = self.c.implicit(spawned.origin.as_dvec3());
        if fo * side < 0.0
            && self.cfg.waive.contains(&Waiver::Crease)
            && self
                .c
                .near_crease(s.p.as_dvec3(), 4.0 * len(s.p_error) * self.cfg.error_scale)
        {
            self.waived.set(self.waived.get() + 1);
            return Ok(false);
        }
        // Exactly on the surface (f = 0) is allowed here; whether the ray then re-hits is
        // what the next step checks.
        ensure!(
            fo * side >= 0.0,
            "spawned origin {} (from p = {}, p_error = {}) lies behind the surface it leaves: f = {fo:e}",
            bits3(spawned.origin),
            bits3(s.p),
            bits3(s.p_error)
        );
        let shape = self.c.shape();
        if let Some(again) = shape.intersect(&spawned, Interval::POSITIVE) {
            let dist = f64::from(again.t) * len(w);
            let zone = 4.0 * len(s.p_error) + self.cfg.t_tolerance * len(s.p);
            if dist > zone {
                return Ok(true);
            }
            // A hit within the zone is legitimate when it lies on another face of a crease
            // (its normal turned by more than CREASE_ANGLE from the one left) and crosses
            // that face the way the ray's start allows: a ray spawned into a closed solid
            // can only leave it (a corner's ray heading out through the adjacent face
            // exits at t ≈ 0), one spawned out of it can only enter. See the module docs.
            // A ray spawned into the solid that touches it at one point (an entry and an exit
            // both at t ≈ 0, along an edge) leaves it too.
            let s2 = shape.surface(&spawned, &again);
            let turn = angle(n.as_dvec3(), s2.normal.as_dvec3());
            let leaves = s2.normal.dot(w) > 0.0;
            let other_face = turn > CREASE_ANGLE;
            let consistent = !shape.is_closed()
                || if side < 0.0 {
                    let mut out = Crossings::new();
                    // An incomplete list still holds every crossing near the start.
                    let _ = shape.crossings(&spawned, Interval::POSITIVE, &mut out);
                    out.iter()
                        .any(|x| !x.entering && f64::from(x.hit.t) * len(w) <= zone)
                } else {
                    !leaves
                };
            let face = if other_face {
                "another face"
            } else {
                "the face it left"
            };
            ensure!(
                other_face && consistent,
                "self-hit: the ray spawned at {} along {} hits again at t = {} ({dist:e} away, within {zone:e}) on {face}: p = {}, normal {} ({turn:e} rad from the normal {} it left), {} the surface there, prim {:?}, part {}, data {:?}{}",
                bits3(spawned.origin),
                bits3(w),
                bits(again.t),
                bits3(s2.p),
                bits3(s2.normal),
                bits3(n),
                if leaves { "leaving" } else { "entering" },
                (again.prim != raycast_core::NO_PRIM).then_some(again.prim),
                again.part,
                again.data,
                if other_face && !consistent {
                    if side < 0.0 {
                        "; spawned into the solid, the ray may only leave it"
                    } else {
                        "; spawned out of the solid, the ray may only enter it"
                    }
                } else {
                    ""
                }
            );
        }
        Ok(true)
    }

    fn transform(&self, c: &AimCase, xf: &Transform) -> CaseResult {
        // The world ray is the image of the aimed local ray, computed in f64.
        let m = xf.matrix();
        let lin = DMat3::from_cols(
            m.matrix3.x_axis.as_dvec3(),
            m.matrix3.y_axis.as_dvec3(),
            m.matrix3.z_axis.as_dvec3(),
        );
        let shift = m.translation.as_dvec3();
        let inv = lin.inverse();
        let (ol, dl) = ray_f64(&c.case.ray);
        let world = Ray::new((lin * ol + shift).as_vec3a(), (lin * dl).as_vec3a());
        if !world.is_valid() {
            return Ok(false);
        }
        let range = c.case.range;
        let placed = Transformed {
            shape: self.c.shape(),
            transform: *xf,
        };
        let hw = placed.intersect(&world, range);
        // The local cast of the world ray, mapped back in f64.
        let (ow, dw) = ray_f64(&world);
        let local = Ray::new((inv * (ow - shift)).as_vec3a(), (inv * dw).as_vec3a());
        let hl = self.hit(&local, range);
        let frob = |a: DMat3| a.to_cols_array().iter().map(|v| v * v).sum::<f64>().sqrt();
        let (lin_norm, inv_norm) = (frob(lin), frob(inv));
        let kappa = lin_norm * inv_norm;
        let eps = f64::from(f32::EPSILON);
        let loose = 64.0 * kappa * eps;
        // How far the f32 world ray, taken back to local space by `Transformed` in f32, may
        // be from the true local ray (the rounding of `inverse_ray`, γ(3) per component,
        // with room to spare): once that is a visible part of the shape, f32 cannot tell hit
        // from miss.
        let blur = 8.0 * eps * (inv_norm * ow.length() + (inv * shift).length());
        let unresolved = blur >= 1e-3 * self.size;
        // The local ray nudged by that rounding: the origin moved by `blur` plus what the
        // direction's rounding moves the point at `t`, along each axis and back. What the
        // world cast answers must be among what these rays answer (a grazing or in-plane ray,
        // at an edge or a rim, legitimately hits or misses after the transform's rounding).
        let nudged = |t: f64| -> Vec<Option<f32>> {
            let push = (blur + 8.0 * eps * inv_norm * dw.length() * t.abs()) as f32;
            (0..6)
                .map(|k| {
                    let mut o = local.origin;
                    o[k % 3] += if k < 3 { push } else { -push };
                    self.c
                        .shape()
                        .intersect(&Ray::new(o, local.dir), range)
                        .map(|h| h.t)
                })
                .collect()
        };
        let grazing = |h: &SurfaceHit, r: &Ray| {
            (h.normal.as_dvec3().dot(r.dir.as_dvec3().normalize())).abs() < 1e-2 + loose
        };
        let near_end = |t: f32, r: &Ray| {
            let mg = self.t_margin(r, t.into()) + loose * (f64::from(t).abs() + 1.0);
            (f64::from(t) - f64::from(range.min)).abs() <= mg
                || (f64::from(t) - f64::from(range.max)).abs() <= mg
        };
        let push_at = |t: f64| blur + 8.0 * eps * inv_norm * dw.length() * t.abs();
        match (hw, hl) {
            (Some(h), None) => {
                let s = placed.surface(&world, &h);
                let sl = self.hit(&local, Interval::ALL);
                // The world hit taken back to local space: if the local ray passes within
                // the rounding of it, the local ray may miss (a needle, a rim) and be right.
                let pl = inv * (s.p.as_dvec3() - shift);
                let (lo, ld) = ray_f64(&local);
                let off = (pl - lo).reject_from(ld).length();
                let near =
                    off <= 2.0 * push_at(h.t.into()) + (inv.abs() * s.p_error.as_dvec3()).length();
                ensure!(
                    unresolved
                        || near
                        || near_end(h.t, &world)
                        || sl.is_some_and(|x| grazing(&x, &local))
                        || grazing(&s, &world)
                        || nudged(h.t.into()).iter().any(Option::is_some),
                    "the world cast hits at t = {} but the local cast of the same ray misses, and so do the local rays nudged by the transform's rounding",
                    bits(h.t)
                );
            }
            (None, Some(l)) => {
                // Within the rounding of the rim of the kept part (a triangle's edge, the cut
                // of a partial shape), the world ray may miss and be right.
                let reach = 2.0 * push_at(l.t.into()) + len(l.p_error);
                let at_rim = (0..6).any(|k| {
                    let mut q = l.p.as_dvec3();
                    q[k % 3] += if k < 3 { reach } else { -reach };
                    !self.c.keeps(q)
                });
                ensure!(
                    unresolved
                        || at_rim
                        || near_end(l.t, &local)
                        || grazing(&l, &local)
                        || nudged(l.t.into()).iter().any(Option::is_none),
                    "the local cast hits at t = {} but the world cast misses, though every local ray nudged by the transform's rounding hits",
                    bits(l.t)
                );
            }
            (Some(h), Some(l))
                if !unresolved
                    && !grazing(&l, &local)
                    && !self.cfg.waive.contains(&Waiver::RayPoint) =>
            {
                // `t` is the same in both spaces: the world `t` must be the local one within
                // the `t` margin (and the direction's rounding, `loose`), or lie within the
                // span of `t` that the nudged rays find (a shallow crossing, where `t` moves
                // by the nudge over the sine of the angle; an edge, where a nudged ray meets
                // the other face; an interval end, where it keeps the other root).
                let m = self.t_margin(&local, l.t.into()) + loose * f64::from(l.t).abs();
                let (tw, tl) = (f64::from(h.t), f64::from(l.t));
                // To first order a move of the origin by `push` (across all three axes: √3,
                // rounded up to 2) moves the crossing by `push / cos θ` along the ray.
                let cos = l
                    .normal
                    .as_dvec3()
                    .dot(local.dir.as_dvec3().normalize())
                    .abs();
                let push = blur + 8.0 * eps * inv_norm * dw.length() * tl.abs();
                let m = m + 2.0 * push / (local.dir.as_dvec3().length() * cos);
                let (lo, hi) = if (tw - tl).abs() <= m {
                    (tl, tl)
                } else {
                    nudged(tl)
                        .into_iter()
                        .flatten()
                        .map(f64::from)
                        .fold((tl, tl), |(a, b), t| (a.min(t), b.max(t)))
                };
                // A ray in the plane of a planar face (or along any surface) meets it along a
                // segment, not at a point: the transform's rounding tilts it across the face
                // anywhere along that segment, and the world hit is right wherever it lands.
                // Excused when the world hit grazes its face and the local ray stays on the
                // kept surface, within that rounding, all the way from the local hit to it;
                // a world hit across a gap (off the surface, or in a cut-away part) is not.
                let along_surface = || {
                    let sw = placed.surface(&world, &h);
                    let back = (lin.transpose() * sw.normal.as_dvec3()).normalize();
                    let (lo, ld) = ray_f64(&local);
                    if !(back.dot(ld.normalize()).abs() < 1e-2 + loose) {
                        return false;
                    }
                    let e = len(l.p_error).max((inv.abs() * sw.p_error.as_dvec3()).length());
                    (0..=32).all(|i| {
                        let t = tl + (tw - tl) * f64::from(i) / 32.0;
                        let q = lo + t * ld;
                        let reach = 2.0 * push_at(t) + e;
                        self.distance(q).is_none_or(|x| x <= reach)
                            && self.kept_within(q, DVec3::splat(reach))
                    })
                };
                ensure!(
                    tw >= lo - m && tw <= hi + m || along_surface(),
                    "the world cast hits at t = {} but the local cast at t = {} (margin {m:e}), outside the span [{lo:e}, {hi:e}] the local rays nudged by the transform's rounding find",
                    bits(h.t),
                    bits(l.t)
                );
            }
            _ => {}
        }
        let Some(h) = hw else { return Ok(false) };
        let s = placed.surface(&world, &h);
        // On the transformed surface: f(M⁻¹(x − T)), gradient M⁻ᵀ ∇f.
        let f = |x: DVec3| self.c.implicit(inv * (x - shift));
        let g = |x: DVec3| inv.transpose() * self.c.gradient(inv * (x - shift));
        let (pw, ew) = (s.p.as_dvec3(), s.p_error.as_dvec3());
        ensure!(
            pw.is_finite() && ew.is_finite() && ew.cmpge(DVec3::ZERO).all(),
            "non-finite or negative world p = {}, p_error = {}",
            bits3(s.p),
            bits3(s.p_error)
        );
        if let Some(ceiling) = self.cfg.error_ceiling {
            // The ceiling in world space: a local bound at the ceiling carried through the
            // transform (pbrt-v4 §6.8.4: `(1 + γ(3))·|M|·e + γ(3)·(|M|·|p| + |T|)`), plus the
            // rounding of the world → local step that spawned rays re-cast through
            // (`|M|·γ(3)·(|M⁻¹|·|p_w| + |M⁻¹·T|)`), twice over.
            let g3 = f64::from(raycast_core::gamma(3));
            let pl = inv * (pw - shift);
            let (am, ai) = (lin.abs(), inv.abs());
            let local_most =
                DVec3::splat(ceiling.factor() * (len(local.origin) + pl.length() + self.size));
            let most = 2.0
                * ((1.0 + g3) * (am * local_most)
                    + g3 * (am * pl.abs() + shift.abs())
                    + (1.0 + g3) * (am * (g3 * (ai * pw.abs() + (inv * shift).abs()))));
            ensure!(
                ew.cmple(most).all(),
                "world p_error = {} at p = {} exceeds the local ceiling {}·γ({})·(|o| + |p| + size) carried through the transform, {most:?}",
                bits3(s.p_error),
                bits3(s.p),
                ceiling.k,
                ceiling.n
            );
        }
        let e_local = inv.abs() * ew;
        let unresolved_p = e_local.length() > 0.1 * self.size;
        if let Err(msg) = self.in_error_box(f, g, pw, ew, unresolved_p) {
            return Err(TestCaseError::fail(format!(
                "world hit point p = {}: {msg}",
                bits3(s.p)
            )));
        }
        // `o_w + t·d_w` on the transformed surface, within the world error bound, the `t`
        // tolerance, and the transform's rounding of the ray mapped back to world space.
        if !unresolved && !self.cfg.waive.contains(&Waiver::RayPoint) {
            let q = ow + f64::from(h.t) * dw;
            let gq = g(q).length();
            if gq > 0.0 && gq.is_finite() {
                let dist = f(q).abs() / gq;
                let allowed = self.cfg.error_scale * ew.length()
                    + self.slack(&world, h.t.into(), pw)
                    + lin_norm * (blur + 8.0 * eps * inv_norm * (f64::from(h.t) * dw).length())
                    + loose * pw.length();
                ensure!(
                    dist <= allowed,
                    "o_w + t·d_w at t = {} is {dist:e} from the transformed surface, more than the {allowed:e} that p_error, t_tolerance and the transform's rounding allow",
                    bits(h.t)
                );
            }
        }
        ensure!(
            (len(s.normal) - 1.0).abs() <= 1e-5,
            "world normal {} is not unit",
            bits3(s.normal)
        );
        if e_local.length() <= 1e-2 * self.size {
            // Compared in local space: the world normal taken back by `Mᵀ` (the inverse of
            // the normal transform `M⁻ᵀ`) must be within the tolerance of `∇f` there, as the
            // local normal is. In world space a non-uniform scale would stretch the angle of
            // an honest local normal by up to the condition number of `M`.
            let back = lin.transpose() * s.normal.as_dvec3();
            let e = e_local * self.cfg.error_scale;
            // The local record the world one is built from (the world ray taken to local
            // space in f32, as `Transformed` does): its point, where it lies in the box,
            // is a point of the surface at which the world normal must hold.
            let sl = self.c.shape().surface(&xf.inverse_ray(&world), &h);
            let witness = (
                sl.p.as_dvec3(),
                sl.p_error.as_dvec3() * self.cfg.error_scale,
            );
            if let Err(a) = normal_fits(
                |q| self.c.gradient(q),
                back,
                inv * (pw - shift),
                e,
                self.cfg.normal_tolerance + loose,
                Some(witness),
            ) {
                return Err(TestCaseError::fail(format!(
                    "world normal {} taken back to local space is {}{a:e} rad from the gradient",
                    bits3(s.normal),
                    flipped(a, self.cfg.normal_tolerance + loose)
                )));
            }
        }
        Ok(true)
    }
}

/// The turn of the normal (radians, about 3°) above which a second hit near a spawned
/// origin is taken to lie on another face of a crease rather than on the face it left: far
/// above the normals check's `1e-3` rad, far below the creases of boxes, capped
/// cylinders and CSG seams.
pub const CREASE_ANGLE: f64 = 0.05;

/// `"flipped: "` when the angle `a` between a normal and the gradient is π within `tol`.
fn flipped(a: f64, tol: f64) -> &'static str {
    if a >= std::f64::consts::PI - tol {
        "flipped: "
    } else {
        ""
    }
}

fn word(inside: bool) -> &'static str {
    if inside { "inside" } else { "outside" }
}
