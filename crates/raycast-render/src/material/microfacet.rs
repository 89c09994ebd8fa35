//! The Trowbridge–Reitz (GGX) microfacet distribution, anisotropic (Walter et al. 2007,
//! "Microfacet Models for Refraction through Rough Surfaces"; pbrt-v4 §9.6), in the local
//! shading frame (`z` the macro normal, `α_x` along the frame's `x`, `α_y` along `y`):
//! - `D(ω_m) = 1 / (π α_x α_y cos⁴θ_m (1 + tan²θ_m (cos²φ_m/α_x² + sin²φ_m/α_y²))²)`,
//!   written as `1 / (π α_x α_y (x²/α_x² + y²/α_y² + z²)²)` of the unit `ω_m`;
//! - Smith's `Λ(ω) = (√(1 + (α_x² x² + α_y² y²)/z²) − 1) / 2`, the masking
//!   `G1(ω) = 1 / (1 + Λ(ω))` and the height-correlated masking-shadowing
//!   `G2(ω_o, ω_i) = 1 / (1 + Λ(ω_o) + Λ(ω_i))` (Heitz 2014, "Understanding the
//!   Masking-Shadowing Function in Microfacet-Based BRDFs", JCGT 3(2), eq. 99), which pbrt-v4
//!   also uses for transmission;
//! - the distribution of visible normals `D_ωo(ω_m) = G1(ω_o)·max(0, ω_o·ω_m)·D(ω_m)/cos θ_o`
//!   and its exact sampling (Heitz 2018, "Sampling the GGX Distribution of Visible Normals",
//!   JCGT 7(4), listing 1).

use glam::{Vec2, Vec3A};
use std::f32::consts::{PI, TAU};

/// The smallest `α` kept: Mitsuba 3's `MicrofacetDistribution` clamps to the same `1e-4`,
/// below which `D` at its peak (`1/(π α²)`) nears the f32 range when squared in a pdf.
pub const MIN_ALPHA: f32 = 1e-4;

/// An anisotropic GGX distribution of roughness `α_x`, `α_y` (Mitsuba's `alpha_u`,
/// `alpha_v`), each at least [`MIN_ALPHA`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ggx {
    /// Roughness along the shading frame's `x` (its tangent).
    pub alpha_x: f32,
    /// Roughness along the shading frame's `y` (its bitangent).
    pub alpha_y: f32,
}

impl Ggx {
    /// The distribution of roughness `alpha_x`, `alpha_y`, each raised to [`MIN_ALPHA`]
    /// (callers reject non-positive or non-finite values before).
    #[inline]
    #[must_use]
    pub fn new(alpha_x: f32, alpha_y: f32) -> Self {
        Self {
            alpha_x: alpha_x.max(MIN_ALPHA),
            alpha_y: alpha_y.max(MIN_ALPHA),
        }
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
        let e = (m.x / ax).powi(2) + (m.y / ay).powi(2) + m.z * m.z;
        1.0 / (PI * ax * ay * e * e)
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
        // √(1 + x) − 1 = x / (√(1 + x) + 1) keeps its digits for small x.
        0.5 * tan2 / ((1.0 + tan2).sqrt() + 1.0)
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
        let (sp, cp) = (TAU * u.y).sin_cos();
        let p1 = r * cp;
        let s = 0.5 * (1.0 + vh.z);
        let p2 = (1.0 - s) * (1.0 - p1 * p1).max(0.0).sqrt() + s * r * sp;
        // Section 4.3: reprojection onto the hemisphere.
        let nh = p1 * t1 + p2 * t2 + (1.0 - p1 * p1 - p2 * p2).max(0.0).sqrt() * vh;
        // Section 3.4: back to the ellipsoid configuration.
        Vec3A::new(ax * nh.x, ay * nh.y, nh.z.max(0.0)).normalize()
    }
}
