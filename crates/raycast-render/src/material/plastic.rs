//! Plastics: a diffuse base under a dielectric coating of relative index `η`, as Mitsuba 3's
//! `plastic` and `roughplastic` model them (`src/bsdfs/plastic.cpp`, `roughplastic.cpp`; the
//! formulas below are theirs, the code is this crate's).
//!
//! [`Plastic`] (smooth coating): a delta reflection of weight `F(cos θ_o)·s` plus the
//! diffuse base seen through the coating,
//! `f_d = ρ/(1 − F_dr)·(1/π)·(1/η²)·(1 − F(cos θ_o))·(1 − F(cos θ_i))`, where `F_dr` is
//! the coating's internal diffuse Fresnel reflectance (light the base sends up that the
//! coating sends back down, summed over bounces), Mitsuba's fit
//! [`fresnel_diffuse_reflectance`]`(1/η)`; `nonlinear` uses `ρ·F_dr` instead of `F_dr`
//! (each bounce off the base tints again, so colours saturate). The specular lobe is
//! chosen with probability `F·w_s / (F·w_s + (1 − F)(1 − w_s))`,
//! `w_s = mean(s) / (mean(ρ) + mean(s))`.
//!
//! [`RoughPlastic`] (microfacet coating, GGX or Beckmann): the rough dielectric reflection
//! `f_s = F(ω_o·ω_h)·D·G2·s / (4 cos θ_o cos θ_i)` plus the base
//! `f_d = ρ/(1 − R_int)·(1/π)·(1/η²)·T(cos θ_o)·T(cos θ_i)`, where `T(μ)` is the rough
//! coating's transmittance at incidence `μ` and `R_int` its internal hemispherical
//! reflectance, both integrated numerically from the microfacet model once per material as
//! Mitsuba's `eval_transmittance` and `eval_reflectance` do (visible normals, Fresnel and
//! the masking `G1` of the outgoing direction; `R_int = 2∫ R(μ) μ dμ` of the reflectance
//! seen from inside, index `1/η`), `T` tabulated at 32 evenly spaced `μ` and interpolated
//! linearly (Mitsuba keeps 64). The specular lobe is chosen with probability
//! `(1 − T)·w_s / ((1 − T)·w_s + T·(1 − w_s))`. This crate's `G2` is height-correlated
//! (see `microfacet`), Mitsuba's the product `G1·G1`: the two differ only where both
//! directions are far from the normal.
//!
//! Both are one-sided in Mitsuba; here `two_sided` (default true in scene files) decides.
//! `w_s` takes `ρ` as shaded (a texture's texel), where Mitsuba takes the texture's mean:
//! the same expectation, other noise.

use super::microfacet::Microfacet;
use super::{MaterialError, fresnel_dielectric, reflect, refract};
use glam::{Vec2, Vec3, Vec3A};
use std::f32::consts::FRAC_1_PI;

/// Mitsuba 3's fit of the diffuse Fresnel reflectance `∫ F(μ, η) 2μ dμ` of an interface of
/// relative index `eta` (`include/mitsuba/render/fresnel.h`, `fresnel_diffuse_reflectance`):
/// Egan and Hilgeman (1973) for `η < 1`, d'Eon and Irving (2011) otherwise.
#[inline]
#[must_use]
pub fn fresnel_diffuse_reflectance(eta: f32) -> f32 {
    let inv = 1.0 / eta;
    if eta < 1.0 {
        0.0636 * inv + eta * (eta * -1.4399 + 0.7099) + 0.6681
    } else {
        let c = [0.919_317, -3.4793, 6.753_35, -7.809_89, 4.985_54, -1.368_81];
        c.iter().rev().fold(0.0, |acc, &c| acc * inv + c)
    }
}

/// The probability of the specular lobe given the share `spec` the coating reflects
/// (`F` or `1 − T`) and the weight `w_s`.
#[inline]
fn specular_probability(spec: f32, ws: f32) -> f32 {
    let (s, d) = (spec * ws, (1.0 - spec) * (1.0 - ws));
    if s + d > 0.0 { s / (s + d) } else { 0.0 }
}

/// `w_s = mean(s) / (mean(ρ) + mean(s))` (0 when both are black).
#[inline]
fn specular_weight(diffuse: Vec3, specular: Vec3) -> f32 {
    let (d, s) = (diffuse.element_sum() / 3.0, specular.element_sum() / 3.0);
    if d + s > 0.0 { s / (d + s) } else { 0.0 }
}

/// What both plastics share: the base, the coating's index and multiplier.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coating {
    /// The base's albedo `ρ` (each channel in `[0, 1]`).
    pub diffuse: Vec3,
    /// Index into [`crate::World::textures`] whose texel multiplies `diffuse`.
    pub texture: Option<u32>,
    /// The coating's reflection multiplier `s` (Mitsuba's `specular_reflectance`).
    pub specular: Vec3,
    /// The coating's index over the outside's.
    pub ior: f32,
    /// Mitsuba's `nonlinear`: internal bounces tint by `ρ` each.
    pub nonlinear: bool,
    /// False: the back side (`ω_o` below the shading surface) reflects nothing.
    pub two_sided: bool,
}

impl Coating {
    /// A coating of index `ior > 0` over `diffuse`, multiplier `specular` (colours in
    /// `[0, 1]`).
    pub fn new(
        diffuse: Vec3,
        specular: Vec3,
        ior: f32,
        nonlinear: bool,
        two_sided: bool,
    ) -> Result<Self, MaterialError> {
        Ok(Self {
            diffuse: super::unit_colour(diffuse, "diffuse")?,
            texture: None,
            specular: super::unit_colour(specular, "specular")?,
            ior: super::positive(ior, "ior")?,
            nonlinear,
            two_sided,
        })
    }

    /// The coating over the base `diffuse × texel` (clamped to 1), its texture looked up.
    #[inline]
    #[must_use]
    pub fn textured(&self, texel: Vec3) -> Self {
        Self {
            diffuse: (self.diffuse * texel).min(Vec3::ONE),
            texture: None,
            ..*self
        }
    }

    /// `ρ/(1 − r)` (`ρ/(1 − ρ r)` when nonlinear) for internal reflectance `r`, over `πη²`.
    #[inline]
    fn base(&self, r: f32) -> Vec3 {
        let rho = self.diffuse;
        let denom = if self.nonlinear {
            Vec3::ONE - rho * r
        } else {
            Vec3::splat(1.0 - r)
        };
        rho / denom * (FRAC_1_PI / (self.ior * self.ior))
    }
}

/// Mitsuba 3's `plastic`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plastic {
    /// Base and coating.
    pub coating: Coating,
}

impl Plastic {
    /// `f` of the diffuse base (the specular lobe is a delta).
    #[inline]
    pub(super) fn eval(&self, wo: Vec3A, wi: Vec3A) -> Vec3 {
        let c = &self.coating;
        let fdr = fresnel_diffuse_reflectance(1.0 / c.ior);
        let (fo, fi) = (
            fresnel_dielectric(wo.z, c.ior),
            fresnel_dielectric(wi.z, c.ior),
        );
        c.base(fdr) * ((1.0 - fo) * (1.0 - fi))
    }

    /// The probability of the specular lobe at `ω_o`.
    #[inline]
    fn specular_probability(&self, wo: Vec3A) -> f32 {
        let c = &self.coating;
        let ws = specular_weight(c.diffuse, c.specular);
        specular_probability(fresnel_dielectric(wo.z, c.ior), ws)
    }

    /// The density of the diffuse lobe's directions (the delta lobe has none).
    #[inline]
    pub(super) fn pdf(&self, wo: Vec3A, wi: Vec3A) -> f32 {
        (1.0 - self.specular_probability(wo)) * wi.z * FRAC_1_PI
    }

    /// The mirror direction with probability of the specular lobe, else a cosine-weighted
    /// one: `(ω_i, weight, pdf, delta)`.
    #[inline]
    pub(super) fn sample(&self, wo: Vec3A, u: Vec2, uc: f32) -> Option<(Vec3A, Vec3, f32, bool)> {
        let ps = self.specular_probability(wo);
        if uc < ps {
            let f = fresnel_dielectric(wo.z, self.coating.ior);
            let wi = Vec3A::new(-wo.x, -wo.y, wo.z);
            return Some((wi, self.coating.specular * (f / ps), ps, true));
        }
        let wi = raycast_core::cosine_hemisphere(u);
        let pdf = (1.0 - ps) * wi.z * FRAC_1_PI;
        (pdf > 0.0).then(|| (wi, self.eval(wo, wi) * (wi.z / pdf), pdf, false))
    }
}

/// How many `μ` the rough coating's transmittance is tabulated at.
pub const TRANSMITTANCE_RES: usize = 32;

/// Mitsuba 3's `roughplastic` (isotropic, as Mitsuba requires).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoughPlastic {
    /// Base and coating.
    pub coating: Coating,
    /// The coating's microfacets.
    pub microfacet: Microfacet,
    /// `R_int`, the coating's hemispherical reflectance from inside.
    pub(crate) internal: f32,
    /// `T(μ_j)` at `μ_j = j/(RES − 1)`.
    pub(crate) transmittance: [f32; TRANSMITTANCE_RES],
}

/// The mean over visible normals `m` of `ω_o = (√(1 − μ²), 0, μ)` of `g(ω_o, m)`, by the
/// midpoint rule on an `n × n` grid of the unit square that [`Microfacet::sample_visible`] warps.
fn visible_mean(mf: &Microfacet, mu: f32, n: usize, g: impl Fn(Vec3A, Vec3A) -> f32) -> f32 {
    let wo = Vec3A::new((1.0 - mu * mu).max(0.0).sqrt(), 0.0, mu);
    let mut sum = 0.0f64;
    for a in 0..n {
        for b in 0..n {
            let u = Vec2::new((a as f32 + 0.5) / n as f32, (b as f32 + 0.5) / n as f32);
            sum += f64::from(g(wo, mf.sample_visible(wo, u)));
        }
    }
    (sum / (n * n) as f64) as f32
}

impl RoughPlastic {
    /// A rough coating of isotropic microfacets `microfacet` on `coating` (Mitsuba's
    /// `roughplastic` takes no anisotropy; `alpha_y` is ignored); integrates the coating's
    /// transmittance table and internal reflectance (about 0.3 M microfacet evaluations).
    pub fn new(coating: Coating, microfacet: Microfacet) -> Result<Self, MaterialError> {
        let a = super::positive(microfacet.alpha_x, "alpha")?;
        let mf = Microfacet {
            alpha_y: a,
            ..microfacet
        };
        let eta = coating.ior;
        // T(μ): the share refracted into the coating through a visible microfacet and not
        // masked on the way in (Mitsuba's `eval_transmittance`); μ = 0 held at 1e-6 as there.
        let mut transmittance = [0.0; TRANSMITTANCE_RES];
        for (j, t) in transmittance.iter_mut().enumerate() {
            let mu = (j as f32 / (TRANSMITTANCE_RES - 1) as f32).max(1e-6);
            *t = visible_mean(&mf, mu, 48, |wo, m| {
                let c = wo.dot(m);
                match refract(wo, m, eta) {
                    Some(wt) if wt.z < 0.0 && c > 0.0 => {
                        (1.0 - fresnel_dielectric(c, eta)) * mf.g1(wt)
                    }
                    _ => 0.0,
                }
            });
        }
        // R_int = 2 ∫ R(μ) μ dμ as Mitsuba sums it: the mean of R(μ)·μ over 64 evenly
        // spaced μ in [0, 1], doubled, R the reflectance seen from inside (index 1/η).
        let n_mu = 64;
        let mut sum = 0.0f64;
        for j in 0..n_mu {
            let mu = (j as f32 / (n_mu - 1) as f32).max(1e-6);
            let r = visible_mean(&mf, mu, 64, |wo, m| {
                let wr = reflect(wo, m);
                let c = wo.dot(m);
                if wr.z > 0.0 && c > 0.0 {
                    fresnel_dielectric(c, 1.0 / eta) * mf.g1(wr)
                } else {
                    0.0
                }
            });
            sum += f64::from(r * mu);
        }
        Ok(Self {
            coating,
            microfacet: mf,
            internal: (2.0 * sum / f64::from(n_mu)) as f32,
            transmittance,
        })
    }

    /// `R_int`.
    #[must_use]
    pub fn internal_reflectance(&self) -> f32 {
        self.internal
    }

    /// `T(μ)`, interpolated linearly in the table.
    #[inline]
    #[must_use]
    pub fn transmittance(&self, mu: f32) -> f32 {
        let x = mu.clamp(0.0, 1.0) * (TRANSMITTANCE_RES - 1) as f32;
        let i = (x as usize).min(TRANSMITTANCE_RES - 2);
        let t = x - i as f32;
        self.transmittance[i] * (1.0 - t) + self.transmittance[i + 1] * t
    }

    /// The probability of the specular lobe at `ω_o`.
    #[inline]
    fn specular_probability(&self, wo: Vec3A) -> f32 {
        let c = &self.coating;
        let ws = specular_weight(c.diffuse, c.specular);
        specular_probability(1.0 - self.transmittance(wo.z), ws)
    }

    /// `f` (both directions above).
    #[inline]
    pub(super) fn eval(&self, wo: Vec3A, wi: Vec3A) -> Vec3 {
        let c = &self.coating;
        let diffuse = c.base(self.internal) * (self.transmittance(wo.z) * self.transmittance(wi.z));
        let Some(h) = (wo + wi).try_normalize() else {
            return diffuse;
        };
        let f = fresnel_dielectric(wo.dot(h), c.ior);
        let spec = f * self.microfacet.d(h) * self.microfacet.g2(wo, wi) / (4.0 * wo.z * wi.z);
        diffuse + c.specular * spec
    }

    /// The density of [`RoughPlastic::sample`]: the lobes' mixture.
    #[inline]
    pub(super) fn pdf(&self, wo: Vec3A, wi: Vec3A) -> f32 {
        let ps = self.specular_probability(wo);
        let spec = (wo + wi).try_normalize().map_or(0.0, |h| {
            let c = wo.dot(h);
            if c > 0.0 {
                self.microfacet.d_visible(wo, h) / (4.0 * c)
            } else {
                0.0
            }
        });
        ps * spec + (1.0 - ps) * wi.z * FRAC_1_PI
    }

    /// A direction from the lobe `uc` picks (a visible normal's reflection or a
    /// cosine-weighted one); the weight is `f·cos θ_i` over the mixture's density.
    #[inline]
    pub(super) fn sample(&self, wo: Vec3A, u: Vec2, uc: f32) -> Option<(Vec3A, Vec3, f32)> {
        let wi = if uc < self.specular_probability(wo) {
            reflect(wo, self.microfacet.sample_visible(wo, u))
        } else {
            raycast_core::cosine_hemisphere(u)
        };
        if !(wi.z > 0.0) {
            return None;
        }
        let pdf = self.pdf(wo, wi);
        (pdf > 0.0).then(|| (wi, self.eval(wo, wi) * (wi.z / pdf), pdf))
    }
}
