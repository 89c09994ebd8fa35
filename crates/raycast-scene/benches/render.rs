//! Render throughput on the embedded default scene and the showcase:
//! `render/{integrator}/{scene}` (160×100, 1 spp, all cores). Their compile times are
//! `scene/compile/{scene}` of the `compiled` bench.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use raycast_render::{Integrator, render};
use raycast_scene::Scene;
use std::path::Path;

const SCENES: [(&str, &str); 2] = [
    ("default", include_str!("../../../scenes/default.toml")),
    ("showcase", include_str!("../../../scenes/showcase.toml")),
];

fn benches(c: &mut Criterion) {
    let scenes_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    for integrator in Integrator::ALL {
        let mut g = c.benchmark_group(format!("render/{}", integrator.name()));
        for (name, text) in SCENES {
            let mut scene = Scene::parse(text, name, &scenes_dir).unwrap();
            scene.world.integrator = integrator;
            let mut settings = scene.render_settings();
            (settings.width, settings.height, settings.spp) = (160, 100, 1);
            g.throughput(Throughput::Elements(160 * 100));
            g.bench_function(name, |b| {
                b.iter(|| render(&scene.world, &settings, &|_, _| {}).unwrap())
            });
        }
        g.finish();
    }
}

criterion_group! {
    name = group;
    config = Criterion::default().sample_size(20);
    targets = benches
}
criterion_main!(group);
