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
use glam::{Vec3, Vec3A};
use raycast_core::{Frame, Interval, Ray, SurfaceHit, power_heuristic};

/// The BSDF sample that led to the current vertex.
#[derive(Clone, Copy)]
struct Prev {
    p: Vec3A,
    pdf: f32,
    delta: bool,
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

/// The estimate of the radiance along camera ray `ray` whose closest hit is `first`. Always
/// inlined: into the render loop, which is compiled once per instruction set.
#[inline(always)]
pub(super) fn radiance<G: SceneGeometry>(
    w: &World<G>,
    ray: &Ray,
    first: Option<(SurfaceHit, ObjectId)>,
    sampler: &mut Sampler,
    stats: &mut RayStats,
) -> Vec3 {
    let constant;
    let env: &Environment = match &w.environment {
        Some(e) => e,
        None => {
            constant = Environment::Constant(w.background);
            &constant
        }
    };
    let env_lit = !env.is_black();
    let n_lights = w.lights.len() + w.area_lights.len() + usize::from(env_lit);
    let select = if n_lights == 0 {
        0.0
    } else {
        1.0 / n_lights as f32
    };
    let mode = w.path.mode;
    let (max_depth, rr_depth) = (w.path.max_depth, w.path.rr_depth);

    let mut l = Vec3::ZERO;
    let mut beta = Vec3::ONE;
    let mut eta2 = 1.0f32;
    let mut ray = *ray;
    // The unit direction of `ray`: normalised once for the camera ray, then the sampled
    // directions, which are unit already (no root and division on the path's chain).
    let mut dir = ray.dir.normalize_or_zero();
    let mut hit = first;
    let mut prev: Option<Prev> = None;
    let mut depth = 0u32;
    loop {
        let Some((h, id)) = hit else {
            // Leaving the scene: the environment, weighed against sampling it.
            let d = dir;
            let le = env.radiance(d);
            if le != Vec3::ZERO {
                let wgt = match prev {
                    Some(p) if !p.delta && env_lit => {
                        weight_of(mode, false, || power_heuristic(p.pdf, select * env.pdf(d)))
                    }
                    _ => 1.0,
                };
                l += beta * le * wgt;
            }
            break;
        };
        let m = w.shading_material(id, &h);
        let m = &*m;
        let wo_world = -dir;

        // Emission seen along the path.
        let le = emitted(m, &h, wo_world);
        if le != Vec3::ZERO {
            let wgt = match (prev, w.area_light_of(id, h.prim)) {
                (Some(p), Some(light)) if !p.delta => weight_of(mode, false, || {
                    let pdf_light = select * light.shape.pdf_solid_angle(p.p, h.p, h.normal);
                    power_heuristic(p.pdf, pdf_light)
                }),
                _ => 1.0,
            };
            l += beta * le * wgt;
        }
        if depth.saturating_add(1) >= max_depth {
            break;
        }

        let frame = Frame::from_z(h.shading_normal);
        let wo = frame.to_local(wo_world);

        // Next-event estimation.
        if !m.is_delta() && n_lights > 0 && mode != PathMode::BsdfOnly {
            let u_light = sampler.next_1d();
            let u = sampler.next_2d();
            let k = ((u_light * n_lights as f32) as usize).min(n_lights - 1);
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
            let term = if k < w.lights.len() {
                w.lights[k].incident(&h).map_or(Vec3::ZERO, |inc| {
                    let s = (inc.wi, inc.li, 1.0, true);
                    light_term(w, &v, s, &inc.shadow, inc.range, stats)
                })
            } else if k < w.lights.len() + w.area_lights.len() {
                let light = &w.area_lights[k - w.lights.len()];
                match light.shape.sample_solid_angle(h.p, u) {
                    Some(s) if s.pdf > 0.0 => {
                        let to = s.p - h.p;
                        let wi = to / to.length();
                        // The light leaves its point toward this one (a side that emits).
                        if light.emits_along(s.n, -wi) {
                            let (shadow, range) = h.spawn_ray_to(s.p);
                            let s = (wi, light.radiance, s.pdf, false);
                            light_term(w, &v, s, &shadow, range, stats)
                        } else {
                            Vec3::ZERO
                        }
                    }
                    _ => Vec3::ZERO,
                }
            } else {
                env.sample(u).map_or(Vec3::ZERO, |(wi, pdf)| {
                    let s = (wi, env.radiance(wi), pdf, false);
                    light_term(w, &v, s, &h.spawn_ray(wi), Interval::POSITIVE, stats)
                })
            };
            if term != Vec3::ZERO {
                l += beta * term;
            }
        }

        // The next direction from the BSDF.
        let u = sampler.next_2d();
        let uc = sampler.next_1d();
        let Some(bs) = m.sample(wo, u, uc) else {
            break;
        };
        let wi_world = frame.to_world(bs.wi);
        // A sampled direction on the wrong side of the geometric surface (possible with
        // shading normals) would leak through it; reflections must stay, refractions cross.
        let crosses = h.normal.dot(wi_world) * h.normal.dot(wo_world) < 0.0;
        if crosses != (bs.wi.z * wo.z < 0.0) {
            break;
        }
        beta *= bs.weight;
        eta2 *= bs.eta * bs.eta;
        prev = Some(Prev {
            p: h.p,
            pdf: bs.pdf,
            delta: bs.delta,
        });
        ray = h.spawn_ray(wi_world);
        dir = wi_world;
        stats.secondary += 1;
        hit = w.geometry.closest(&ray, Interval::POSITIVE);
        // Beer–Lambert along a segment inside glass (it leaves through a back face).
        if let (Material::Glass { absorption, .. }, Some((h2, _))) = (&m, &hit)
            && *absorption != Vec3::ZERO
            && h2.normal.dot(ray.dir) > 0.0
        {
            beta *= (-*absorption * (h2.t * ray.dir.length())).exp();
        }
        depth += 1;

        // Russian roulette.
        let beta_max = beta.max_element();
        if !(beta_max > 0.0) {
            break;
        }
        if depth >= rr_depth {
            let q = (beta_max * eta2).min(0.95);
            if sampler.next_1d() >= q {
                break;
            }
            beta /= q;
        }
    }
    l
}

/// What light sampling needs to know of the vertex it runs at.
struct Vertex<'a> {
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

/// What one light sample adds at vertex `v` (before the path throughput): radiance `li`
/// arriving along unit `wi` with density `pdf` per solid angle (`delta`: a point, spot or
/// directional light, density 1), times the BSDF, the cosine and the MIS weight, when the
/// shadow ray `shadow` is free within `range`.
#[inline(always)]
fn light_term<G: SceneGeometry>(
    w: &World<G>,
    v: &Vertex<'_>,
    (wi_world, li, pdf, delta): (Vec3A, Vec3, f32, bool),
    shadow: &Ray,
    range: Interval,
    stats: &mut RayStats,
) -> Vec3 {
    let wi = v.frame.to_local(wi_world);
    // Light must arrive on the side of the geometric surface that the shading frame says:
    // the viewer's side for reflection, the other for transmission (rough glass), as the
    // sampled directions are held to below; a direction the two frames disagree on would
    // leak through the surface.
    let geometric = v.normal.dot(wi_world) * v.normal.dot(v.wo_world);
    let consistent = geometric != 0.0 && (geometric > 0.0) == (wi.z * v.wo.z > 0.0);
    let f = v.m.eval(v.wo, wi) * wi.z.abs();
    if !(consistent && f != Vec3::ZERO && li != Vec3::ZERO) {
        return Vec3::ZERO;
    }
    let wgt = if delta {
        1.0
    } else {
        weight_of(v.mode, true, || {
            power_heuristic(v.select * pdf, v.m.pdf(v.wo, wi))
        })
    };
    if !(wgt > 0.0) {
        return Vec3::ZERO;
    }
    stats.shadow += 1;
    if w.geometry.occluded(shadow, range) {
        Vec3::ZERO
    } else {
        f * li * (wgt / (v.select * pdf))
    }
}
