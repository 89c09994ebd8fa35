//! Whole-pipeline tests: determinism, AOVs, shadows and self-shadowing at every scale.

use crate::*;
use glam::{Vec3, Vec3A};
use proptest::prelude::*;
use raycast_core::{Aabb, Hit, Intersect, NO_PRIM, SurfaceHit, gamma};
use raycast_core::{Interval, Ray};

/// A test sphere (render must not depend on `raycast-shapes`): the stable quadratic of
/// Ray Tracing Gems ch. 7 and the re-projected hit point of pbrt-v4 §6.8.5.
pub(crate) struct Sphere {
    pub(crate) c: Vec3A,
    pub(crate) r: f32,
}

impl Sphere {
    pub(crate) fn new(c: Vec3A, r: f32) -> Self {
        Self { c, r }
    }
}

impl Intersect for Sphere {
    fn bounds(&self) -> Aabb {
        Aabb::new(self.c - self.r, self.c + self.r)
    }
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        let f = ray.origin - self.c;
        let a = ray.dir.length_squared();
        let b = -f.dot(ray.dir);
        let l = f + (b / a) * ray.dir;
        let disc = a * (self.r * self.r - l.length_squared());
        if disc.is_nan() || disc < 0.0 {
            return None;
        }
        let q = b + disc.sqrt().copysign(b);
        let (t0, t1) = ((f.length_squared() - self.r * self.r) / q, q / a);
        let (t0, t1) = if t0 <= t1 { (t0, t1) } else { (t1, t0) };
        [t0, t1]
            .into_iter()
            .find(|t| range.contains(*t))
            .map(Hit::at)
    }
    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        let d = ray.at(hit.t) - self.c;
        let d = d * (self.r / d.length());
        let p = self.c + d;
        let n = d / self.r;
        let p_error = gamma(5) * d.abs() + gamma(1) * p.abs();
        SurfaceHit {
            t: hit.t,
            p,
            p_error,
            normal: n,
            shading_normal: n,
            uv: glam::Vec2::ZERO,
            prim: NO_PRIM,
            part: 0,
        }
    }
}

/// A test plane through `p` with unit normal `n`.
pub(crate) struct Plane {
    p: Vec3A,
    n: Vec3A,
}

impl Plane {
    pub(crate) fn new(p: Vec3A, n: Vec3A) -> Option<Self> {
        Some(Self {
            p,
            n: n.try_normalize()?,
        })
    }
}

impl Intersect for Plane {
    fn bounds(&self) -> Aabb {
        Aabb::INFINITE
    }
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        let t = self.n.dot(self.p - ray.origin) / self.n.dot(ray.dir);
        (t.is_finite() && range.contains(t)).then(|| Hit::at(t))
    }
    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        let p0 = ray.at(hit.t);
        let p = p0 - self.n * self.n.dot(p0 - self.p);
        let p_error = gamma(7) * (p.abs() + self.p.abs());
        SurfaceHit {
            t: hit.t,
            p,
            p_error,
            normal: self.n,
            shading_normal: self.n,
            uv: glam::Vec2::ZERO,
            prim: NO_PRIM,
            part: 0,
        }
    }
}

fn phong(d: Vec3) -> Material {
    Material::Phong(Phong::new(d, d, Vec3::splat(0.4), 30.0).unwrap())
}

/// Two spheres on a plane, two point lights, one directional.
pub(crate) fn scene(integrator: Integrator) -> World {
    let camera =
        Camera::perspective(Vec3A::new(0.0, 2.0, 6.0), Vec3A::ZERO, Vec3A::Y, 45.0).unwrap();
    let mut objects = ObjectList::new();
    objects.push(Box::new(Sphere::new(Vec3A::ZERO, 1.0)));
    objects.push(Box::new(Sphere::new(Vec3A::new(1.5, -0.5, 1.0), 0.5)));
    objects.push(Box::new(
        Plane::new(Vec3A::new(0.0, -1.0, 0.0), Vec3A::Y).unwrap(),
    ));
    let mut w = World::new(camera, objects);
    w.materials = vec![
        phong(Vec3::new(0.8, 0.2, 0.2)),
        phong(Vec3::new(0.2, 0.8, 0.2)),
    ];
    w.object_materials = vec![0, 1, 1];
    w.lights = vec![
        Light::point(Vec3A::new(3.0, 5.0, 3.0), Vec3::splat(40.0)).unwrap(),
        Light::point(Vec3A::new(-4.0, 3.0, 2.0), Vec3::splat(20.0)).unwrap(),
        Light::directional(Vec3A::new(0.0, -1.0, -0.3), Vec3::splat(0.3)).unwrap(),
    ];
    w.ambient = Vec3::splat(0.05);
    w.background = Vec3::new(0.1, 0.1, 0.2);
    w.integrator = integrator;
    w
}

pub(crate) fn settings(spp: u32, threads: Option<usize>, tile: u32) -> RenderSettings {
    RenderSettings {
        width: 37,
        height: 23,
        spp,
        threads,
        tile,
        ..RenderSettings::default()
    }
}

#[test]
fn images_are_identical_for_every_thread_count_and_tile_size() {
    let w = scene(Integrator::Phong);
    let base = render(&w, &settings(4, Some(1), 16), &|_, _| {}).unwrap();
    for (threads, tile) in [(Some(2), 16), (Some(3), 5), (None, 1), (Some(1), 64)] {
        let f = render(&w, &settings(4, threads, tile), &|_, _| {}).unwrap();
        assert!(f == base, "threads {threads:?} tile {tile} differ");
    }
    // Jitter does change colour somewhere (the samples are not all at the centre).
    let one = render(&w, &settings(1, Some(1), 16), &|_, _| {}).unwrap();
    assert!(one.pixels() != base.pixels());
}

#[test]
fn aovs_come_from_the_centre_sample_whatever_the_spp() {
    let w = scene(Integrator::Phong);
    let a = render(&w, &settings(1, None, 16), &|_, _| {}).unwrap();
    let b = render(&w, &settings(9, None, 16), &|_, _| {}).unwrap();
    for j in 0..a.height() {
        for i in 0..a.width() {
            let (p, q) = (a.aov(i, j), b.aov(i, j));
            assert_eq!(
                (p.t, p.normal, p.object_id, p.prim_id),
                (q.t, q.normal, q.object_id, q.prim_id)
            );
            // Albedo is the mean over the samples: inside the range of the albedos seen.
            assert!(q.albedo.max_element() <= 0.8 + 1e-6 && q.albedo.min_element() >= 0.0);
            let r = w.camera.center_ray(i, j, a.width(), a.height());
            let expect = w
                .geometry
                .closest(&r, Interval::POSITIVE)
                .map(|(h, id)| (h.t * r.dir.length(), id.0 as i32));
            assert_eq!(expect.map_or(-1, |e| e.1), a.aov(i, j).object_id);
            assert_eq!(expect.map_or(f32::INFINITY, |e| e.0), a.aov(i, j).t);
        }
    }
    // All three objects and the background are seen.
    let ids: std::collections::BTreeSet<i32> = (0..a.height())
        .flat_map(|j| (0..a.width()).map(move |i| (i, j)))
        .map(|(i, j)| a.aov(i, j).object_id)
        .collect();
    assert_eq!(ids.into_iter().collect::<Vec<_>>(), [-1, 0, 1, 2]);
}

#[test]
fn aov_t_is_a_distance_whatever_the_direction_length() {
    let w = scene(Integrator::Phong);
    let r = Ray::new(Vec3A::new(0.0, 0.0, 5.0), -Vec3A::Z);
    let (_, a) = w.trace(&r, &mut Sampler::new(0, 0, 0), &mut RayStats::default());
    let (_, b) = w.trace(
        &Ray::new(r.origin, r.dir * 3.0),
        &mut Sampler::new(0, 0, 0),
        &mut RayStats::default(),
    );
    assert!(
        (a.t - 4.0).abs() < 1e-6 && (b.t - 4.0).abs() < 1e-5,
        "{} {}",
        a.t,
        b.t
    );
    assert_eq!((a.normal, a.object_id, a.prim_id), (Vec3::Z, 0, -1));
    let (c, miss) = w.trace(
        &Ray::new(r.origin, Vec3A::Z),
        &mut Sampler::new(0, 0, 0),
        &mut RayStats::default(),
    );
    assert_eq!((c, miss), (w.background, AovSample::MISS));
}

#[test]
fn shadows_fall_where_the_occluder_is() {
    let mut w = scene(Integrator::Phong);
    w.lights = vec![Light::point(Vec3A::new(0.0, 10.0, 0.0), Vec3::splat(100.0)).unwrap()];
    // The plane point right below the unit sphere, seen from the side.
    let below = Ray::new(Vec3A::new(0.0, -0.9, 5.0), Vec3A::new(0.0, -0.1, -4.2));
    let (shadowed, a) = w.trace(&below, &mut Sampler::new(0, 0, 0), &mut RayStats::default());
    assert_eq!(a.object_id, 2);
    let open = Ray::new(Vec3A::new(3.0, -0.5, 5.0), Vec3A::new(0.0, -0.5, -2.0));
    let (lit, b) = w.trace(&open, &mut Sampler::new(0, 0, 0), &mut RayStats::default());
    assert_eq!(b.object_id, 2);
    // In shadow only the ambient term remains.
    let ambient = w.ambient * Vec3::new(0.2, 0.8, 0.2);
    assert!(
        (shadowed - ambient).abs().max_element() < 1e-6,
        "{shadowed}"
    );
    assert!(lit.y > 10.0 * ambient.y, "{lit}");
}

#[test]
fn debug_integrators_show_normals_and_flat_colour() {
    let w = scene(Integrator::Normals);
    let (c, _) = w.trace(
        &Ray::new(Vec3A::new(0.0, 0.0, 5.0), -Vec3A::Z),
        &mut Sampler::new(0, 0, 0),
        &mut RayStats::default(),
    );
    assert!((c - Vec3::new(0.5, 0.5, 1.0)).abs().max_element() < 1e-6);
    let w = scene(Integrator::Cast);
    let (c, _) = w.trace(
        &Ray::new(Vec3A::new(0.0, 0.0, 5.0), -Vec3A::Z),
        &mut Sampler::new(0, 0, 0),
        &mut RayStats::default(),
    );
    assert!((c - Vec3::new(0.8, 0.2, 0.2)).abs().max_element() < 1e-6);
    for i in Integrator::ALL {
        assert_eq!(Integrator::from_name(i.name()), Some(i));
    }
}

#[test]
fn progress_reaches_the_total_once_per_tile() {
    let w = scene(Integrator::Cast);
    let calls = std::sync::Mutex::new(Vec::new());
    let s = settings(1, Some(2), 8);
    render(&w, &s, &|d, t| calls.lock().unwrap().push((d, t))).unwrap();
    let calls = calls.into_inner().unwrap();
    assert_eq!(calls.len(), (37usize.div_ceil(8)) * (23usize.div_ceil(8)));
    assert!(calls.iter().all(|&(_, t)| t == 37 * 23));
    assert_eq!(calls.iter().map(|c| c.0).max(), Some(37 * 23));
}

#[test]
fn empty_settings_are_errors() {
    let w = scene(Integrator::Cast);
    for s in [
        settings(0, None, 8),
        RenderSettings {
            width: 0,
            ..settings(1, None, 8)
        },
        settings(1, None, 0),
    ] {
        assert!(matches!(
            render(&w, &s, &|_, _| {}),
            Err(RenderError::Empty { .. })
        ));
    }
}

/// `10^uniform(lo, hi)`.
fn magnitude(lo: f32, hi: f32) -> impl Strategy<Value = f32> {
    (lo..hi).prop_map(|e| 10f32.powf(e))
}

fn unit() -> impl Strategy<Value = Vec3A> {
    (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0)
        .prop_filter_map("zero", |(x, y, z)| Vec3A::new(x, y, z).try_normalize())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, rng_seed: proptest::test_runner::RngSeed::Fixed(7), ..ProptestConfig::default() })]

    /// A lit point of a lone sphere (and of a lone plane) is never shadowed by itself: the
    /// shadow ray starts at the error-bounded offset origin, at any scale (radius 1e-4 to
    /// 1e4) and position.
    #[test]
    fn no_shadow_acne_at_any_scale(
        r in magnitude(-4.0, 4.0), ratio in magnitude(-3.0, 3.0), cdir in unit(),
        view in unit(), light in unit(), far in magnitude(0.5, 3.0),
    ) {
        // Positions up to 1e3 radii from the origin: beyond that f32 cannot hold the sphere.
        let centre = cdir * (r * ratio);
        let mut objects = ObjectList::new();
        objects.push(Box::new(Sphere::new(centre, r)));
        let eye = centre + view * (3.0 * r);
        let ray = Ray::new(eye, (centre - eye).normalize());
        let Some((hit, _)) = objects.closest(&ray, Interval::POSITIVE) else {
            return Err(TestCaseError::fail("aimed at the centre, missed"));
        };
        let l = (light + hit.normal * 1.01).normalize();
        prop_assume!(l.dot(hit.normal) > 0.05);
        let target = hit.p + l * (r * far);
        let (shadow, range) = hit.spawn_ray_to(target);
        prop_assert!(!objects.occluded(&shadow, range), "sphere r={r} c={centre} shadows itself");
        let dl = Light::directional(-l, Vec3::ONE).unwrap().incident(&hit).unwrap();
        prop_assert!(!objects.occluded(&dl.shadow, dl.range));

        let mut plane = ObjectList::new();
        plane.push(Box::new(Plane::new(centre, cdir).unwrap()));
        let ray = Ray::new(centre + (cdir + view * 0.5) * r, -(cdir + view * 0.5));
        if let Some((hit, _)) = plane.closest(&ray, Interval::POSITIVE) {
            let l = (light + cdir * 1.01).normalize();
            prop_assume!(l.dot(cdir) > 0.05);
            let (shadow, range) = hit.spawn_ray_to(hit.p + l * (r * far));
            prop_assert!(!plane.occluded(&shadow, range), "plane at {centre} shadows itself");
        }
    }
}

#[test]
fn orthographic_aov_t_is_the_distance_along_minus_w() {
    // A plane 5 units in front of an orthographic camera: every pixel sees it at t = 5.
    let camera = Camera::orthographic(
        Vec3A::new(1.0, 2.0, 5.0),
        Vec3A::new(1.0, 2.0, 0.0),
        Vec3A::Y,
        3.0,
    )
    .unwrap();
    let mut objects = ObjectList::new();
    objects.push(Box::new(Plane::new(Vec3A::ZERO, Vec3A::Z).unwrap()));
    let w = World::new(camera, objects);
    let f = render(&w, &settings(2, None, 8), &|_, _| {}).unwrap();
    for j in 0..f.height() {
        for i in 0..f.width() {
            assert_eq!(f.aov(i, j).t, 5.0);
            assert_eq!(f.aov(i, j).normal, Vec3::Z);
        }
    }
}

#[test]
fn phong_matches_the_formula_at_one_point() {
    // Unit sphere at the origin, viewed along −z from (0, 0, 5): the hit is (0, 0, 1), n = +z.
    let camera =
        Camera::perspective(Vec3A::new(0.0, 0.0, 5.0), Vec3A::ZERO, Vec3A::Y, 40.0).unwrap();
    let mut objects = ObjectList::new();
    objects.push(Box::new(Sphere::new(Vec3A::ZERO, 1.0)));
    let mut w = World::new(camera, objects);
    let (ka, kd, ks, s) = (
        Vec3::new(0.1, 0.2, 0.3),
        Vec3::new(0.5, 0.4, 0.3),
        Vec3::splat(0.6),
        10.0,
    );
    w.materials = vec![Material::Phong(Phong::new(ka, kd, ks, s).unwrap())];
    w.object_materials = vec![0];
    w.ambient = Vec3::splat(0.5);
    let light = Vec3A::new(2.0, 0.0, 3.0);
    w.lights = vec![Light::point(light, Vec3::splat(8.0)).unwrap()];
    let (c, _) = w.trace(
        &Ray::new(Vec3A::new(0.0, 0.0, 5.0), -Vec3A::Z),
        &mut Sampler::new(0, 0, 0),
        &mut RayStats::default(),
    );
    let (p, n, v) = (Vec3A::Z, Vec3A::Z, Vec3A::Z);
    let l = (light - p).normalize();
    let r = 2.0 * n.dot(l) * n - l;
    let li = 8.0 / (light - p).length_squared();
    let want = ka * 0.5 + li * (kd * n.dot(l) + ks * r.dot(v).max(0.0).powf(s));
    assert!((c - want).abs().max_element() < 1e-5, "{c} vs {want}");
    // A light behind the surface contributes nothing; only the ambient term is left.
    w.lights = vec![Light::point(Vec3A::new(0.0, 0.0, -3.0), Vec3::splat(8.0)).unwrap()];
    let (c, _) = w.trace(
        &Ray::new(Vec3A::new(0.0, 0.0, 5.0), -Vec3A::Z),
        &mut Sampler::new(0, 0, 0),
        &mut RayStats::default(),
    );
    assert!((c - ka * 0.5).abs().max_element() < 1e-6, "{c}");
}

#[test]
fn cast_view_scales_the_colour_by_the_cosine() {
    // Along −z from (0.6, 0, 5) the unit sphere is hit at (0.6, 0, 0.8): |n·d| = 0.8.
    let w = scene(Integrator::Cast);
    let (c, _) = w.trace(
        &Ray::new(Vec3A::new(0.6, 0.0, 5.0), -Vec3A::Z),
        &mut Sampler::new(0, 0, 0),
        &mut RayStats::default(),
    );
    let want = 0.8 * Vec3::new(0.8, 0.2, 0.2);
    assert!((c - want).abs().max_element() < 1e-5, "{c} vs {want}");
}

#[test]
fn phong_lights_a_surface_seen_from_behind_from_its_seen_side() {
    // The plane y = 1 (normal +y) seen from below, lit from below: the model's terms with
    // n turned to the viewer, n = −y (a two-sided surface).
    let camera = Camera::perspective(Vec3A::new(0.0, -2.0, 0.0), Vec3A::Y, Vec3A::Z, 40.0).unwrap();
    let mut objects = ObjectList::new();
    objects.push(Box::new(Plane::new(Vec3A::Y, Vec3A::Y).unwrap()));
    let mut w = World::new(camera, objects);
    let (kd, ks, s) = (Vec3::new(0.5, 0.4, 0.3), Vec3::splat(0.6), 4.0);
    w.materials = vec![Material::Phong(Phong::new(Vec3::ZERO, kd, ks, s).unwrap())];
    w.object_materials = vec![0];
    let light = Vec3A::new(1.0, -1.0, 0.0);
    w.lights = vec![Light::point(light, Vec3::splat(8.0)).unwrap()];
    let (c, _) = w.trace(
        &Ray::new(Vec3A::new(0.0, -2.0, 0.0), Vec3A::Y),
        &mut Sampler::new(0, 0, 0),
        &mut RayStats::default(),
    );
    let (n, v) = (-Vec3A::Y, -Vec3A::Y);
    let l = (light - Vec3A::Y).normalize();
    let r = 2.0 * n.dot(l) * n - l;
    let want = 8.0 / (light - Vec3A::Y).length_squared()
        * (kd * n.dot(l) + ks * r.dot(v).max(0.0).powf(s));
    assert!((c - want).abs().max_element() < 1e-5, "{c} vs {want}");
}
