//! Helpers shared by the integration tests.

// Each test binary compiles this module on its own and uses only part of it.
#![allow(dead_code)]

use glam::DVec3;
use raycast_core::Aabb;

/// SplitMix64 (Steele et al. 2014): a tiny seeded generator, so every run draws the same
/// cases.
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `[-1, 1)`.
    pub fn sym(&mut self) -> f64 {
        2.0 * self.unit() - 1.0
    }

    /// A uniform unit direction (rejection from the cube).
    pub fn dir(&mut self) -> DVec3 {
        loop {
            let p = DVec3::new(self.unit(), self.unit(), self.unit()) * 2.0 - 1.0;
            let l = p.length_squared();
            if l > 1e-4 && l <= 1.0 {
                return p / l.sqrt();
            }
        }
    }

    /// A uniform point of `b`.
    pub fn in_box(&mut self, b: &Aabb) -> DVec3 {
        b.min.as_dvec3() + DVec3::new(self.unit(), self.unit(), self.unit()) * b.extent().as_dvec3()
    }
}
