//! Hit records, in the two stages of pbrt-v4: a cheap [`Hit`] from the intersection test
//! (enough for shadow rays and closest-hit selection), then a full [`SurfaceHit`] built only
//! for the hit that is kept.

use crate::{Interval, Ray, Transform, offset_ray_origin};
use glam::{Vec2, Vec3A};
use smallvec::SmallVec;

/// `prim` of shapes that have no sub-primitives (analytic shapes); shown as `-1` in AOVs.
pub const NO_PRIM: u32 = u32::MAX;

/// The first stage of a hit: the ray parameter and the few numbers a shape needs to finish
/// the surface record later.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Ray parameter, in units of the ray's (possibly unnormalised) direction.
    pub t: f32,
    /// Shape-defined parameters: barycentrics `(b1, b2)` for triangles, `(u, v)` of the
    /// parametrisation for analytic and parametric shapes.
    pub uv: Vec2,
    /// Primitive index within the shape in the user's original order (triangle index
    /// within a mesh), or [`NO_PRIM`].
    pub prim: u32,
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
        }
    }

    /// A hit at `t` with parameters `uv`.
    #[inline]
    #[must_use]
    pub const fn with_uv(t: f32, uv: Vec2) -> Self {
        Self {
            t,
            uv,
            prim: NO_PRIM,
        }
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
    /// Primitive index, as in [`Hit::prim`].
    pub prim: u32,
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
