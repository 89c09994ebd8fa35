//! Criterion bench of BVH builds on a mesh of your own: `bvh_build/{preset}/own`.
//!
//! `RAYCAST_MESH=path/to/mesh.obj cargo bench -p raycast-mesh --bench own_mesh`
//! (`.obj`, `.gltf` or `.glb`; every object and placement in the file is merged into one
//! mesh; without `RAYCAST_MESH` the 3.6k bunny of `assets/` is used). Add
//! `--features parallel` to build on every core.
use std::hint::black_box;
use std::path::PathBuf;

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use raycast_mesh::{BuildConfig, Mesh, MeshOptions, load_file};

fn own(c: &mut Criterion) {
    let path = std::env::var_os("RAYCAST_MESH").map_or_else(
        || {
            PathBuf::from(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../../assets/bunny.obj"
            ))
        },
        PathBuf::from,
    );
    let shown = path.display().to_string();
    let file = load_file(&path).unwrap_or_else(|e| panic!("RAYCAST_MESH: {e}"));
    let data = file
        .merged(&shown)
        .unwrap_or_else(|e| panic!("RAYCAST_MESH: {e}"));
    let mut g = c.benchmark_group("bvh_build");
    g.throughput(Throughput::Elements(data.indices.len() as u64));
    for (name, build) in [
        ("binned", BuildConfig::binned()),
        ("fast", BuildConfig::fast()),
        ("medium", BuildConfig::medium()),
    ] {
        g.bench_function(format!("{name}/own"), |b| {
            b.iter_batched(
                || data.clone(),
                |d| {
                    black_box(
                        Mesh::new(
                            d,
                            MeshOptions {
                                build,
                                ..MeshOptions::default()
                            },
                        )
                        .expect("mesh"),
                    )
                },
                BatchSize::LargeInput,
            );
        });
    }
    g.finish();
}

criterion_group!(benches, own);
criterion_main!(benches);
