//! Light-transport tests: BSDF energy and sampling (chi-square), the white furnace, the three
//! path-tracing strategies converging to one mean, Mitsuba's depth convention against an
//! analytic direct-lighting value, and Whitted's refraction geometry (slab displacement,
//! total internal reflection). Every statistical test uses fixed seeds and states its bound.

use crate::material::fresnel_dielectric;
use crate::tests::{Plane, Sphere};
use crate::*;
use glam::{Vec2, Vec3, Vec3A};
use raycast_core::{Interval, Ray, SampleShape, ShapeSample, SurfaceHit, uniform_sphere};
use std::f32::consts::{PI, TAU};
use std::sync::{Arc, Mutex};

/// The test sphere as an area light: uniform by area (the default solid-angle conversion).
impl SampleShape for Sphere {
    fn area(&self) -> f32 {
        4.0 * PI * self.r * self.r
    }
    fn sample_area(&self, u: Vec2) -> Option<ShapeSample> {
        let n = uniform_sphere(u);
        Some(ShapeSample {
            p: self.c + self.r * n,
            n,
            pdf: 1.0 / self.area(),
        })
    }
    fn pdf_area(&self, _p: Vec3A, _n: Vec3A) -> f32 {
        1.0 / self.area()
    }
}

pub(crate) fn dir(theta: f32, phi: f32) -> Vec3A {
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = phi.sin_cos();
    Vec3A::new(st * cp, st * sp, ct)
}

pub(crate) fn non_delta_bsdfs() -> Vec<(&'static str, Material)> {
    let phong = |kd: f32, ks: f32, s: f32| {
        Material::Phong(Phong::new(Vec3::ZERO, Vec3::splat(kd), Vec3::splat(ks), s).unwrap())
    };
    vec![
        ("lambert", Material::lambert(Vec3::ONE).unwrap()),
        ("phong 1", phong(0.3, 0.7, 1.0)),
        ("phong 20", phong(0.5, 0.5, 20.0)),
        ("phong 200", phong(0.1, 0.9, 200.0)),
        // Coefficients above 1 in sum: scaled down to conserve energy.
        ("phong bright", phong(0.9, 0.9, 40.0)),
    ]
}

/// ∫ f(ω_o, ω_i) |cos θ_i| dω_i over the sphere by the midpoint rule in (θ, φ).
pub(crate) fn albedo(m: &Material, wo: Vec3A, n_theta: usize) -> Vec3 {
    let n_phi = 2 * n_theta;
    let (dt, dp) = (PI / n_theta as f32, TAU / n_phi as f32);
    let mut sum = glam::DVec3::ZERO;
    for i in 0..n_theta {
        let theta = (i as f32 + 0.5) * dt;
        for j in 0..n_phi {
            let wi = dir(theta, (j as f32 + 0.5) * dp);
            let v = m.eval(wo, wi) * wi.z.abs() * theta.sin() * dt * dp;
            sum += v.as_dvec3();
        }
    }
    sum.as_vec3()
}

#[test]
fn no_bsdf_reflects_more_than_it_receives() {
    for (name, m) in non_delta_bsdfs() {
        for deg in [0.0f32, 30.0, 60.0, 85.0] {
            let wo = dir(deg.to_radians(), 0.7);
            let a = albedo(&m, wo, 720);
            assert!(a.max_element() <= 1.0 + 3e-3, "{name} at {deg}°: {a}");
            // Seen from below, the same (two-sided).
            let b = albedo(&m, -wo, 720);
            assert!((a - b).abs().max_element() < 1e-4, "{name}: {a} vs {b}");
        }
    }
    // Lambert of albedo 1 reflects everything; 0.5 half.
    let a = albedo(&Material::lambert(Vec3::ONE).unwrap(), Vec3A::Z, 720);
    assert!((a - Vec3::ONE).abs().max_element() < 3e-3, "{a}");
    let a = albedo(&Material::lambert(Vec3::splat(0.5)).unwrap(), Vec3A::Z, 720);
    assert!((a - Vec3::splat(0.5)).abs().max_element() < 2e-3, "{a}");
    // Delta BSDFs: the mirror returns its reflectance; glass's reflected and transmitted
    // shares sum to one, and its transmitted radiance scale 1/η² is exactly undone on the way
    // back out (η² times), so no energy is created.
    let mirror = Material::mirror(Vec3::splat(0.9)).unwrap();
    let s = mirror.sample(dir(0.4, 0.0), Vec2::splat(0.5), 0.5).unwrap();
    assert!(s.delta && s.weight == Vec3::splat(0.9) && (s.wi.z - 0.4f32.cos()).abs() < 1e-6);
    let glass = Material::glass(1.5, Vec3::ZERO).unwrap();
    for deg in [0.0f32, 20.0, 50.0, 80.0] {
        let wo = dir(deg.to_radians(), 0.0);
        let r = glass.sample(wo, Vec2::ZERO, 0.0).unwrap();
        let t = glass.sample(wo, Vec2::ZERO, 0.999_999).unwrap();
        assert!((r.pdf + t.pdf - 1.0).abs() < 1e-6 && r.wi.z > 0.0 && t.wi.z < 0.0);
        // Looking back up along the transmitted direction from inside: refraction undoes
        // itself.
        let back = glass.sample(t.wi, Vec2::ZERO, 0.999_999).unwrap();
        assert!((t.weight.x * back.weight.x - 1.0).abs() < 1e-5, "{deg}°");
        assert!(
            (back.wi - wo).length() < 1e-4,
            "{deg}°: {} vs {wo}",
            back.wi
        );
    }
}

#[test]
fn fresnel_is_exact() {
    // Normal incidence: ((η − 1)/(η + 1))².
    assert!((fresnel_dielectric(1.0, 1.5) - 0.04).abs() < 1e-6);
    // Reciprocity: F(θ_i, η) = F(θ_t, 1/η) for the refracted angle θ_t.
    for deg in [5.0f32, 30.0, 60.0, 89.0] {
        let ci = deg.to_radians().cos();
        let st = deg.to_radians().sin() / 1.33;
        let ct = (1.0 - st * st).sqrt();
        let (a, b) = (fresnel_dielectric(ci, 1.33), fresnel_dielectric(-ct, 1.33));
        // f32 rounding of cos θ near grazing incidence: 1e-4.
        assert!((a - b).abs() < 1e-4, "{deg}°: {a} vs {b}");
    }
    // Grazing: everything reflects; beyond the critical angle from inside: total reflection.
    assert!((fresnel_dielectric(0.0, 1.5) - 1.0).abs() < 1e-6);
    let critical = (1.0f32 / 1.5).asin();
    assert_eq!(fresnel_dielectric(-(critical + 0.01).cos(), 1.5), 1.0);
    assert!(fresnel_dielectric(-(critical - 0.01).cos(), 1.5) < 1.0);
}

/// Wilson–Hilferty: the χ² statistic with `k` degrees of freedom as a standard normal score.
fn chi2_z(chi2: f64, k: f64) -> f64 {
    ((chi2 / k).cbrt() - (1.0 - 2.0 / (9.0 * k))) / (2.0 / (9.0 * k)).sqrt()
}

#[test]
fn bsdf_sampling_matches_its_pdf() {
    // pbrt-v4's and Mitsuba's test: bin sampled directions in (θ, φ), compare with the pdf
    // integrated over each bin, pool bins expecting fewer than 5, reject at z > 3.7
    // (p ≈ 1e-4 one-sided per case).
    let (nt, np, n) = (20usize, 40usize, 200_000usize);
    for (name, m) in non_delta_bsdfs() {
        for deg in [10.0f32, 50.0, 80.0] {
            let wo = dir(deg.to_radians(), 1.1);
            let mut counts = vec![0f64; nt * np];
            let mut sampler = Sampler::new(deg as u64, 7, 1234);
            for _ in 0..n {
                let u = sampler.next_2d();
                let uc = sampler.next_1d();
                let Some(s) = m.sample(wo, u, uc) else {
                    continue;
                };
                // The reported density and weight agree with pdf and eval.
                let pdf = m.pdf(wo, s.wi);
                assert!(
                    (s.pdf - pdf).abs() <= 1e-3 * pdf,
                    "{name}: {} vs {pdf}",
                    s.pdf
                );
                let w = m.eval(wo, s.wi) * s.wi.z.abs() / pdf;
                assert!((s.weight - w).abs().max_element() <= 1e-3 * w.max_element().max(1e-3));
                let theta = s.wi.z.clamp(-1.0, 1.0).acos();
                let phi = s.wi.y.atan2(s.wi.x).rem_euclid(TAU);
                let i = ((theta / PI * nt as f32) as usize).min(nt - 1);
                let j = ((phi / TAU * np as f32) as usize).min(np - 1);
                counts[i * np + j] += 1.0;
            }
            let sub = 8;
            let mut expected = vec![0f64; nt * np];
            for i in 0..nt {
                for j in 0..np {
                    let mut e = 0.0f64;
                    for a in 0..sub {
                        for b in 0..sub {
                            let theta = (i as f32 + (a as f32 + 0.5) / sub as f32) * PI / nt as f32;
                            let phi = (j as f32 + (b as f32 + 0.5) / sub as f32) * TAU / np as f32;
                            let dw =
                                theta.sin() * (PI / (nt * sub) as f32) * (TAU / (np * sub) as f32);
                            e += f64::from(m.pdf(wo, dir(theta, phi)) * dw);
                        }
                    }
                    expected[i * np + j] = e * n as f64;
                }
            }
            chi2_check(&format!("{name} at {deg}°"), &counts, &expected);
        }
    }
}

/// Pearson's χ² test of `observed` counts against `expected` ones (pbrt-v4's and Mitsuba's
/// sampling test). Bins expecting fewer than 5 are pooled into one, which joins the test
/// when it expects 5 or more and otherwise may hold at most `5 + 3·expected` (a Poisson
/// count of mean below 5 exceeds that with probability below 1e-5). The statistic becomes
/// a standard normal score by Wilson–Hilferty and is rejected at z > 3.7 (p ≈ 1e-4
/// one-sided). Power: a density off by a factor 1.05 adds about `n·0.05²` to χ² (500 for
/// 200 000 draws), against a statistic of mean `dof` and standard deviation `√(2·dof)`
/// (about 30 for 500 bins): z ≈ 15. An error confined to a tenth of the mass adds a tenth
/// of that.
pub(crate) fn chi2_check(what: &str, observed: &[f64], expected: &[f64]) {
    assert_eq!(observed.len(), expected.len());
    let (mut chi2, mut dof, mut pool_obs, mut pool_exp) = (0.0f64, 0.0f64, 0.0, 0.0);
    for (&o, &e) in observed.iter().zip(expected) {
        if e < 5.0 {
            pool_obs += o;
            pool_exp += e.max(0.0);
        } else {
            chi2 += (o - e).powi(2) / e;
            dof += 1.0;
        }
    }
    if pool_exp >= 5.0 {
        chi2 += (pool_obs - pool_exp).powi(2) / pool_exp;
        dof += 1.0;
    } else {
        assert!(
            pool_obs <= 5.0 + 3.0 * pool_exp,
            "{what}: {pool_obs} draws where the density expects {pool_exp:.2}"
        );
    }
    assert!(
        dof >= 10.0,
        "{what}: only {dof} bins: the test would prove little"
    );
    let z = chi2_z(chi2, dof - 1.0);
    assert!(
        z < 3.7,
        "{what}: χ² = {chi2:.1} over {dof} bins, z = {z:.2}"
    );
}

/// Asserts that `estimate` (mean, standard error) agrees with `expect` within 4 standard
/// errors (false alarm rate 2Φ(−4) ≈ 6e-5 per check; the seeds are fixed, so a run is
/// reproducible) plus `slack` for f32 rounding, and that the test has the power to see a
/// 5 % energy error: the standard error is at most 5 %/6.33 of `expect`, so such an error
/// lies 6.33 standard errors away and fails the 4-error bound with probability ≥ Φ(2.33)
/// = 99 %.
pub(crate) fn assert_estimate(what: &str, (mean, se): (f64, f64), expect: f64, slack: f64) {
    assert!(
        se <= 0.05 * expect.abs() / 6.33,
        "{what}: standard error {se:.2e} is too large to see a 5 % error of {expect}"
    );
    assert!(
        (mean - expect).abs() <= 4.0 * se + slack,
        "{what}: {mean} ± {se:.2e}, want {expect}"
    );
}

/// Asserts that paired samples `a[k]`, `b[k]` of two estimators (drawn along the same
/// camera ray, independent across `k`) have the same mean: their differences' mean within
/// 4 of its standard errors of zero (the shared part of the two, such as a light seen
/// directly, cancels). Power: the standard error is at most `effect`/6.33 of `a`'s mean,
/// so a relative error of `effect` fails with probability ≥ 99 % (as [`assert_estimate`]).
pub(crate) fn assert_agree(what: &str, a: &[f32], b: &[f32], effect: f64) {
    assert_eq!(a.len(), b.len());
    let d: Vec<f32> = a.iter().zip(b).map(|(x, y)| x - y).collect();
    let (diff, se) = mean_se(&d);
    let level = mean_se(a).0;
    assert!(
        se <= effect * level.abs() / 6.33,
        "{what}: standard error {se:.2e} of the difference is too large to see a {} % error of {level}",
        100.0 * effect
    );
    assert!(
        diff.abs() <= 4.0 * se,
        "{what}: differ by {diff} ± {se:.2e}"
    );
}

/// Mean and standard error of `f` over `n` independent draws.
pub(crate) fn mean_se(values: &[f32]) -> (f64, f64) {
    let n = values.len() as f64;
    let mean = values.iter().map(|&v| f64::from(v)).sum::<f64>() / n;
    let var = values
        .iter()
        .map(|&v| (f64::from(v) - mean).powi(2))
        .sum::<f64>()
        / (n - 1.0);
    (mean, (var / n).sqrt())
}

/// The luminance-free red channel of `spp` path samples per pixel of a `size²` image.
fn samples(w: &World, size: u32, spp: u32, region: impl Fn(u32, u32) -> bool) -> Vec<f32> {
    let mut out = Vec::new();
    let mut stats = RayStats::default();
    for j in 0..size {
        for i in 0..size {
            if !region(i, j) {
                continue;
            }
            for k in 0..spp {
                let mut s = Sampler::new(u64::from(j * size + i), k, 99);
                let ray = w.camera.ray(i, j, s.next_2d(), size, size);
                out.push(w.trace(&ray, &mut s, &mut stats).0.x);
            }
        }
    }
    assert!(stats.primary > 0 && stats.secondary > 0);
    out
}

fn furnace(albedo: f32) -> World {
    let camera =
        Camera::perspective(Vec3A::new(0.0, 0.0, 2.5), Vec3A::ZERO, Vec3A::Y, 20.0).unwrap();
    let mut objects = ObjectList::new();
    objects.push(Box::new(Sphere::new(Vec3A::ZERO, 1.0)));
    let mut w = World::new(camera, objects);
    w.materials = vec![Material::lambert(Vec3::splat(albedo)).unwrap()];
    w.object_materials = vec![0];
    w.environment = Some(Environment::Constant(Vec3::ONE));
    w.integrator = Integrator::Path;
    w.path.max_depth = u32::MAX;
    w
}

#[test]
fn white_furnace() {
    // A lambert sphere inside a uniform environment of radiance 1 returns ρ·1 for a convex
    // shape (every bounce leaves it), and 1 for ρ = 1 with unlimited depth. Every pixel sees
    // the sphere; bound and power: `assert_estimate`.
    for albedo in [1.0f32, 0.5] {
        let w = furnace(albedo);
        let v = samples(&w, 24, 16, |_, _| true);
        let est = mean_se(&v);
        assert_estimate(&format!("albedo {albedo}"), est, f64::from(albedo), 1e-4);
        // For ρ = 1 every estimate is near 1: MIS weights sum to one and nothing is absorbed.
        if albedo == 1.0 {
            assert!(est.1 < 0.01, "{est:?}");
        }
    }
}

/// The radius of `lit_floor`'s light.
const LIGHT_R: f32 = 0.5;

/// A lambert floor lit by a spherical area light; `mode` picks the strategies.
pub(crate) fn lit_floor(mode: PathMode, max_depth: u32, ball: bool) -> World {
    let camera = Camera::perspective(
        Vec3A::new(0.0, 2.0, 4.0),
        Vec3A::new(0.0, -0.5, 0.0),
        Vec3A::Y,
        60.0,
    )
    .unwrap();
    let mut objects = ObjectList::new();
    objects.push(Box::new(
        Plane::new(Vec3A::new(0.0, -1.0, 0.0), Vec3A::Y).unwrap(),
    ));
    objects.push(Box::new(Sphere::new(Vec3A::new(0.0, 1.0, 0.0), LIGHT_R)));
    if ball {
        objects.push(Box::new(Sphere::new(Vec3A::new(1.2, -0.5, 0.5), 0.5)));
    }
    let mut w = World::new(camera, objects);
    w.materials = vec![
        Material::lambert(Vec3::splat(0.5)).unwrap(),
        Material::emissive(Vec3::splat(4.0)).unwrap(),
        Material::Phong(Phong::new(Vec3::ZERO, Vec3::splat(0.4), Vec3::splat(0.5), 30.0).unwrap()),
    ];
    w.object_materials = vec![0, 1, 2];
    w.area_lights.push(AreaLight {
        object: ObjectId(1),
        prims: 0..=u32::MAX,
        shape: Arc::new(Sphere::new(Vec3A::new(0.0, 1.0, 0.0), LIGHT_R)),
        radiance: Vec3::splat(4.0),
        two_sided: false,
    });
    w.integrator = Integrator::Path;
    w.path = PathSettings {
        max_depth,
        rr_depth: 3,
        mode,
    };
    w
}

#[test]
fn nee_bsdf_and_mis_converge_to_the_same_mean() {
    const SPP: u32 = 160;
    // Four quadrants of a 16² image, SPP samples per pixel: MIS agrees with each strategy
    // alone in every quadrant (`assert_agree`, paired along the same camera rays), and is
    // not noisier than the worse of the two alone.
    let size = 16;
    for q in 0..4u32 {
        let region = |i: u32, j: u32| (i / 8) + 2 * (j / 8) == q;
        let v: Vec<Vec<f32>> = [PathMode::Mis, PathMode::NeeOnly, PathMode::BsdfOnly]
            .into_iter()
            .map(|m| samples(&lit_floor(m, 5, true), size, SPP, region))
            .collect();
        let est: Vec<(f64, f64)> = v.iter().map(|v| mean_se(v)).collect();
        let (mis, nee, bsdf) = (est[0], est[1], est[2]);
        assert!(mis.0 > 0.01, "quadrant {q} is dark: {mis:?}");
        // The lit upper quadrants are held to 5 %; the lower ones (the floor near the
        // camera, lit by a small far light and through the glossy ball, where light and
        // BSDF sampling alone are both noisy) to 50 %: `strategies_agree_under_*` and the
        // enclosure test hold these code paths to 5 % against closed forms.
        let effect = if q < 2 { 0.05 } else { 0.5 };
        for (name, other) in [("nee", &v[1]), ("bsdf", &v[2])] {
            assert_agree(
                &format!("quadrant {q}: mis and {name}"),
                &v[0],
                other,
                effect,
            );
        }
        assert!(
            mis.1 <= nee.1.max(bsdf.1) * 1.05,
            "{mis:?} {nee:?} {bsdf:?}"
        );
    }
}

#[test]
fn depth_counts_as_mitsuba_counts() {
    // The floor point right below the light, seen from the side. A sphere of radiance L and
    // radius r at distance d above a lambert point gives L_o = ρ·L·(r/d)² (the sphere's
    // irradiance π·L·sin²α times ρ/π).
    let ray = Ray::new(Vec3A::new(3.0, 0.0, 0.0), Vec3A::new(-3.0, -1.0, 0.0));
    let at = |max_depth: u32, mode: PathMode| {
        // Only the floor and the light.
        let w = lit_floor(mode, max_depth, false);
        let mut stats = RayStats::default();
        // BSDF sampling finds the light with probability (r/d)² = 1/16: it needs more draws
        // for the same standard error.
        let n = if mode == PathMode::BsdfOnly {
            300_000
        } else {
            50_000
        };
        let v: Vec<f32> = (0..n)
            .map(|k| {
                let mut s = Sampler::new(5, k, 3);
                w.trace(&ray, &mut s, &mut stats).0.x
            })
            .collect();
        mean_se(&v)
    };
    // max_depth 1: only emitters seen directly; the floor is black.
    assert_eq!(at(1, PathMode::Mis), (0.0, 0.0));
    // max_depth 2: direct light only (no second bounce exists here anyway, but the floor has
    // one vertex of light transport).
    let expect = 0.5 * 4.0 * (f64::from(LIGHT_R) / 2.0).powi(2);
    for mode in [PathMode::Mis, PathMode::NeeOnly, PathMode::BsdfOnly] {
        assert_estimate(&format!("{mode:?}"), at(2, mode), expect, 1e-4);
    }
    // Seen directly, the light is its radiance at any depth.
    let w = lit_floor(PathMode::Mis, 1, false);
    let (c, _) = w.trace(
        &Ray::new(Vec3A::new(0.0, 1.0, 3.0), -Vec3A::Z),
        &mut Sampler::new(0, 0, 0),
        &mut RayStats::default(),
    );
    assert_eq!(c, Vec3::splat(4.0));
}

/// Geometry that records every closest-hit query.
struct Recorder {
    inner: ObjectList,
    rays: Mutex<Vec<Ray>>,
}

impl SceneGeometry for Recorder {
    fn closest(&self, ray: &Ray, range: Interval) -> Option<(SurfaceHit, ObjectId)> {
        self.rays.lock().unwrap().push(*ray);
        self.inner.closest(ray, range)
    }
    fn occluded(&self, ray: &Ray, range: Interval) -> bool {
        self.inner.occluded(ray, range)
    }
    fn bounds(&self) -> (raycast_core::Aabb, usize) {
        self.inner.bounds()
    }
}

/// A glass slab `−thickness ≤ z ≤ 0` (two planes, normals outward) seen by Whitted.
fn slab(thickness: f32, ior: f32) -> World<Recorder> {
    let camera =
        Camera::perspective(Vec3A::new(0.0, 0.0, 5.0), Vec3A::ZERO, Vec3A::Y, 40.0).unwrap();
    let mut objects = ObjectList::new();
    objects.push(Box::new(Plane::new(Vec3A::ZERO, Vec3A::Z).unwrap()));
    objects.push(Box::new(
        Plane::new(Vec3A::new(0.0, 0.0, -thickness), -Vec3A::Z).unwrap(),
    ));
    let mut w = World::new(
        camera,
        Recorder {
            inner: objects,
            rays: Mutex::new(Vec::new()),
        },
    );
    w.materials = vec![Material::glass(ior, Vec3::ZERO).unwrap()];
    w.object_materials = vec![0, 0];
    w.integrator = Integrator::Whitted;
    w.path.max_depth = 4;
    w
}

#[test]
fn whitted_slab_displaces_rays_by_the_analytic_amount() {
    // A ray through a slab of thickness d and index n at incidence θ leaves parallel to
    // itself, shifted sideways by d·sin θ·(1 − cos θ / √(n² − sin² θ)).
    let (d, n) = (0.7f32, 1.5f32);
    for deg in [15.0f32, 40.0, 70.0] {
        let w = slab(d, n);
        let (s, c) = deg.to_radians().sin_cos();
        let inc = Ray::new(Vec3A::new(-5.0 * s / c, 0.0, 5.0), Vec3A::new(s, 0.0, -c));
        let _ = w.trace(&inc, &mut Sampler::new(0, 0, 0), &mut RayStats::default());
        let rays = w.geometry.rays.lock().unwrap().clone();
        // The ray that left through the bottom face: starts at z = −d, goes down.
        let out = rays
            .iter()
            .find(|r| (r.origin.z + d).abs() < 1e-3 && r.dir.z < 0.0 && r.dir.x > 0.0)
            .unwrap_or_else(|| panic!("no exit ray at {deg}°: {rays:?}"));
        let od = out.dir.normalize();
        assert!(
            (od - inc.dir).length() < 1e-4,
            "not parallel at {deg}°: {od}"
        );
        let shift = (out.origin - inc.origin).cross(inc.dir).length();
        let expect = d * s * (1.0 - c / (n * n - s * s).sqrt());
        assert!((shift - expect).abs() < 1e-4, "{deg}°: {shift} vs {expect}");
    }
}

#[test]
fn whitted_reflects_totally_beyond_the_critical_angle() {
    let (d, n) = (1.0f32, 1.5f32);
    let critical = (1.0 / n).asin().to_degrees();
    for (deg, tir) in [(critical + 2.0, true), (critical - 2.0, false)] {
        let w = slab(d, n);
        // From inside the slab, up toward the top face at `deg` from its normal.
        let (s, c) = deg.to_radians().sin_cos();
        let inc = Ray::new(Vec3A::new(0.0, 0.0, -0.5), Vec3A::new(s, 0.0, c));
        let _ = w.trace(&inc, &mut Sampler::new(0, 0, 0), &mut RayStats::default());
        let rays = w.geometry.rays.lock().unwrap().clone();
        let from_top: Vec<&Ray> = rays.iter().filter(|r| r.origin.z.abs() < 1e-3).collect();
        let escaped = from_top.iter().any(|r| r.dir.z > 0.0);
        let reflected = from_top.iter().any(|r| r.dir.z < 0.0);
        assert!(reflected, "{deg}°: {rays:?}");
        assert_eq!(escaped, !tir, "{deg}°: {rays:?}");
    }
}
