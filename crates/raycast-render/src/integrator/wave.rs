//! The path tracer of `path.rs` over a wave of paths at once (Laine, Karras and Aila 2013,
//! *Megakernels considered harmful: wavefront path tracing on GPUs*): the camera rays'
//! closest hits in one loop, then per bounce the vertex work of every live path
//! ([`path::shade`]), all their shadow rays, all their next closest hits, and Russian
//! roulette ([`path::advance`]), each stage a tight loop over the live paths' records.
//! Each path keeps its own sampler and goes through the same functions with the same
//! numbers in the same order as when traced alone, so its radiance is bit-identical to
//! [`super::path::radiance`]'s. The vertices on Lambert surfaces (the commonest kind) and
//! on mirrors and smooth glass run [`LANES`] paths at a time with their arithmetic in
//! lanes ([`lambert_lanes`], [`delta_lanes`]), written with `raycast_core::lanes` in the
//! same operations as the one-path code, so the bits stay the same; the other materials
//! take the one-path code ([`path::shade_at`]).

use super::path::{self, PathState, Prev, Setup, Shadow};
use crate::material::{fresnel_dielectrics, refracts};
use crate::{AovSample, Material, ObjectId, PathMode, RayStats, Sampler, SceneGeometry, World};
use glam::{Vec3, Vec3A};
use raycast_core::lanes::{Lanes, Mask, V3};
use raycast_core::{
    Frames, Interval, Ray, SurfaceHit, cosine_hemispheres, offset_ray_origins, power_heuristics,
};
use std::f32::consts::FRAC_1_PI;

/// Paths the Lambert stage carries at once: eight f32 lanes fill an AVX2 register.
const LANES: usize = 8;

/// A path at a Lambert vertex, queued for [`lambert_lanes`]: its index, its albedo (the
/// texel applied) and whether the back side reflects.
type LambertVertex = (u32, Vec3, bool);

/// A path at a mirror or smooth-glass vertex, queued for [`delta_lanes`]: its index, the
/// glass's index of refraction (0 for a mirror), and the mirror's reflectance or the
/// glass's absorption coefficient.
type DeltaVertex = (u32, f32, Vec3);

/// A path's closest hit and the object hit (`None`: it leaves the scene).
type NextHit = Option<(SurfaceHit, ObjectId)>;

/// A shadow ray of a bounce, with its path and the path's throughput at the vertex.
type Deferred = (u32, Shadow, Vec3);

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
    hits: Vec<NextHit>,
    /// The live paths, by index.
    live: Vec<u32>,
    /// The paths whose new ray is being traced.
    going: Vec<u32>,
    /// The shadow rays of this bounce, with their path and its throughput at the vertex.
    shadows: Vec<Deferred>,
    /// The paths at Lambert vertices this bounce, for [`lambert_lanes`].
    lambert: Vec<LambertVertex>,
    /// The paths at mirror and smooth-glass vertices this bounce, for [`delta_lanes`].
    delta: Vec<DeltaVertex>,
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
            lambert,
            delta,
            ..
        } = wave;
        while !live.is_empty() {
            going.clear();
            shadows.clear();
            lambert.clear();
            delta.clear();
            for &k in live.iter() {
                let k_ = k as usize;
                let defer = |st: &mut PathState, sh: Shadow| shadows.push((k, sh, st.beta));
                let st = &mut states[k_];
                let Some((h, id)) = &hits[k_] else {
                    path::shade(self, &s, st, None, &mut samplers[k_], stats, defer);
                    continue;
                };
                let m = self.shading_material(*id, h);
                // These kinds emit nothing: a path at its last vertex ends there.
                let last = st.depth.saturating_add(1) >= s.max_depth;
                match *m {
                    Material::Lambert {
                        albedo, two_sided, ..
                    } => {
                        if !last {
                            lambert.push((k, albedo, two_sided));
                        }
                        continue;
                    }
                    Material::Mirror { reflectance } => {
                        if !last {
                            delta.push((k, 0.0, reflectance));
                        }
                        continue;
                    }
                    Material::Glass { ior, absorption } => {
                        if !last {
                            delta.push((k, ior, absorption));
                        }
                        continue;
                    }
                    _ => {}
                }
                let sampler = &mut samplers[k_];
                if path::shade_at(self, &s, st, (h, *id), &m, sampler, stats, defer) {
                    going.push(k);
                }
            }
            for group in lambert.chunks(LANES) {
                let out = (&mut *shadows, &mut *going, &mut *stats);
                lambert_lanes(self, &s, group, (states, hits, samplers), out);
            }
            for group in delta.chunks(LANES) {
                delta_lanes(group, (states, hits, samplers), (&mut *going, &mut *stats));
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

/// [`path::shade_at`] for up to [`LANES`] paths at Lambert vertices (`group`): light
/// selection and the light's sample per path, the rest in lanes — the shading frame, the
/// light term with its MIS weight, the cosine-weighted direction, the geometric-side test
/// and the ray-origin offset. Each path draws the same numbers and gets the same results
/// as `shade_at` gives it alone. The shadow rays go to `shadows`, the paths that go on to
/// `going`, the rays to `stats`.
#[inline(always)]
fn lambert_lanes<G: SceneGeometry>(
    w: &World<G>,
    s: &Setup<'_>,
    group: &[LambertVertex],
    (states, hits, samplers): (&mut [PathState], &[NextHit], &mut [Sampler]),
    (shadows, going, stats): (&mut Vec<Deferred>, &mut Vec<u32>, &mut RayStats),
) {
    type L = Lanes<LANES>;
    let zero = V3::<LANES>::splat(Vec3A::ZERO);
    let Vertices {
        p,
        p_error,
        n,
        ns,
        dir,
    } = Vertices::gather(group.iter().map(|v| v.0), hits, states);
    let (mut albedo, mut two_sided) = (zero, Mask::splat(false));
    for (j, &(_, a, ts)) in group.iter().enumerate() {
        albedo.set(j, a.into());
        two_sided.set(j, ts);
    }
    let frame = Frames::from_z(ns);
    let wo_world = -dir;
    let wo = frame.to_local(wo_world);
    let n_wo = n.dot(wo_world);

    // Light selection and sampling, path by path; then the BSDF's numbers.
    let nee = s.n_lights > 0 && s.mode != PathMode::BsdfOnly;
    let (mut wi_world, mut li, mut pdf_light) = (zero, zero, L::splat(1.0));
    let (mut delta, mut lit) = (Mask::splat(false), Mask::splat(false));
    let mut rays = [None; LANES];
    let (mut ux, mut uy) = (L::splat(0.0), L::splat(0.0));
    for (j, &(k, ..)) in group.iter().enumerate() {
        let sampler = &mut samplers[k as usize];
        if nee && let Some((h, _)) = &hits[k as usize] {
            let u_light = sampler.next_1d();
            let u = sampler.next_2d();
            if let Some(ls) = path::sample_light(w, s, h, u_light, u, path::KeepSample) {
                wi_world.set(j, ls.wi);
                li.set(j, ls.li.into());
                pdf_light.0[j] = ls.pdf;
                delta.set(j, ls.delta);
                lit.set(j, ls.li != Vec3::ZERO);
                rays[j] = Some((ls.shadow, ls.range));
            }
        }
        let u = sampler.next_2d();
        // The lobe's number, which a Lambert surface does not use.
        let _ = sampler.next_1d();
        (ux.0[j], uy.0[j]) = (u.x, u.y);
    }

    if nee {
        // `path::light_term` with Lambert's `eval` and `pdf`, in lanes.
        let wi = frame.to_local(wi_world);
        let geometric = n.dot(wi_world) * n_wo;
        let consistent = geometric.ne(0.0) & !(geometric.gt(0.0) ^ (wi.z * wo.z).gt(0.0));
        let blocks = (wo.z * wi.z).le(0.0) | (wo.z.lt(0.0) & !two_sided);
        let f = V3::select(blocks, zero, albedo.scale(L::splat(FRAC_1_PI))).scale(wi.z.abs());
        let f_nonzero = f.x.ne(0.0) | f.y.ne(0.0) | f.z.ne(0.0);
        let pdf_bsdf = L::select(blocks, L::splat(0.0), wi.z * wo.z.signum() * FRAC_1_PI);
        let density = s.select * pdf_light;
        let wgt = match s.mode {
            PathMode::Mis => L::select(delta, L::splat(1.0), power_heuristics(density, pdf_bsdf)),
            _ => L::splat(1.0),
        };
        let adds = lit & consistent & f_nonzero & wgt.gt(0.0);
        let scale = wgt / density;
        for (j, &(k, ..)) in group.iter().enumerate() {
            if adds.get(j)
                && let Some((ray, range)) = rays[j]
            {
                stats.shadow += 1;
                let sh = Shadow {
                    ray,
                    range,
                    f: f.get(j).into(),
                    li: li.get(j).into(),
                    scale: scale.0[j],
                };
                shadows.push((k, sh, states[k as usize].beta));
            }
        }
    }

    // Lambert's `sample` and the side test of `shade_at`, in lanes.
    let up = cosine_hemispheres(ux, uy);
    let pdf = up.z * FRAC_1_PI;
    let wi = V3::new(up.x, up.y, up.z * wo.z.signum());
    let wi_world = frame.to_world(wi);
    let crosses = (n.dot(wi_world) * n_wo).lt(0.0);
    let faces = wo.z.ne(0.0) & !(wo.z.lt(0.0) & !two_sided);
    let go = faces & pdf.gt(0.0) & !(crosses ^ (wi.z * wo.z).lt(0.0));
    let origin = offset_ray_origins(p, p_error, n, wi_world);
    for (j, &(k, a, _)) in group.iter().enumerate() {
        if !go.get(j) {
            continue;
        }
        let st = &mut states[k as usize];
        st.beta *= a;
        st.absorption = Vec3::ZERO;
        let prev = (p.get(j), pdf.0[j], false);
        go_on(st, prev, Ray::new(origin.get(j), wi_world.get(j)));
        stats.secondary += 1;
        going.push(k);
    }
}

/// [`path::shade_at`] for up to [`LANES`] paths at mirror and smooth-glass vertices
/// (`group`), in lanes: no light sampling (their lobes are deltas), the Fresnel choice
/// between reflection and refraction, the side test and the ray-origin offset. Each path
/// draws the same numbers and gets the same results as `shade_at` gives it alone. The
/// paths that go on go to `going`, their rays to `stats`.
#[inline(always)]
fn delta_lanes(
    group: &[DeltaVertex],
    (states, hits, samplers): (&mut [PathState], &[NextHit], &mut [Sampler]),
    (going, stats): (&mut Vec<u32>, &mut RayStats),
) {
    type L = Lanes<LANES>;
    let Vertices {
        p,
        p_error,
        n,
        ns,
        dir,
    } = Vertices::gather(group.iter().map(|v| v.0), hits, states);
    let (mut ior, mut uc) = (L::splat(1.0), L::splat(0.0));
    let mut glass = Mask::splat(false);
    for (j, &(k, eta, _)) in group.iter().enumerate() {
        let sampler = &mut samplers[k as usize];
        // The direction's numbers, which a delta lobe does not use, then the lobe's.
        let _ = sampler.next_2d();
        uc.0[j] = sampler.next_1d();
        glass.set(j, eta > 0.0);
        ior.0[j] = if eta > 0.0 { eta } else { 1.0 };
    }
    let frame = Frames::from_z(ns);
    let wo_world = -dir;
    let wo = frame.to_local(wo_world);

    // `Material::sample` of a mirror and of smooth glass, in lanes.
    let mirrored = V3::new(-wo.x, -wo.y, wo.z);
    let f = fresnel_dielectrics(wo.z, ior);
    let reflects = !glass | uc.lt(f);
    let up = wo.z.gt(0.0);
    let etap = L::select(up, ior, 1.0 / ior);
    let normal = V3::new(L::splat(0.0), L::splat(0.0), wo.z.signum());
    let (refracted, exists) = refracts(wo, normal, etap);
    let wi = V3::select(reflects, mirrored, refracted);
    let pdf = L::select(glass, L::select(reflects, f, 1.0 - f), L::splat(1.0));
    let eta = L::select(reflects, L::splat(1.0), etap);
    let weight = L::select(reflects, L::splat(1.0), 1.0 / (etap * etap));

    // The side test of `shade_at`.
    let wi_world = frame.to_world(wi);
    let crosses = (n.dot(wi_world) * n.dot(wo_world)).lt(0.0);
    let sampled = wo.z.ne(0.0) & (reflects | exists);
    let go = sampled & !(crosses ^ (wi.z * wo.z).lt(0.0));
    let origin = offset_ray_origins(p, p_error, n, wi_world);
    for (j, &(k, eta_k, colour)) in group.iter().enumerate() {
        if !go.get(j) {
            continue;
        }
        let st = &mut states[k as usize];
        if eta_k > 0.0 {
            st.beta *= Vec3::splat(weight.0[j]);
            st.eta2 *= eta.0[j] * eta.0[j];
            st.absorption = colour;
        } else {
            st.beta *= colour;
            st.absorption = Vec3::ZERO;
        }
        let prev = (p.get(j), pdf.0[j], true);
        go_on(st, prev, Ray::new(origin.get(j), wi_world.get(j)));
        stats.secondary += 1;
        going.push(k);
    }
}

/// The vertex records of up to [`LANES`] paths as rows of lanes: the hit point, its error
/// bound, the geometric and shading normals, and the unit direction the path arrived along.
struct Vertices {
    p: V3<LANES>,
    p_error: V3<LANES>,
    n: V3<LANES>,
    ns: V3<LANES>,
    dir: V3<LANES>,
}

impl Vertices {
    /// The records of the paths `ks` (lane `j` the `j`-th), from their hits and states.
    #[inline(always)]
    fn gather(ks: impl Iterator<Item = u32>, hits: &[NextHit], states: &[PathState]) -> Self {
        let zero = V3::<LANES>::splat(Vec3A::ZERO);
        let mut v = Self {
            p: zero,
            p_error: zero,
            n: zero,
            ns: zero,
            dir: zero,
        };
        for (j, k) in ks.enumerate() {
            if let Some((h, _)) = &hits[k as usize] {
                v.p.set(j, h.p);
                v.p_error.set(j, h.p_error);
                v.n.set(j, h.normal);
                v.ns.set(j, h.shading_normal);
            }
            v.dir.set(j, states[k as usize].dir);
        }
        v
    }
}

/// Path `st` leaves its vertex along `ray` (a unit direction), its BSDF sample
/// `(point, pdf, delta)` kept for the MIS weights at the next vertex.
#[inline(always)]
fn go_on(st: &mut PathState, (p, pdf, delta): (Vec3A, f32, bool), ray: Ray) {
    st.prev = Some(Prev { p, pdf, delta });
    st.dir = ray.dir;
    st.ray = ray;
}
