//! Path-tracing throughput in camera samples per second (both cores): the Cornell box
//! (`scenes/cornell.toml`, Mitsuba's box) and the bunny scene (`scenes/bunny.toml`, its
//! Phong materials as modified Phong BRDFs, lit by its point lights and its sky).
//! Group: `light/path/{scene}`, 128×128 pixels, 4 samples per pixel, max_depth 8.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use raycast_render::{Integrator, render};
use raycast_scene::Scene;
use std::path::Path;

fn benches(c: &mut Criterion) {
    let scenes = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    let mut g = c.benchmark_group("light/path");
    for name in ["cornell", "bunny"] {
        let mut scene = Scene::load(&scenes.join(format!("{name}.toml"))).unwrap();
        scene.world.integrator = Integrator::Path;
        scene.world.path.max_depth = 8;
        let mut settings = scene.render_settings();
        (settings.width, settings.height, settings.spp) = (128, 128, 4);
        g.throughput(Throughput::Elements(128 * 128 * 4));
        g.bench_function(name, |b| {
            b.iter(|| render(&scene.world, &settings, &|_, _| {}).unwrap())
        });
    }
    g.finish();
}

criterion_group! {
    name = group;
    config = Criterion::default().sample_size(10);
    targets = benches
}
criterion_main!(group);
