//! Unidirectional path tracing of the rendering equation
//! `L(p, ω_o) = L_e + ∫ f(p, ω_i, ω_o) L(p, ω_i) |cos θ_i| dω_i` (Kajiya 1986; pbrt-v4
//! §13.4). At every vertex:
//! - emission seen along the path is added, weighted against light sampling by the power
//!   heuristic (Veach 1997 §9.2) with the density light sampling would have had;
//! - next-event estimation: one light chosen uniformly among the point/spot/directional
//!   lights, the area lights and the environment; a point on it by solid angle
//!   ([`raycast_core::SampleShape::sample_solid_angle`]); a shadow ray; weighted by the power
//!   heuristic against the BSDF's density (delta lights weigh 1);
//! - the next direction from the BSDF's own sampling;
//! - Russian roulette once `rr_depth` bounces are done, with survival probability
//!   `min(max(β)·η², 0.95)` (as Mitsuba 3's `path` does: `η` the product of relative indices
//!   crossed).
//!
//! Depth counts as Mitsuba 3 counts it: the camera ray's hit is depth 0; light sampling and
//! new rays at depth `d` need `d + 1 < max_depth`.

use super::emitted;
use crate::{Environment, Material, ObjectId, PathMode, RayStats, Sampler, SceneGeometry, World};
use glam::{Vec2, Vec3, Vec3A};
use raycast_core::{Frame, Interval, Ray, SurfaceHit, power_heuristic};

/// The BSDF sample that led to the current vertex.
#[derive(Clone, Copy)]
pub(super) struct Prev {
    pub(super) p: Vec3A,
    pub(super) pdf: f32,
    pub(super) delta: bool,
}

/// What a strategy's weight is under `mode`: `mis` the power-heuristic weight.
#[inline]
fn weight_of(mode: PathMode, nee: bool, mis: impl FnOnce() -> f32) -> f32 {
    match (mode, nee) {
        (PathMode::Mis, _) => mis(),
        (PathMode::NeeOnly, true) | (PathMode::BsdfOnly, false) => 1.0,
        (PathMode::NeeOnly, false) | (PathMode::BsdfOnly, true) => 0.0,
    }
}

/// What every path of a render reads of its world: the environment (the constant
/// background when there is none), how many lights light sampling chooses among and the
/// path settings.
pub(super) struct Setup<'a> {
    env: Option<&'a Environment>,
    constant: Environment,
    env_lit: bool,
    pub(super) n_lights: usize,
    /// The probability of choosing any one light.
    pub(super) select: f32,
    pub(super) mode: PathMode,
    pub(super) max_depth: u32,
    rr_depth: u32,
}

impl<'a> Setup<'a> {
    #[inline(always)]
    pub(super) fn new<G: SceneGeometry>(w: &'a World<G>) -> Self {
        let env = w.environment.as_ref();
        let constant = Environment::Constant(if env.is_some() {
            Vec3::ZERO
        } else {
            w.background
        });
        let env_lit = !env.unwrap_or(&constant).is_black();
        let n_lights = w.lights.len() + w.area_lights.len() + usize::from(env_lit);
        Self {
            env,
            constant,
            env_lit,
            n_lights,
            select: if n_lights == 0 {
                0.0
            } else {
                1.0 / n_lights as f32
            },
            mode: w.path.mode,
            max_depth: w.path.max_depth,
            rr_depth: w.path.rr_depth,
        }
    }

    #[inline(always)]
    fn env(&self) -> &Environment {
        self.env.unwrap_or(&self.constant)
    }
}

/// One path between its vertices: what it has gathered, its throughput and the ray it
/// follows.
#[derive(Clone, Copy)]
pub(super) struct PathState {
    /// The radiance gathered so far.
    pub(super) l: Vec3,
    /// The path throughput.
    pub(super) beta: Vec3,
    pub(super) eta2: f32,
    /// The ray to the next vertex.
    pub(super) ray: Ray,
    /// The unit direction of `ray`: normalised once for the camera ray, then the sampled
    /// directions, which are unit already (no root and division on the path's chain).
    pub(super) dir: Vec3A,
    pub(super) prev: Option<Prev>,
    pub(super) depth: u32,
    /// Beer–Lambert absorption inside the glass the ray leaves (zero elsewhere).
    pub(super) absorption: Vec3,
}

impl PathState {
    /// A path starting along camera ray `ray`.
    #[inline(always)]
    pub(super) fn new(ray: &Ray) -> Self {
        Self {
            l: Vec3::ZERO,
            beta: Vec3::ONE,
            eta2: 1.0,
            ray: *ray,
            dir: ray.dir.normalize_or_zero(),
            prev: None,
            depth: 0,
            absorption: Vec3::ZERO,
        }
    }
}

/// A shadow ray light sampling asks for: when `ray` is free within `range`, the light
/// sample adds `f · li · scale` (BSDF times cosine, incident radiance, MIS weight over
/// density) times the path throughput of its vertex to the path's radiance
/// ([`Shadow::add_to`]).
#[derive(Clone, Copy)]
pub(super) struct Shadow {
    pub(super) ray: Ray,
    pub(super) range: Interval,
    pub(super) f: Vec3,
    pub(super) li: Vec3,
    pub(super) scale: f32,
}

impl Shadow {
    /// Adds the sample to `l` under throughput `beta` (the ray found free). Computed only
    /// then, as light sampling alone would.
    #[inline(always)]
    pub(super) fn add_to(&self, l: &mut Vec3, beta: Vec3) {
        let term = self.f * self.li * self.scale;
        if term != Vec3::ZERO {
            *l += beta * term;
        }
    }
}

/// The estimate of the radiance along camera ray `ray` whose closest hit is `first`. Always
/// inlined: into the render loop, which is compiled once per instruction set. The vertex
/// work is [`shade`] and [`advance`], which the wavefront runs over many paths at once
/// (`wave.rs`): one path through them here gives the same numbers in the same order.
#[inline(always)]
pub(super) fn radiance<G: SceneGeometry>(
    w: &World<G>,
    ray: &Ray,
    first: Option<(SurfaceHit, ObjectId)>,
    sampler: &mut Sampler,
    stats: &mut RayStats,
) -> Vec3 {
    let s = Setup::new(w);
    let mut st = PathState::new(ray);
    let mut hit = first;
    loop {
        // The shadow ray is cast where light sampling asks for it.
        let cast = |st: &mut PathState, sh: Shadow| {
            if !w.geometry.occluded(&sh.ray, sh.range) {
                sh.add_to(&mut st.l, st.beta);
            }
        };
        if !shade(w, &s, &mut st, hit.as_ref(), sampler, stats, cast) {
            break;
        }
        hit = w.geometry.closest(&st.ray, Interval::POSITIVE);
        if !advance(&s, &mut st, hit.as_ref(), sampler) {
            break;
        }
    }
    st.l
}

/// The work at the vertex `hit` of path `st` (`None`: the path leaves the scene): emission
/// seen along the path, light sampling (its shadow ray goes to `cast`, which adds the
/// sample to `st.l` under the throughput `st.beta` has when `cast` is called, if the ray is
/// free, then or later, before the next vertex)
/// and the next direction from the BSDF (`st.ray` becomes the ray along it; it is counted
/// in `stats` as cast). False when the path ends here.
#[inline(always)]
pub(super) fn shade<G: SceneGeometry>(
    w: &World<G>,
    s: &Setup<'_>,
    st: &mut PathState,
    hit: Option<&(SurfaceHit, ObjectId)>,
    sampler: &mut Sampler,
    stats: &mut RayStats,
    cast: impl FnOnce(&mut PathState, Shadow),
) -> bool {
    let (mode, select) = (s.mode, s.select);
    let env = s.env();
    let Some((h, id)) = hit else {
        // Leaving the scene: the environment, weighed against sampling it.
        let d = st.dir;
        let le = env.radiance(d);
        if le != Vec3::ZERO {
            let wgt = match st.prev {
                Some(p) if !p.delta && s.env_lit => {
                    weight_of(mode, false, || power_heuristic(p.pdf, select * env.pdf(d)))
                }
                _ => 1.0,
            };
            st.l += st.beta * le * wgt;
        }
        return false;
    };
    let m = w.shading_material(*id, h);
    shade_at(w, s, st, (h, *id), &m, sampler, stats, cast)
}

/// [`shade`] at a hit `h` of object `id` whose shading material (textures applied) is `m`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn shade_at<G: SceneGeometry>(
    w: &World<G>,
    s: &Setup<'_>,
    st: &mut PathState,
    (h, id): (&SurfaceHit, ObjectId),
    m: &Material,
    sampler: &mut Sampler,
    stats: &mut RayStats,
    cast: impl FnOnce(&mut PathState, Shadow),
) -> bool {
    let (mode, n_lights, select) = (s.mode, s.n_lights, s.select);
    let wo_world = -st.dir;

    // Emission seen along the path.
    let le = emitted(m, h, wo_world);
    if le != Vec3::ZERO {
        let wgt = match (st.prev, w.area_light_of(id, h.prim)) {
            (Some(p), Some(light)) if !p.delta => weight_of(mode, false, || {
                let pdf_light = select * light.shape.pdf_solid_angle(p.p, h.p, h.normal);
                power_heuristic(p.pdf, pdf_light)
            }),
            _ => 1.0,
        };
        st.l += st.beta * le * wgt;
    }
    if st.depth.saturating_add(1) >= s.max_depth {
        return false;
    }

    let frame = Frame::from_z(h.shading_normal);
    let wo = frame.to_local(wo_world);

    // Next-event estimation.
    if !m.is_delta() && n_lights > 0 && mode != PathMode::BsdfOnly {
        let u_light = sampler.next_1d();
        let u = sampler.next_2d();
        let v = Vertex {
            m,
            frame,
            wo,
            wo_world,
            normal: h.normal,
            mode,
            select,
        };
        // Each light's sample is weighed where it is made, so no sample record passes
        // through memory between choosing and using it.
        let shadow = sample_light(w, s, h, u_light, u, &v);
        if let Some(sh) = shadow {
            stats.shadow += 1;
            cast(st, sh);
        }
    }

    // The next direction from the BSDF.
    let u = sampler.next_2d();
    let uc = sampler.next_1d();
    let Some(bs) = m.sample(wo, u, uc) else {
        return false;
    };
    let wi_world = frame.to_world(bs.wi);
    // A sampled direction on the wrong side of the geometric surface (possible with
    // shading normals) would leak through it; reflections must stay, refractions cross.
    let crosses = h.normal.dot(wi_world) * h.normal.dot(wo_world) < 0.0;
    if crosses != (bs.wi.z * wo.z < 0.0) {
        return false;
    }
    st.beta *= bs.weight;
    st.eta2 *= bs.eta * bs.eta;
    st.prev = Some(Prev {
        p: h.p,
        pdf: bs.pdf,
        delta: bs.delta,
    });
    st.absorption = match m {
        Material::Glass { absorption, .. } => *absorption,
        _ => Vec3::ZERO,
    };
    st.ray = h.spawn_ray(wi_world);
    st.dir = wi_world;
    stats.secondary += 1;
    true
}

/// The path `st` reaches its next vertex `hit` (`None`: it leaves the scene): absorption
/// along the segment inside glass, then Russian roulette. False when the path ends.
#[inline(always)]
pub(super) fn advance(
    s: &Setup<'_>,
    st: &mut PathState,
    hit: Option<&(SurfaceHit, ObjectId)>,
    sampler: &mut Sampler,
) -> bool {
    // Beer–Lambert along a segment inside glass (it leaves through a back face).
    if st.absorption != Vec3::ZERO
        && let Some((h2, _)) = hit
        && h2.normal.dot(st.ray.dir) > 0.0
    {
        st.beta *= (-st.absorption * (h2.t * st.ray.dir.length())).exp();
    }
    st.depth += 1;

    // Russian roulette.
    let beta_max = st.beta.max_element();
    if !(beta_max > 0.0) {
        return false;
    }
    if st.depth >= s.rr_depth {
        let q = (beta_max * st.eta2).min(0.95);
        if sampler.next_1d() >= q {
            return false;
        }
        st.beta /= q;
    }
    true
}

/// A light sample at a vertex: radiance `li` arriving along unit `wi` with density `pdf`
/// per solid angle (`delta`: a point, spot or directional light, density 1), if the shadow
/// ray `shadow` is free within `range`.
#[derive(Clone, Copy)]
pub(super) struct LightSample {
    pub(super) wi: Vec3A,
    pub(super) li: Vec3,
    pub(super) pdf: f32,
    pub(super) delta: bool,
    pub(super) shadow: Ray,
    pub(super) range: Interval,
}

/// What is made of a light sample where it is drawn: [`light_term`] at a [`Vertex`], or
/// the sample itself ([`KeepSample`]).
pub(super) trait OnSample {
    type Out;
    fn on(self, ls: LightSample) -> Option<Self::Out>;
}

impl OnSample for &Vertex<'_> {
    type Out = Shadow;
    #[inline(always)]
    fn on(self, ls: LightSample) -> Option<Shadow> {
        light_term(self, ls)
    }
}

/// The light sample kept as drawn.
pub(super) struct KeepSample;

impl OnSample for KeepSample {
    type Out = LightSample;
    #[inline(always)]
    fn on(self, ls: LightSample) -> Option<LightSample> {
        Some(ls)
    }
}

/// Light sampling at `h`: one light chosen uniformly by `u_light`, a point on it by `u`;
/// `then` of the sample, or `None` when the light gives none. `then` runs in each light
/// kind's branch, where its sample is made.
#[inline(always)]
pub(super) fn sample_light<G: SceneGeometry, T: OnSample>(
    w: &World<G>,
    s: &Setup<'_>,
    h: &SurfaceHit,
    u_light: f32,
    u: Vec2,
    then: T,
) -> Option<T::Out> {
    let n_lights = s.n_lights;
    let k = ((u_light * n_lights as f32) as usize).min(n_lights - 1);
    if k < w.lights.len() {
        w.lights[k].incident(h).and_then(|inc| {
            then.on(LightSample {
                wi: inc.wi,
                li: inc.li,
                pdf: 1.0,
                delta: true,
                shadow: inc.shadow,
                range: inc.range,
            })
        })
    } else if k < w.lights.len() + w.area_lights.len() {
        let light = &w.area_lights[k - w.lights.len()];
        match light.shape.sample_solid_angle(h.p, u) {
            Some(sample) if sample.pdf > 0.0 => {
                let to = sample.p - h.p;
                let wi = to / to.length();
                // The light leaves its point toward this one (a side that emits).
                if light.emits_along(sample.n, -wi) {
                    let (shadow, range) = h.spawn_ray_to(sample.p);
                    then.on(LightSample {
                        wi,
                        li: light.radiance,
                        pdf: sample.pdf,
                        delta: false,
                        shadow,
                        range,
                    })
                } else {
                    None
                }
            }
            _ => None,
        }
    } else {
        let env = s.env();
        env.sample(u).and_then(|(wi, pdf)| {
            then.on(LightSample {
                wi,
                li: env.radiance(wi),
                pdf,
                delta: false,
                shadow: h.spawn_ray(wi),
                range: Interval::POSITIVE,
            })
        })
    }
}

/// What light sampling needs to know of the vertex it runs at.
pub(super) struct Vertex<'a> {
    m: &'a Material,
    frame: Frame,
    /// Toward the viewer, local and world.
    wo: Vec3A,
    wo_world: Vec3A,
    /// The geometric normal.
    normal: Vec3A,
    mode: PathMode,
    /// The probability of choosing any one light.
    select: f32,
}

/// What light sample `ls` adds at vertex `v` (before the path throughput): the BSDF, the
/// cosine and the MIS weight times its radiance over its density, when its shadow ray is
/// free. `None` when it adds nothing whatever the shadow ray finds (no shadow ray is cast).
#[inline(always)]
fn light_term(v: &Vertex<'_>, ls: LightSample) -> Option<Shadow> {
    let LightSample {
        wi: wi_world,
        li,
        pdf,
        delta,
        shadow,
        range,
    } = ls;
    let wi = v.frame.to_local(wi_world);
    // Light must arrive on the side of the geometric surface that the shading frame says:
    // the viewer's side for reflection, the other for transmission (rough glass), as the
    // sampled directions are held to below; a direction the two frames disagree on would
    // leak through the surface.
    let geometric = v.normal.dot(wi_world) * v.normal.dot(v.wo_world);
    let consistent = geometric != 0.0 && (geometric > 0.0) == (wi.z * v.wo.z > 0.0);
    let f = v.m.eval(v.wo, wi) * wi.z.abs();
    if !(consistent && f != Vec3::ZERO && li != Vec3::ZERO) {
        return None;
    }
    let wgt = if delta {
        1.0
    } else {
        weight_of(v.mode, true, || {
            power_heuristic(v.select * pdf, v.m.pdf(v.wo, wi))
        })
    };
    if !(wgt > 0.0) {
        return None;
    }
    Some(Shadow {
        ray: shadow,
        range,
        f,
        li,
        scale: wgt / (v.select * pdf),
    })
}
