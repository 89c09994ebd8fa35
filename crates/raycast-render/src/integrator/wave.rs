//! The path tracer of `path.rs` over a wave of paths at once (Laine, Karras and Aila 2013,
//! *Megakernels considered harmful: wavefront path tracing on GPUs*): the camera rays'
//! closest hits in one loop, then per bounce the vertex work of every live path
//! ([`path::shade`]), all their shadow rays, all their next closest hits, and Russian
//! roulette ([`path::advance`]), each stage a tight loop over the live paths' records.
//! Each path keeps its own sampler and goes through the same functions with the same
//! numbers in the same order as when traced alone, so its radiance is bit-identical to
//! [`super::path::radiance`]'s.

use super::path::{self, PathState, Setup, Shadow};
use crate::{AovSample, ObjectId, RayStats, Sampler, SceneGeometry, World};
use glam::Vec3;
use raycast_core::{Interval, Ray, SurfaceHit};

/// The paths of one wave, in structure-of-arrays form: camera rays and samplers in, first
/// hits and radiance out, and the per-bounce records between. Its buffers are kept from
/// wave to wave.
#[derive(Default)]
pub(crate) struct Wave {
    rays: Vec<Ray>,
    samplers: Vec<Sampler>,
    /// Whether to record the camera rays' first-hit AOVs.
    aovs: bool,
    aov: Vec<AovSample>,
    l: Vec<Vec3>,
    states: Vec<PathState>,
    hits: Vec<Option<(SurfaceHit, ObjectId)>>,
    /// The live paths, by index.
    live: Vec<u32>,
    /// The paths whose new ray is being traced.
    going: Vec<u32>,
    /// The shadow rays of this bounce, with their path and its throughput at the vertex.
    shadows: Vec<(u32, Shadow, Vec3)>,
}

impl Wave {
    /// An empty wave with room for `n` paths, recording first-hit AOVs when `aovs`.
    pub(crate) fn with_capacity(n: usize, aovs: bool) -> Self {
        Self {
            rays: Vec::with_capacity(n),
            samplers: Vec::with_capacity(n),
            aovs,
            ..Self::default()
        }
    }

    /// The number of paths in the wave.
    pub(crate) fn len(&self) -> usize {
        self.rays.len()
    }

    /// Empties the wave (its buffers stay).
    pub(crate) fn clear(&mut self) {
        self.rays.clear();
        self.samplers.clear();
    }

    /// Adds a path along camera ray `ray` drawing from `sampler`.
    pub(crate) fn push(&mut self, ray: Ray, sampler: Sampler) {
        self.rays.push(ray);
        self.samplers.push(sampler);
    }

    /// The camera rays' first-hit records, in the order pushed (after
    /// [`World::radiance_wave`]; empty without AOVs).
    pub(crate) fn aovs(&self) -> &[AovSample] {
        &self.aov
    }

    /// Each path's radiance (after [`World::radiance_wave`]).
    pub(crate) fn radiance(&self) -> &[Vec3] {
        &self.l
    }
}

impl<G: SceneGeometry> World<G> {
    /// Traces every path of `wave` to its end: [`World::radiance`] of each camera ray with
    /// its sampler, the same numbers, run stage by stage over the wave. Every ray cast is
    /// counted in `stats`.
    #[inline(always)]
    pub(crate) fn radiance_wave(&self, wave: &mut Wave, stats: &mut RayStats) {
        let s = Setup::new(self);
        let n = wave.rays.len();
        stats.primary += n as u64;
        wave.hits.clear();
        wave.hits.extend(
            wave.rays
                .iter()
                .map(|r| self.geometry.closest(r, Interval::POSITIVE)),
        );
        wave.aov.clear();
        if wave.aovs {
            let first = wave.rays.iter().zip(&wave.hits);
            wave.aov
                .extend(first.map(|(r, h)| self.aov_of(r, h.as_ref())));
        }
        wave.states.clear();
        wave.states.extend(wave.rays.iter().map(PathState::new));
        wave.live.clear();
        wave.live.extend(0..n as u32);
        let Wave {
            samplers,
            states,
            hits,
            live,
            going,
            shadows,
            ..
        } = wave;
        while !live.is_empty() {
            going.clear();
            shadows.clear();
            for &k in live.iter() {
                let k_ = k as usize;
                let defer = |st: &mut PathState, sh: Shadow| shadows.push((k, sh, st.beta));
                let next = path::shade(
                    self,
                    &s,
                    &mut states[k_],
                    hits[k_].as_ref(),
                    &mut samplers[k_],
                    stats,
                    defer,
                );
                if next {
                    going.push(k);
                }
            }
            for (k, sh, beta) in shadows.iter() {
                if !self.geometry.occluded(&sh.ray, sh.range) {
                    sh.add_to(&mut states[*k as usize].l, *beta);
                }
            }
            for &k in going.iter() {
                let k = k as usize;
                hits[k] = self.geometry.closest(&states[k].ray, Interval::POSITIVE);
            }
            live.clear();
            for &k in going.iter() {
                let k_ = k as usize;
                if path::advance(&s, &mut states[k_], hits[k_].as_ref(), &mut samplers[k_]) {
                    live.push(k);
                }
            }
        }
        wave.l.clear();
        wave.l.extend(wave.states.iter().map(|st| st.l));
    }
}
