//! The query trait every geometry crate implements, and the transformed-shape wrapper.

use crate::{Aabb, Crossing, Crossings, Hit, Interval, Ray, SurfaceHit, Transform, next_up};
use glam::Vec3A;

/// Most crossings one [`Intersect::crossings`] call may leave in its output list. A ray
/// that crosses a solid's boundary more often than this gets
/// [`CrossingsError::TooMany`] rather than a list cut short: a truncated list would turn
/// the inside of a CSG result into the outside beyond the cut, a wrong image.
pub const MAX_CROSSINGS: usize = 1024;

/// Why [`Intersect::crossings`] could not report the complete list.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum CrossingsError {
    /// The ray crosses the boundary more than `limit` ([`MAX_CROSSINGS`]) times in range.
    #[error(
        "the ray crosses the surface more than {limit} times; the crossing list would be incomplete"
    )]
    TooMany {
        /// The limit that was reached.
        limit: usize,
    },
}

impl CrossingsError {
    /// The error for a list that would grow past [`MAX_CROSSINGS`].
    pub const TOO_MANY: Self = Self::TooMany {
        limit: MAX_CROSSINGS,
    };

    /// `Ok` while `len` crossings fit under [`MAX_CROSSINGS`], the error otherwise.
    #[inline]
    pub const fn check(len: usize) -> Result<(), Self> {
        if len > MAX_CROSSINGS {
            Err(Self::TOO_MANY)
        } else {
            Ok(())
        }
    }
}

/// Ray queries on a shape, in the shape's own (local) space.
///
/// Implement three methods: [`bounds`](Intersect::bounds), the cheap closest-hit test
/// [`intersect`](Intersect::intersect) and the surface record [`surface`](Intersect::surface).
/// The rest is provided and may be overridden where a shape does better: the any-hit query
/// for shadow rays, every boundary crossing along a ray for CSG, and the inside test of
/// closed solids.
///
/// # Contract
/// - `intersect` returns the hit with the smallest `t` inside the closed `range`, or `None`.
///   Invalid rays (NaN or infinite components, zero direction) and empty ranges miss.
/// - `t` is in units of `ray.dir`, which need not be unit length; scaling `dir` by `s`
///   divides `t` by `s` and changes nothing else.
/// - Normals follow [`SurfaceHit`]'s orientation rule: outward for closed shapes, along
///   the defining gradient for open ones, never flipped toward the ray. A ray starting on
///   the surface should start from [`SurfaceHit::spawn_origin`]; from there it does not
///   hit the same surface at `t ≈ 0`.
/// - Every hit point lies inside [`bounds`](Intersect::bounds).
pub trait Intersect {
    /// A box holding the whole shape ([`Aabb::INFINITE`] for unbounded shapes).
    fn bounds(&self) -> Aabb;

    /// The closest hit with `t` in `range`.
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit>;

    /// The full surface record of a hit that `intersect` returned for the same ray.
    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit;

    /// True when any hit lies in `range` (shadow rays). May stop at the first one found.
    #[inline]
    fn intersect_any(&self, ray: &Ray, range: Interval) -> bool {
        self.intersect(ray, range).is_some()
    }

    /// The closest hit and its surface record.
    #[inline]
    fn intersect_surface(&self, ray: &Ray, range: Interval) -> Option<SurfaceHit> {
        self.intersect(ray, range).map(|h| self.surface(ray, &h))
    }

    /// True for closed solids, whose inside is well defined: only they may take part in CSG.
    #[inline]
    fn is_closed(&self) -> bool {
        false
    }

    /// True when `p` lies inside the solid. Meaningful only where
    /// [`is_closed`](Intersect::is_closed) holds; open surfaces have no inside.
    #[inline]
    fn contains(&self, _p: Vec3A) -> bool {
        false
    }

    /// Appends every boundary crossing in `range` to `out`, sorted by `t`.
    ///
    /// The list is complete or the call fails: when `out` would hold more than
    /// [`MAX_CROSSINGS`] crossings the call returns [`CrossingsError::TooMany`] (what it
    /// appended so far is then meaningless). Invalid rays and empty ranges append nothing.
    ///
    /// The default walks the closest hits one after another and classifies each by the
    /// sign of `dot(d, normal)`; solids with a closed form (two roots of a quadric) override it.
    fn crossings(
        &self,
        ray: &Ray,
        range: Interval,
        out: &mut Crossings,
    ) -> Result<(), CrossingsError> {
        let mut range = range;
        while let Some(hit) = self.intersect(ray, range) {
            CrossingsError::check(out.len() + 1)?;
            let entering = self.surface(ray, &hit).normal.dot(ray.dir) < 0.0;
            out.push(Crossing { hit, entering });
            range.min = next_up(hit.t);
        }
        Ok(())
    }

    /// How many parts a hit's [`Hit::part`] can name: 1 for a leaf shape, the sum over its
    /// children for a composite (see [`Hit`] for the numbering rule).
    #[inline]
    fn parts(&self) -> u32 {
        1
    }

    /// This shape placed in the world by `transform` (local → world).
    #[inline]
    fn transformed(self, transform: Transform) -> Transformed<Self>
    where
        Self: Sized,
    {
        Transformed {
            shape: self,
            transform,
        }
    }
}

/// A shape placed by an affine transform. Rays go to local space without renormalising the
/// direction, so `t` is the same in both spaces; surface records come back to world space
/// with their error bounds grown by the transform's rounding.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transformed<S> {
    /// The shape in its local frame.
    pub shape: S,
    /// Local → world.
    pub transform: Transform,
}

impl<S: Intersect> Intersect for Transformed<S> {
    #[inline]
    fn bounds(&self) -> Aabb {
        self.transform.aabb(&self.shape.bounds())
    }

    #[inline]
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        self.shape
            .intersect(&self.transform.inverse_ray(ray), range)
    }

    #[inline]
    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        let local = self.transform.inverse_ray(ray);
        self.shape.surface(&local, hit).transformed(&self.transform)
    }

    #[inline]
    fn intersect_any(&self, ray: &Ray, range: Interval) -> bool {
        self.shape
            .intersect_any(&self.transform.inverse_ray(ray), range)
    }

    #[inline]
    fn is_closed(&self) -> bool {
        self.shape.is_closed()
    }

    #[inline]
    fn contains(&self, p: Vec3A) -> bool {
        self.shape.contains(self.transform.inverse().point(p))
    }

    #[inline]
    fn crossings(
        &self,
        ray: &Ray,
        range: Interval,
        out: &mut Crossings,
    ) -> Result<(), CrossingsError> {
        self.shape
            .crossings(&self.transform.inverse_ray(ray), range, out)
    }

    #[inline]
    fn parts(&self) -> u32 {
        self.shape.parts()
    }
}

macro_rules! forward_intersect {
    ($(impl[$($g:tt)*] for $ty:ty;)*) => {$(
        impl<$($g)*> Intersect for $ty {
            #[inline]
            fn bounds(&self) -> Aabb { (**self).bounds() }
            #[inline]
            fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> { (**self).intersect(ray, range) }
            #[inline]
            fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit { (**self).surface(ray, hit) }
            #[inline]
            fn intersect_any(&self, ray: &Ray, range: Interval) -> bool { (**self).intersect_any(ray, range) }
            #[inline]
            fn is_closed(&self) -> bool { (**self).is_closed() }
            #[inline]
            fn contains(&self, p: Vec3A) -> bool { (**self).contains(p) }
            #[inline]
            fn crossings(&self, ray: &Ray, range: Interval, out: &mut Crossings) -> Result<(), CrossingsError> {
                (**self).crossings(ray, range, out)
            }
            #[inline]
            fn parts(&self) -> u32 { (**self).parts() }
        }
    )*};
}
forward_intersect!(
    impl[T: Intersect + ?Sized] for &T;
    impl[T: Intersect + ?Sized] for Box<T>;
    impl[T: Intersect + ?Sized] for std::sync::Arc<T>;
    impl[] for Solid;
);

/// A shape of any kind, boxed and shareable between threads: what a composite of mixed
/// kinds holds. `Csg<Solid>` (raycast-csg) combines a box, a ball and a cylinder; a renderer
/// holds it as it holds any other shape (it is `Send + Sync`), and a scene's objects of
/// kinds it does not store by value (CSG trees, fluids) are `Solid`s. Every [`Intersect`]
/// method forwards to the boxed shape, so a `Solid` answers exactly as the shape does.
///
/// ```
/// use raycast_core::{Aabb, Hit, Intersect, Interval, NO_PRIM, Ray, Solid, SurfaceHit};
/// use raycast_core::glam::{Vec2, Vec3A};
///
/// struct Slab; // z in [0, 1]
/// impl Intersect for Slab {
///     fn bounds(&self) -> Aabb { Aabb::new(Vec3A::new(-1.0, -1.0, 0.0), Vec3A::ONE) }
///     fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
///         self.bounds().intersect_ray(ray, range).map(|i| Hit::at(i.min))
///     }
///     fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
///         let p = ray.at(hit.t);
///         SurfaceHit { t: hit.t, p, p_error: Vec3A::ZERO, normal: -Vec3A::Z,
///                      shading_normal: -Vec3A::Z, uv: Vec2::ZERO, prim: NO_PRIM, part: 0 }
///     }
/// }
///
/// let shapes = vec![Solid::new(Slab), Solid::new(Slab)];
/// let ray = Ray::new(Vec3A::new(0.0, 0.0, -2.0), Vec3A::Z);
/// assert_eq!(shapes[0].intersect(&ray, Interval::POSITIVE).map(|h| h.t), Some(2.0));
/// ```
pub struct Solid(Box<dyn Intersect + Send + Sync>);

impl Solid {
    /// `shape`, boxed.
    #[must_use]
    pub fn new(shape: impl Intersect + Send + Sync + 'static) -> Self {
        Self(Box::new(shape))
    }
}

impl std::fmt::Debug for Solid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Solid")
            .field("bounds", &self.0.bounds())
            .field("parts", &self.0.parts())
            .field("closed", &self.0.is_closed())
            .finish()
    }
}

impl std::ops::Deref for Solid {
    type Target = dyn Intersect + Send + Sync;

    fn deref(&self) -> &Self::Target {
        &*self.0
    }
}

/// Implements [`Intersect`] for an enum whose every variant holds an `Intersect` value,
/// every method forwarded to the variant: `$dispatch!(self, s => expr)` is the enum's own
/// `match`, evaluating `expr` with `s` bound to the variant's value. One macro, so the
/// enums of shapes (`raycast_shapes::Analytic`, the scene's compiled objects) cannot
/// forget a method the trait gains.
///
/// The per-ray methods (`intersect`, `intersect_any`, `surface`) are `#[inline]`; a third
/// argument, `#[inline(always)]`, puts that on them instead, for an enum queried inside a
/// BVH walk, whose dispatch the inliner would otherwise leave out of line there (a call
/// per object the walk reaches).
#[macro_export]
macro_rules! intersect_by_dispatch {
    ($ty:ty, $dispatch:ident) => {
        $crate::intersect_by_dispatch!($ty, $dispatch, #[inline]);
    };
    ($ty:ty, $dispatch:ident, #[$hot:meta]) => {
        impl $crate::Intersect for $ty {
            #[inline]
            fn bounds(&self) -> $crate::Aabb {
                $dispatch!(self, s => s.bounds())
            }
            #[$hot]
            fn intersect(
                &self,
                ray: &$crate::Ray,
                range: $crate::Interval,
            ) -> Option<$crate::Hit> {
                $dispatch!(self, s => s.intersect(ray, range))
            }
            #[$hot]
            fn surface(&self, ray: &$crate::Ray, hit: &$crate::Hit) -> $crate::SurfaceHit {
                $dispatch!(self, s => s.surface(ray, hit))
            }
            #[$hot]
            fn intersect_any(&self, ray: &$crate::Ray, range: $crate::Interval) -> bool {
                $dispatch!(self, s => s.intersect_any(ray, range))
            }
            #[inline]
            fn is_closed(&self) -> bool {
                $dispatch!(self, s => s.is_closed())
            }
            #[inline]
            fn contains(&self, p: $crate::glam::Vec3A) -> bool {
                $dispatch!(self, s => s.contains(p))
            }
            #[inline]
            fn crossings(
                &self,
                ray: &$crate::Ray,
                range: $crate::Interval,
                out: &mut $crate::Crossings,
            ) -> Result<(), $crate::CrossingsError> {
                $dispatch!(self, s => s.crossings(ray, range, out))
            }
            #[inline]
            fn parts(&self) -> u32 {
                $dispatch!(self, s => s.parts())
            }
        }
    };
}
