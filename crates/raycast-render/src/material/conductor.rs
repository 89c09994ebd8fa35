//! Conductors: Fresnel reflectance of a complex index of refraction (pbrt-v4 §9.4,
//! `FrComplex`), the named metals of Mitsuba 3, the smooth conductor (a delta BSDF:
//! `f = F(cos θ_o)·s·δ(ω_i − reflect(ω_o))/|cos θ_i|`) and the rough one, a microfacet
//! BRDF `f = D(ω_h)·G2(ω_o, ω_i)·F(ω_o·ω_h)·s / (4 cos θ_o cos θ_i)` with `ω_h` the half
//! vector (Walter et al. 2007, eq. 20), sampled by visible normals, so that the weight
//! `f·cos θ_i/pdf` is `F·s·G2/G1(ω_o)` (pbrt-v4 §9.6.5); `s` is the `specular` multiplier
//! (Mitsuba's `specular_reflectance`).

use super::MaterialError;
use super::microfacet::Microfacet;
use glam::{Vec2, Vec3, Vec3A};

/// `a + i b`, just what [`fresnel_complex`] needs.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Complex {
    re: f32,
    im: f32,
}

impl Complex {
    const fn new(re: f32, im: f32) -> Self {
        Self { re, im }
    }
    fn add(self, o: Self) -> Self {
        Self::new(self.re + o.re, self.im + o.im)
    }
    fn sub(self, o: Self) -> Self {
        Self::new(self.re - o.re, self.im - o.im)
    }
    fn mul(self, o: Self) -> Self {
        Self::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
    fn scale(self, s: f32) -> Self {
        Self::new(self.re * s, self.im * s)
    }
    fn div(self, o: Self) -> Self {
        let d = o.norm();
        Self::new(
            (self.re * o.re + self.im * o.im) / d,
            (self.im * o.re - self.re * o.im) / d,
        )
    }
    /// `|z|²`.
    fn norm(self) -> f32 {
        self.re * self.re + self.im * self.im
    }
    /// The principal square root (pbrt-v4's `pstd::sqrt` of a complex number).
    fn sqrt(self) -> Self {
        let n = self.norm().sqrt();
        if n == 0.0 {
            return Self::new(0.0, 0.0);
        }
        let t1 = (0.5 * (n + self.re.abs())).sqrt();
        let t2 = 0.5 * self.im / t1;
        if self.re >= 0.0 {
            Self::new(t1, t2)
        } else {
            Self::new(t2.abs(), t1.copysign(self.im))
        }
    }
}

/// Unpolarised Fresnel reflectance of a conductor of complex relative index `η + i k` at
/// incidence `cos_i` (clamped to `[0, 1]`): pbrt-v4's `FrComplex`, the mean of
/// `|r_∥|²` and `|r_⊥|²` with the complex Snell cosine `cos θ_t = √(1 − sin²θ_i/η̃²)`.
#[inline]
#[must_use]
pub fn fresnel_complex(cos_i: f32, eta: f32, k: f32) -> f32 {
    let c = cos_i.clamp(0.0, 1.0);
    let eta = Complex::new(eta, k);
    let sin2_t = Complex::new(1.0 - c * c, 0.0).div(eta.mul(eta));
    let cos_t = Complex::new(1.0, 0.0).sub(sin2_t).sqrt();
    let ec = eta.scale(c);
    let r_parl = ec.sub(cos_t).div(ec.add(cos_t));
    let ect = eta.mul(cos_t);
    let ci = Complex::new(c, 0.0);
    let r_perp = ci.sub(ect).div(ci.add(ect));
    0.5 * (r_parl.norm() + r_perp.norm())
}

/// [`fresnel_complex`] per RGB channel.
#[inline]
#[must_use]
pub fn fresnel_conductor(cos_i: f32, eta: Vec3, k: Vec3) -> Vec3 {
    Vec3::new(
        fresnel_complex(cos_i, eta.x, k.x),
        fresnel_complex(cos_i, eta.y, k.y),
        fresnel_complex(cos_i, eta.z, k.z),
    )
}

/// The named metals of Mitsuba 3's `conductor` and `roughconductor` (`material`): the
/// complex index `η + i k` per linear RGB channel, as Mitsuba 3's `scalar_rgb` variant
/// builds them from the spectra in its `resources/data/ior/` (`NAME.eta.spd`,
/// `NAME.k.spd`, the same data pbrt ships, from the Luxpop database after Palik et al.):
/// read with `mi.traverse(mi.load_dict({'type': 'conductor', 'material': NAME}))`
/// (`eta.value`, `k.value`), Mitsuba 3 as `pip install mitsuba` gives it; where Mitsuba
/// clamps an out-of-gamut colour (it warns) the clamped value is what it renders with and
/// what is written here. `benches/mitsuba/suite.py --check` compares a few of them with
/// the installed Mitsuba at run time. `"none"` (`η = 0`, `k = 1`: a reflectance of exactly
/// 1) is not in the table; [`metal`] answers it. Sorted by name, ignoring case.
pub const METALS: &[(&str, [f32; 3], [f32; 3])] = &[
    (
        "a-C",
        [2.9440458, 2.2271364, 1.9681617],
        [0.8874649, 0.7992985, 0.81529],
    ),
    (
        "Ag",
        [0.1552762, 0.116727956, 0.13838764],
        [4.8283544, 3.1222224, 2.1469011],
    ),
    (
        "Al",
        [1.6575009, 0.8804047, 0.52124447],
        [9.223811, 6.269502, 4.837004],
    ),
    (
        "AlAs",
        [3.605296, 3.2329378, 2.2163186],
        [0.0006794373, 0.0, 0.007512709],
    ),
    (
        "AlAs_palik",
        [3.605296, 3.2329378, 2.2163186],
        [0.0006794373, 0.0, 0.007512709],
    ),
    (
        "AlSb",
        [0.0, 4.1393747, 4.6692543],
        [0.0, 0.09400908, 1.30057],
    ),
    (
        "AlSb_palik",
        [0.0, 4.1393747, 4.6692543],
        [0.0, 0.09400908, 1.30057],
    ),
    (
        "Au",
        [0.14303598, 0.37530708, 1.4420453],
        [3.982997, 2.3855565, 1.6033592],
    ),
    (
        "Be",
        [4.1850123, 3.1850293, 2.7840612],
        [3.835466, 3.0101223, 2.868994],
    ),
    (
        "Be_palik",
        [4.1850123, 3.1850293, 2.7840612],
        [3.835466, 3.0101223, 2.868994],
    ),
    (
        "Cr",
        [4.3696675, 2.9165053, 1.6549046],
        [5.206547, 4.231306, 3.7546988],
    ),
    ("CsI", [2.1448996, 1.7023189, 1.6624272], [0.0, 0.0, 0.0]),
    (
        "CsI_palik",
        [2.1448996, 1.7023189, 1.6624272],
        [0.0, 0.0, 0.0],
    ),
    (
        "Cu",
        [0.20100547, 0.9237495, 1.1022154],
        [3.9132621, 2.4530451, 2.1420898],
    ),
    (
        "Cu2O",
        [3.5517726, 2.9498696, 2.7518754],
        [0.11420702, 0.19389686, 0.6061339],
    ),
    (
        "Cu2O_palik",
        [3.5517726, 2.9498696, 2.7518754],
        [0.11420702, 0.19389686, 0.6061339],
    ),
    (
        "Cu_palik",
        [0.21322851, 0.9197154, 1.1024108],
        [3.9218733, 2.4573317, 2.136584],
    ),
    (
        "CuO",
        [3.247541, 2.4478052, 2.2102196],
        [0.52108955, 0.57003075, 0.72217894],
    ),
    (
        "CuO_palik",
        [3.247541, 2.4478052, 2.2102196],
        [0.52108955, 0.57003075, 0.72217894],
    ),
    ("d-C", [2.7087197, 2.3188257, 2.2288976], [0.0, 0.0, 0.0]),
    (
        "d-C_palik",
        [2.7087197, 2.3188257, 2.2288976],
        [0.0, 0.0, 0.0],
    ),
    (
        "Hg",
        [2.3989387, 1.440028, 0.9095704],
        [6.327587, 4.371925, 3.4217637],
    ),
    (
        "Hg_palik",
        [2.3989387, 1.440028, 0.9095704],
        [6.327587, 4.371925, 3.4217637],
    ),
    (
        "HgTe",
        [4.77904, 3.2311962, 2.6599011],
        [1.6316127, 1.5808104, 1.7292874],
    ),
    (
        "HgTe_palik",
        [4.77904, 3.2311962, 2.6599011],
        [1.6316127, 1.5808104, 1.7292874],
    ),
    (
        "Ir",
        [3.0863, 2.0821905, 1.6179146],
        [5.592153, 4.067088, 3.267312],
    ),
    (
        "Ir_palik",
        [3.0863, 2.0821905, 1.6179146],
        [5.592153, 4.067088, 3.267312],
    ),
    (
        "K",
        [0.06404319, 0.046409767, 0.038184915],
        [2.1041996, 1.34894, 0.9131259],
    ),
    (
        "K_palik",
        [0.06404319, 0.046409767, 0.038184915],
        [2.1041996, 1.34894, 0.9131259],
    ),
    (
        "Li",
        [0.26579094, 0.19561832, 0.22094862],
        [3.540155, 2.3111234, 1.6686072],
    ),
    (
        "Li_palik",
        [0.26579094, 0.19561832, 0.22094862],
        [3.540155, 2.3111234, 1.6686072],
    ),
    (
        "MgO",
        [2.0895839, 1.6507235, 1.594879],
        [4.3326952e-12, 0.0, 2.4986457e-11],
    ),
    (
        "MgO_palik",
        [2.0895839, 1.6507235, 1.594879],
        [4.3326952e-12, 0.0, 2.4986457e-11],
    ),
    (
        "Mo",
        [4.483974, 3.5251307, 2.7763104],
        [4.1114373, 3.420827, 3.1506073],
    ),
    (
        "Mo_palik",
        [4.483974, 3.5251307, 2.7763104],
        [4.1114373, 3.420827, 3.1506073],
    ),
    (
        "Na_palik",
        [0.060269356, 0.056140948, 0.061988432],
        [3.1792734, 2.1124904, 1.5790411],
    ),
    (
        "Nb",
        [3.420074, 2.7900932, 2.3956294],
        [3.4413946, 2.7376661, 2.5797458],
    ),
    (
        "Nb_palik",
        [3.420074, 2.7900932, 2.3956294],
        [3.4413946, 2.7376661, 2.5797458],
    ),
    (
        "Ni_palik",
        [2.3673046, 1.6633731, 1.4670781],
        [4.4988117, 3.050153, 2.3454392],
    ),
    (
        "Rh",
        [2.5857935, 1.8602164, 1.5542634],
        [6.7822604, 4.702987, 3.976073],
    ),
    (
        "Rh_palik",
        [2.5857935, 1.8602164, 1.5542634],
        [6.7822604, 4.702987, 3.976073],
    ),
    (
        "Se",
        [4.0583115, 2.842935, 2.8208535],
        [0.75404954, 0.6384435, 0.52180755],
    ),
    (
        "Se_palik",
        [4.0583115, 2.842935, 2.8208535],
        [0.75404954, 0.6384435, 0.52180755],
    ),
    (
        "SiC",
        [3.1723416, 2.5259717, 2.4793706],
        [7.5376636e-07, 0.0, 1.0192531e-05],
    ),
    (
        "SiC_palik",
        [3.1723416, 2.5259717, 2.4793706],
        [7.5376636e-07, 0.0, 1.0192531e-05],
    ),
    ("SnTe", [4.5242496, 1.981645, 1.2815913], [0.0, 0.0, 0.0]),
    (
        "SnTe_palik",
        [4.5242496, 1.981645, 1.2815913],
        [0.0, 0.0, 0.0],
    ),
    (
        "Ta",
        [2.062721, 2.3929389, 2.6279287],
        [2.4083598, 1.7414864, 1.9470278],
    ),
    (
        "Ta_palik",
        [2.062721, 2.3929389, 2.6279287],
        [2.4083598, 1.7414864, 1.9470278],
    ),
    (
        "Te",
        [7.3902335, 4.482105, 2.637106],
        [3.2560222, 3.5270588, 3.2920542],
    ),
    (
        "Te_palik",
        [7.3902335, 4.482105, 2.637106],
        [3.2560222, 3.5270588, 3.2920542],
    ),
    ("ThF4", [1.8307136, 1.4422286, 1.3876476], [0.0, 0.0, 0.0]),
    (
        "ThF4_palik",
        [1.8307136, 1.4422286, 1.3876476],
        [0.0, 0.0, 0.0],
    ),
    (
        "TiC",
        [3.7005284, 2.8374221, 2.582287],
        [3.265635, 2.3515892, 2.1727905],
    ),
    (
        "TiC_palik",
        [3.7005284, 2.8374221, 2.582287],
        [3.265635, 2.3515892, 2.1727905],
    ),
    (
        "TiN",
        [1.6484497, 1.150516, 1.3798234],
        [3.368328, 1.9434981, 1.1020677],
    ),
    (
        "TiN_palik",
        [1.6484497, 1.150516, 1.3798234],
        [3.368328, 1.9434981, 1.1020677],
    ),
    (
        "TiO2",
        [3.45661, 2.8017359, 2.905175],
        [0.00010526484, 0.0, 0.0006528865],
    ),
    (
        "TiO2_palik",
        [3.45661, 2.8017359, 2.905175],
        [0.00010526484, 0.0, 0.0006528865],
    ),
    (
        "V_palik",
        [4.277582, 3.5129488, 2.7610714],
        [3.4913008, 2.8894548, 3.111522],
    ),
    (
        "VC",
        [3.657566, 2.752736, 2.532672],
        [3.0683007, 2.1986873, 1.9631927],
    ),
    (
        "VC_palik",
        [3.657566, 2.752736, 2.532672],
        [3.0683007, 2.1986873, 1.9631927],
    ),
    (
        "VN",
        [2.8656023, 2.119189, 1.9400911],
        [3.0322425, 2.0561156, 1.6163063],
    ),
    (
        "VN_palik",
        [2.8656023, 2.119189, 1.9400911],
        [3.0322425, 2.0561156, 1.6163063],
    ),
    (
        "W",
        [4.3708167, 3.3002465, 2.9984074],
        [3.5006406, 2.604874, 2.2732332],
    ),
];

/// The complex index `(η, k)` of a metal named as Mitsuba 3 names it (`"none"` included:
/// `η = 0`, `k = 1`, a perfect reflector); `None` for an unknown name.
#[must_use]
pub fn metal(name: &str) -> Option<(Vec3, Vec3)> {
    if name == "none" {
        return Some((Vec3::ZERO, Vec3::ONE));
    }
    METALS
        .iter()
        .find(|m| m.0 == name)
        .map(|&(_, eta, k)| (Vec3::from(eta), Vec3::from(k)))
}

/// A smooth conductor: the delta reflection of reflectance `F(cos θ_o)·specular`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Conductor {
    /// Real part of the relative index per channel.
    pub eta: Vec3,
    /// Imaginary part (extinction) per channel.
    pub k: Vec3,
    /// A multiplier of the reflectance (Mitsuba's `specular_reflectance`).
    pub specular: Vec3,
    /// False: the back side (`ω_o` below the shading surface) reflects nothing.
    pub two_sided: bool,
}

impl Conductor {
    /// A conductor of index `eta + i k` (each channel finite, non-negative and not both
    /// zero) and `specular` multiplier (each channel in `[0, 1]`).
    pub fn new(eta: Vec3, k: Vec3, specular: Vec3, two_sided: bool) -> Result<Self, MaterialError> {
        let eta = super::colour(eta, "eta")?;
        let k = super::colour(k, "k")?;
        if (0..3).any(|c| eta[c] == 0.0 && k[c] == 0.0) {
            return Err(MaterialError::ZeroIndex);
        }
        Ok(Self {
            eta,
            k,
            specular: super::unit_colour(specular, "specular")?,
            two_sided,
        })
    }

    /// The reflectance at incidence `cos` (against the normal of `ω_o`'s side).
    #[inline]
    #[must_use]
    pub fn reflectance(&self, cos: f32) -> Vec3 {
        fresnel_conductor(cos, self.eta, self.k) * self.specular
    }
}

/// A rough conductor: microfacets (GGX or Beckmann) of a [`Conductor`]'s index.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoughConductor {
    /// The index, multiplier and sidedness.
    pub conductor: Conductor,
    /// The microfacet distribution.
    pub microfacet: Microfacet,
}

impl RoughConductor {
    /// `f(ω_o, ω_i)` for both directions above the surface.
    #[inline]
    pub(super) fn eval(&self, wo: Vec3A, wi: Vec3A) -> Vec3 {
        let h = (wo + wi).normalize_or_zero();
        let c = wo.dot(h);
        if !(c > 0.0) {
            return Vec3::ZERO;
        }
        let d = self.microfacet.d(h);
        let g = self.microfacet.g2(wo, wi);
        self.conductor.reflectance(c) * (d * g / (4.0 * wo.z * wi.z))
    }

    /// The density of [`RoughConductor::sample`]: `D_ωo(ω_h) / (4 ω_o·ω_h)`, the visible
    /// normals' density times the Jacobian of reflection.
    #[inline]
    pub(super) fn pdf(&self, wo: Vec3A, wi: Vec3A) -> f32 {
        let h = (wo + wi).normalize_or_zero();
        let c = wo.dot(h);
        if !(c > 0.0) {
            return 0.0;
        }
        self.microfacet.d_visible(wo, h) / (4.0 * c)
    }

    /// A visible normal, the mirror direction about it, and the weight `F·s·G2/G1(ω_o)`.
    #[inline]
    pub(super) fn sample(&self, wo: Vec3A, u: Vec2) -> Option<(Vec3A, Vec3, f32)> {
        let m = self.microfacet.sample_visible(wo, u);
        let c = wo.dot(m);
        let wi = super::reflect(wo, m);
        if !(wi.z > 0.0 && c > 0.0) {
            return None;
        }
        let pdf = self.microfacet.d_visible(wo, m) / (4.0 * c);
        if !(pdf > 0.0) {
            return None;
        }
        let weight =
            self.conductor.reflectance(c) * (self.microfacet.g2(wo, wi) / self.microfacet.g1(wo));
        Some((wi, weight, pdf))
    }
}
