//! Surface materials and their BSDFs (the [`Material`] docs give each one). One file per
//! family besides the classic ones here: `microfacet.rs` (GGX and Beckmann), `conductor.rs`,
//! `dielectric.rs` (rough and thin glass), `plastic.rs`.

mod conductor;
mod dielectric;
mod microfacet;
mod plastic;

pub use conductor::{Conductor, METALS, RoughConductor, fresnel_complex, fresnel_conductor, metal};
pub use dielectric::{RoughGlass, ThinGlass};
pub use microfacet::{Distribution, MIN_ALPHA, Microfacet};
pub use plastic::{Coating, Plastic, RoughPlastic, TRANSMITTANCE_RES, fresnel_diffuse_reflectance};

use glam::{Vec2, Vec3, Vec3A};
use raycast_core::lanes::{Lanes, Mask, V3};
use raycast_core::{Frame, cosine_hemisphere};
use std::f32::consts::{FRAC_1_PI, TAU};

/// Why a material cannot be built.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum MaterialError {
    /// A parameter is NaN or infinite.
    #[error("`{0}` must be finite")]
    NotFinite(&'static str),
    /// A parameter is negative.
    #[error("`{0}` must not be negative")]
    Negative(&'static str),
    /// A reflectance exceeds 1 (the surface would create energy).
    #[error("`{0}` must not exceed 1")]
    AboveOne(&'static str),
    /// A parameter that must be positive is zero or negative.
    #[error("`{0}` must be > 0")]
    NotPositive(&'static str),
    /// A conductor's complex index is zero in some channel.
    #[error("`eta` and `k` must not both be 0 in a channel")]
    ZeroIndex,
}

/// The Phong reflection model's coefficients (linear RGB).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Phong {
    /// Reflectance of the ambient light `k_a`.
    pub ambient: Vec3,
    /// Diffuse reflectance `k_d`.
    pub diffuse: Vec3,
    /// Specular reflectance `k_s`.
    pub specular: Vec3,
    /// Specular exponent `s` (larger is sharper).
    pub shininess: f32,
    /// Index into [`crate::World::textures`] whose texel multiplies `ambient` and `diffuse`
    /// (a base-colour map; see [`crate::World::shading_material`]).
    pub texture: Option<u32>,
}

impl Phong {
    /// A Phong material; every coefficient finite and non-negative.
    pub fn new(
        ambient: Vec3,
        diffuse: Vec3,
        specular: Vec3,
        shininess: f32,
    ) -> Result<Self, MaterialError> {
        for (c, name) in [
            (ambient, "ambient"),
            (diffuse, "diffuse"),
            (specular, "specular"),
        ] {
            if !c.is_finite() {
                return Err(MaterialError::NotFinite(name));
            }
            if c.min_element() < 0.0 {
                return Err(MaterialError::Negative(name));
            }
        }
        if !shininess.is_finite() {
            return Err(MaterialError::NotFinite("shininess"));
        }
        if shininess < 0.0 {
            return Err(MaterialError::Negative("shininess"));
        }
        Ok(Self {
            ambient,
            diffuse,
            specular,
            shininess,
            texture: None,
        })
    }
}

/// A surface material.
///
/// The `phong` and `whitted` integrators shade [`Material::Phong`] with the Phong model
/// (Phong 1975): `L = k_a·A + Σ_lights L_i·(k_d·max(0, n·l) + k_s·max(0, r·v)^s)`
/// with `r` the mirror image of `l` about `n`. For the path tracer every material is a BSDF
/// that can be evaluated, sampled and asked for the density of a direction
/// ([`Material::eval`], [`Material::sample`], [`Material::pdf`]), in the local shading frame
/// (`z` along the outward shading normal, pbrt-v4 §9.1):
/// - Lambert: `f = ρ/π`, cosine-weighted sampling (pbrt-v4 §9.2).
/// - Modified Phong (Lafortune and Willems 1994): `f = k_d/π + k_s·(s + 2)/(2π)·cos^s α`, `α`
///   between `ω_i` and the mirror direction of `ω_o`; energy-conserving when
///   `k_d + k_s ≤ 1`, so larger coefficients are scaled down to that for path tracing.
///   Sampled by choosing the diffuse or the specular lobe by their weights, the lobe by
///   `cos^s α` (density `(s + 1)/(2π)·cos^s α`).
/// - Mirror: a perfect specular reflector of reflectance `R` (a delta BSDF).
/// - Glass: a smooth dielectric interface with the exact unpolarised Fresnel reflectance
///   (pbrt-v4 §9.3, `FrDielectric`), total internal reflection past the critical angle, and
///   refraction by Snell's law; reflection is chosen with probability `F`. Radiance is scaled
///   by `1/η²` on refraction (pbrt-v4 §9.5.2). The integrator applies Beer–Lambert
///   absorption `exp(−σ_a·d)` over the length `d` of each path segment inside.
/// - Emissive: reflects nothing; emits radiance `L_e` from the side its geometric normal
///   faces (one-sided, as Mitsuba's and pbrt's area lights), or from both sides when
///   `two_sided` (pbrt-v4's `diffuse` area light with `twosided`).
/// - Conductor: a smooth metal, the delta reflection of the complex-index Fresnel
///   reflectance (pbrt-v4 §9.4) times `specular` ([`Conductor`]).
/// - Rough conductor: GGX or Beckmann microfacets of a conductor, sampled by visible normals
///   ([`RoughConductor`], [`Microfacet`]).
/// - Rough glass: a microfacet dielectric interface, reflection and transmission (Walter et al.
///   2007), with the smooth glass's sidedness and `1/η²` radiance scale ([`RoughGlass`]).
/// - Thin glass: Mitsuba's `thindielectric`, a delta reflection of `2R/(1 + R)` or a straight
///   pass ([`ThinGlass`]).
/// - Plastic and rough plastic: a diffuse base under a smooth or microfacet dielectric coating, as
///   Mitsuba 3's `plastic` and `roughplastic` ([`Plastic`], [`RoughPlastic`]).
///
/// Lambert, Phong, conductors and plastics are two-sided (the frame turns to the side `ω_o`
/// is on) unless their `two_sided` is false: then `ω_o` below the shading surface sees
/// black, as a Mitsuba BSDF without `twosided`. Glass of every kind has two sides by nature.
///
/// The enum is `Copy`, as large as its largest variant: the rough plastic, whose coating's
/// transmittance table of [`TRANSMITTANCE_RES`] floats makes it 184 bytes (every other
/// kind fits in 64; `bsdf_tests` holds it to that).
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Material {
    /// Phong illumination (for the path tracer, the modified Phong BRDF).
    Phong(Phong),
    /// Ideal diffuse reflection.
    Lambert {
        /// Albedo `ρ` (each channel in `[0, 1]`).
        albedo: Vec3,
        /// Index into [`crate::World::textures`] whose texel multiplies `albedo`.
        texture: Option<u32>,
        /// False: the back side reflects nothing.
        two_sided: bool,
    },
    /// A perfect mirror.
    Mirror {
        /// Reflectance per channel.
        reflectance: Vec3,
    },
    /// A smooth dielectric (glass, water).
    Glass {
        /// Index of refraction inside (outside is 1).
        ior: f32,
        /// Absorption coefficient `σ_a` per unit length inside (Beer–Lambert).
        absorption: Vec3,
    },
    /// An emitter that reflects nothing.
    Emissive {
        /// Emitted radiance, from the front side (and the back when `two_sided`).
        radiance: Vec3,
        /// True: the back side emits `radiance` too.
        two_sided: bool,
    },
    /// A smooth conductor.
    Conductor(Conductor),
    /// A microfacet conductor.
    RoughConductor(RoughConductor),
    /// A microfacet dielectric.
    RoughGlass(RoughGlass),
    /// A thin dielectric pane.
    ThinGlass(ThinGlass),
    /// A diffuse base under a smooth coating.
    Plastic(Plastic),
    /// A diffuse base under a microfacet coating.
    RoughPlastic(RoughPlastic),
}

/// A direction drawn from a BSDF.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BsdfSample {
    /// The sampled incident direction (local frame).
    pub wi: Vec3A,
    /// `f · |cos θ_i| / pdf`: what the path throughput is multiplied by.
    pub weight: Vec3,
    /// Density of `wi` per solid angle (the discrete probability for delta lobes).
    pub pdf: f32,
    /// True when `wi` came from a delta lobe (mirror, glass), which light sampling cannot
    /// reach.
    pub delta: bool,
    /// Relative index of refraction crossed (`η_t / η_i`; 1 for reflection).
    pub eta: f32,
}

/// Unpolarised Fresnel reflectance of a smooth dielectric interface (pbrt-v4 §9.3.4):
/// `cos_i` of the incident direction against the normal on the outside (negative: the ray
/// arrives from inside), `eta` = inside ÷ outside index. 1 past the critical angle.
#[inline]
#[must_use]
pub fn fresnel_dielectric(cos_i: f32, eta: f32) -> f32 {
    let (mut cos_i, mut eta) = (cos_i.clamp(-1.0, 1.0), eta);
    if cos_i < 0.0 {
        eta = 1.0 / eta;
        cos_i = -cos_i;
    }
    let sin2_t = (1.0 - cos_i * cos_i) / (eta * eta);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin2_t).max(0.0).sqrt();
    let r_parl = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    let r_perp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    0.5 * (r_parl * r_parl + r_perp * r_perp)
}

/// [`fresnel_dielectric`] of each lane, branch-free, with its bits in every lane. (The
/// scalar form keeps its early exit past the critical angle: the one-lane case of this one
/// cost the rough materials 1.7 % more instructions a sample; the tests hold the two to
/// the same bits.)
#[inline(always)]
#[must_use]
pub fn fresnel_dielectrics<const N: usize>(cos_i: Lanes<N>, eta: Lanes<N>) -> Lanes<N> {
    let cos_i = cos_i.clamp(-1.0, 1.0);
    // Arriving from inside: the indices swap and the cosine turns.
    let inside = cos_i.lt(0.0);
    let eta = Lanes::select(inside, 1.0 / eta, eta);
    let cos_i = Lanes::select(inside, -cos_i, cos_i);
    let sin2_t = (1.0 - cos_i * cos_i) / (eta * eta);
    let cos_t = (1.0 - sin2_t).max(0.0).sqrt();
    let r_parl = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    let r_perp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    let f = 0.5 * (r_parl * r_parl + r_perp * r_perp);
    Lanes::select(sin2_t.ge(1.0), Lanes::splat(1.0), f)
}

/// The refracted direction of `wi` (unit, pointing away from the surface on the side of `n`)
/// through the interface of normal `n` with relative index `eta` (transmitted ÷ incident),
/// or `None` on total internal reflection (pbrt-v4 §9.3.2).
#[inline]
#[must_use]
pub fn refract(wi: Vec3A, n: Vec3A, eta: f32) -> Option<Vec3A> {
    let cos_i = n.dot(wi);
    let sin2_t = (1.0 - cos_i * cos_i).max(0.0) / (eta * eta);
    if sin2_t >= 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Some(-wi / eta + (cos_i / eta - cos_t) * n)
}

/// [`refract`] of each lane, branch-free: the direction, and where it exists (false on
/// total internal reflection); the bits of `refract` in every lane, as for
/// [`fresnel_dielectrics`].
#[inline(always)]
#[must_use]
pub fn refracts<const N: usize>(wi: V3<N>, n: V3<N>, eta: Lanes<N>) -> (V3<N>, Mask<N>) {
    let cos_i = n.dot(wi);
    let sin2_t = (1.0 - cos_i * cos_i).max(0.0) / (eta * eta);
    let cos_t = (1.0 - sin2_t).sqrt();
    let (a, b) = (-wi, cos_i / eta - cos_t);
    let w = V3::new(a.x / eta, a.y / eta, a.z / eta) + n.scale(b);
    (w, !sin2_t.ge(1.0))
}

/// The mirror image of `w` about `n`.
#[inline]
#[must_use]
pub fn reflect(w: Vec3A, n: Vec3A) -> Vec3A {
    2.0 * n.dot(w) * n - w
}

#[inline]
fn luminance(c: Vec3) -> f32 {
    c.dot(Vec3::new(0.2126, 0.7152, 0.0722))
}

impl Phong {
    /// `k_d`, `k_s` scaled so that `k_d + k_s ≤ 1` in every channel: the modified Phong
    /// BRDF then reflects at most what it receives.
    #[inline]
    #[must_use]
    pub fn conserving(&self) -> (Vec3, Vec3) {
        let m = (self.diffuse + self.specular).max_element();
        if m > 1.0 {
            (self.diffuse / m, self.specular / m)
        } else {
            (self.diffuse, self.specular)
        }
    }

    /// Probability of sampling the specular lobe.
    #[inline]
    pub(crate) fn specular_share(kd: Vec3, ks: Vec3) -> f32 {
        let (d, s) = (luminance(kd), luminance(ks));
        if d + s > 0.0 { s / (d + s) } else { 0.0 }
    }
}

impl Material {
    /// Every kind's name, as [`Material::kind`] gives it.
    pub const KINDS: [&'static str; 11] = [
        "phong",
        "lambert",
        "emissive",
        "glass",
        "mirror",
        "conductor",
        "rough_conductor",
        "rough_glass",
        "thin_glass",
        "plastic",
        "rough_plastic",
    ];

    /// The kind's name as in scene files.
    #[must_use]
    pub const fn kind(&self) -> &'static str {
        match self {
            Self::Phong(_) => "phong",
            Self::Lambert { .. } => "lambert",
            Self::Emissive { .. } => "emissive",
            Self::Glass { .. } => "glass",
            Self::Mirror { .. } => "mirror",
            Self::Conductor(_) => "conductor",
            Self::RoughConductor(_) => "rough_conductor",
            Self::RoughGlass(_) => "rough_glass",
            Self::ThinGlass(_) => "thin_glass",
            Self::Plastic(_) => "plastic",
            Self::RoughPlastic(_) => "rough_plastic",
        }
    }

    /// Light grey, matte: what objects without a material get.
    pub const DEFAULT: Self = Self::Phong(Phong {
        ambient: Vec3::splat(0.7),
        diffuse: Vec3::splat(0.7),
        specular: Vec3::ZERO,
        shininess: 1.0,
        texture: None,
    });

    /// A Lambertian material of `albedo` (each channel in `[0, 1]`).
    pub fn lambert(albedo: Vec3) -> Result<Self, MaterialError> {
        Ok(Self::Lambert {
            albedo: unit_colour(albedo, "diffuse")?,
            texture: None,
            two_sided: true,
        })
    }

    /// A mirror of `reflectance` (each channel in `[0, 1]`).
    pub fn mirror(reflectance: Vec3) -> Result<Self, MaterialError> {
        Ok(Self::Mirror {
            reflectance: unit_colour(reflectance, "reflectance")?,
        })
    }

    /// Glass of index `ior > 0` with absorption `absorption ≥ 0` per unit length.
    pub fn glass(ior: f32, absorption: Vec3) -> Result<Self, MaterialError> {
        if !ior.is_finite() {
            return Err(MaterialError::NotFinite("ior"));
        }
        if !(ior > 0.0) {
            return Err(MaterialError::Negative("ior"));
        }
        Ok(Self::Glass {
            ior,
            absorption: colour(absorption, "absorption")?,
        })
    }

    /// An emitter of `radiance ≥ 0` from its front side.
    pub fn emissive(radiance: Vec3) -> Result<Self, MaterialError> {
        Ok(Self::Emissive {
            radiance: colour(radiance, "radiance")?,
            two_sided: false,
        })
    }

    /// An emitter of `radiance ≥ 0` from both sides.
    pub fn emissive_two_sided(radiance: Vec3) -> Result<Self, MaterialError> {
        Ok(Self::Emissive {
            radiance: colour(radiance, "radiance")?,
            two_sided: true,
        })
    }

    /// The diffuse colour (what the `cast` debug integrator and the albedo AOV show): the
    /// albedo, reflectance or diffuse coefficient; white for glass; an emitter's radiance
    /// scaled into `[0, 1]`.
    #[inline]
    #[must_use]
    pub fn base_color(&self) -> Vec3 {
        match *self {
            Self::Phong(p) => p.diffuse,
            Self::Lambert { albedo, .. } => albedo,
            Self::Mirror { reflectance } => reflectance,
            Self::Glass { .. } | Self::RoughGlass(_) | Self::ThinGlass(_) => Vec3::ONE,
            Self::Emissive { radiance, .. } => radiance / radiance.max_element().max(1.0),
            Self::Conductor(c) | Self::RoughConductor(RoughConductor { conductor: c, .. }) => {
                c.reflectance(1.0)
            }
            Self::Plastic(Plastic { coating: c })
            | Self::RoughPlastic(RoughPlastic { coating: c, .. }) => c.diffuse,
        }
    }

    /// The index of the texture whose texel multiplies the base colour: a Lambert or
    /// plastic albedo, a Phong material's ambient and diffuse coefficients (see
    /// [`crate::World::shading_material`]).
    #[inline]
    #[must_use]
    pub const fn texture(&self) -> Option<u32> {
        match self {
            Self::Phong(p) => p.texture,
            Self::Lambert { texture, .. } => *texture,
            Self::Plastic(Plastic { coating: c })
            | Self::RoughPlastic(RoughPlastic { coating: c, .. }) => c.texture,
            _ => None,
        }
    }

    /// This material with `texel` applied to what [`Material::texture`] names: a Lambert or
    /// plastic albedo times the texel (clamped to 1), a Phong material's ambient and diffuse
    /// coefficients times it; the texture index cleared. Other kinds are returned as they are.
    #[must_use]
    pub fn textured(&self, texel: Vec3) -> Self {
        match *self {
            Self::Lambert {
                albedo, two_sided, ..
            } => Self::Lambert {
                albedo: (albedo * texel).min(Vec3::ONE),
                texture: None,
                two_sided,
            },
            Self::Plastic(Plastic { coating }) => Self::Plastic(Plastic {
                coating: coating.textured(texel),
            }),
            Self::RoughPlastic(p) => Self::RoughPlastic(RoughPlastic {
                coating: p.coating.textured(texel),
                ..p
            }),
            Self::Phong(p) => Self::Phong(Phong {
                ambient: p.ambient * texel,
                diffuse: p.diffuse * texel,
                texture: None,
                ..p
            }),
            _ => *self,
        }
    }

    /// False when the back side (`ω_o` below the shading surface) reflects nothing.
    /// For an emitter: whether the back side emits too.
    #[inline]
    #[must_use]
    pub const fn two_sided(&self) -> bool {
        match self {
            Self::Lambert { two_sided, .. } | Self::Emissive { two_sided, .. } => *two_sided,
            Self::Conductor(c) | Self::RoughConductor(RoughConductor { conductor: c, .. }) => {
                c.two_sided
            }
            Self::Plastic(Plastic { coating: c })
            | Self::RoughPlastic(RoughPlastic { coating: c, .. }) => c.two_sided,
            _ => true,
        }
    }

    /// Radiance emitted toward the front side (and the back when [`Material::two_sided`]).
    #[inline]
    #[must_use]
    pub const fn emission(&self) -> Vec3 {
        match *self {
            Self::Emissive { radiance, .. } => radiance,
            _ => Vec3::ZERO,
        }
    }

    /// True when the BSDF is made of delta lobes only (light sampling cannot help).
    #[inline]
    #[must_use]
    pub const fn is_delta(&self) -> bool {
        matches!(
            self,
            Self::Mirror { .. } | Self::Glass { .. } | Self::Conductor(_) | Self::ThinGlass(_)
        )
    }

    /// True where a reflecting kind's pair `(ω_o, ω_i)` carries no light: the two on
    /// opposite sides (or one in the surface), or `ω_o` behind a one-sided material.
    #[inline(always)]
    fn blocks(&self, wo: Vec3A, wi: Vec3A) -> bool {
        wo.z * wi.z <= 0.0 || (wo.z < 0.0 && !self.two_sided())
    }

    /// The BSDF `f(ω_o, ω_i)` (local frame, not times the cosine); zero for delta lobes.
    // `eval` and `sample` always inlined: with the microfacet kinds' arms the inliner left
    // them out of line in the path tracer, 1.2 % of the Cornell box's instructions
    // (BENCHMARKS.md, "The scene compiler"; `pdf` inlined too cost 0.1 % more).
    #[inline(always)]
    #[must_use]
    pub fn eval(&self, wo: Vec3A, wi: Vec3A) -> Vec3 {
        if let Self::RoughGlass(g) = self {
            return Vec3::splat(g.eval(wo, wi));
        }
        if self.blocks(wo, wi) {
            return Vec3::ZERO;
        }
        let (wo, wi) = upper_side(wo, wi);
        match *self {
            Self::Lambert { albedo, .. } => albedo * FRAC_1_PI,
            Self::Phong(p) => {
                let (kd, ks) = p.conserving();
                let r = Vec3A::new(-wo.x, -wo.y, wo.z);
                let cos_a = r.dot(wi).max(0.0);
                let spec = if ks == Vec3::ZERO {
                    0.0
                } else {
                    (p.shininess + 2.0) / TAU * cos_a.powf(p.shininess)
                };
                kd * FRAC_1_PI + ks * spec
            }
            Self::RoughConductor(c) => c.eval(wo, wi),
            Self::Plastic(p) => p.eval(wo, wi),
            Self::RoughPlastic(p) => p.eval(wo, wi),
            Self::Mirror { .. }
            | Self::Glass { .. }
            | Self::Emissive { .. }
            | Self::Conductor(_)
            | Self::RoughGlass(_)
            | Self::ThinGlass(_) => Vec3::ZERO,
        }
    }

    /// The density with which [`Material::sample`] returns `wi` given `wo` (zero for delta
    /// lobes).
    #[inline]
    #[must_use]
    pub fn pdf(&self, wo: Vec3A, wi: Vec3A) -> f32 {
        if let Self::RoughGlass(g) = self {
            return g.pdf(wo, wi);
        }
        if self.blocks(wo, wi) {
            return 0.0;
        }
        let (wo, wi) = upper_side(wo, wi);
        match *self {
            Self::Lambert { .. } => wi.z * FRAC_1_PI,
            Self::Phong(p) => {
                let (kd, ks) = p.conserving();
                let ps = Phong::specular_share(kd, ks);
                let r = Vec3A::new(-wo.x, -wo.y, wo.z);
                let cos_a = r.dot(wi).max(0.0);
                let lobe = if ps > 0.0 {
                    (p.shininess + 1.0) / TAU * cos_a.powf(p.shininess)
                } else {
                    0.0
                };
                (1.0 - ps) * wi.z * FRAC_1_PI + ps * lobe
            }
            Self::RoughConductor(c) => c.pdf(wo, wi),
            Self::Plastic(p) => p.pdf(wo, wi),
            Self::RoughPlastic(p) => p.pdf(wo, wi),
            Self::Mirror { .. }
            | Self::Glass { .. }
            | Self::Emissive { .. }
            | Self::Conductor(_)
            | Self::RoughGlass(_)
            | Self::ThinGlass(_) => 0.0,
        }
    }

    /// Draws `ω_i` given `ω_o` (local frame) from `u` (the direction) and `uc` (the lobe).
    #[inline(always)]
    #[must_use]
    pub fn sample(&self, wo: Vec3A, u: Vec2, uc: f32) -> Option<BsdfSample> {
        if wo.z == 0.0 || (wo.z < 0.0 && !self.two_sided()) {
            return None;
        }
        let s = wo.z.signum();
        let flip = |w: Vec3A| Vec3A::new(w.x, w.y, w.z * s);
        match *self {
            Self::Lambert { albedo, .. } => {
                // f·cos θ / p = (ρ/π)·cos θ / (cos θ/π) = ρ: the weight is the albedo itself.
                let wi = cosine_hemisphere(u);
                let pdf = wi.z * FRAC_1_PI;
                (pdf > 0.0).then(|| BsdfSample {
                    wi: flip(wi),
                    weight: albedo,
                    pdf,
                    delta: false,
                    eta: 1.0,
                })
            }
            Self::Phong(p) => {
                let wo_up = flip(wo);
                let (kd, ks) = p.conserving();
                if kd == Vec3::ZERO && ks == Vec3::ZERO {
                    return None;
                }
                let wi_up = if uc < Phong::specular_share(kd, ks) {
                    // The lobe around the mirror direction: cos α = u^(1/(s+1)).
                    let r = Vec3A::new(-wo_up.x, -wo_up.y, wo_up.z);
                    let cos_a = u.x.powf(1.0 / (p.shininess + 1.0));
                    let sin_a = (1.0 - cos_a * cos_a).max(0.0).sqrt();
                    let (sp, cp) = raycast_core::sin_cos_turn(u.y);
                    let w = Frame::from_z(r).to_world(Vec3A::new(sin_a * cp, sin_a * sp, cos_a));
                    if w.z <= 0.0 {
                        return None;
                    }
                    w
                } else {
                    cosine_hemisphere(u)
                };
                if wi_up.z <= 0.0 {
                    return None;
                }
                let wi = flip(wi_up);
                let pdf = self.pdf(wo, wi);
                if !(pdf > 0.0) {
                    return None;
                }
                Some(BsdfSample {
                    wi,
                    weight: self.eval(wo, wi) * wi_up.z / pdf,
                    pdf,
                    delta: false,
                    eta: 1.0,
                })
            }
            Self::Mirror { reflectance } => Some(BsdfSample {
                wi: Vec3A::new(-wo.x, -wo.y, wo.z),
                weight: reflectance,
                pdf: 1.0,
                delta: true,
                eta: 1.0,
            }),
            Self::Glass { ior, .. } => {
                let f = fresnel_dielectric(wo.z, ior);
                if uc < f {
                    return Some(BsdfSample {
                        wi: Vec3A::new(-wo.x, -wo.y, wo.z),
                        weight: Vec3::ONE,
                        pdf: f,
                        delta: true,
                        eta: 1.0,
                    });
                }
                // Relative index for the side `wo` is on; the normal turned to that side.
                let etap = if wo.z > 0.0 { ior } else { 1.0 / ior };
                let n = Vec3A::new(0.0, 0.0, s);
                let wi = refract(wo, n, etap)?;
                Some(BsdfSample {
                    wi,
                    weight: Vec3::splat(1.0 / (etap * etap)),
                    pdf: 1.0 - f,
                    delta: true,
                    eta: etap,
                })
            }
            Self::Emissive { .. } => None,
            Self::Conductor(c) => Some(BsdfSample {
                wi: Vec3A::new(-wo.x, -wo.y, wo.z),
                weight: c.reflectance(wo.z.abs()),
                pdf: 1.0,
                delta: true,
                eta: 1.0,
            }),
            Self::RoughConductor(c) => {
                let (wi, weight, pdf) = c.sample(flip(wo), u)?;
                Some(BsdfSample {
                    wi: flip(wi),
                    weight,
                    pdf,
                    delta: false,
                    eta: 1.0,
                })
            }
            Self::RoughGlass(g) => {
                let (wi, weight, pdf, eta) = g.sample(wo, u, uc)?;
                Some(BsdfSample {
                    wi,
                    weight: Vec3::splat(weight),
                    pdf,
                    delta: false,
                    eta,
                })
            }
            Self::ThinGlass(t) => {
                let r = t.reflectance(wo.z);
                Some(if uc < r {
                    BsdfSample {
                        wi: Vec3A::new(-wo.x, -wo.y, wo.z),
                        weight: Vec3::ONE,
                        pdf: r,
                        delta: true,
                        eta: 1.0,
                    }
                } else {
                    BsdfSample {
                        wi: -wo,
                        weight: Vec3::ONE,
                        pdf: 1.0 - r,
                        delta: true,
                        eta: 1.0,
                    }
                })
            }
            Self::Plastic(p) => {
                let (wi, weight, pdf, delta) = p.sample(flip(wo), u, uc)?;
                Some(BsdfSample {
                    wi: flip(wi),
                    weight,
                    pdf,
                    delta,
                    eta: 1.0,
                })
            }
            Self::RoughPlastic(p) => {
                let (wi, weight, pdf) = p.sample(flip(wo), u, uc)?;
                Some(BsdfSample {
                    wi: flip(wi),
                    weight,
                    pdf,
                    delta: false,
                    eta: 1.0,
                })
            }
        }
    }
}

fn colour(c: Vec3, name: &'static str) -> Result<Vec3, MaterialError> {
    if !c.is_finite() {
        Err(MaterialError::NotFinite(name))
    } else if c.min_element() < 0.0 {
        Err(MaterialError::Negative(name))
    } else {
        Ok(c)
    }
}

/// `v`, when finite and positive.
fn positive(v: f32, name: &'static str) -> Result<f32, MaterialError> {
    if !v.is_finite() {
        Err(MaterialError::NotFinite(name))
    } else if !(v > 0.0) {
        Err(MaterialError::NotPositive(name))
    } else {
        Ok(v)
    }
}

fn unit_colour(c: Vec3, name: &'static str) -> Result<Vec3, MaterialError> {
    let c = colour(c, name)?;
    if c.max_element() > 1.0 {
        Err(MaterialError::AboveOne(name))
    } else {
        Ok(c)
    }
}

impl Default for Material {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// `(ω_o, ω_i)` turned to `ω_o`'s side: a reflecting kind's lobes are written for the upper
/// hemisphere, and a two-sided kind reflects alike on both.
#[inline(always)]
fn upper_side(wo: Vec3A, wi: Vec3A) -> (Vec3A, Vec3A) {
    let s = wo.z.signum();
    (
        Vec3A::new(wo.x, wo.y, wo.z * s),
        Vec3A::new(wi.x, wi.y, wi.z * s),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each lane of the eight-lane Fresnel term and refraction gives the scalar
    /// functions' bits, across the sphere of directions, both sides, grazing and normal
    /// incidence, total internal reflection, and indices from 1.0001 to 4 and below 1.
    #[test]
    fn fresnel_and_refraction_lanes_give_the_scalar_bits() {
        use raycast_core::splitmix64;
        let same = |a: f32, b: f32| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
        let unit = |i: u64| (splitmix64(i) >> 40) as f32 / 16_777_216.0;
        for i in 0..20_000u64 {
            let lanes = |o: u64| Lanes::<8>(std::array::from_fn(|j| unit(64 * i + o + j as u64)));
            let specials = [0.0, -0.0, 1.0, -1.0, 1e-7, -1e-7, 0.999_999, -0.999_999];
            let c = if i % 16 == 0 {
                Lanes(specials)
            } else {
                lanes(0).zip(lanes(8), |a, b| (2.0 * a - 1.0).copysign(b - 0.5))
            };
            let eta = lanes(16).map(|e| {
                if e < 0.2 {
                    1.0 / (1.0 + 3.0 * e)
                } else {
                    1.0001 + 3.0 * e
                }
            });
            let f = fresnel_dielectrics(c, eta);
            let wi = V3::new(lanes(24) - 0.5, lanes(32) - 0.5, c);
            let n = V3::new(Lanes::splat(0.0), Lanes::splat(0.0), c.signum());
            let (w, ok) = refracts(wi, n, eta);
            for j in 0..8 {
                assert!(
                    same(f.0[j], fresnel_dielectric(c.0[j], eta.0[j])),
                    "{} {}",
                    c.0[j],
                    eta.0[j]
                );
                let want = refract(wi.get(j), n.get(j), eta.0[j]);
                assert_eq!(ok.get(j), want.is_some(), "{j}");
                if let Some(want) = want {
                    let got = w.get(j);
                    assert!((0..3).all(|k| same(got[k], want[k])), "{got} {want}");
                }
            }
        }
    }

    #[test]
    fn phong_validates() {
        assert!(Phong::new(Vec3::ZERO, Vec3::ONE, Vec3::ONE, 10.0).is_ok());
        assert_eq!(
            Phong::new(Vec3::ZERO, Vec3::NAN, Vec3::ONE, 1.0),
            Err(MaterialError::NotFinite("diffuse"))
        );
        assert_eq!(
            Phong::new(Vec3::ZERO, Vec3::ONE, -Vec3::ONE, 1.0),
            Err(MaterialError::Negative("specular"))
        );
        assert_eq!(
            Phong::new(Vec3::ZERO, Vec3::ONE, Vec3::ONE, -1.0),
            Err(MaterialError::Negative("shininess"))
        );
    }

    #[test]
    fn emitters_show_their_radiance_scaled_into_the_unit_range() {
        // The brightest channel scaled to 1, dimmer emitters as they are.
        let e = Material::emissive(Vec3::new(4.0, 2.0, 1.0)).unwrap();
        assert_eq!(e.base_color(), Vec3::new(1.0, 0.5, 0.25));
        let dim = Material::emissive(Vec3::new(0.5, 0.25, 0.0)).unwrap();
        assert_eq!(dim.base_color(), Vec3::new(0.5, 0.25, 0.0));
    }

    #[test]
    fn phong_without_a_specular_part_samples_like_lambert() {
        // k_s = 0: the diffuse lobe alone, even at uc = 0 (the specular share is 0, and
        // uc < 0 never holds): the cosine-weighted direction of u, f·cos/pdf = k_d; black
        // Phong draws nothing.
        let kd = Vec3::new(0.6, 0.3, 0.1);
        let m = Material::Phong(Phong::new(Vec3::ZERO, kd, Vec3::ZERO, 10.0).unwrap());
        let black = Material::Phong(Phong::new(Vec3::ONE, Vec3::ZERO, Vec3::ZERO, 10.0).unwrap());
        let wo = Vec3A::new(0.3, -0.2, 0.9).normalize();
        for k in 0..16 {
            let u = Vec2::new(
                (k as f32 + 0.5) / 16.0,
                (k as f32 * 0.618_034 + 0.2).fract(),
            );
            let b = m.sample(wo, u, 0.0).unwrap();
            assert!(b.wi == cosine_hemisphere(u) && !b.delta, "{b:?}");
            assert!((b.weight - kd).abs().max_element() < 1e-5, "{b:?}");
            assert!(black.sample(wo, u, 0.0).is_none());
        }
    }

    #[test]
    fn lambert_draws_no_direction_of_zero_density() {
        // u.x = 0 maps to the rim of the concentric disk: a direction in the tangent plane,
        // whose cosine density is 0; no sample is made of it.
        let u = Vec2::new(0.0, 0.3);
        assert_eq!(cosine_hemisphere(u).z, 0.0);
        let m = Material::lambert(Vec3::splat(0.5)).unwrap();
        assert!(m.sample(Vec3A::Z, u, 0.5).is_none());
    }

    #[test]
    fn phong_draws_no_direction_of_zero_density() {
        // All specular (k_d = 0): u.x = 0 gives cos α = 0, a direction at right angles to
        // the mirror direction, where the lobe's density cos^s α is 0. For ω_o 60° from the
        // normal that circle runs above the surface for about half of u.y, so some draws
        // pass the horizon test and reach the density test; none may be made.
        let m = Material::Phong(Phong::new(Vec3::ZERO, Vec3::ZERO, Vec3::ONE, 10.0).unwrap());
        let wo = Vec3A::new(0.6f32.cos(), 0.6f32.sin(), 0.0) * 60f32.to_radians().sin()
            + Vec3A::Z * 60f32.to_radians().cos();
        for k in 0..16 {
            let u = Vec2::new(0.0, (k as f32 + 0.5) / 16.0);
            if let Some(b) = m.sample(wo, u, 0.5) {
                panic!("drew {b:?}");
            }
        }
        // Away from u.x = 0 it draws, with a positive density.
        let b = m.sample(wo, Vec2::new(0.5, 0.25), 0.5).unwrap();
        assert!(b.pdf > 0.0 && b.weight.is_finite(), "{b:?}");
    }

    #[test]
    fn delta_lobes_reflect_about_the_normal_and_refract_with_their_radiance_scale() {
        // Reflection turns the tangential part of ω_o around: (−x, −y, z), from either side.
        let mirror = Material::mirror(Vec3::splat(0.9)).unwrap();
        let glass = Material::glass(1.5, Vec3::ZERO).unwrap();
        for wo in [
            Vec3A::new(0.3, -0.4, 0.866_025_4),
            Vec3A::new(-0.5, 0.1, -0.860_232_5),
        ] {
            let want = Vec3A::new(-wo.x, -wo.y, wo.z);
            assert_eq!(mirror.sample(wo, Vec2::ZERO, 0.5).unwrap().wi, want);
            assert_eq!(glass.sample(wo, Vec2::ZERO, 0.0).unwrap().wi, want);
        }
        // Refraction scales radiance by 1/η² entering (η = 1.5) and by η² leaving.
        let enter = glass.sample(Vec3A::Z, Vec2::ZERO, 0.999).unwrap();
        assert!(
            enter.wi.z < 0.0 && (enter.weight.x - 1.0 / 2.25).abs() < 1e-6,
            "{enter:?}"
        );
        let leave = glass.sample(-Vec3A::Z, Vec2::ZERO, 0.999).unwrap();
        assert!(
            leave.wi.z > 0.0 && (leave.weight.x - 2.25).abs() < 1e-5,
            "{leave:?}"
        );
        // Index-matched glass at normal incidence reflects nothing (F = 0 exactly), not
        // even at uc = 0: it passes straight through with probability 1.
        let matched = Material::glass(1.0, Vec3::ZERO).unwrap();
        assert_eq!(fresnel_dielectric(1.0, 1.0), 0.0);
        let t = matched.sample(Vec3A::Z, Vec2::ZERO, 0.0).unwrap();
        assert!(t.wi == -Vec3A::Z && t.pdf == 1.0, "{t:?}");
    }
}
