//! Microfacet distributions, anisotropic, in the local shading frame (`z` the macro
//! normal, `α_x` along the frame's `x`, `α_y` along `y`; `e = x²/α_x² + y²/α_y²` of the unit
//! `ω_m` over `z²` is `tan²θ_m (cos²φ_m/α_x² + sin²φ_m/α_y²)`):
//! - Trowbridge–Reitz (GGX; Walter et al. 2007, "Microfacet Models for Refraction through
//!   Rough Surfaces"; pbrt-v4 §9.6): `D = 1 / (π α_x α_y cos⁴θ_m (1 + e)²)`, Smith's
//!   `Λ(ω) = (√(1 + a⁻²) − 1) / 2` with `a = 1 / (α tan θ)` (`α² tan²θ` being
//!   `(α_x² x² + α_y² y²)/z²` of `ω`), and the exact sampling of visible normals (Heitz 2018,
//!   "Sampling the GGX Distribution of Visible Normals", JCGT 7(4), listing 1);
//! - Beckmann: `D = exp(−e) / (π α_x α_y cos⁴θ_m)`, `Λ` by Walter et al.'s rational fit
//!   `(1 − 1.259a + 0.396a²) / (3.535a + 2.181a²)` for `a < 1.6`, else 0 (`G1 = 1/(1 + Λ)` is
//!   then Mitsuba 3's fit, under 0.35 % from the exact one), visible normals sampled as
//!   Mitsuba 3 does (Jakob's numerical inversion of the slope distribution of Heitz and
//!   d'Eon 2014, "Importance Sampling Microfacet-Based BSDFs using the Distribution of
//!   Visible Normals": three Newton steps in the `erf` domain);
//! - for both, the masking `G1(ω) = 1 / (1 + Λ(ω))`, the height-correlated
//!   masking-shadowing `G2(ω_o, ω_i) = 1 / (1 + Λ(ω_o) + Λ(ω_i))` (Heitz 2014,
//!   "Understanding the Masking-Shadowing Function in Microfacet-Based BRDFs", JCGT 3(2),
//!   eq. 99), which pbrt-v4 also uses for transmission, and the distribution of visible
//!   normals `D_ωo(ω_m) = G1(ω_o)·max(0, ω_o·ω_m)·D(ω_m)/cos θ_o`.

use glam::{Vec2, Vec3A};
use std::f32::consts::PI;

/// The smallest `α` kept: Mitsuba 3's `MicrofacetDistribution` clamps to the same `1e-4`,
/// below which `D` at its peak (`1/(π α²)`) nears the f32 range when squared in a pdf.
pub const MIN_ALPHA: f32 = 1e-4;

/// Which distribution of normals.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Distribution {
    /// Trowbridge–Reitz.
    Ggx,
    /// Beckmann–Spizzichino.
    Beckmann,
}

/// An anisotropic microfacet distribution of roughness `α_x`, `α_y` (Mitsuba's `alpha_u`,
/// `alpha_v`), each at least [`MIN_ALPHA`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Microfacet {
    /// GGX or Beckmann.
    pub distribution: Distribution,
    /// Roughness along the shading frame's `x` (its tangent).
    pub alpha_x: f32,
    /// Roughness along the shading frame's `y` (its bitangent).
    pub alpha_y: f32,
}

impl Microfacet {
    /// The `distribution` of roughness `alpha_x`, `alpha_y`, each raised to [`MIN_ALPHA`]
    /// (callers reject non-positive or non-finite values before).
    #[inline]
    #[must_use]
    pub fn new(distribution: Distribution, alpha_x: f32, alpha_y: f32) -> Self {
        Self {
            distribution,
            alpha_x: alpha_x.max(MIN_ALPHA),
            alpha_y: alpha_y.max(MIN_ALPHA),
        }
    }

    /// GGX of roughness `alpha_x`, `alpha_y`.
    #[inline]
    #[must_use]
    pub fn ggx(alpha_x: f32, alpha_y: f32) -> Self {
        Self::new(Distribution::Ggx, alpha_x, alpha_y)
    }

    /// Beckmann of roughness `alpha_x`, `alpha_y`.
    #[inline]
    #[must_use]
    pub fn beckmann(alpha_x: f32, alpha_y: f32) -> Self {
        Self::new(Distribution::Beckmann, alpha_x, alpha_y)
    }

    /// True when both roughnesses are equal.
    #[inline]
    #[must_use]
    pub fn is_isotropic(&self) -> bool {
        self.alpha_x == self.alpha_y
    }

    /// The density of microfacet normals `D(ω_m)` (per solid angle, projected: `∫ D cos θ_m
    /// dω_m = 1`); 0 below the surface.
    #[inline]
    #[must_use]
    pub fn d(&self, m: Vec3A) -> f32 {
        if m.z <= 0.0 {
            return 0.0;
        }
        let (ax, ay) = (self.alpha_x, self.alpha_y);
        match self.distribution {
            Distribution::Ggx => {
                let e = (m.x / ax).powi(2) + (m.y / ay).powi(2) + m.z * m.z;
                1.0 / (PI * ax * ay * e * e)
            }
            Distribution::Beckmann => {
                let z2 = m.z * m.z;
                let e = ((m.x / ax).powi(2) + (m.y / ay).powi(2)) / z2;
                (-e).exp() / (PI * ax * ay * z2 * z2)
            }
        }
    }

    /// Smith's `Λ(ω)` (either hemisphere: it depends on `z²`); infinite at grazing.
    #[inline]
    #[must_use]
    pub fn lambda(&self, w: Vec3A) -> f32 {
        let t = (self.alpha_x * w.x).powi(2) + (self.alpha_y * w.y).powi(2);
        if t == 0.0 {
            return 0.0;
        }
        let tan2 = t / (w.z * w.z);
        if !tan2.is_finite() {
            return f32::INFINITY;
        }
        match self.distribution {
            // √(1 + x) − 1 = x / (√(1 + x) + 1) keeps its digits for small x.
            Distribution::Ggx => 0.5 * tan2 / ((1.0 + tan2).sqrt() + 1.0),
            Distribution::Beckmann => {
                let a = 1.0 / tan2.sqrt();
                if a >= 1.6 {
                    0.0
                } else {
                    (1.0 - 1.259 * a + 0.396 * a * a) / (3.535 * a + 2.181 * a * a)
                }
            }
        }
    }

    /// The masking function `G1(ω) = 1 / (1 + Λ(ω))`.
    #[inline]
    #[must_use]
    pub fn g1(&self, w: Vec3A) -> f32 {
        1.0 / (1.0 + self.lambda(w))
    }

    /// The height-correlated masking-shadowing function `G2 = 1 / (1 + Λ(ω_o) + Λ(ω_i))`.
    #[inline]
    #[must_use]
    pub fn g2(&self, wo: Vec3A, wi: Vec3A) -> f32 {
        1.0 / (1.0 + self.lambda(wo) + self.lambda(wi))
    }

    /// The density of the normals visible from `wo` (`wo.z > 0`):
    /// `D_ωo(ω_m) = G1(ω_o)·max(0, ω_o·ω_m)·D(ω_m)/cos θ_o`.
    #[inline]
    #[must_use]
    pub fn d_visible(&self, wo: Vec3A, m: Vec3A) -> f32 {
        let c = wo.dot(m);
        if !(wo.z > 0.0 && c > 0.0) {
            return 0.0;
        }
        self.g1(wo) * c * self.d(m) / wo.z
    }

    /// A normal drawn from `D_ωo` (`wo.z > 0`) by Heitz's (2018) listing 1: stretch `ω_o` to
    /// the unit-roughness configuration, sample the projected hemisphere it sees (a disk of
    /// which the part behind the hemisphere's edge is squeezed), unstretch.
    #[inline]
    #[must_use]
    pub fn sample_visible(&self, wo: Vec3A, u: Vec2) -> Vec3A {
        match self.distribution {
            Distribution::Ggx => self.sample_visible_ggx(wo, u),
            Distribution::Beckmann => self.sample_visible_beckmann(wo, u),
        }
    }

    /// Beckmann's visible normals as Mitsuba 3's `MicrofacetDistribution::sample` draws them:
    /// stretch `ω_o` to unit roughness, draw the slopes `(x̃, ỹ)` a unit-roughness surface
    /// shows it, rotate them to `ω_o`'s azimuth, unstretch, and take the normal
    /// `(−x̃, −ỹ, 1)`. The slope across the azimuth is Gaussian (`erf⁻¹(2u − 1)`); the one
    /// along it solves `1 + x + tan θ e^{−erf⁻¹(x)²}/√π = u·(1 + erf(cot θ) + tan θ
    /// e^{−cot²θ}/√π)` for `x = erf(x̃)` by Newton's method from the exact solution at
    /// grazing.
    fn sample_visible_beckmann(&self, wo: Vec3A, u: Vec2) -> Vec3A {
        let (ax, ay) = (f64::from(self.alpha_x), f64::from(self.alpha_y));
        let w = glam::DVec3::new(ax * f64::from(wo.x), ay * f64::from(wo.y), f64::from(wo.z))
            .normalize();
        let sin_t = (w.x * w.x + w.y * w.y).sqrt();
        let (cos_p, sin_p) = if sin_t > 0.0 {
            (w.x / sin_t, w.y / sin_t)
        } else {
            (1.0, 0.0)
        };
        let cos_t = w.z;
        let tan_t = sin_t / cos_t;
        let cot_t = 1.0 / tan_t;
        let inv_sqrt_pi = 1.0 / std::f64::consts::PI.sqrt();
        let u = glam::DVec2::new(f64::from(u.x), f64::from(u.y))
            .clamp(glam::DVec2::splat(1e-6), glam::DVec2::splat(1.0 - 1e-6));
        let maxval = erf(cot_t);
        let mut x = maxval - (maxval + 1.0) * erf((-u.x.ln()).sqrt());
        let target = u.x * (1.0 + maxval + inv_sqrt_pi * tan_t * (-cot_t * cot_t).exp());
        for _ in 0..3 {
            let slope = erfinv(x);
            let value = 1.0 + x + inv_sqrt_pi * tan_t * (-slope * slope).exp() - target;
            let derivative = 1.0 - slope * tan_t;
            x -= value / derivative;
        }
        let (s1, s2) = (erfinv(x), erfinv(2.0 * u.y - 1.0));
        let sx = (cos_p * s1 - sin_p * s2) * ax;
        let sy = (sin_p * s1 + cos_p * s2) * ay;
        let m = glam::DVec3::new(-sx, -sy, 1.0).normalize();
        Vec3A::new(m.x as f32, m.y as f32, m.z as f32)
    }

    /// GGX's visible normals (Heitz 2018, listing 1).
    fn sample_visible_ggx(&self, wo: Vec3A, u: Vec2) -> Vec3A {
        let (ax, ay) = (self.alpha_x, self.alpha_y);
        // Section 3.2: the view direction in the hemisphere configuration.
        let vh = Vec3A::new(ax * wo.x, ay * wo.y, wo.z).normalize();
        // Section 4.1: an orthonormal basis around it (the first vector horizontal).
        let len2 = vh.x * vh.x + vh.y * vh.y;
        let t1 = if len2 > 0.0 {
            Vec3A::new(-vh.y, vh.x, 0.0) / len2.sqrt()
        } else {
            Vec3A::X
        };
        let t2 = vh.cross(t1);
        // Section 4.2: a point of the projected area, uniform on a disk, its lower half
        // squeezed onto the part the hemisphere's silhouette leaves visible.
        let r = u.x.sqrt();
        let (sp, cp) = raycast_core::sin_cos_turn(u.y);
        let p1 = r * cp;
        let s = 0.5 * (1.0 + vh.z);
        let p2 = (1.0 - s) * (1.0 - p1 * p1).max(0.0).sqrt() + s * r * sp;
        // Section 4.3: reprojection onto the hemisphere.
        let nh = p1 * t1 + p2 * t2 + (1.0 - p1 * p1 - p2 * p2).max(0.0).sqrt() * vh;
        // Section 3.4: back to the ellipsoid configuration.
        Vec3A::new(ax * nh.x, ay * nh.y, nh.z.max(0.0)).normalize()
    }
}

/// The error function: `1 − erfc(x)` by Numerical Recipes' `erfcc` (Press et al., §6.2, a
/// Chebyshev fit of fractional error below 1.2·10⁻⁷ everywhere, so the tails keep their
/// digits).
fn erf(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let c = [
        -1.265_512_23,
        1.000_023_68,
        0.374_091_96,
        0.096_784_18,
        -0.186_288_06,
        0.278_868_07,
        -1.135_203_98,
        1.488_515_87,
        -0.822_152_23,
        0.170_872_77,
    ];
    let poly = c.iter().rev().fold(0.0, |acc, &c| acc * t + c);
    let erfc = t * (-z * z + poly).exp();
    if x >= 0.0 { 1.0 - erfc } else { erfc - 1.0 }
}

/// The inverse error function on `(−1, 1)`: Giles 2010 ("Approximating the erfinv
/// function", GPU Computing Gems), single-precision version (relative error below
/// 4·10⁻⁷), evaluated in f64.
fn erfinv(x: f64) -> f64 {
    let x = x.clamp(-1.0 + 1e-15, 1.0 - 1e-15);
    let w = -((1.0 - x) * (1.0 + x)).ln();
    let p = if w < 5.0 {
        let w = w - 2.5;
        [
            2.810_226_36e-08,
            3.432_739_39e-07,
            -3.523_387_7e-06,
            -4.391_506_54e-06,
            0.000_218_580_87,
            -0.001_253_725_03,
            -0.004_177_681_64,
            0.246_640_727,
            1.501_409_41,
        ]
        .iter()
        .fold(0.0, |acc, &c| acc * w + c)
    } else {
        let w = w.sqrt() - 3.0;
        [
            -0.000_200_214_257,
            0.000_100_950_558,
            0.001_349_343_22,
            -0.003_673_428_44,
            0.005_739_507_73,
            -0.007_622_461_3,
            0.009_438_870_47,
            1.001_674_06,
            2.832_976_82,
        ]
        .iter()
        .fold(0.0, |acc, &c| acc * w + c)
    };
    p * x
}
