//! Criterion benches: `bvh_build/{preset}/{mesh}` and
//! `traverse/{closest,any}/{mesh}/{primary,incoherent,shadow}` on the 3.6k bunny, the 75k
//! bunny and the 75k bunny midpoint-subdivided twice (1.2M triangles, built in code).
//!
//! Run: `cargo bench -p raycast-mesh --bench bvh` (filter with e.g. `-- traverse/closest/bunny75k`).
//! Builds run on one thread unless the `parallel` feature is on (`--features parallel`, or
//! `cargo xtask bench`, whose workspace build turns it on through the facade).
use std::hint::black_box;
use std::path::Path;

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use glam::Vec3A;
use raycast_core::{Aabb, Intersect, Interval, Ray};
use raycast_mesh::{BuildConfig, Mesh, MeshData, MeshOptions, subdivide};
use raycast_testkit::Rng;

const RAYS: usize = 1 << 14;

fn load(name: &str) -> MeshData {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets")
        .join(name);
    let mut file = raycast_mesh::load_file(&path).expect("bench mesh");
    file.meshes.swap_remove(0)
}

fn meshes() -> Vec<(&'static str, MeshData)> {
    let b75 = load("bunny75k.obj");
    vec![
        ("bunny3k", load("bunny.obj")),
        ("bunny1m", subdivide(&b75, 2)),
        ("bunny75k", b75),
    ]
}

fn primary(b: &Aabb, rng: &mut Rng) -> Vec<(Ray, Interval)> {
    let r = 0.5 * b.extent().length();
    let eye = b.center() + Vec3A::new(0.3, 0.4, 1.0).normalize() * (2.7 * r);
    let fwd = (b.center() - eye).normalize();
    let right = fwd.cross(Vec3A::Y).normalize();
    let up = right.cross(fwd);
    let n = (RAYS as f32).sqrt() as usize;
    let half = 22.5f32.to_radians().tan();
    (0..n * n)
        .map(|i| {
            let u = (((i % n) as f32 + rng.f32()) / n as f32 * 2.0 - 1.0) * half;
            let v = (1.0 - ((i / n) as f32 + rng.f32()) / n as f32 * 2.0) * half;
            (
                Ray::new(eye, (fwd + u * right + v * up).normalize()),
                Interval::POSITIVE,
            )
        })
        .collect()
}

fn ray_sets(mesh: &Mesh) -> Vec<(&'static str, Vec<(Ray, Interval)>)> {
    let b = mesh.bounds();
    let mut rng = Rng::new(1);
    let prim = primary(&b, &mut rng);
    let incoherent = (0..RAYS)
        .map(|_| {
            let o =
                b.center() + b.extent() * 1.2 * (Vec3A::new(rng.f32(), rng.f32(), rng.f32()) - 0.5);
            (Ray::new(o, rng.dir_f32()), Interval::POSITIVE)
        })
        .collect();
    let light = b.center() + Vec3A::new(1.0, 2.0, 1.5) * (0.5 * b.extent().length());
    let mut shadow = Vec::with_capacity(RAYS);
    while shadow.len() < RAYS {
        let hits: Vec<_> = primary(&b, &mut rng)
            .iter()
            .filter_map(|(r, i)| mesh.intersect_surface(r, *i))
            .map(|s| s.spawn_ray_to(light))
            .collect();
        shadow.extend(hits.into_iter().take(RAYS - shadow.len()));
    }
    vec![
        ("primary", prim),
        ("incoherent", incoherent),
        ("shadow", shadow),
    ]
}

fn benches(c: &mut Criterion) {
    let meshes = meshes();
    let mut group = c.benchmark_group("bvh_build");
    group.sample_size(10);
    for (name, data) in &meshes {
        for preset in BuildConfig::NAMES {
            let build = BuildConfig::from_name(preset).expect("preset");
            group.throughput(Throughput::Elements(data.indices.len() as u64));
            group.bench_function(format!("{preset}/{name}"), |bench| {
                // The copy of the input is made outside the timed part.
                bench.iter_batched(
                    || data.clone(),
                    |data| {
                        let options = MeshOptions {
                            build,
                            ..MeshOptions::default()
                        };
                        Mesh::new(data, options).expect("mesh")
                    },
                    BatchSize::LargeInput,
                );
            });
        }
    }
    group.finish();

    let mut group = c.benchmark_group("traverse");
    group.sample_size(20);
    group.throughput(Throughput::Elements(RAYS as u64));
    for (name, data) in &meshes {
        let mesh = Mesh::new(data.clone(), MeshOptions::default()).expect("mesh");
        for (kind, rays) in ray_sets(&mesh) {
            group.bench_function(format!("closest/{name}/{kind}"), |bench| {
                bench.iter(|| {
                    rays.iter()
                        .filter(|(r, i)| black_box(mesh.intersect(r, *i)).is_some())
                        .count()
                });
            });
            group.bench_function(format!("any/{name}/{kind}"), |bench| {
                bench.iter(|| {
                    rays.iter()
                        .filter(|(r, i)| mesh.intersect_any(r, *i))
                        .count()
                });
            });
        }
    }
    group.finish();
}

criterion_group!(bvh, benches);
criterion_main!(bvh);
