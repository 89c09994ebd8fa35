//! The one seeded generator of the workspace's tests, benches and examples: PCG64
//! (O'Neill 2014, through `rand_pcg`), so a seed draws the same cases on every run and
//! every machine. Helpers give the draws the geometry tests need (unit numbers, directions,
//! points in a box) in f64 and f32.

use glam::{DVec3, Vec3A};
use rand::{Rng as _, RngCore, SeedableRng};
use rand_pcg::Pcg64;
use raycast_core::Aabb;

/// A seeded PCG64 stream.
#[derive(Clone, Debug)]
pub struct Rng(Pcg64);

impl Rng {
    /// The stream of `seed`.
    #[must_use]
    pub fn new(seed: u64) -> Self {
        Self(Pcg64::seed_from_u64(seed))
    }

    /// 64 uniform bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0.next_u64()
    }

    /// 32 uniform bits.
    pub fn next_u32(&mut self) -> u32 {
        self.0.next_u32()
    }

    /// Uniform in `[0, 1)` (53 bits).
    pub fn unit(&mut self) -> f64 {
        self.0.random::<f64>()
    }

    /// Uniform in `[0, 1)` (24 bits).
    pub fn f32(&mut self) -> f32 {
        self.0.random::<f32>()
    }

    /// Uniform in `[-1, 1)`.
    pub fn sym(&mut self) -> f64 {
        2.0 * self.unit() - 1.0
    }

    /// Uniform in `[a, b)` in f32.
    pub fn range(&mut self, a: f32, b: f32) -> f32 {
        a + (b - a) * self.f32()
    }

    /// Uniform below `n` (`n > 0`).
    pub fn below(&mut self, n: usize) -> usize {
        self.0.random_range(0..n.max(1))
    }

    /// A uniform unit direction (rejection from the cube).
    pub fn dir(&mut self) -> DVec3 {
        loop {
            let p = DVec3::new(self.sym(), self.sym(), self.sym());
            let l = p.length_squared();
            if l > 1e-4 && l <= 1.0 {
                return p / l.sqrt();
            }
        }
    }

    /// [`Rng::dir`] in f32.
    pub fn dir_f32(&mut self) -> Vec3A {
        self.dir().as_vec3a().normalize()
    }

    /// A uniform point of `b`.
    pub fn in_box(&mut self, b: &Aabb) -> DVec3 {
        b.min.as_dvec3() + DVec3::new(self.unit(), self.unit(), self.unit()) * b.extent().as_dvec3()
    }
}

#[cfg(test)]
mod tests {
    use super::Rng;

    /// One seed, one stream; another seed, another; draws stay in their ranges.
    #[test]
    fn seeded_streams_repeat_and_stay_in_range() {
        let (mut a, mut b, mut c) = (Rng::new(7), Rng::new(7), Rng::new(8));
        let xs: Vec<u64> = (0..16).map(|_| a.next_u64()).collect();
        assert_eq!(xs, (0..16).map(|_| b.next_u64()).collect::<Vec<_>>());
        assert_ne!(xs, (0..16).map(|_| c.next_u64()).collect::<Vec<_>>());
        for _ in 0..1000 {
            assert!((0.0..1.0).contains(&a.unit()));
            assert!((-1.0..1.0).contains(&a.sym()));
            assert!(a.below(5) < 5);
            assert!((a.dir().length() - 1.0).abs() < 1e-12);
        }
    }
}
