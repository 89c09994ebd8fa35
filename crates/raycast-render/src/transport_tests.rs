//! Light-transport references with closed forms: many bounces and Russian roulette in a
//! closed lambert enclosure, the dielectric's Fresnel reflectance at named angles,
//! Beer–Lambert absorption through a slab, glass in a white furnace, the modified Phong
//! BRDF's albedo, reciprocity of every BSDF and one-sided emission.

use crate::light_tests::{albedo, assert_estimate, dir, mean_se, non_delta_bsdfs};
use crate::material::{fresnel_dielectric, reflect};
use crate::*;
use glam::{Vec2, Vec3, Vec3A};
use raycast_core::uniform_sphere;
use raycast_core::{Aabb, Hit, Intersect, Interval, Ray, SurfaceHit, Transform, Transformed};
use raycast_shapes::{Disk, Plane, Quad, Sphere};
use std::sync::Arc;

/// The inside of a unit sphere cut at `z = Z_LID`: the spherical wall (`z ≤ Z_LID`) is
/// lambert of albedo `RHO`, the disk closing it emits `LE` downward (into the enclosure).
const Z_LID: f32 = 0.6;
const RHO: f32 = 0.8;
const LE: f32 = 1.0;

fn enclosure(max_depth: u32, rr_depth: u32) -> World {
    let camera = Camera::perspective(Vec3A::ZERO, -Vec3A::Z, Vec3A::Y, 40.0).unwrap();
    let mut objects = ObjectList::new();
    objects.push(Box::new(
        Sphere::partial(Vec3A::ZERO, 1.0, -1.0, Z_LID, 360.0).unwrap(),
    ));
    // The unit disk at z = −Z_LID turned over: at z = Z_LID, normal −z.
    let radius = (1.0 - Z_LID * Z_LID).sqrt();
    let lid = Transformed {
        shape: Disk::new(radius, 0.0, -Z_LID, 360.0).unwrap(),
        transform: Transform::rotate(Vec3::X, 180.0).unwrap(),
    };
    objects.push(Box::new(lid));
    let mut w = World::new(camera, objects);
    w.materials = vec![
        Material::lambert(Vec3::splat(RHO)).unwrap(),
        Material::emissive(Vec3::splat(LE)).unwrap(),
    ];
    w.object_materials = vec![0, 1];
    w.area_lights.push(AreaLight {
        object: ObjectId(1),
        prims: 0..=u32::MAX,
        shape: Arc::new(lid),
        radiance: Vec3::splat(LE),
        two_sided: false,
    });
    w.integrator = Integrator::Path;
    w.path = PathSettings {
        max_depth,
        rr_depth,
        mode: PathMode::Mis,
    };
    w
}

/// The wall's radiance after paths of at most `bounces` lambert vertices. Inside a sphere
/// every point sees any other part of it with the same form factor, its area fraction
/// (the lid hides exactly the cap above it, with the same cosines), so the wall's radiance
/// is uniform and solves `L = ρ·(f·L_e + (1 − f)·L)`, `f = (1 − Z_LID)/2` the cap's share:
/// `L = ρ·f·L_e / (1 − ρ(1 − f))`, the sum over `k` of `ρ·f·L_e·(ρ(1 − f))^(k−1)`.
fn wall_radiance(bounces: Option<u32>) -> f64 {
    let (rho, f) = (f64::from(RHO), (1.0 - f64::from(Z_LID)) / 2.0);
    let a = rho * (1.0 - f);
    let series = match bounces {
        None => 1.0 / (1.0 - a),
        Some(k) => (1.0 - a.powi(k as i32)) / (1.0 - a),
    };
    rho * f * f64::from(LE) * series
}

/// `n` estimates of the wall's radiance, along rays from a point inside toward the lower
/// hemisphere (all of which meet the wall).
fn wall(w: &World, n: u32) -> (f64, f64) {
    let mut stats = RayStats::default();
    let v: Vec<f32> = (0..n)
        .map(|k| {
            let mut s = Sampler::new(9, k, 5);
            let d = uniform_sphere(s.next_2d());
            let ray = Ray::new(Vec3A::new(0.1, -0.2, 0.0), Vec3A::new(d.x, d.y, -d.z.abs()));
            w.trace(&ray, &mut s, &mut stats).0.x
        })
        .collect();
    assert!(stats.secondary > u64::from(n), "{stats:?}");
    mean_se(&v)
}

#[test]
fn many_bounces_in_a_closed_enclosure_reach_the_closed_form() {
    // Unlimited depth: with roulette from the first bounce, and without any (paths end
    // only on the lid). Each bounce keeps ρ(1 − f) = 0.64 of the light, so 0.64⁵ ≈ 11 % of
    // it comes from paths of more than five bounces: depth and the roulette weight both
    // show.
    let full = wall_radiance(None);
    for (rr_depth, n) in [(1, 30_000), (u32::MAX, 30_000)] {
        let est = wall(&enclosure(u32::MAX, rr_depth), n);
        assert_estimate(&format!("rr_depth {rr_depth}"), est, full, 1e-4);
    }
    // Cut at max_depth: paths of up to max_depth − 1 lambert vertices before the lid, with
    // roulette on from the first or the third bounce (beyond it at the later depths).
    for (max_depth, rr_depth) in [(4, 1), (7, 3)] {
        let est = wall(&enclosure(max_depth, rr_depth), 30_000);
        let want = wall_radiance(Some(max_depth - 1));
        assert_estimate(
            &format!("max_depth {max_depth}, rr_depth {rr_depth}"),
            est,
            want,
            1e-4,
        );
        assert!(want < 0.97 * full);
    }
}

/// Unpolarised reflectance of a smooth dielectric of relative index `eta` at incidence
/// `theta` (radians), in f64: the mean of the s- and p-polarised Fresnel equations
/// (pbrt-v4 §9.3.4).
fn fresnel_exact(theta: f64, eta: f64) -> f64 {
    let (s, c) = theta.sin_cos();
    let st = s / eta;
    if st >= 1.0 {
        return 1.0;
    }
    let ct = (1.0 - st * st).sqrt();
    let rs = ((c - eta * ct) / (c + eta * ct)).powi(2);
    let rp = ((eta * c - ct) / (eta * c + ct)).powi(2);
    0.5 * (rs + rp)
}

#[test]
fn fresnel_reflectance_is_the_exact_dielectric_formula() {
    // At Brewster's angle the p-polarised part vanishes: R = Rs/2 = ((η² − 1)/(η² + 1))²/2
    // ≈ 0.0740 at η = 1.5. Schlick's approximation is 0.0569 there and 0.1585 at 70°
    // (exact: 0.1707), far outside 1e-5.
    let brewster = 1.5f64.atan();
    assert!((fresnel_exact(brewster, 1.5) - (1.25f64 / 3.25).powi(2) / 2.0).abs() < 1e-12);
    for (name, theta) in [
        ("0°", 0.0f64),
        ("30°", 30f64.to_radians()),
        ("45°", 45f64.to_radians()),
        ("Brewster", brewster),
        ("70°", 70f64.to_radians()),
    ] {
        for eta in [1.5f64, 1.33] {
            let want = fresnel_exact(theta, eta);
            let got = f64::from(fresnel_dielectric(theta.cos() as f32, eta as f32));
            assert!(
                (got - want).abs() < 1e-5,
                "{name}, η {eta}: {got} vs {want}"
            );
            // Glass chooses reflection with exactly that probability.
            let glass = Material::glass(eta as f32, Vec3::ZERO).unwrap();
            let wo = dir(theta as f32, 0.3);
            let r = glass.sample(wo, Vec2::ZERO, 0.0).unwrap();
            assert!(
                r.wi.z > 0.0 && (f64::from(r.pdf) - want).abs() < 1e-5,
                "{name}"
            );
        }
    }
    // From inside the denser medium: the same formula with 1/η, total past the critical
    // angle.
    for deg in [20.0f64, 40.0, 41.5, 45.0] {
        let want = fresnel_exact(deg.to_radians(), 1.0 / 1.5);
        let got = f64::from(fresnel_dielectric(-(deg.to_radians().cos() as f32), 1.5));
        assert!(
            (got - want).abs() < 1e-5,
            "inside at {deg}°: {got} vs {want}"
        );
    }
}

/// A slab `−thickness ≤ z ≤ 0` of glass (`ior`, absorption `sigma`), its faces' normals
/// outward, over a plane at `z = −3` emitting 1 upward; nothing else, black around.
fn absorbing_slab(thickness: f32, ior: f32, sigma: f32) -> World {
    let camera =
        Camera::perspective(Vec3A::new(0.0, 0.0, 5.0), Vec3A::ZERO, Vec3A::Y, 40.0).unwrap();
    let mut objects = ObjectList::new();
    objects.push(Box::new(Plane::new(Vec3A::ZERO, Vec3A::Z).unwrap()));
    objects.push(Box::new(
        Plane::new(Vec3A::new(0.0, 0.0, -thickness), -Vec3A::Z).unwrap(),
    ));
    objects.push(Box::new(
        Plane::new(Vec3A::new(0.0, 0.0, -3.0), Vec3A::Z).unwrap(),
    ));
    let mut w = World::new(camera, objects);
    w.materials = vec![
        Material::glass(ior, Vec3::splat(sigma)).unwrap(),
        Material::emissive(Vec3::ONE).unwrap(),
    ];
    w.object_materials = vec![0, 0, 1];
    w.integrator = Integrator::Path;
    w.path = PathSettings {
        max_depth: 64,
        rr_depth: 64,
        mode: PathMode::Mis,
    };
    w
}

#[test]
fn beer_lambert_attenuates_by_the_path_length_inside() {
    // Index-matched glass (η = 1: no reflection, no bending): the light behind a slab of
    // thickness d seen at incidence θ is exp(−σ·d / cos θ), the same for every sample.
    let (d, sigma) = (0.7f32, 1.3f32);
    let w = absorbing_slab(d, 1.0, sigma);
    for deg in [0.0f32, 35.0, 60.0] {
        let (s, c) = deg.to_radians().sin_cos();
        let ray = Ray::new(Vec3A::new(-2.0 * s / c, 0.0, 2.0), Vec3A::new(s, 0.0, -c));
        let want = (-f64::from(sigma * d) / f64::from(c)).exp();
        for k in 0..8 {
            let (l, _) = w.trace(&ray, &mut Sampler::new(0, k, 0), &mut RayStats::default());
            let got = f64::from(l.x);
            assert!(
                (got - want).abs() < 1e-5 * want.max(1e-3) + 1e-6,
                "{deg}°: {got} vs {want}"
            );
        }
    }
    // η = 1.5 at normal incidence: the incoherent sum of the internal reflections,
    // T = (1 − R)²·τ / (1 − R²·τ²) with τ = exp(−σd) and R = 0.04.
    let w = absorbing_slab(d, 1.5, sigma);
    let ray = Ray::new(Vec3A::new(0.0, 0.0, 2.0), -Vec3A::Z);
    let mut stats = RayStats::default();
    let v: Vec<f32> = (0..20_000)
        .map(|k| w.trace(&ray, &mut Sampler::new(1, k, 2), &mut stats).0.x)
        .collect();
    let (r, tau) = (0.04f64, (-f64::from(sigma * d)).exp());
    let want = (1.0 - r).powi(2) * tau / (1.0 - r * r * tau * tau);
    assert_estimate("slab at η 1.5", mean_se(&v), want, 1e-5);
}

/// A glass sphere (`ior`, absorption `sigma`) alone in a white environment of radiance 1.
pub(crate) fn glass_furnace(ior: f32, sigma: f32, rr_depth: u32) -> World {
    let camera =
        Camera::perspective(Vec3A::new(0.0, 0.0, 3.0), Vec3A::ZERO, Vec3A::Y, 40.0).unwrap();
    let mut objects = ObjectList::new();
    objects.push(Box::new(Sphere::new(Vec3A::ZERO, 1.0).unwrap()));
    let mut w = World::new(camera, objects);
    w.materials = vec![Material::glass(ior, Vec3::splat(sigma)).unwrap()];
    w.object_materials = vec![0];
    w.environment = Some(Environment::Constant(Vec3::ONE));
    w.integrator = Integrator::Path;
    w.path = PathSettings {
        max_depth: 256,
        rr_depth,
        mode: PathMode::Mis,
    };
    w
}

/// `n` estimates along rays from the camera at (0, 0, 3) through points of the sphere's
/// disk seen from there.
fn glass_samples(w: &World, n: u32) -> Vec<f32> {
    let mut stats = RayStats::default();
    (0..n)
        .map(|k| {
            let mut s = Sampler::new(4, k, 8);
            let u = s.next_2d();
            let target = Vec3A::new(0.9 * (u.x - 0.5), 0.9 * (u.y - 0.5), 0.0);
            let o = Vec3A::new(0.0, 0.0, 3.0);
            w.trace(&Ray::new(o, target - o), &mut s, &mut stats).0.x
        })
        .collect()
}

#[test]
fn glass_in_a_white_furnace_keeps_energy() {
    // Clear glass: every path leaves the sphere (no ray is trapped in a sphere) and the
    // 1/η² of entering is undone by the η² of leaving, so without roulette every sample
    // is 1 exactly; with roulette the mean is 1.
    let clear = glass_samples(&glass_furnace(1.5, 0.0, 256), 2_000);
    for v in &clear {
        assert!((v - 1.0).abs() < 1e-5, "{v}");
    }
    // With roulette from the first bounce: β·η² stays 1 along a path here, so each bounce
    // survives with q = 0.95 and a sample is 0 or 0.95^−k; their mean is 1.
    let est = mean_se(&glass_samples(&glass_furnace(1.5, 0.0, 1), 20_000));
    assert_estimate("glass with roulette", est, 1.0, 1e-5);
    // Absorbing glass never returns more than it receives, and returns less.
    let dark = glass_samples(&glass_furnace(1.5, 0.8, 256), 2_000);
    assert!(dark.iter().all(|&v| v <= 1.0 + 1e-5));
    let (mean, se) = mean_se(&dark);
    assert!(mean + 4.0 * se < 0.95, "{mean} ± {se}");
}

#[test]
fn phong_with_kd_plus_ks_one_reflects_everything_at_normal_incidence() {
    // ∫ (s + 2)/(2π) cos^s α cos θ dω = 1 at normal incidence (α = θ), so the albedo is
    // k_d + k_s exactly; coefficients summing above 1 are scaled to sum to 1. Within 1 %.
    let phong = |kd: f32, ks: f32, s: f32| {
        Material::Phong(Phong::new(Vec3::ZERO, Vec3::splat(kd), Vec3::splat(ks), s).unwrap())
    };
    for (kd, ks, s) in [
        (0.0, 1.0, 1.0),
        (0.0, 1.0, 20.0),
        (0.3, 0.7, 5.0),
        (0.5, 0.5, 50.0),
        (0.9, 0.9, 10.0),
    ] {
        let m = phong(kd, ks, s);
        let a = albedo(&m, Vec3A::Z, 720);
        assert!(
            (a - Vec3::ONE).abs().max_element() < 0.01,
            "kd {kd} ks {ks} s {s}: {a}"
        );
        // The sampled weights have the same mean (a 5 % error would be > 6 standard
        // errors of 20 000 draws away: their spread is below 0.5).
        let mut sampler = Sampler::new(1, 2, 3);
        let w: Vec<f32> = (0..20_000)
            .map(|_| {
                m.sample(Vec3A::Z, sampler.next_2d(), sampler.next_1d())
                    .map_or(0.0, |b| b.weight.x)
            })
            .collect();
        assert_estimate(
            &format!("kd {kd} ks {ks} s {s} sampled"),
            mean_se(&w),
            1.0,
            1e-5,
        );
    }
}

/// A Phong material whose channels differ, so per-channel mistakes show.
fn phong_coloured() -> Material {
    let (kd, ks) = (Vec3::new(0.6, 0.2, 0.1), Vec3::new(0.2, 0.5, 0.3));
    Material::Phong(Phong::new(Vec3::ZERO, kd, ks, 12.0).unwrap())
}

#[test]
fn every_bsdf_is_reciprocal() {
    // f(ω_o, ω_i) = f(ω_i, ω_o) for pairs on the same side and across it, from every
    // material (delta and emissive ones evaluate to zero both ways).
    let mut all = non_delta_bsdfs();
    all.push(("mirror", Material::mirror(Vec3::splat(0.9)).unwrap()));
    all.push(("glass", Material::glass(1.5, Vec3::ZERO).unwrap()));
    all.push(("emissive", Material::emissive(Vec3::ONE).unwrap()));
    all.push(("phong coloured", phong_coloured()));
    let mut sampler = Sampler::new(8, 8, 8);
    for (name, m) in all {
        let mut nonzero = 0;
        for _ in 0..2_000 {
            let a = uniform_sphere(sampler.next_2d());
            let b = uniform_sphere(sampler.next_2d());
            let (f, g) = (m.eval(a, b), m.eval(b, a));
            assert!(
                (f - g).abs().max_element() <= 1e-5 * f.max_element().max(1.0),
                "{name}: f({a}, {b}) = {f}, reversed {g}"
            );
            nonzero += usize::from(f != Vec3::ZERO);
        }
        if !m.is_delta() && m.emission() == Vec3::ZERO {
            assert!(nonzero > 500, "{name}: only {nonzero} pairs tested");
        }
    }
    // The glass's delta lobes: transmission chosen with the same probability both ways
    // (F(θ_i, η) = F(θ_t, 1/η)), the mirror maps ω_o to ω_i and back.
    let glass = Material::glass(1.5, Vec3::ZERO).unwrap();
    for deg in [10.0f32, 45.0, 75.0] {
        let wo = dir(deg.to_radians(), 0.4);
        let t = glass.sample(wo, Vec2::ZERO, 0.999_999).unwrap();
        let back = glass.sample(t.wi, Vec2::ZERO, 0.999_999).unwrap();
        assert!(
            (t.pdf - back.pdf).abs() < 1e-5,
            "{deg}°: {} vs {}",
            t.pdf,
            back.pdf
        );
    }
}

/// A quad light at `y = 1` (2 × 2, emitting 3 toward `+y` only) between a lambert floor
/// at `y = 0` and a lambert ceiling at `y = 2`.
fn one_sided(mode: PathMode) -> World {
    let camera =
        Camera::perspective(Vec3A::new(4.0, 1.0, 0.0), Vec3A::ZERO, Vec3A::Y, 40.0).unwrap();
    let mut objects = ObjectList::new();
    objects.push(Box::new(Plane::new(Vec3A::ZERO, Vec3A::Y).unwrap()));
    objects.push(Box::new(
        Plane::new(Vec3A::new(0.0, 2.0, 0.0), -Vec3A::Y).unwrap(),
    ));
    let q = Quad::new(
        Vec3A::new(-1.0, 1.0, -1.0),
        Vec3A::new(0.0, 0.0, 2.0),
        Vec3A::new(2.0, 0.0, 0.0),
    )
    .unwrap();
    assert!(q.normal().y > 0.99);
    objects.push(Box::new(q));
    let mut w = World::new(camera, objects);
    w.materials = vec![
        Material::lambert(Vec3::splat(0.5)).unwrap(),
        Material::emissive(Vec3::splat(3.0)).unwrap(),
    ];
    w.object_materials = vec![0, 0, 1];
    w.area_lights.push(AreaLight {
        object: ObjectId(2),
        prims: 0..=u32::MAX,
        shape: Arc::new(q),
        radiance: Vec3::splat(3.0),
        two_sided: false,
    });
    w.integrator = Integrator::Path;
    w.path = PathSettings {
        max_depth: 2,
        rr_depth: 2,
        mode,
    };
    w
}

#[test]
fn emission_is_one_sided() {
    let trace = |w: &World, o: Vec3A, d: Vec3A, k: u32| {
        w.trace(
            &Ray::new(o, d),
            &mut Sampler::new(2, k, 6),
            &mut RayStats::default(),
        )
        .0
    };
    for mode in [PathMode::Mis, PathMode::NeeOnly, PathMode::BsdfOnly] {
        let w = one_sided(mode);
        // Seen from above, the light; from below, nothing.
        assert_eq!(
            trace(&w, Vec3A::new(0.2, 1.8, 0.1), -Vec3A::Y, 0),
            Vec3::splat(3.0)
        );
        assert_eq!(
            trace(&w, Vec3A::new(0.2, 0.2, 0.1), Vec3A::Y, 0),
            Vec3::ZERO
        );
        // The floor under the light's back gets nothing, by any strategy; the ceiling it
        // faces is lit.
        let (mut floor, mut ceiling) = (Vec3::ZERO, Vec3::ZERO);
        for k in 0..2_000 {
            floor += trace(
                &w,
                Vec3A::new(3.0, 0.5, 0.0),
                Vec3A::new(-3.0, -0.5, 0.0),
                k,
            );
            ceiling += trace(&w, Vec3A::new(3.0, 1.5, 0.0), Vec3A::new(-3.0, 0.5, 0.0), k);
        }
        assert_eq!(floor, Vec3::ZERO, "{mode:?}");
        assert!(ceiling.x > 100.0, "{mode:?}: {ceiling}");
    }
}

#[test]
fn sampled_directions_carry_the_weight_and_density_of_eval_and_pdf() {
    // Every non-delta sample must satisfy weight = f·|cos θ_i| / pdf with f = eval and
    // pdf = the `pdf` method, from an oblique ω_o off both axes (so a lobe mirrored about
    // the wrong axis shows), for dim Phong coefficients whose lobe shares are not the
    // luminances' raw values, and for a coloured one.
    let mut all = non_delta_bsdfs();
    all.push((
        "phong dim",
        Material::Phong(Phong::new(Vec3::ZERO, Vec3::splat(0.2), Vec3::splat(0.3), 8.0).unwrap()),
    ));
    all.push(("phong coloured", phong_coloured()));
    let mut sampler = Sampler::new(4, 5, 6);
    for (name, m) in &all {
        for wo in [dir(0.7, 0.4), -dir(1.1, 2.5)] {
            for _ in 0..2_000 {
                let Some(b) = m.sample(wo, sampler.next_2d(), sampler.next_1d()) else {
                    continue;
                };
                let pdf = m.pdf(wo, b.wi);
                assert!(
                    (b.pdf - pdf).abs() <= 1e-3 * pdf.max(1.0),
                    "{name} {wo}: pdf {} vs {pdf}",
                    b.pdf
                );
                let want = m.eval(wo, b.wi) * b.wi.z.abs() / b.pdf;
                assert!(
                    (b.weight - want).abs().max_element() <= 1e-3 * want.max_element().max(1.0),
                    "{name} {wo} → {}: weight {} vs f·cos/pdf {want}",
                    b.wi,
                    b.weight
                );
            }
        }
    }
}

#[test]
fn phong_picks_its_lobes_in_proportion_to_their_albedos() {
    // The specular lobe is sampled with probability lum(k_s) / (lum(k_d) + lum(k_s)), the
    // share that keeps the weights near the albedo; a black Phong samples neither, and its
    // density stays a number.
    let share = |kd: Vec3, ks: Vec3| Phong::specular_share(kd, ks);
    assert!((share(Vec3::splat(0.2), Vec3::splat(0.3)) - 0.6).abs() < 1e-6);
    assert!((share(Vec3::splat(0.1), Vec3::splat(0.1)) - 0.5).abs() < 1e-6);
    assert_eq!(share(Vec3::ONE, Vec3::ZERO), 0.0);
    assert_eq!(share(Vec3::ZERO, Vec3::ZERO), 0.0);
    let black = Material::Phong(Phong::new(Vec3::ZERO, Vec3::ZERO, Vec3::ZERO, 10.0).unwrap());
    for wi in [dir(0.3, 1.0), dir(1.2, -2.0)] {
        let pdf = black.pdf(dir(0.5, 0.2), wi);
        assert!(pdf.is_finite() && pdf >= 0.0, "{pdf}");
    }
}

#[test]
fn reflect_mirrors_about_the_normal() {
    // About +y and about a tilted unit normal: the tangential part flips, the normal part
    // stays, the length is kept.
    let s = std::f32::consts::FRAC_1_SQRT_2;
    let r = reflect(Vec3A::new(s, s, 0.0), Vec3A::Y);
    assert!((r - Vec3A::new(-s, s, 0.0)).length() < 1e-6, "{r}");
    let n = Vec3A::new(0.0, 0.6, 0.8);
    let w = Vec3A::new(0.36, 0.48, 0.8);
    let r = reflect(w, n);
    assert!(
        (r.dot(n) - w.dot(n)).abs() < 1e-6 && (r.length() - 1.0).abs() < 1e-6,
        "{r}"
    );
    assert!((r + w - 2.0 * w.dot(n) * n).length() < 1e-6, "{r}");
}

#[test]
fn phong_evaluates_its_formula_off_the_axes() {
    // The modified Phong BRDF k_d/π + k_s (s + 2)/(2π) cos^s α, α the angle between ω_i and
    // ω_o mirrored about the normal (`reflect`), at pairs off both tangent axes: a lobe
    // mirrored about one axis only shows here (at normal incidence, or with ω_o in a
    // coordinate plane, it would not).
    let (kd, ks, s) = (0.3f32, 0.6f32, 7.0f32);
    let m = Material::Phong(Phong::new(Vec3::ZERO, Vec3::splat(kd), Vec3::splat(ks), s).unwrap());
    for (wo, wi) in [
        (dir(0.6, 0.5), dir(0.5, 0.5 + std::f32::consts::PI)),
        (dir(0.9, 2.0), dir(0.7, -1.3)),
        (dir(0.4, -0.8), dir(0.45, 2.2)),
    ] {
        let cos_a = reflect(wo, Vec3A::Z).dot(wi).max(0.0);
        let want =
            kd / std::f32::consts::PI + ks * (s + 2.0) / std::f32::consts::TAU * cos_a.powf(s);
        let got = m.eval(wo, wi);
        assert!(
            (got - Vec3::splat(want)).abs().max_element() <= 1e-5 * want.max(1.0),
            "{wo} {wi}: {got} vs {want}"
        );
    }
}

#[test]
fn roulette_leaves_throughput_times_eta_squared_at_one() {
    // Mitsuba's survival probability q = min(β·η², 0.95): in the absorbing slab at normal
    // incidence with roulette from the first bounce, every segment inside ends with
    // β·η² = τ < 0.95, so q = τ and β·η² is 1 again; leaving the glass makes β = 1 and
    // η² = 1, and the last roulette (q = 0.95) makes it 1/0.95. So every path that reaches
    // the emitter carries exactly 1/0.95, however often it bounced inside; the others
    // (reflected away to the black sky, or ended by roulette) carry 0.
    let mut w = absorbing_slab(0.7, 1.5, 1.3);
    w.path.rr_depth = 1;
    let ray = Ray::new(Vec3A::new(0.0, 0.0, 2.0), -Vec3A::Z);
    let mut stats = RayStats::default();
    let mut lit = 0;
    for k in 0..2_000 {
        let l = w.trace(&ray, &mut Sampler::new(1, k, 2), &mut stats).0.x;
        if l != 0.0 {
            lit += 1;
            assert!((l - 1.0 / 0.95).abs() < 1e-5, "sample {k}: {l}");
        }
    }
    // About (1 − R)²·τ·0.95 ≈ 35 % of the paths get through.
    assert!((500..1_000).contains(&lit), "{lit}");
}

#[test]
fn a_path_of_zero_throughput_ends() {
    // A black enclosure (albedo 0) without roulette: every path stops after its first
    // bounce, so exactly one secondary ray per camera ray.
    let mut w = enclosure(u32::MAX, u32::MAX);
    w.materials[0] = Material::lambert(Vec3::ZERO).unwrap();
    let mut stats = RayStats::default();
    for k in 0..100 {
        let ray = Ray::new(Vec3A::new(0.1, -0.2, 0.0), Vec3A::new(0.3, 0.2, -1.0));
        let (l, _) = w.trace(&ray, &mut Sampler::new(9, k, 5), &mut stats);
        assert_eq!(l, Vec3::ZERO);
    }
    assert_eq!(stats.secondary, 100, "{stats:?}");
}

/// A plane whose shading normal is tilted away from its geometric one, as interpolated
/// vertex normals are.
struct Bent {
    plane: Plane,
    shading: Vec3A,
}

impl Intersect for Bent {
    fn bounds(&self) -> Aabb {
        self.plane.bounds()
    }
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        self.plane.intersect(ray, range)
    }
    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        SurfaceHit {
            shading_normal: self.shading,
            ..self.plane.surface(ray, hit)
        }
    }
}

#[test]
fn light_from_behind_the_geometric_surface_never_leaks_through_a_bent_normal() {
    // The floor y = 1 with its shading normal tilted 30° toward +x; a point light below the
    // floor, along (1, −0.2, 0) from the point seen: above the shading tangent plane, below
    // the real surface. Nothing reaches the viewer above, and no shadow ray is cast for it,
    // by the path tracer or the Phong model.
    let camera = Camera::perspective(Vec3A::new(0.0, 4.0, 0.0), Vec3A::Y, Vec3A::Z, 40.0).unwrap();
    let mut objects = ObjectList::new();
    let shading = Vec3A::new(0.5, 0.75f32.sqrt(), 0.0);
    objects.push(Box::new(Bent {
        plane: Plane::new(Vec3A::Y, Vec3A::Y).unwrap(),
        shading,
    }));
    let mut w = World::new(camera, objects);
    w.materials = vec![Material::lambert(Vec3::splat(0.8)).unwrap()];
    w.object_materials = vec![0];
    let to_light = Vec3A::new(1.0, -0.2, 0.0);
    assert!(to_light.dot(shading) > 0.0 && to_light.y < 0.0);
    w.lights = vec![Light::point(Vec3A::Y + 2.0 * to_light, Vec3::splat(10.0)).unwrap()];
    w.integrator = Integrator::Path;
    for mode in [PathMode::Mis, PathMode::NeeOnly] {
        w.path = PathSettings {
            max_depth: 2,
            rr_depth: 2,
            mode,
        };
        let mut stats = RayStats::default();
        for k in 0..64 {
            let ray = Ray::new(Vec3A::new(0.0, 4.0, 0.0), -Vec3A::Y);
            let (l, _) = w.trace(&ray, &mut Sampler::new(0, k, 1), &mut stats);
            assert_eq!(l, Vec3::ZERO, "{mode:?}");
        }
        assert_eq!(stats.shadow, 0, "{mode:?}: {stats:?}");
    }
    // The Phong model, alone and under Whitted, by the same rule (no ambient light here).
    w.materials = vec![Material::Phong(
        Phong::new(Vec3::ZERO, Vec3::splat(0.5), Vec3::splat(0.4), 5.0).unwrap(),
    )];
    for integrator in [Integrator::Phong, Integrator::Whitted] {
        w.integrator = integrator;
        let mut stats = RayStats::default();
        let ray = Ray::new(Vec3A::new(0.0, 4.0, 0.0), -Vec3A::Y);
        let (l, _) = w.trace(&ray, &mut Sampler::new(0, 0, 1), &mut stats);
        assert_eq!(l, Vec3::ZERO, "{integrator:?}");
        assert_eq!(stats.shadow, 0, "{integrator:?}: {stats:?}");
    }
}

#[test]
fn whitted_attenuates_by_the_path_length_inside_too() {
    // The index-matched slab of `beer_lambert_attenuates_by_the_path_length_inside` under
    // Whitted: exp(−σ·d / cos θ), from the two refracted rays (and reflections of weight
    // F ≈ 0) each camera ray spawns.
    let (d, sigma) = (0.7f32, 1.3f32);
    let mut w = absorbing_slab(d, 1.0, sigma);
    w.integrator = Integrator::Whitted;
    for deg in [0.0f32, 35.0, 60.0] {
        let (s, c) = deg.to_radians().sin_cos();
        let ray = Ray::new(Vec3A::new(-2.0 * s / c, 0.0, 2.0), Vec3A::new(s, 0.0, -c));
        let want = (-f64::from(sigma * d) / f64::from(c)).exp();
        let mut stats = RayStats::default();
        let (l, _) = w.trace(&ray, &mut Sampler::new(0, 0, 0), &mut stats);
        let got = f64::from(l.x);
        assert!(
            (got - want).abs() < 1e-5 * want.max(1e-3) + 1e-6,
            "{deg}°: {got} vs {want}"
        );
        assert!(stats.secondary >= 2, "{deg}°: {stats:?}");
    }
}

#[test]
fn whitted_sums_the_reflected_and_refracted_branches() {
    // Glass of η = 1.5 at normal incidence: Whitted follows both branches at every face,
    // so it sums the incoherent series of internal reflections exactly (to R^63 at depth
    // 64): T = (1 − R)²·τ / (1 − R²·τ²), τ = exp(−σd), R = 0.04, for the emitter behind
    // the slab (the reflected branches leave into the black sky).
    let (d, sigma) = (0.7f32, 1.3f32);
    let mut w = absorbing_slab(d, 1.5, sigma);
    w.integrator = Integrator::Whitted;
    let ray = Ray::new(Vec3A::new(0.0, 0.0, 2.0), -Vec3A::Z);
    let (l, _) = w.trace(&ray, &mut Sampler::new(0, 0, 0), &mut RayStats::default());
    let (r, tau) = (0.04f64, (-f64::from(sigma * d)).exp());
    let want = (1.0 - r).powi(2) * tau / (1.0 - r * r * tau * tau);
    assert!((f64::from(l.x) - want).abs() < 1e-5, "{} vs {want}", l.x);
    // With a grey sky of 0.5 above, the front face's reflection adds R·0.5 and the light
    // coming back up out of the slab; a mirror of reflectance 0.9 shows 0.9 of the sky.
    w.background = Vec3::splat(0.5);
    let (l, _) = w.trace(&ray, &mut Sampler::new(0, 0, 0), &mut RayStats::default());
    let back = (1.0 - r).powi(2) * r * tau * tau / (1.0 - r * r * tau * tau);
    let want = want + 0.5 * (r + back);
    assert!((f64::from(l.x) - want).abs() < 1e-5, "{} vs {want}", l.x);
    // From a camera inside the slab (its own segment is not absorbed), looking down: one
    // transmission out, with the radiance scale η² of leaving the denser medium, and the
    // internal reflections behind it: (1 − R)·η² / (1 − R²·τ²).
    let inside = Ray::new(Vec3A::new(0.0, 0.0, -0.35), -Vec3A::Z);
    w.background = Vec3::ZERO;
    let (l, _) = w.trace(
        &inside,
        &mut Sampler::new(0, 0, 0),
        &mut RayStats::default(),
    );
    let want = (1.0 - r) * 2.25 / (1.0 - r * r * tau * tau);
    assert!((f64::from(l.x) - want).abs() < 1e-5, "{} vs {want}", l.x);
    w.background = Vec3::splat(0.5);
    w.materials[0] = Material::mirror(Vec3::splat(0.9)).unwrap();
    let (l, _) = w.trace(&ray, &mut Sampler::new(0, 0, 0), &mut RayStats::default());
    assert!((l.x - 0.45).abs() < 1e-6, "{}", l.x);
}
