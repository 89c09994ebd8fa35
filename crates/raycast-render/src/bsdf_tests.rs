//! Tests of the microfacet, conductor, rough and thin glass and plastic BSDFs
//! (`material/`): χ² of every rough BSDF's sampling against its pdf (the machinery and its
//! power: `light_tests::chi2_check`), at grazing to normal incidence, α from 0.01 to 1 and
//! anisotropic; the pdfs' integrals; weight = f·|cos|/pdf; reciprocity; energy; the smooth
//! limit α → 0; plastic against Mitsuba 3's formulas evaluated here in f64; the one-sided
//! back; the complex Fresnel against Mitsuba's closed form; and each kind under every
//! integrator.

use crate::light_tests::{assert_estimate, chi2_check, dir, mean_se};
use crate::tests::Sphere;
use crate::*;
use glam::{Vec2, Vec3, Vec3A};
use raycast_core::Frame;
use std::f32::consts::{PI, TAU};

fn au(specular: Vec3, two_sided: bool) -> Conductor {
    let (eta, k) = metal("Au").unwrap();
    Conductor::new(eta, k, specular, two_sided).unwrap()
}

fn perfect() -> Conductor {
    Conductor::new(Vec3::ZERO, Vec3::ONE, Vec3::ONE, true).unwrap()
}

fn rough_conductor(c: Conductor, ax: f32, ay: f32) -> Material {
    Material::RoughConductor(RoughConductor {
        conductor: c,
        microfacet: Microfacet::ggx(ax, ay),
    })
}

fn rough_glass(ior: f32, ax: f32, ay: f32) -> Material {
    Material::RoughGlass(RoughGlass::new(ior, Microfacet::ggx(ax, ay)).unwrap())
}

fn coating(nonlinear: bool) -> Coating {
    Coating::new(Vec3::new(0.6, 0.3, 0.1), Vec3::ONE, 1.49, nonlinear, true).unwrap()
}

fn plastic(nonlinear: bool) -> Material {
    Material::Plastic(Plastic {
        coating: coating(nonlinear),
    })
}

fn rough_plastic(alpha: f32) -> Material {
    Material::RoughPlastic(
        RoughPlastic::new(coating(false), Microfacet::ggx(alpha, alpha)).unwrap(),
    )
}

/// A grid over the sphere of directions around `centre`: polar angle `θ' = π t^p` for `t`
/// in `nt` even steps (`p > 1` crowds bins near `centre`, so a lobe of width 0.01 still
/// spans many), azimuth in `np` even steps. `integrate` sums `g(ω) dω` over each bin by
/// the midpoint rule on `sub × sub` cells of `(t, φ')`.
struct Grid {
    frame: Frame,
    p: f32,
    nt: usize,
    np: usize,
}

impl Grid {
    fn new(centre: Vec3A, p: f32) -> Self {
        Self {
            frame: Frame::from_z(centre.normalize()),
            p,
            nt: 24,
            np: 40,
        }
    }

    fn bin(&self, w: Vec3A) -> usize {
        let l = self.frame.to_local(w);
        // atan2, not acos: the innermost rings are narrower than f32's resolution of cos θ'.
        let theta = (l.x * l.x + l.y * l.y).sqrt().atan2(l.z);
        let t = (theta / PI).powf(1.0 / self.p);
        let phi = l.y.atan2(l.x).rem_euclid(TAU);
        let i = ((t * self.nt as f32) as usize).min(self.nt - 1);
        let j = ((phi / TAU * self.np as f32) as usize).min(self.np - 1);
        i * self.np + j
    }

    fn integrate(&self, sub: usize, g: impl Fn(Vec3A) -> f64) -> Vec<f64> {
        let mut out = vec![0f64; self.nt * self.np];
        let (dt, dp) = (
            1.0 / (self.nt * sub) as f64,
            TAU as f64 / (self.np * sub) as f64,
        );
        for i in 0..self.nt * sub {
            let t = (i as f64 + 0.5) * dt;
            let theta = std::f64::consts::PI * t.powf(f64::from(self.p));
            // dθ/dt = π p t^(p−1); dω = sin θ dθ dφ.
            let jac = std::f64::consts::PI * f64::from(self.p) * t.powf(f64::from(self.p) - 1.0);
            let w_t = theta.sin() * jac * dt * dp;
            for j in 0..self.np * sub {
                let phi = (j as f64 + 0.5) * dp;
                let l = dir(theta as f32, phi as f32);
                let w = self.frame.to_world(l);
                out[(i / sub) * self.np + j / sub] += g(w) * w_t;
            }
        }
        out
    }
}

/// Draws `n` samples of `m` at `wo` and checks: each sample's pdf is `m.pdf`, its weight
/// `f·|cos|/pdf` (delta samples aside); the directions follow the pdf (χ² on `grid`); the
/// pdf integrates to the share of draws that gave a non-delta direction (within 4 binomial
/// standard errors and the quadrature's 0.3 %).
fn check_sampling(what: &str, m: &Material, wo: Vec3A, grid: &Grid, seed: u64) {
    let n = 200_000usize;
    let mut counts = vec![0f64; grid.nt * grid.np];
    let mut sampler = Sampler::new(seed, 3, 4321);
    let mut drawn = 0usize;
    for _ in 0..n {
        let u = sampler.next_2d();
        let uc = sampler.next_1d();
        let Some(s) = m.sample(wo, u, uc) else {
            continue;
        };
        if s.delta {
            continue;
        }
        // 5e-3: the sampled microfacet normal and the half vector `pdf` rebuilds from
        // `ω_i` differ by rounding, which Fresnel's square-root edge at the critical angle
        // (total internal reflection) magnifies to a few 1e-3; 1e-6 more in the far tail,
        // where the pdf is 1e-5 and a sample an ulp from that edge differs by 0.7 %.
        let pdf = m.pdf(wo, s.wi);
        assert!(
            (s.pdf - pdf).abs() <= 5e-3 * pdf + 1e-6,
            "{what}: sampled pdf {} vs pdf {pdf} at {}",
            s.pdf,
            s.wi
        );
        let w = m.eval(wo, s.wi) * s.wi.z.abs() / pdf;
        assert!(
            (s.weight - w).abs().max_element() <= 5e-3 * w.max_element().max(1e-3),
            "{what}: weight {} vs f·cos/pdf {w} at {}",
            s.weight,
            s.wi
        );
        drawn += 1;
        counts[grid.bin(s.wi)] += 1.0;
    }
    let expected: Vec<f64> = grid
        .integrate(10, |w| f64::from(m.pdf(wo, w)))
        .into_iter()
        .map(|e| e * n as f64)
        .collect();
    let total: f64 = expected.iter().sum();
    let p = drawn as f64 / n as f64;
    let se = (n as f64 * p * (1.0 - p)).sqrt();
    assert!(
        (total - drawn as f64).abs() <= 4.0 * se + 3e-3 * n as f64,
        "{what}: ∫pdf = {:.5}, drawn {:.5}",
        total / n as f64,
        p
    );
    chi2_check(what, &counts, &expected);
}

fn mirror(wo: Vec3A) -> Vec3A {
    Vec3A::new(-wo.x, -wo.y, wo.z)
}

#[test]
fn rough_conductor_samples_its_pdf() {
    let c = au(Vec3::ONE, true);
    for (ax, ay, p) in [
        (0.01, 0.01, 3.0),
        (0.3, 0.3, 1.5),
        (1.0, 1.0, 1.0),
        (0.05, 0.4, 2.0),
    ] {
        let m = rough_conductor(c, ax, ay);
        for deg in [5.0f32, 45.0, 80.0] {
            let wo = dir(deg.to_radians(), 0.9);
            let what = format!("rough conductor α = ({ax}, {ay}) at {deg}°");
            check_sampling(&what, &m, wo, &Grid::new(mirror(wo), p), deg as u64);
            // Seen from below (two-sided), the same lobe mirrored.
            if deg == 45.0 {
                check_sampling(&what, &m, -wo, &Grid::new(-mirror(wo), p), 99);
            }
        }
    }
}

#[test]
fn beckmann_samples_its_pdf() {
    // Beckmann's visible normals (Mitsuba's numerical inversion) against its pdf: a conductor
    // narrow, rough and anisotropic, glass from both sides, a rough plastic.
    let c = au(Vec3::ONE, true);
    for (ax, ay, p) in [(0.05, 0.05, 2.0), (0.6, 0.6, 1.0), (0.1, 0.4, 1.5)] {
        let m = Material::RoughConductor(RoughConductor {
            conductor: c,
            microfacet: Microfacet::beckmann(ax, ay),
        });
        for deg in [10.0f32, 60.0, 85.0] {
            let wo = dir(deg.to_radians(), 0.9);
            let what = format!("Beckmann conductor α = ({ax}, {ay}) at {deg}°");
            check_sampling(&what, &m, wo, &Grid::new(mirror(wo), p), deg as u64);
        }
    }
    let g = Material::RoughGlass(RoughGlass::new(1.5, Microfacet::beckmann(0.3, 0.3)).unwrap());
    for side in [1.0f32, -1.0] {
        let wo = dir(0.7, 0.4) * side;
        check_sampling("Beckmann glass", &g, wo, &Grid::new(Vec3A::Z, 1.0), 7);
    }
    let p = Material::RoughPlastic(
        RoughPlastic::new(coating(false), Microfacet::beckmann(0.3, 0.3)).unwrap(),
    );
    check_sampling(
        "Beckmann plastic",
        &p,
        dir(0.9, 0.1),
        &Grid::new(Vec3A::Z, 1.0),
        8,
    );
}

#[test]
fn rough_glass_samples_its_pdf() {
    for (ax, ay, p) in [
        (0.1, 0.1, 1.5),
        (0.3, 0.3, 1.0),
        (1.0, 1.0, 1.0),
        (0.1, 0.4, 1.0),
    ] {
        let m = rough_glass(1.5, ax, ay);
        for deg in [10.0f32, 50.0, 80.0] {
            for side in [1.0f32, -1.0] {
                let wo = dir(deg.to_radians(), 0.4) * side;
                let what = format!("rough glass α = ({ax}, {ay}) at {deg}°, side {side}");
                // The grid crowds toward the transmitted direction when there is one (the
                // narrow lobe), else the mirror one.
                let n = Vec3A::Z * side;
                let eta = if side > 0.0 { 1.5 } else { 1.0 / 1.5 };
                let centre = refract(wo, n, eta).unwrap_or(mirror(wo));
                check_sampling(&what, &m, wo, &Grid::new(centre, p), deg as u64);
            }
        }
    }
}

#[test]
fn plastics_sample_their_pdf() {
    for (name, m, p) in [
        ("plastic", plastic(false), 1.0),
        ("rough plastic 0.05", rough_plastic(0.05), 2.0),
        ("rough plastic 0.6", rough_plastic(0.6), 1.0),
    ] {
        for deg in [10.0f32, 50.0, 80.0] {
            let wo = dir(deg.to_radians(), 2.0);
            let what = format!("{name} at {deg}°");
            check_sampling(&what, &m, wo, &Grid::new(mirror(wo), p), deg as u64);
        }
    }
}

#[test]
fn visible_normals_are_a_normalised_density() {
    // ∫ D(m) cos θ_m dm = 1 (the projected area of the microsurface is the macro surface's)
    // and ∫ D_ωo(m) dm = 1 (visible normals: the G1 in it is what normalises it).
    for (ax, ay, beckmann) in [
        (0.05f32, 0.05f32, false),
        (0.3, 0.3, false),
        (1.0, 1.0, false),
        (0.1, 0.5, false),
        (0.05, 0.05, true),
        (0.5, 0.5, true),
        (0.1, 0.4, true),
    ] {
        let g = if beckmann {
            Microfacet::beckmann(ax, ay)
        } else {
            Microfacet::ggx(ax, ay)
        };
        let grid = Grid::new(Vec3A::Z, if ax < 0.1 { 2.5 } else { 1.0 });
        let proj: f64 = grid
            .integrate(8, |m| f64::from(g.d(m) * m.z.max(0.0)))
            .iter()
            .sum();
        assert!(
            (proj - 1.0).abs() < 2e-3,
            "α = ({ax}, {ay}): ∫D cos = {proj}"
        );
        for deg in [0.0f32, 40.0, 75.0, 88.0] {
            let wo = dir(deg.to_radians(), 0.3);
            let vis: f64 = grid
                .integrate(8, |m| f64::from(g.d_visible(wo, m)))
                .iter()
                .sum();
            // Beckmann's G1 is a fit within 0.35 % of the exact one.
            let tol = if beckmann { 5e-3 } else { 3e-3 };
            assert!((vis - 1.0).abs() < tol, "{g:?} at {deg}°: ∫D_ωo = {vis}");
        }
    }
}

#[test]
fn reflection_is_reciprocal_and_transmission_scales_by_eta_squared() {
    let mats = [
        (
            "rough conductor",
            rough_conductor(au(Vec3::ONE, true), 0.3, 0.3),
        ),
        (
            "anisotropic",
            rough_conductor(au(Vec3::ONE, true), 0.1, 0.5),
        ),
        ("rough glass", rough_glass(1.5, 0.3, 0.3)),
        ("plastic", plastic(false)),
        ("nonlinear plastic", plastic(true)),
        ("rough plastic", rough_plastic(0.3)),
    ];
    let mut rng = Sampler::new(5, 5, 5);
    for (name, m) in mats {
        for _ in 0..200 {
            let wo = raycast_core::uniform_sphere(rng.next_2d());
            let wi = raycast_core::uniform_sphere(rng.next_2d());
            let (a, b) = (m.eval(wo, wi), m.eval(wi, wo));
            let scale = if wo.z * wi.z < 0.0 {
                // f(ω_i, ω_o) = η² f(ω_o, ω_i), η the index of ω_i's side over ω_o's.
                if wo.z > 0.0 { 1.5f32 * 1.5 } else { 1.0 / 2.25 }
            } else {
                1.0
            };
            assert!(
                (a * scale - b).abs().max_element() <= 1e-4 * b.max_element().max(1e-3),
                "{name}: f({wo}, {wi}) = {a} (×{scale}), reversed {b}"
            );
        }
    }
}

#[test]
fn perfect_conductors_lose_energy_only_to_masking() {
    // `metal = "none"` (F = 1): every sample's weight G2/G1 ≤ 1, their mean (the albedo) ≤ 1,
    // near 1 for a smooth microsurface, and lower as α and the incidence grow; the
    // quadrature of f·cos agrees with the mean weight.
    let mut prev = [1.0f64; 3];
    for alpha in [0.01f32, 0.3, 1.0] {
        let m = rough_conductor(perfect(), alpha, alpha);
        for (k, deg) in [0.0f32, 60.0, 85.0].into_iter().enumerate() {
            let wo = dir(deg.to_radians(), 0.2);
            let mut s = Sampler::new(1, 2, 3);
            let mut w = Vec::new();
            for _ in 0..20_000 {
                let b = m.sample(wo, s.next_2d(), s.next_1d());
                let v = b.map_or(0.0, |b| b.weight.x);
                assert!(v <= 1.0 + 1e-5, "α {alpha} at {deg}°: weight {v}");
                w.push(v);
            }
            let (mean, se) = mean_se(&w);
            let grid = Grid::new(mirror(wo), if alpha < 0.1 { 3.0 } else { 1.0 });
            let quad: f64 = grid
                .integrate(6, |wi| f64::from(m.eval(wo, wi).x * wi.z.abs()))
                .iter()
                .sum();
            assert!(
                (quad - mean).abs() <= 4.0 * se + 3e-3,
                "α {alpha} at {deg}°: ∫f cos = {quad}, mean weight {mean} ± {se}"
            );
            assert!(mean <= 1.0, "α {alpha} at {deg}°: {mean}");
            if alpha == 0.01 && deg < 80.0 {
                assert!(mean > 0.999, "α {alpha} at {deg}°: {mean}");
            }
            // Rougher loses more (normals past 45° send light below the horizon: 8 % of
            // them at α = 0.3 and normal incidence, where Mitsuba's albedo is 0.876).
            assert!(
                mean < prev[k] + 1e-3,
                "α {alpha} at {deg}°: {mean} vs {}",
                prev[k]
            );
            prev[k] = mean;
        }
    }
    // Rough glass: what reflects plus what transmits (its radiance scale undone) ≤ 1.
    let g = rough_glass(1.5, 0.5, 0.5);
    let mut s = Sampler::new(7, 7, 7);
    for side in [1.0f32, -1.0] {
        let wo = dir(0.7, 0.0) * side;
        for _ in 0..5000 {
            if let Some(b) = g.sample(wo, s.next_2d(), s.next_1d()) {
                let e = b.weight.x * b.eta * b.eta;
                assert!(e <= 1.0 + 1e-5, "rough glass: {b:?}");
            }
        }
    }
}

#[test]
fn rough_kinds_tend_to_their_smooth_counterparts() {
    // α = 1e-3: the sampled direction is the smooth one within 0.05 (GGX's long tail puts
    // 0.16 % of normals past that), its weight the smooth weight within 1 % in the lobe's
    // core, the lobe chosen as often.
    let c = au(Vec3::new(0.9, 0.8, 1.0), true);
    let pairs = [
        (
            "conductor",
            rough_conductor(c, 1e-3, 1e-3),
            Material::Conductor(c),
        ),
        (
            "glass",
            rough_glass(1.5, 1e-3, 1e-3),
            Material::glass(1.5, Vec3::ZERO).unwrap(),
        ),
        ("plastic", rough_plastic(1e-3), plastic(false)),
    ];
    for (name, rough, smooth) in pairs {
        for deg in [0.0f32, 30.0, 70.0] {
            for side in [1.0f32, -1.0] {
                if side < 0.0 && name != "glass" {
                    continue;
                }
                let wo = dir(deg.to_radians(), 0.5) * side;
                let mut s = Sampler::new(2, 2, 2);
                let (mut same_lobe, mut deltas) = (0, 0);
                for k in 0..400 {
                    let (u, uc) = (s.next_2d(), (k as f32 + 0.5) / 400.0);
                    let Some(m) = smooth.sample(wo, u, uc) else {
                        continue;
                    };
                    if !m.delta {
                        continue;
                    }
                    deltas += 1;
                    let Some(r) = rough.sample(wo, u, uc) else {
                        continue;
                    };
                    if (r.wi - m.wi).length() < 0.05 {
                        same_lobe += 1;
                        // In the lobe's core (4α; a plastic's tail samples carry its
                        // diffuse base in the mixture's weight besides).
                        let rel =
                            (r.weight - m.weight).abs().max_element() / m.weight.max_element();
                        let core = (r.wi - m.wi).length() < 4e-3;
                        assert!(!core || rel < 0.01, "{name} at {deg}°: {r:?} vs {m:?}");
                        assert_eq!(r.eta, m.eta, "{name} at {deg}°");
                    }
                }
                // Every smooth delta sample has its rough twin but for a few draws at the
                // lobes' boundary in `uc` (F of the macro and of the micro normal differ).
                let want = deltas - 4;
                assert!(
                    deltas > 0 && same_lobe >= want,
                    "{name} at {deg}°, side {side}: {same_lobe} of {deltas}"
                );
            }
        }
    }
    // The plastic's diffuse base: T(μ) → 1 − F(μ) and R_int → Mitsuba's fit of F_dr.
    let (Material::RoughPlastic(r), Material::Plastic(_)) = (rough_plastic(1e-3), plastic(false))
    else {
        unreachable!()
    };
    for mu in [0.1f32, 0.5, 0.9, 1.0] {
        let t = r.transmittance(mu);
        let want = 1.0 - fresnel_dielectric(mu, 1.49);
        assert!((t - want).abs() < 5e-3, "T({mu}) = {t}, 1 − F = {want}");
    }
    // R_int as Mitsuba sums it for a smooth coating: 2·mean of F(μ, 1/η)·μ over 64 evenly
    // spaced μ (0.5792; the integral itself is 0.5902, and Mitsuba's fit for the smooth
    // plastic 0.5907: the two plugins differ by that much as α → 0).
    let sum: f64 = (0..64)
        .map(|j| {
            let mu = (f64::from(j) / 63.0).max(1e-6);
            fresnel64(mu, 1.0 / 1.49) * mu
        })
        .sum();
    let want = 2.0 * sum / 64.0;
    let got = f64::from(r.internal_reflectance());
    assert!((got - want).abs() < 2e-3, "R_int {got} vs {want}");
}

/// Mitsuba 3's `fresnel` (`include/mitsuba/render/fresnel.h`) in f64 for `cos_i ≥ 0`.
fn fresnel64(cos_i: f64, eta: f64) -> f64 {
    let sin2_t = (1.0 - cos_i * cos_i) / (eta * eta);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let a_s = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    let a_p = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    0.5 * (a_s * a_s + a_p * a_p)
}

#[test]
fn plastic_follows_mitsubas_formulas() {
    // Mitsuba 3's `plastic` (src/bsdfs/plastic.cpp) evaluated here in f64: eval =
    // ρ/(1 − F_dr)·(1/π)·(1/η²)(1 − F_i)(1 − F_o) (ρ·F_dr when nonlinear), F_dr its fit
    // (d'Eon and Irving's polynomial in η of the inside, 1/(1/η) = η here); pdf = the diffuse
    // probability (1 − F_i)(1 − w)/(F_i w + (1 − F_i)(1 − w)) times cos/π, w = 1/(mean ρ + 1);
    // the specular weight F_i/P_spec.
    let rho = [0.6f64, 0.3, 0.1];
    let eta = 1.49f64;
    let x = eta; // 1/η_inside, η_inside = 1/1.49
    let fdr = 0.0636 * x + (1.0 / eta) * ((1.0 / eta) * -1.4399 + 0.7099) + 0.6681;
    let w = 1.0 / (rho.iter().sum::<f64>() / 3.0 + 1.0);
    for nonlinear in [false, true] {
        let m = plastic(nonlinear);
        for (to, ti) in [(0.1f32, 0.2f32), (0.7, 1.0), (1.3, 0.4), (1.5, 1.45)] {
            let wo = dir(to, 0.3);
            let wi = dir(ti, 2.5);
            let (fo, fi) = (
                fresnel64(f64::from(wo.z), eta),
                fresnel64(f64::from(wi.z), eta),
            );
            let f = m.eval(wo, wi);
            for c in 0..3 {
                let d = if nonlinear { rho[c] * fdr } else { fdr };
                let want = rho[c] / (1.0 - d) / std::f64::consts::PI / (eta * eta)
                    * (1.0 - fo)
                    * (1.0 - fi);
                assert!(
                    (f64::from(f[c]) - want).abs() <= 1e-5 * want,
                    "nonlinear {nonlinear}, θ {to}/{ti}, channel {c}: {} vs {want}",
                    f[c]
                );
            }
            let ps = fo * w / (fo * w + (1.0 - fo) * (1.0 - w));
            let pdf = (1.0 - ps) * f64::from(wi.z) / std::f64::consts::PI;
            let got = f64::from(m.pdf(wo, wi));
            assert!((got - pdf).abs() <= 1e-5 * pdf, "pdf {got} vs {pdf}");
            // The delta lobe: chosen below P_spec, weight F/P_spec, mirror direction.
            let s = m.sample(wo, Vec2::splat(0.5), (ps * 0.99) as f32).unwrap();
            assert!(s.delta && (s.wi - mirror(wo)).length() < 1e-6);
            assert!((f64::from(s.weight.x) - fo / ps).abs() <= 1e-4 * fo / ps);
            let s = m
                .sample(wo, Vec2::splat(0.5), (ps + 0.01).min(0.999) as f32)
                .unwrap();
            assert!(!s.delta);
        }
    }
}

#[test]
fn complex_fresnel_matches_mitsubas_closed_form() {
    // Mitsuba 3's `fresnel_conductor` (after Moeller's "Optics") in f64, against pbrt-v4's
    // complex form here; and at normal incidence ((η − 1)² + k²)/((η + 1)² + k²).
    fn moeller(c: f64, eta: f64, k: f64) -> f64 {
        let (c2, s2) = (c * c, 1.0 - c * c);
        let t1 = eta * eta - k * k - s2;
        let a2b2 = (t1 * t1 + 4.0 * k * k * eta * eta).sqrt();
        let a = (0.5 * (a2b2 + t1)).max(0.0).sqrt();
        let (t_1, t_2) = (a2b2 + c2, 2.0 * c * a);
        let rs = (t_1 - t_2) / (t_1 + t_2);
        let (t_3, t_4) = (a2b2 * c2 + s2 * s2, t_2 * s2);
        let rp = rs * (t_3 - t_4) / (t_3 + t_4);
        0.5 * (rs + rp)
    }
    for name in ["Au", "Cu", "Al", "Ag", "Cr", "CsI", "none"] {
        let (eta, k) = metal(name).unwrap();
        for c in [1.0f32, 0.8, 0.5, 0.2, 0.05, 0.0] {
            let got = fresnel_conductor(c, eta, k);
            for ch in 0..3 {
                let want = moeller(f64::from(c), f64::from(eta[ch]), f64::from(k[ch]));
                assert!(
                    (f64::from(got[ch]) - want).abs() < 2e-5,
                    "{name} at cos {c}, channel {ch}: {} vs {want}",
                    got[ch]
                );
            }
        }
        let f0 = fresnel_conductor(1.0, eta, k);
        let want = ((eta - 1.0).powf(2.0) + k * k) / ((eta + 1.0).powf(2.0) + k * k);
        assert!(
            (f0 - want).abs().max_element() < 1e-5,
            "{name}: {f0} vs {want}"
        );
    }
    // "none" reflects everything at every angle.
    let (eta, k) = metal("none").unwrap();
    assert!(
        (fresnel_conductor(0.3, eta, k) - Vec3::ONE)
            .abs()
            .max_element()
            < 1e-6
    );
    assert!(metal("gold").is_none());
    // The table is sorted by name ignoring case, one entry each.
    for w in METALS.windows(2) {
        assert!(w[0].0.to_lowercase() < w[1].0.to_lowercase(), "{}", w[1].0);
    }
}

#[test]
fn one_sided_kinds_are_black_from_behind() {
    let one = |m: Material| -> Material {
        match m {
            Material::Lambert {
                albedo, texture, ..
            } => Material::Lambert {
                albedo,
                texture,
                two_sided: false,
            },
            Material::Conductor(c) => Material::Conductor(Conductor {
                two_sided: false,
                ..c
            }),
            Material::RoughConductor(r) => Material::RoughConductor(RoughConductor {
                conductor: Conductor {
                    two_sided: false,
                    ..r.conductor
                },
                ..r
            }),
            Material::Plastic(p) => Material::Plastic(Plastic {
                coating: Coating {
                    two_sided: false,
                    ..p.coating
                },
            }),
            Material::RoughPlastic(p) => Material::RoughPlastic(RoughPlastic {
                coating: Coating {
                    two_sided: false,
                    ..p.coating
                },
                ..p
            }),
            _ => unreachable!(),
        }
    };
    let kinds = [
        Material::lambert(Vec3::splat(0.5)).unwrap(),
        Material::Conductor(au(Vec3::ONE, true)),
        rough_conductor(au(Vec3::ONE, true), 0.3, 0.3),
        plastic(false),
        rough_plastic(0.3),
    ];
    let mut s = Sampler::new(9, 9, 9);
    for two in kinds {
        let one = one(two);
        let mut back = 0;
        assert!(two.two_sided() && !one.two_sided());
        for _ in 0..100 {
            let wo = raycast_core::cosine_hemisphere(s.next_2d());
            let wi = raycast_core::cosine_hemisphere(s.next_2d());
            let (u, uc) = (s.next_2d(), s.next_1d());
            // The front: as the two-sided material.
            assert_eq!(one.eval(wo, wi), two.eval(wo, wi));
            assert_eq!(one.pdf(wo, wi), two.pdf(wo, wi));
            assert_eq!(one.sample(wo, u, uc), two.sample(wo, u, uc));
            // The back: nothing, where the two-sided one reflects.
            assert_eq!(one.eval(-wo, -wi), Vec3::ZERO);
            assert_eq!(one.pdf(-wo, -wi), 0.0);
            assert!(one.sample(-wo, u, uc).is_none());
            let b = two.sample(-wo, u, uc);
            assert!(b.is_none_or(|b| b.wi.z < 0.0), "{}: {b:?}", two.kind());
            back += usize::from(b.is_some());
        }
        assert!(
            back > 80,
            "{}: {back} of 100 drawn from the back",
            two.kind()
        );
    }
}

#[test]
fn thin_glass_sums_its_internal_reflections() {
    // R' = R + T²R/(1 − R²) with R = F(|cos|), T = 1 − R, from either side; transmission is
    // straight through with weight 1, each lobe chosen with its share.
    let t = Material::ThinGlass(ThinGlass::new(1.5).unwrap());
    for deg in [0.0f32, 45.0, 80.0] {
        for side in [1.0f32, -1.0] {
            let wo = dir(deg.to_radians(), 1.0) * side;
            let r = f64::from(fresnel_dielectric(wo.z.abs(), 1.5));
            let want = r + (1.0 - r).powi(2) * r / (1.0 - r * r);
            let refl = t.sample(wo, Vec2::ZERO, 0.0).unwrap();
            assert!(
                (f64::from(refl.pdf) - want).abs() < 1e-6,
                "{deg}°: {refl:?}"
            );
            assert!(refl.delta && refl.wi == mirror(wo) && refl.weight == Vec3::ONE);
            let pass = t.sample(wo, Vec2::ZERO, 0.999_99).unwrap();
            assert!(pass.wi == -wo && pass.weight == Vec3::ONE && pass.eta == 1.0);
            assert!((f64::from(pass.pdf) - (1.0 - want)).abs() < 1e-6);
        }
    }
}

/// A sphere of material `m` under a point light, an area-lit sky (a constant environment),
/// seen by a camera.
fn ball(m: Material, integrator: Integrator) -> World {
    let camera =
        Camera::perspective(Vec3A::new(0.0, 0.0, 3.0), Vec3A::ZERO, Vec3A::Y, 40.0).unwrap();
    let mut objects = ObjectList::new();
    objects.push(Box::new(Sphere::new(Vec3A::ZERO, 1.0)));
    let mut w = World::new(camera, objects);
    w.materials = vec![m];
    w.object_materials = vec![0];
    w.environment = Some(Environment::Constant(Vec3::splat(0.5)));
    w.lights = vec![Light::point(Vec3A::new(2.0, 3.0, 3.0), Vec3::splat(20.0)).unwrap()];
    w.integrator = integrator;
    w
}

fn pixels(w: &World, size: u32, spp: u32) -> Vec<Vec3> {
    let mut out = Vec::new();
    let mut stats = RayStats::default();
    for j in 0..size {
        for i in 0..size {
            let mut c = Vec3::ZERO;
            for k in 0..spp {
                let mut s = Sampler::new(u64::from(j * size + i), k, 1);
                let ray = w.camera.ray(i, j, s.next_2d(), size, size);
                c += w.trace(&ray, &mut s, &mut stats).0;
            }
            out.push(c / spp as f32);
        }
    }
    out
}

#[test]
fn every_integrator_renders_every_new_kind() {
    // Each kind under each integrator: finite, non-negative, not black (the sphere is lit).
    // Whitted traces the rough kinds as their smooth limits: the same pixels, bit for bit.
    let c = au(Vec3::ONE, true);
    let kinds = [
        Material::Conductor(c),
        rough_conductor(c, 0.2, 0.2),
        rough_glass(1.5, 0.2, 0.2),
        Material::ThinGlass(ThinGlass::new(1.5).unwrap()),
        plastic(false),
        rough_plastic(0.2),
    ];
    for m in kinds {
        for integrator in [
            Integrator::Cast,
            Integrator::Phong,
            Integrator::Whitted,
            Integrator::Path,
        ] {
            let px = pixels(&ball(m, integrator), 8, 2);
            assert!(
                px.iter().all(|p| p.is_finite() && p.min_element() >= 0.0),
                "{} under {integrator:?}",
                m.kind()
            );
            assert!(
                px.iter().map(|p| p.max_element()).sum::<f32>() > 0.1,
                "{} under {integrator:?} is black",
                m.kind()
            );
        }
    }
    let limits = [
        (rough_conductor(c, 0.2, 0.2), Material::Conductor(c)),
        (
            rough_glass(1.5, 0.2, 0.2),
            Material::glass(1.5, Vec3::ZERO).unwrap(),
        ),
        (rough_plastic(0.2), plastic(false)),
    ];
    for (rough, smooth) in limits {
        let a = pixels(&ball(rough, Integrator::Whitted), 8, 1);
        let b = pixels(&ball(smooth, Integrator::Whitted), 8, 1);
        assert_eq!(a, b, "{}", rough.kind());
    }
}

#[test]
fn white_furnace_of_rough_kinds() {
    // A ball in a uniform environment of radiance 1, path traced without a depth limit: a
    // perfect rough conductor returns its albedo (≤ 1, near 1 at α = 0.1), rough glass what
    // its interfaces do not lose to single-scattering masking (≤ 1), thin glass exactly 1.
    let furnace = |m: Material| {
        let mut w = ball(m, Integrator::Path);
        w.environment = Some(Environment::Constant(Vec3::ONE));
        w.lights.clear();
        w.path.max_depth = u32::MAX;
        w
    };
    for (m, lo) in [
        (rough_conductor(perfect(), 0.1, 0.1), 0.97),
        (rough_glass(1.5, 0.1, 0.1), 0.9),
        (
            Material::ThinGlass(ThinGlass::new(1.5).unwrap()),
            1.0 - 1e-4,
        ),
    ] {
        let v: Vec<f32> = pixels(&furnace(m), 12, 16).iter().map(|p| p.x).collect();
        let (mean, se) = mean_se(&v);
        assert!(mean <= 1.0 + 4.0 * se + 1e-4, "{}: {mean} ± {se}", m.kind());
        assert!(mean >= lo - 4.0 * se, "{}: {mean} ± {se}", m.kind());
    }
    // The estimator's power: a perfect smooth conductor returns exactly 1 per sample.
    let v: Vec<f32> = pixels(&furnace(Material::Conductor(perfect())), 12, 4)
        .iter()
        .map(|p| p.x)
        .collect();
    assert_estimate("perfect conductor", mean_se(&v), 1.0, 1e-4);
}

#[test]
fn light_sampling_reaches_through_rough_glass() {
    // A rough glass ball (and a rough plastic one) in a uniform sky: light sampling from a
    // vertex inside the glass aims out through the surface, so next-event estimation must
    // evaluate transmission; the MIS estimate then equals BSDF sampling alone (paired per
    // camera sample; power: `assert_agree`, a 2 % error fails).
    for m in [rough_glass(1.5, 0.3, 0.3), rough_plastic(0.3)] {
        let world = |mode| {
            let mut w = ball(m, Integrator::Path);
            w.lights.clear();
            w.path.mode = mode;
            w.path.max_depth = 16;
            w
        };
        let (mis, bsdf) = (world(PathMode::Mis), world(PathMode::BsdfOnly));
        let a: Vec<f32> = pixels(&mis, 24, 64).iter().map(|p| p.x).collect();
        let b: Vec<f32> = pixels(&bsdf, 24, 64).iter().map(|p| p.x).collect();
        crate::light_tests::assert_agree(m.kind(), &a, &b, 0.02);
    }
}

#[test]
fn materials_stay_small_enough_to_copy() {
    // `Material` is copied at every shading point: the rough plastic's coating table sets
    // its size (the `Material` docs say how big), every other kind fits in 64 bytes.
    assert_eq!(std::mem::size_of::<Material>(), 184);
    assert!(std::mem::size_of::<Conductor>() <= 64 && std::mem::size_of::<RoughConductor>() <= 64);
    assert!(std::mem::size_of::<Plastic>() <= 64 && std::mem::size_of::<Phong>() <= 64);
}
