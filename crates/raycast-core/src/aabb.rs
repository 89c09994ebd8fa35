//! Axis-aligned bounding boxes and the robust ray/slab test.
//!
//! The slab test follows Williams et al. 2005 with the robustness fix of Ize 2013
//! ("Robust BVH Ray Traversal"): each slab's far bound is multiplied by `1 + 2γ(3)`, which
//! covers the three roundings in `(max - o)·(1/d)` for both the near and the far bound, so a
//! ray that truly touches a box is never reported as a miss. Zero direction components are
//! exact: `1/±0 = ±inf` gives the whole line inside the slab or nothing, and the `0·inf = NaN`
//! of an origin lying exactly on a slab plane is neutral in the comparisons (the slab keeps
//! the ray), so no clamping of `1/d` is ever needed.

use crate::{Interval, Ray, gamma};
use glam::Vec3A;

/// An axis-aligned box `[min, max]`. Empty when any `min > max` (see [`Aabb::EMPTY`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Lower corner.
    pub min: Vec3A,
    /// Upper corner.
    pub max: Vec3A,
}

/// The far-bound widening of Ize 2013.
const FAR_SCALE: f32 = 1.0 + 2.0 * gamma(3);

impl Aabb {
    /// The empty box: the identity of [`Aabb::union`].
    pub const EMPTY: Self = Self::new(Vec3A::INFINITY, Vec3A::NEG_INFINITY);
    /// The box that holds all of space (planes and other unbounded shapes).
    pub const INFINITE: Self = Self::new(Vec3A::NEG_INFINITY, Vec3A::INFINITY);

    /// The box `[min, max]`.
    #[inline]
    #[must_use]
    pub const fn new(min: Vec3A, max: Vec3A) -> Self {
        Self { min, max }
    }

    /// The smallest box that holds all `points` (empty for none).
    #[must_use]
    pub fn from_points(points: impl IntoIterator<Item = Vec3A>) -> Self {
        points.into_iter().fold(Self::EMPTY, Self::grow)
    }

    /// True when the box holds no point.
    #[inline]
    #[must_use]
    pub fn is_empty(&self) -> bool {
        !self.min.cmple(self.max).all()
    }

    /// True when both corners are finite.
    #[inline]
    #[must_use]
    pub fn is_finite(&self) -> bool {
        self.min.is_finite() && self.max.is_finite()
    }

    /// The box grown to hold `p`.
    #[inline]
    #[must_use]
    pub fn grow(self, p: Vec3A) -> Self {
        Self::new(self.min.min(p), self.max.max(p))
    }

    /// The smallest box holding both.
    #[inline]
    #[must_use]
    pub fn union(self, other: Self) -> Self {
        Self::new(self.min.min(other.min), self.max.max(other.max))
    }

    /// The overlap of both (possibly empty).
    #[inline]
    #[must_use]
    pub fn intersection(self, other: Self) -> Self {
        Self::new(self.min.max(other.min), self.max.min(other.max))
    }

    /// The box widened by `margin` on every side.
    #[inline]
    #[must_use]
    pub fn expand(self, margin: Vec3A) -> Self {
        Self::new(self.min - margin, self.max + margin)
    }

    /// Centre point.
    #[inline]
    #[must_use]
    pub fn center(&self) -> Vec3A {
        0.5 * (self.min + self.max)
    }

    /// `max - min`.
    #[inline]
    #[must_use]
    pub fn extent(&self) -> Vec3A {
        self.max - self.min
    }

    /// Surface area (0 for an empty box).
    #[inline]
    #[must_use]
    pub fn surface_area(&self) -> f32 {
        if self.is_empty() {
            return 0.0;
        }
        let e = self.extent();
        2.0 * (e.x * e.y + e.y * e.z + e.z * e.x)
    }

    /// True when `p` lies in the closed box.
    #[inline]
    #[must_use]
    pub fn contains(&self, p: Vec3A) -> bool {
        self.min.cmple(p).all() && p.cmple(self.max).all()
    }

    /// True when the two closed boxes share a point.
    #[inline]
    #[must_use]
    pub fn overlaps(&self, other: &Self) -> bool {
        !self.intersection(*other).is_empty()
    }

    /// The 8 corners, index bit `k` choosing max on axis `k`.
    #[must_use]
    pub fn corners(&self) -> [Vec3A; 8] {
        std::array::from_fn(|i| {
            Vec3A::new(
                if i & 1 == 0 { self.min.x } else { self.max.x },
                if i & 2 == 0 { self.min.y } else { self.max.y },
                if i & 4 == 0 { self.min.z } else { self.max.z },
            )
        })
    }

    /// The part of `range` where `ray` is inside the box, or `None` when it misses.
    /// Conservative: never misses a box the exact ray touches. Invalid rays (NaN or
    /// infinite origin or direction) miss.
    #[inline]
    #[must_use]
    pub fn intersect_ray(&self, ray: &Ray, range: Interval) -> Option<Interval> {
        if !(ray.origin.is_finite() && ray.dir.is_finite()) {
            return None;
        }
        self.intersect_inv(ray.origin, ray.inv_dir(), range)
    }

    /// [`Aabb::intersect_ray`] with `1/d` precomputed (what BVH traversal calls per node).
    /// The caller guarantees a finite origin.
    #[inline]
    #[must_use]
    pub fn intersect_inv(
        &self,
        origin: Vec3A,
        inv_dir: Vec3A,
        range: Interval,
    ) -> Option<Interval> {
        let (mut t0, mut t1) = (range.min, range.max);
        if !(t0 <= t1) {
            return None;
        }
        for axis in 0..3 {
            let (lo, hi) = (self.min[axis], self.max[axis]);
            (t0, t1) = clip_slab((t0, t1), lo, hi, origin[axis], inv_dir[axis]);
            if t0 > t1 {
                return None;
            }
        }
        Some(Interval::new(t0, t1))
    }
}

/// One slab of the robust slab test: `(t0, t1)` narrowed to where the ray's coordinate
/// `o + t/inv` lies between the planes `lo ≤ hi`. The near and far planes are picked by the
/// sign bit of `inv` (Williams et al. 2005), so `1/-0 = -inf` orders them like any negative
/// direction; the far bound is widened by `1 + 2γ(3)` for the rounding of both (Ize 2013);
/// a NaN bound (`0·inf`: the origin on a slab plane with the direction parallel to it,
/// inside the slab) leaves the interval as it was. An empty result has `t0 > t1`.
#[inline(always)]
#[must_use]
pub fn clip_slab((t0, t1): (f32, f32), lo: f32, hi: f32, o: f32, inv: f32) -> (f32, f32) {
    let (near, far) = if inv.is_sign_negative() {
        (hi, lo)
    } else {
        (lo, hi)
    };
    let near = (near - o) * inv;
    let far = (far - o) * inv * FAR_SCALE;
    (
        if near > t0 { near } else { t0 },
        if far < t1 { far } else { t1 },
    )
}

impl Default for Aabb {
    fn default() -> Self {
        Self::EMPTY
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit() -> Aabb {
        Aabb::new(Vec3A::ZERO, Vec3A::ONE)
    }

    #[test]
    fn slab_basic_hit_and_miss() {
        let b = unit();
        let r = Ray::new(Vec3A::new(-1.0, 0.5, 0.5), Vec3A::X);
        let i = b.intersect_ray(&r, Interval::POSITIVE).unwrap();
        assert!((i.min - 1.0).abs() < 1e-6 && (i.max - 2.0).abs() < 1e-6);
        let miss = Ray::new(Vec3A::new(-1.0, 1.5, 0.5), Vec3A::X);
        assert!(b.intersect_ray(&miss, Interval::POSITIVE).is_none());
        // Behind the origin: outside the requested range.
        assert!(
            b.intersect_ray(
                &Ray::new(Vec3A::new(3.0, 0.5, 0.5), Vec3A::X),
                Interval::POSITIVE
            )
            .is_none()
        );
    }

    #[test]
    fn zero_direction_components_are_exact() {
        let b = unit();
        // Parallel to x and y slabs, inside them.
        let r = Ray::new(Vec3A::new(0.5, 0.5, -2.0), Vec3A::Z);
        assert!(b.intersect_ray(&r, Interval::POSITIVE).is_some());
        // Parallel but outside the x slab: miss, no matter the sign of zero.
        for dx in [0.0, -0.0] {
            let r = Ray::new(Vec3A::new(1.5, 0.5, -2.0), Vec3A::new(dx, 0.0, 1.0));
            assert!(b.intersect_ray(&r, Interval::POSITIVE).is_none());
        }
        // Origin exactly on a slab plane with zero direction component (0·inf = NaN): kept.
        for x in [0.0, 1.0] {
            let r = Ray::new(Vec3A::new(x, 0.5, -2.0), Vec3A::new(-0.0, 0.0, 1.0));
            let i = b.intersect_ray(&r, Interval::POSITIVE).unwrap();
            assert!((i.min - 2.0).abs() < 1e-6 && (i.max - 3.0).abs() < 1e-5);
        }
        // Tiny (denormal) direction components are not clamped away.
        let r = Ray::new(
            Vec3A::new(-1.0, 0.5, 0.5),
            Vec3A::new(f32::from_bits(100), f32::from_bits(100), 0.0),
        );
        let i = b.intersect_ray(&r, Interval::POSITIVE).unwrap();
        assert!(i.min > 1e38);
    }

    #[test]
    fn origin_inside_gives_zero_near() {
        let b = unit();
        let r = Ray::new(Vec3A::splat(0.5), Vec3A::new(1.0, -2.0, 0.25));
        let i = b.intersect_ray(&r, Interval::POSITIVE).unwrap();
        assert_eq!(i.min, 0.0);
        assert!((i.max - 0.25).abs() < 1e-6);
    }

    #[test]
    fn grazing_an_edge_or_a_face_is_a_hit() {
        let b = unit();
        // Along the top face, in its plane.
        let r = Ray::new(Vec3A::new(-1.0, 1.0, 0.5), Vec3A::X);
        assert!(b.intersect_ray(&r, Interval::POSITIVE).is_some());
        // Through the corner (1,1,1) diagonally.
        let r = Ray::new(Vec3A::new(2.0, 2.0, 2.0), Vec3A::new(-1.0, -1.0, -1.0));
        assert!(b.intersect_ray(&r, Interval::POSITIVE).is_some());
        // Far away box: the widened far bound keeps thin-box hits.
        let far = Aabb::new(Vec3A::new(1e7, 0.0, 0.0), Vec3A::new(1e7, 1.0, 1.0));
        let r = Ray::new(Vec3A::new(0.0, 0.5, 0.5), Vec3A::X);
        assert!(far.intersect_ray(&r, Interval::POSITIVE).is_some());
    }

    #[test]
    fn invalid_rays_miss() {
        let b = unit();
        assert!(
            b.intersect_ray(&Ray::new(Vec3A::NAN, Vec3A::X), Interval::POSITIVE)
                .is_none()
        );
        assert!(
            b.intersect_ray(&Ray::new(Vec3A::ZERO, Vec3A::NAN), Interval::POSITIVE)
                .is_none()
        );
        assert!(
            b.intersect_ray(
                &Ray::new(Vec3A::ZERO, Vec3A::X),
                Interval::new(f32::NAN, 1.0)
            )
            .is_none()
        );
    }

    #[test]
    fn infinite_and_empty_boxes() {
        let r = Ray::new(Vec3A::new(3.0, -2.0, 1e30), Vec3A::new(0.0, 1.0, 0.0));
        assert!(
            Aabb::INFINITE
                .intersect_ray(&r, Interval::POSITIVE)
                .is_some()
        );
        assert!(Aabb::EMPTY.intersect_ray(&r, Interval::POSITIVE).is_none());
        assert!(Aabb::EMPTY.is_empty() && !unit().is_empty());
        let maxbox = Aabb::new(Vec3A::splat(-f32::MAX), Vec3A::splat(f32::MAX));
        assert!(maxbox.intersect_ray(&r, Interval::POSITIVE).is_some());
    }

    #[test]
    fn set_operations() {
        let b = Aabb::from_points([Vec3A::ZERO, Vec3A::new(1.0, 2.0, 3.0)]);
        assert_eq!(b.extent(), Vec3A::new(1.0, 2.0, 3.0));
        assert_eq!(b.surface_area(), 22.0);
        assert!(b.contains(Vec3A::new(1.0, 1.0, 1.0)) && !b.contains(Vec3A::splat(-0.1)));
        assert_eq!(Aabb::EMPTY.union(b), b);
        assert!(b.overlaps(&unit()));
        assert!(!b.overlaps(&Aabb::new(Vec3A::splat(5.0), Vec3A::splat(6.0))));
        assert_eq!(b.corners()[7], b.max);
    }
}
