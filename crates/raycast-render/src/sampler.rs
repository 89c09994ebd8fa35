//! Deterministic random streams for rendering. Each (pixel, sample) pair owns its own PCG32
//! stream (O'Neill 2014), seeded from the pixel's index in the full image, the sample's index
//! and the scene seed, so a sample's numbers depend on nothing else: the image is
//! bit-identical for any thread count, tile order, crop window or pass schedule.

use glam::Vec2;
use rand::RngCore;
use rand_pcg::Pcg32;
use raycast_core::mix64;

/// A per-pixel, per-sample stream of uniform numbers in `[0, 1)`.
#[derive(Clone, Debug)]
pub struct Sampler {
    rng: Pcg32,
}

impl Sampler {
    /// The stream of sample `sample` of pixel `pixel` (`j·W + i` in the full image, whatever
    /// window is rendered) under scene seed `seed`.
    #[inline]
    #[must_use]
    pub fn new(pixel: u64, sample: u32, seed: u64) -> Self {
        let state = mix64(pixel ^ mix64(seed ^ 0x9e37_79b9_7f4a_7c15));
        let stream = mix64(u64::from(sample) ^ mix64(seed.rotate_left(32)));
        Self {
            rng: Pcg32::new(state, stream),
        }
    }

    /// A uniform number in `[0, 1)`: the top 24 bits of the next output, so every value is
    /// an exact f32 below 1.
    #[inline]
    pub fn next_1d(&mut self) -> f32 {
        (self.rng.next_u32() >> 8) as f32 * (1.0 / 16_777_216.0)
    }

    /// Two uniform numbers in `[0, 1)²`.
    #[inline]
    pub fn next_2d(&mut self) -> Vec2 {
        let x = self.next_1d();
        Vec2::new(x, self.next_1d())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_are_reproducible_and_distinct() {
        let a: Vec<f32> = {
            let mut s = Sampler::new(17, 3, 9);
            (0..8).map(|_| s.next_1d()).collect()
        };
        let mut again = Sampler::new(17, 3, 9);
        assert!(a.iter().all(|&x| x == again.next_1d()));
        for (p, k, seed) in [(18, 3, 9), (17, 4, 9), (17, 3, 10)] {
            let mut o = Sampler::new(p, k, seed);
            assert!(a.iter().any(|&x| x != o.next_1d()), "{p} {k} {seed}");
        }
    }

    #[test]
    fn numbers_are_uniform_in_the_unit_interval() {
        // 16 bins, 64k draws over many streams: each bin within 5σ of its expected count.
        let mut bins = [0u32; 16];
        let n = 1 << 16;
        for p in 0..(n / 4) {
            let mut s = Sampler::new(p as u64, 0, 1);
            for _ in 0..4 {
                let x = s.next_1d();
                assert!((0.0..1.0).contains(&x));
                bins[(x * 16.0) as usize] += 1;
            }
        }
        let e = f64::from(n) / 16.0;
        let sigma = (e * (1.0 - 1.0 / 16.0)).sqrt();
        for b in bins {
            assert!((f64::from(b) - e).abs() < 5.0 * sigma, "{bins:?}");
        }
    }
}
