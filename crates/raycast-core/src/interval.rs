//! Closed parameter intervals `[min, max]` along a ray.

/// A closed interval `[min, max]` of ray parameters. Empty when `min > max` or either end is NaN.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interval {
    /// Lower end (inclusive).
    pub min: f32,
    /// Upper end (inclusive); may be `+inf`.
    pub max: f32,
}

impl Interval {
    /// The empty interval.
    pub const EMPTY: Self = Self::new(f32::INFINITY, f32::NEG_INFINITY);
    /// `[0, +inf]`: everything in front of the ray origin.
    pub const POSITIVE: Self = Self::new(0.0, f32::INFINITY);
    /// `[-inf, +inf]`: the whole line.
    pub const ALL: Self = Self::new(f32::NEG_INFINITY, f32::INFINITY);

    /// `[min, max]`.
    #[inline]
    #[must_use]
    pub const fn new(min: f32, max: f32) -> Self {
        Self { min, max }
    }

    /// `[0, max]`.
    #[inline]
    #[must_use]
    pub const fn up_to(max: f32) -> Self {
        Self::new(0.0, max)
    }

    /// True when no parameter lies in the interval (including NaN ends).
    #[inline]
    #[must_use]
    pub fn is_empty(&self) -> bool {
        !(self.min <= self.max)
    }

    /// True when `min ≤ t ≤ max` (false for NaN).
    #[inline]
    #[must_use]
    pub fn contains(&self, t: f32) -> bool {
        self.min <= t && t <= self.max
    }

    /// The overlap of two intervals.
    #[inline]
    #[must_use]
    pub fn intersect(&self, other: Self) -> Self {
        Self::new(self.min.max(other.min), self.max.min(other.max))
    }

    /// The same interval with a new upper end: how closest-hit searches shrink.
    #[inline]
    #[must_use]
    pub const fn with_max(self, max: f32) -> Self {
        Self::new(self.min, max)
    }

    /// The same interval with a new lower end.
    #[inline]
    #[must_use]
    pub const fn with_min(self, min: f32) -> Self {
        Self::new(min, self.max)
    }

    /// `max - min` (negative or NaN when empty).
    #[inline]
    #[must_use]
    pub fn length(&self) -> f32 {
        self.max - self.min
    }
}

impl Default for Interval {
    fn default() -> Self {
        Self::POSITIVE
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn contains_is_closed_and_rejects_nan() {
        let i = Interval::new(1.0, 2.0);
        assert!(i.contains(1.0) && i.contains(2.0) && i.contains(1.5));
        assert!(!i.contains(0.999) && !i.contains(f32::NAN));
        assert!(Interval::EMPTY.is_empty());
        assert!(Interval::new(f32::NAN, 1.0).is_empty());
        assert!(!Interval::POSITIVE.is_empty());
        assert!(Interval::POSITIVE.contains(f32::INFINITY));
    }

    #[test]
    fn intersect_overlaps() {
        let a = Interval::new(0.0, 5.0);
        assert_eq!(
            a.intersect(Interval::new(3.0, 9.0)),
            Interval::new(3.0, 5.0)
        );
        assert!(a.intersect(Interval::new(6.0, 9.0)).is_empty());
        assert_eq!(a.with_max(1.0).length(), 1.0);
    }
}
