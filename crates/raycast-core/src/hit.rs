//! Hit records, in the two stages of pbrt-v4: a cheap [`Hit`] from the intersection test
//! (enough for shadow rays and closest-hit selection), then a full [`SurfaceHit`] built only
//! for the hit that is kept.

use crate::{Interval, Ray, Transform, offset_ray_origin};
use glam::{Vec2, Vec3A};
use smallvec::SmallVec;

/// `prim` of shapes that have no sub-primitives (analytic shapes); shown as `-1` in AOVs.
pub const NO_PRIM: u32 = u32::MAX;

/// Shape-private data a hit carries from [`Intersect::intersect`](crate::Intersect::intersect)
/// to [`Intersect::surface`](crate::Intersect::surface): only the shape that made the hit
/// reads or writes it, and every wrapper and composite passes it through untouched.
///
/// The fields have a conventional use, so the shapes of this workspace share helpers, but a
/// shape of one's own may store anything in them:
/// - `tag`: which piece of a shape was hit (a cuboid's face, a cylinder's side or cap);
/// - `t_lo`: the low part of an f64 root, `t_f64 ≈ t + t_lo` (double-f32), so the surface
///   record rebuilds the root the test found rather than its f32 rounding;
/// - `value`: one more number (an implicit surface's root bracket width, say).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HitData {
    /// Which piece of the shape was hit.
    pub tag: u32,
    /// Low part of the f64 ray parameter: `t + t_lo` is the root the test found.
    pub t_lo: f32,
    /// One more shape-defined value.
    pub value: f32,
}

/// The first stage of a hit: the ray parameter and the few numbers a shape needs to finish
/// the surface record later.
///
/// # Who owns which field
/// - `t`, `uv` and `prim` are set by the leaf shape that was hit and mean what its docs say.
/// - `data` is the leaf shape's private scratch ([`HitData`]).
/// - `part` is owned by composites (instance sets, CSG trees, groups): it names the part of
///   the composite that produced the hit, so `surface` can be forwarded to it. A composite
///   with children `c₀, c₁, …` gives child `k` the part range
///   `offset_k .. offset_k + c_k.parts()`, where `offset_k` is the sum of the
///   [`parts`](crate::Intersect::parts) of the children before it, and rewrites a child's
///   hit to `part = offset_k + child_hit.part`. To forward, it finds `k` from `part` and
///   hands the child its hit with `part − offset_k`. The rule nests to any depth: a leaf has
///   one part (`part == 0`), and every composite numbers its parts densely from 0.
#[derive(Clone, Copy, PartialEq)]
pub struct Hit {
    /// Ray parameter, in units of the ray's (possibly unnormalised) direction.
    pub t: f32,
    /// Shape-defined parameters: barycentrics `(b1, b2)` for triangles, `(u, v)` of the
    /// parametrisation for parametric shapes, zero where a shape has none to report early.
    pub uv: Vec2,
    /// Primitive index within the leaf shape in the user's original order (triangle index
    /// within a mesh), or [`NO_PRIM`].
    pub prim: u32,
    /// Part of a composite that produced the hit (see the type docs); 0 for a leaf.
    pub part: u32,
    /// The leaf shape's private data ([`HitData`]).
    pub data: HitData,
}

impl std::fmt::Debug for Hit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Hit")
            .field("t", &self.t)
            .field("uv", &self.uv)
            .field("prim", &(self.prim != NO_PRIM).then_some(self.prim))
            .field("part", &self.part)
            .field("data", &self.data)
            .finish()
    }
}

impl Hit {
    /// A hit at `t` with no parameters and no primitive.
    #[inline]
    #[must_use]
    pub const fn at(t: f32) -> Self {
        Self {
            t,
            uv: Vec2::ZERO,
            prim: NO_PRIM,
            part: 0,
            data: HitData {
                tag: 0,
                t_lo: 0.0,
                value: 0.0,
            },
        }
    }

    /// A hit at `t` with parameters `uv`.
    #[inline]
    #[must_use]
    pub const fn with_uv(t: f32, uv: Vec2) -> Self {
        Self { uv, ..Self::at(t) }
    }

    /// A hit at `t` on primitive `prim` with parameters `uv` (triangles: barycentrics).
    #[inline]
    #[must_use]
    pub const fn on_prim(t: f32, uv: Vec2, prim: u32) -> Self {
        Self {
            uv,
            prim,
            ..Self::at(t)
        }
    }

    /// A hit at the f64 root `t`, stored as `t` (rounded) plus `data.t_lo` (the rest), on
    /// piece `tag` of the shape. [`Hit::t_f64`] gives the root back.
    #[inline]
    #[must_use]
    pub fn at_f64(t: f64, tag: u32) -> Self {
        let t32 = t as f32;
        let mut hit = Self::at(t32);
        hit.data.tag = tag;
        hit.data.t_lo = (t - f64::from(t32)) as f32;
        hit
    }

    /// The f64 root of a hit made by [`Hit::at_f64`]: `t + data.t_lo`.
    #[inline]
    #[must_use]
    pub fn t_f64(&self) -> f64 {
        f64::from(self.t) + f64::from(self.data.t_lo)
    }

    /// This hit as a composite reports it for a child whose parts start at `offset`.
    #[inline]
    #[must_use]
    pub const fn in_part(self, offset: u32) -> Self {
        Self {
            part: offset + self.part,
            ..self
        }
    }
}

/// The part ranges of a composite's children (see [`Hit`]): child `k` owns parts
/// `offsets[k] .. offsets[k + 1]`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct PartTable {
    offsets: Vec<u32>,
}

impl PartTable {
    /// The table for children with these part counts, or `None` when the total does not fit
    /// in a `u32`.
    #[must_use]
    pub fn new(parts: impl IntoIterator<Item = u32>) -> Option<Self> {
        let mut offsets = vec![0u32];
        let mut total = 0u32;
        for p in parts {
            total = total.checked_add(p)?;
            offsets.push(total);
        }
        Some(Self { offsets })
    }

    /// The first part of child `k`.
    #[inline]
    #[must_use]
    pub fn offset(&self, k: usize) -> u32 {
        self.offsets[k]
    }

    /// Parts over all children: the composite's own [`parts`](crate::Intersect::parts).
    #[inline]
    #[must_use]
    pub fn total(&self) -> u32 {
        self.offsets.last().copied().unwrap_or(0)
    }

    /// The child that owns `part` and the hit to hand it (`part` made local), or `None`
    /// for a part no child owns.
    #[inline]
    #[must_use]
    pub fn locate(&self, hit: &Hit) -> Option<(usize, Hit)> {
        if hit.part >= self.total() {
            return None;
        }
        let k = self.offsets.partition_point(|&o| o <= hit.part) - 1;
        Some((
            k,
            Hit {
                part: hit.part - self.offsets[k],
                ..*hit
            },
        ))
    }
}

/// The second stage: everything shading and spawning secondary rays need.
///
/// `normal` is the unit geometric normal. For closed shapes it points out of the solid;
/// for open ones it follows the gradient of the shape's defining function (for triangles
/// `(p1 − p0) × (p2 − p0)`). It is never flipped toward the ray: a ray that starts outside
/// a closed shape sees `dot(d, normal) < 0` at its first hit, one that starts inside sees
/// `> 0`. Use [`SurfaceHit::facing`] to get a normal against the ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceHit {
    /// Ray parameter.
    pub t: f32,
    /// The hit point.
    pub p: Vec3A,
    /// Absolute error bound of `p`, per component: the true surface point lies in
    /// `[p - p_error, p + p_error]`.
    pub p_error: Vec3A,
    /// Unit geometric normal (see the type docs for its orientation).
    pub normal: Vec3A,
    /// Unit shading normal (interpolated for meshes; equal to `normal` elsewhere).
    pub shading_normal: Vec3A,
    /// Surface parameters (texture coordinates where the shape has them).
    pub uv: Vec2,
    /// Primitive index, as in [`Hit::prim`] (composites may report a global id; their
    /// docs say which).
    pub prim: u32,
    /// Part of a composite, as in [`Hit::part`].
    pub part: u32,
}

/// Shadow rays stop this fraction short of their target so they do not hit a surface the
/// target lies on (pbrt-v4's `ShadowEpsilon`).
pub const SHADOW_EPSILON: f32 = 1e-4;

impl SurfaceHit {
    /// The geometric normal turned to face against direction `d`.
    #[inline]
    #[must_use]
    pub fn facing(&self, d: Vec3A) -> Vec3A {
        if self.normal.dot(d) > 0.0 {
            -self.normal
        } else {
            self.normal
        }
    }

    /// The origin for a ray leaving this point along `w`, moved off the surface by its
    /// error bound (see [`offset_ray_origin`]).
    #[inline]
    #[must_use]
    pub fn spawn_origin(&self, w: Vec3A) -> Vec3A {
        offset_ray_origin(self.p, self.p_error, self.normal, w)
    }

    /// A secondary ray leaving this point along `dir` (reflection, refraction, sampling).
    #[inline]
    #[must_use]
    pub fn spawn_ray(&self, dir: Vec3A) -> Ray {
        Ray::new(self.spawn_origin(dir), dir)
    }

    /// A shadow ray toward `target` and the interval to test: `t = 1` is the target, the
    /// interval stops [`SHADOW_EPSILON`] short of it.
    #[inline]
    #[must_use]
    pub fn spawn_ray_to(&self, target: Vec3A) -> (Ray, Interval) {
        let o = self.spawn_origin(target - self.p);
        (
            Ray::new(o, target - o),
            Interval::new(0.0, 1.0 - SHADOW_EPSILON),
        )
    }

    /// The record moved from local to world space by `xf`: the point and its error bound by
    /// [`Transform::point_with_error`], normals by the inverse transpose. The error bound
    /// also covers the rounding of taking a spawned origin back to local space
    /// ([`Transform::inverse_point_error`]), so rays spawned from the world record never
    /// re-hit the local surface.
    #[must_use]
    pub fn transformed(&self, xf: &Transform) -> Self {
        let (p, p_error) = xf.point_with_error(self.p, self.p_error);
        let p_error = p_error + xf.inverse_point_error(p);
        Self {
            p,
            p_error,
            normal: xf.normal(self.normal).normalize_or(self.normal),
            shading_normal: xf
                .normal(self.shading_normal)
                .normalize_or(self.shading_normal),
            ..*self
        }
    }
}

/// One boundary crossing of a ray with a closed solid: the ray enters or leaves the inside.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crossing {
    /// The hit at the boundary (finish it with `surface` for the normal there).
    pub hit: Hit,
    /// True where the ray goes from outside to inside.
    pub entering: bool,
}

/// A list of crossings sorted by `t`, inline for the common case (no allocation per ray).
pub type Crossings = SmallVec<[Crossing; 8]>;
