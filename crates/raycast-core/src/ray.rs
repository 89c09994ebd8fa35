//! Rays `r(t) = o + t·d`.

use glam::Vec3A;

/// A ray `r(t) = origin + t·dir`. The direction need not be unit length: every query in
/// raycast reports `t` in units of `dir`, so a transformed ray keeps the same `t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Origin `o`.
    pub origin: Vec3A,
    /// Direction `d` (any non-zero length).
    pub dir: Vec3A,
}

impl Ray {
    /// A ray from `origin` along `dir`.
    #[inline]
    #[must_use]
    pub const fn new(origin: Vec3A, dir: Vec3A) -> Self {
        Self { origin, dir }
    }

    /// The point `o + t·d`.
    #[inline]
    #[must_use]
    pub fn at(&self, t: f32) -> Vec3A {
        self.origin + t * self.dir
    }

    /// True when the origin and direction are finite and the direction is not zero.
    /// Queries on invalid rays report a miss.
    #[inline]
    #[must_use]
    pub fn is_valid(&self) -> bool {
        self.origin.is_finite() && self.dir.is_finite() && self.dir != Vec3A::ZERO
    }

    /// The same ray with a unit direction, or `None` when the direction cannot be normalised.
    #[inline]
    #[must_use]
    pub fn try_normalize(&self) -> Option<Self> {
        self.dir
            .try_normalize()
            .map(|dir| Self::new(self.origin, dir))
    }

    /// `1/d` per component, `±inf` for zero components (the sign of the zero is kept).
    #[inline]
    #[must_use]
    pub fn inv_dir(&self) -> Vec3A {
        self.dir.recip()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn at_and_validity() {
        let r = Ray::new(Vec3A::ONE, Vec3A::X * 2.0);
        assert_eq!(r.at(1.5), Vec3A::new(4.0, 1.0, 1.0));
        assert!(r.is_valid());
        assert!(!Ray::new(Vec3A::ONE, Vec3A::ZERO).is_valid());
        assert!(!Ray::new(Vec3A::NAN, Vec3A::X).is_valid());
        assert!(!Ray::new(Vec3A::ZERO, Vec3A::new(f32::INFINITY, 0.0, 0.0)).is_valid());
        assert_eq!(r.try_normalize().unwrap().dir, Vec3A::X);
        let inv = Ray::new(Vec3A::ZERO, Vec3A::new(-0.0, 0.0, 4.0)).inv_dir();
        assert_eq!(inv, Vec3A::new(f32::NEG_INFINITY, f32::INFINITY, 0.25));
    }
}
