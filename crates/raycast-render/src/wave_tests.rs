//! The path tracer's waves (`integrator/wave.rs`, `integrator = "path"`) against the same
//! path tracer one camera sample at a time (`integrator/path.rs`,
//! `integrator = "path_scalar"`): the same image bit for bit and the same ray counts, on a scene
//! with every material kind, every light kind and an environment map, for every
//! strategy, depth limit, thread count, tile size, crop window, sample split, pass
//! schedule and with and without AOVs.

use crate::*;
use glam::{Vec3, Vec3A};
use raycast_shapes::{Plane, Quad, Sphere};
use std::sync::Arc;
use std::time::Duration;

/// A row of spheres, one of each material kind (a textured Lambert among them), on a
/// matte floor, under a one-sided quad area light, a point, a spot and a directional
/// light and an equirectangular sky map.
fn every_kind(integrator: Integrator, path: PathSettings) -> World {
    let camera = Camera::perspective(
        Vec3A::new(0.0, 2.5, 7.0),
        Vec3A::new(0.0, 0.3, 0.0),
        Vec3A::Y,
        50.0,
    )
    .unwrap();
    let (eta, k) = metal("Au").unwrap();
    let au = Conductor::new(eta, k, Vec3::ONE, true).unwrap();
    let coating = Coating::new(Vec3::new(0.6, 0.3, 0.1), Vec3::ONE, 1.49, false, true).unwrap();
    let kinds = [
        Material::Lambert {
            albedo: Vec3::new(0.8, 0.6, 0.4),
            texture: Some(0),
            two_sided: false,
        },
        Material::DEFAULT,
        Material::mirror(Vec3::splat(0.9)).unwrap(),
        Material::glass(1.5, Vec3::new(0.3, 0.1, 0.0)).unwrap(),
        Material::Conductor(au),
        Material::RoughConductor(RoughConductor {
            conductor: au,
            microfacet: Microfacet::ggx(0.3, 0.1),
        }),
        Material::RoughGlass(RoughGlass::new(1.5, Microfacet::ggx(0.2, 0.2)).unwrap()),
        Material::ThinGlass(ThinGlass::new(1.5).unwrap()),
        Material::Plastic(Plastic { coating }),
        Material::RoughPlastic(RoughPlastic::new(coating, Microfacet::ggx(0.3, 0.3)).unwrap()),
    ];
    let mut objects = ObjectList::new();
    for n in 0..kinds.len() {
        let x = -3.6 + 0.8 * n as f32;
        objects.push(Box::new(
            Sphere::new(Vec3A::new(x, 0.35 + 0.3 * (n % 2) as f32, 0.0), 0.35).unwrap(),
        ));
    }
    objects.push(Box::new(Plane::new(Vec3A::ZERO, Vec3A::Y).unwrap()));
    let quad = Quad::new(
        Vec3A::new(-1.0, 3.0, -1.0),
        Vec3A::new(0.0, 0.0, 2.0),
        Vec3A::new(2.0, 0.0, 0.0),
    )
    .unwrap();
    objects.push(Box::new(quad));
    let mut w = World::new(camera, objects);
    let texture = Texture::new(
        2,
        2,
        vec![Vec3::ONE, Vec3::splat(0.2), Vec3::splat(0.5), Vec3::ONE],
    )
    .unwrap();
    assert_eq!(w.add_texture(texture), 0);
    for (n, m) in kinds.into_iter().enumerate() {
        let id = w.add_material(m);
        w.set_material(ObjectId(n as u32), id);
    }
    let floor = w.add_material(Material::lambert(Vec3::splat(0.5)).unwrap());
    w.set_material(ObjectId(kinds.len() as u32), floor);
    let light = ObjectId(kinds.len() as u32 + 1);
    let emitter = w.add_material(Material::emissive(Vec3::splat(3.0)).unwrap());
    w.set_material(light, emitter);
    assert!(w.add_area_light(light, 0..=u32::MAX, Arc::new(quad)));
    w.lights = vec![
        Light::point(Vec3A::new(3.0, 4.0, 3.0), Vec3::splat(10.0)).unwrap(),
        Light::spot(
            Vec3A::new(-3.0, 4.0, 2.0),
            Vec3A::new(0.5, -1.0, -0.3),
            Vec3::splat(30.0),
            30.0,
            5.0,
        )
        .unwrap(),
        Light::directional(Vec3A::new(0.3, -1.0, -0.2), Vec3::splat(0.5)).unwrap(),
    ];
    let sky = (0..8 * 4)
        .map(|i| Vec3::new(0.2 + 0.05 * (i % 8) as f32, 0.4, 0.1 + 0.1 * (i / 8) as f32))
        .collect();
    w.environment = Some(Environment::Map(Box::new(EnvMap::new(
        Texture::new(8, 4, sky).unwrap(),
        1.0,
    ))));
    w.integrator = integrator;
    w.path = path;
    w
}

fn settings() -> RenderSettings {
    RenderSettings {
        width: 40,
        height: 18,
        spp: 4,
        threads: Some(1),
        tile: 16,
        seed: 3,
        ..RenderSettings::default()
    }
}

/// Renders `s` with `path_scalar` and with `path` (in waves) and asserts the same film and
/// ray counts.
fn same(what: &str, path: PathSettings, s: &RenderSettings) -> Rendered {
    let a = render_with(&every_kind(Integrator::PathScalar, path), s, &|_| {}).unwrap();
    let b = render_with(&every_kind(Integrator::Path, path), s, &|_| {}).unwrap();
    assert!(a.film == b.film, "{what}: the images differ");
    assert_eq!(a.rays, b.rays, "{what}: the ray counts differ");
    assert_eq!((a.samples, a.complete), (b.samples, b.complete), "{what}");
    b
}

#[test]
fn the_wavefront_gives_the_path_tracers_bits_and_ray_counts() {
    let deep = PathSettings {
        max_depth: 12,
        rr_depth: 3,
        mode: PathMode::Mis,
    };
    let r = same("every kind, MIS", deep, &settings());
    // The scene exercises what it is for: light and bounce rays, and colour everywhere.
    assert!(
        r.rays.shadow > 1000 && r.rays.secondary > 2000,
        "{:?}",
        r.rays
    );
    assert!(
        r.film
            .pixels()
            .iter()
            .all(|p| p.is_finite() && p.min_element() >= 0.0)
    );
    for mode in [PathMode::NeeOnly, PathMode::BsdfOnly] {
        same(
            &format!("{mode:?}"),
            PathSettings { mode, ..deep },
            &settings(),
        );
    }
    for max_depth in [1, 2, 3] {
        let p = PathSettings { max_depth, ..deep };
        same(&format!("max_depth {max_depth}"), p, &settings());
    }
    let s = settings();
    let cases = [
        (
            "2 threads, tile 5",
            RenderSettings {
                threads: Some(2),
                tile: 5,
                ..s
            },
        ),
        (
            "3 threads, tile 64",
            RenderSettings {
                threads: Some(3),
                tile: 64,
                ..s
            },
        ),
        ("no AOVs", RenderSettings { aovs: false, ..s }),
        ("one sample a pixel", RenderSettings { spp: 1, ..s }),
        (
            "Gaussian filter",
            RenderSettings {
                filter: Filter::Gaussian,
                ..s
            },
        ),
        (
            "crop",
            RenderSettings {
                crop: Some(Window {
                    x0: 7,
                    y0: 3,
                    x1: 29,
                    y1: 15,
                }),
                ..s
            },
        ),
        (
            "samples 1..3",
            RenderSettings {
                samples: Some((1, 3)),
                ..s
            },
        ),
        // A limit that is never reached: progressive passes over the whole window.
        (
            "passes",
            RenderSettings {
                spp: 7,
                time_limit: Some(Duration::from_secs(3600)),
                ..s
            },
        ),
    ];
    for (what, s) in cases {
        same(what, deep, &s);
    }
}

#[test]
fn a_wave_of_one_path_is_the_path_tracer_traced_alone() {
    // `World::trace` under `path` traces the one path, and the waves' pixel values are
    // each camera sample's own: one pixel of one sample by both routes.
    let path = PathSettings::default();
    let w = every_kind(Integrator::Path, path);
    let s = RenderSettings {
        spp: 1,
        ..settings()
    };
    let f = render(&w, &s, &|_, _| {}).unwrap();
    let mut stats = RayStats::default();
    for (i, j) in [(0, 0), (20, 9), (39, 17), (13, 12)] {
        let ray = w.camera.center_ray(i, j, s.width, s.height);
        let mut sampler = Sampler::new(u64::from(j * s.width + i), 0, s.seed);
        let (l, _) = w.trace(&ray, &mut sampler, &mut stats);
        assert_eq!(f.rgb(i, j), l, "pixel ({i}, {j})");
    }
    // `wavefront` names the same schedule.
    let v = render(&every_kind(Integrator::Wavefront, path), &s, &|_, _| {}).unwrap();
    assert!(v == f, "wavefront and path differ");
}
