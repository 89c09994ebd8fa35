//! Rough and thin dielectrics.
//!
//! [`RoughGlass`]: a microfacet interface (GGX or Beckmann) (Walter et al. 2007, "Microfacet Models for
//! Refraction through Rough Surfaces", eqs. 20–21; pbrt-v4 §9.7), with the conventions of the
//! smooth [`super::Material::Glass`]: `ior` is the index inside (where the normal points
//! away from) over outside, the BSDF is the same seen from either side with `η` relative to
//! the side of `ω_o`, and transmitted radiance is scaled by `1/η²` (pbrt-v4 §9.5.2). With
//! `ω_o` above the surface and `η` the index below over above:
//! - reflection, `ω_h = normalize(ω_o + ω_i)`:
//!   `f_r = F(ω_o·ω_h)·D(ω_h)·G2 / (4 |cos θ_o| |cos θ_i|)`;
//! - transmission, `ω_h = ±normalize(ω_o + η ω_i)` turned up, facing `ω_o` and not `ω_i`:
//!   `f_t = (1 − F)·D·G2·|ω_o·ω_h|·|ω_i·ω_h| / (|cos θ_o| |cos θ_i| (ω_o·ω_h + η ω_i·ω_h)²)`
//!   (the `η²` of Walter's eq. 21 cancelled by the `1/η²` radiance scale);
//! - sampling: a visible normal (Heitz 2018), reflection about it with probability
//!   `F(ω_o·ω_m)`, else refraction through it; the density is `D_ωo(ω_h)` times the
//!   Jacobian `1/(4 ω_o·ω_h)` (reflection) or `η² |ω_i·ω_h| / (ω_o·ω_h + η ω_i·ω_h)²`
//!   (transmission, Walter eq. 17), times the lobe's probability; the weight is
//!   `G2/G1(ω_o)`, divided by `η²` on transmission.
//!
//! [`ThinGlass`]: Mitsuba 3's `thindielectric`, a pane so thin that its two interfaces are
//! one surface: light is reflected with `R' = R + T²R/(1 − R²) = 2R/(1 + R)` (every
//! internal bounce summed, `R = F(|cos θ_o|)`, `T = 1 − R`) and otherwise passes straight
//! through (`ω_i = −ω_o`, weight 1, no change of index): two delta lobes.

use super::microfacet::Microfacet;
use super::{MaterialError, fresnel_dielectric, reflect, refract};
use glam::{Vec2, Vec3A};

/// A rough dielectric interface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoughGlass {
    /// Index inside over outside.
    pub ior: f32,
    /// The microfacet distribution.
    pub microfacet: Microfacet,
}

/// A sampled direction of a rough dielectric: `(ω_i, weight, pdf, η crossed)`.
pub(super) type Sampled = (Vec3A, f32, f32, f32);

/// A pair of directions of a rough dielectric as its BSDF and density read them
/// ([`RoughGlass::pair`]).
struct Pair {
    /// `ω_o`, above the surface.
    wo: Vec3A,
    /// `ω_i`, turned with `ω_o`.
    wi: Vec3A,
    /// The index below over above.
    eta: f32,
    /// The half vector, turned up.
    h: Vec3A,
    /// Whether `ω_i` is below (the transmission lobe).
    transmit: bool,
    /// `ω_o·ω_h`.
    co: f32,
    /// `ω_i·ω_h`.
    ci: f32,
    /// The Fresnel reflectance at `ω_h`.
    f: f32,
}

impl RoughGlass {
    /// Rough glass of index `ior > 0` and microfacets `microfacet`.
    pub fn new(ior: f32, microfacet: Microfacet) -> Result<Self, MaterialError> {
        Ok(Self {
            ior: super::positive(ior, "ior")?,
            microfacet,
        })
    }

    /// `(ω_o, ω_i, η)` turned so that `ω_o` is above the surface (both negated when it is
    /// below, which mirrors the configuration through the surface), `η` relative to `ω_o`'s
    /// side.
    #[inline]
    fn up(&self, wo: Vec3A, wi: Vec3A) -> (Vec3A, Vec3A, f32) {
        if wo.z >= 0.0 {
            (wo, wi, self.ior)
        } else {
            (-wo, -wi, 1.0 / self.ior)
        }
    }

    /// The half vector of `(wo, wi)` (`wo` above, `eta` relative) turned up, with a flag for
    /// transmission; `None` where no microfacet joins the two (a back-facing one).
    #[inline]
    fn half(wo: Vec3A, wi: Vec3A, eta: f32) -> Option<(Vec3A, bool)> {
        let transmit = wi.z < 0.0;
        let h = if transmit { wo + eta * wi } else { wo + wi };
        let h = h.try_normalize()?;
        let h = if h.z < 0.0 { -h } else { h };
        let ok = if transmit {
            wo.dot(h) > 0.0 && wi.dot(h) < 0.0
        } else {
            wo.dot(h) > 0.0 && wi.dot(h) > 0.0
        };
        ok.then_some((h, transmit))
    }

    /// What [`RoughGlass::eval`] and [`RoughGlass::pdf`] both start from: the pair turned
    /// so that `ω_o` is above ([`RoughGlass::up`]), its half vector and lobe
    /// ([`RoughGlass::half`]), `ω_o·ω_h`, `ω_i·ω_h` and the Fresnel reflectance at `ω_h`;
    /// `None` where the BSDF and its density are zero (a direction in the surface, no
    /// microfacet joining the two).
    #[inline]
    fn pair(&self, wo: Vec3A, wi: Vec3A) -> Option<Pair> {
        if wo.z == 0.0 || wi.z == 0.0 {
            return None;
        }
        let (wo, wi, eta) = self.up(wo, wi);
        let (h, transmit) = Self::half(wo, wi, eta)?;
        let (co, ci) = (wo.dot(h), wi.dot(h));
        Some(Pair {
            wo,
            wi,
            eta,
            h,
            transmit,
            co,
            ci,
            f: fresnel_dielectric(co, eta),
        })
    }

    /// `f(ω_o, ω_i)`, both lobes.
    #[inline]
    pub(super) fn eval(&self, wo: Vec3A, wi: Vec3A) -> f32 {
        let Some(Pair {
            wo,
            wi,
            eta,
            h,
            transmit,
            co,
            ci,
            f,
        }) = self.pair(wo, wi)
        else {
            return 0.0;
        };
        let dg = self.microfacet.d(h) * self.microfacet.g2(wo, wi);
        if transmit {
            let s = co + eta * ci;
            (1.0 - f) * dg * (co * ci).abs() / ((wo.z * wi.z).abs() * s * s)
        } else {
            f * dg / (4.0 * wo.z * wi.z)
        }
    }

    /// The density of [`RoughGlass::sample`].
    #[inline]
    pub(super) fn pdf(&self, wo: Vec3A, wi: Vec3A) -> f32 {
        let Some(Pair {
            wo,
            eta,
            h,
            transmit,
            co,
            ci,
            f,
            ..
        }) = self.pair(wo, wi)
        else {
            return 0.0;
        };
        let dv = self.microfacet.d_visible(wo, h);
        if transmit {
            let s = co + eta * ci;
            (1.0 - f) * dv * eta * eta * ci.abs() / (s * s)
        } else {
            f * dv / (4.0 * co)
        }
    }

    /// Draws `ω_i` from `u` (the visible normal) and `uc` (the lobe).
    #[inline]
    pub(super) fn sample(&self, wo: Vec3A, u: Vec2, uc: f32) -> Option<Sampled> {
        if wo.z == 0.0 {
            return None;
        }
        let flip = if wo.z > 0.0 { 1.0 } else { -1.0 };
        let (wo, _, eta) = self.up(wo, wo);
        let m = self.microfacet.sample_visible(wo, u);
        let co = wo.dot(m);
        if !(co > 0.0) {
            return None;
        }
        let f = fresnel_dielectric(co, eta);
        let dv = self.microfacet.d_visible(wo, m);
        let g = |wi: Vec3A| self.microfacet.g2(wo, wi) / self.microfacet.g1(wo);
        let (wi, weight, pdf, crossed) = if uc < f {
            let wi = reflect(wo, m);
            if !(wi.z > 0.0) {
                return None;
            }
            (wi, g(wi), f * dv / (4.0 * co), 1.0)
        } else {
            let wi = refract(wo, m, eta)?;
            if !(wi.z < 0.0) {
                return None;
            }
            let ci = wi.dot(m);
            let s = co + eta * ci;
            let pdf = (1.0 - f) * dv * eta * eta * ci.abs() / (s * s);
            (wi, g(wi) / (eta * eta), pdf, eta)
        };
        (pdf > 0.0 && weight.is_finite()).then_some((wi * flip, weight, pdf, crossed))
    }
}

/// A thin dielectric pane (Mitsuba 3's `thindielectric`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThinGlass {
    /// Index of the pane over its surroundings.
    pub ior: f32,
}

impl ThinGlass {
    /// A pane of index `ior > 0`.
    pub fn new(ior: f32) -> Result<Self, MaterialError> {
        Ok(Self {
            ior: super::positive(ior, "ior")?,
        })
    }

    /// `R' = 2R/(1 + R)`: the share reflected at incidence `cos` (either side), every
    /// internal reflection included.
    #[inline]
    #[must_use]
    pub fn reflectance(&self, cos: f32) -> f32 {
        let r = fresnel_dielectric(cos.abs(), self.ior);
        2.0 * r / (1.0 + r)
    }
}
