//! What the compiled scene costs over the structures it is made of, on the same rays:
//! - `compiled/spheres/{100,10000}`: random spheres through `Scene`'s geometry against a
//!   hand-written loop over the sphere kernel under the same top-level `Bvh`
//!   ([`Geometry::TOP_LEVEL`]), closest hit and surface record, primary rays of a 256×256
//!   pinhole;
//! - `compiled/bunny75k`: one mesh object through `Scene` against `raycast-mesh`'s `Mesh`
//!   used directly;
//! - `scene/compile/{spheres10000,default,cornell,showcase}`: compiling the 10,000-sphere
//!   scene, the default scene, the Cornell box and the showcase (the scenes the `render`
//!   bench renders are the default scene and the showcase).
//!
//! Figures (ratios) are in BENCHMARKS.md, "The scene compiler".

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use glam::Vec3A;
use rand::{Rng, SeedableRng};
use raycast_core::{Intersect, Interval, Pinhole, Ray, SurfaceHit};
use raycast_mesh::{Bvh, Mesh, MeshOptions};
use raycast_render::SceneGeometry;
use raycast_scene::{Geometry, Scene};
use raycast_shapes::Sphere;
use std::hint::black_box;
use std::path::Path;

/// `n` spheres in a cube of side 20 at a constant total volume, seeded.
fn spheres(n: usize) -> Vec<(Vec3A, f32)> {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
    let r = 0.5 * (1000.0 / n as f32).cbrt();
    (0..n)
        .map(|_| {
            let c = Vec3A::new(
                rng.random_range(-10.0..10.0),
                rng.random_range(-10.0..10.0),
                rng.random_range(-10.0..10.0),
            );
            (c, r)
        })
        .collect()
}

fn scene_text(spheres: &[(Vec3A, f32)]) -> String {
    let mut s = String::from("[camera]\neye = [0.0, 0.0, 30.0]\nlook_at = [0.0, 0.0, 0.0]\n");
    for (c, r) in spheres {
        s += &format!(
            "[[object]]\nshape = \"sphere\"\ncenter = [{}, {}, {}]\nradius = {r}\n",
            c.x, c.y, c.z
        );
    }
    s
}

fn rays(eye: Vec3A, target: Vec3A) -> Vec<Ray> {
    let cam = Pinhole::look_at(eye, target, Vec3A::Y, 50.0, 256, 256).unwrap();
    cam.rays().collect()
}

/// The structure a ray is traced against, hidden from the optimiser afresh for every ray.
/// A renderer's loop does more between two queries than the compiler can see through, so
/// it pays each query's dispatch on the kind of what it traces per ray; in a bench loop of
/// nothing but queries, LLVM proves the structure the same on every iteration and hoists
/// that dispatch out of the loop (loop unswitching), which measures a query no renderer
/// runs. Every bench here passes its structure through this, scene and direct alike.
#[inline(always)]
fn opaque<T>(x: T) -> T {
    black_box(x)
}

/// Sums what a renderer reads of each closest hit, so nothing is optimised away.
fn trace(rays: &[Ray], mut closest: impl FnMut(&Ray) -> Option<SurfaceHit>) -> f32 {
    rays.iter()
        .filter_map(&mut closest)
        .map(|s| s.t + s.normal.x)
        .sum()
}

fn benches(c: &mut Criterion) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut g = c.benchmark_group("compiled/spheres");
    let rs = rays(Vec3A::new(0.0, 0.0, 30.0), Vec3A::ZERO);
    g.throughput(Throughput::Elements(rs.len() as u64));
    for n in [100, 10_000] {
        let balls = spheres(n);
        let scene = Scene::parse(&scene_text(&balls), "spheres", dir).unwrap();
        let geometry: &Geometry = &scene.world.geometry;
        g.bench_with_input(BenchmarkId::new("scene", n), &rs, |b, rs| {
            b.iter(|| {
                trace(rs, |r| {
                    opaque(geometry).closest(r, Interval::POSITIVE).map(|h| h.0)
                })
            })
        });
        let kernels: Vec<Sphere> = balls
            .iter()
            .map(|&(c, r)| Sphere::new(c, r).unwrap())
            .collect();
        let boxes: Vec<_> = kernels.iter().map(Intersect::bounds).collect();
        let bvh = Bvh::build(&boxes, &Geometry::TOP_LEVEL);
        g.bench_with_input(BenchmarkId::new("hand", n), &rs, |b, rs| {
            b.iter(|| {
                trace(rs, |r| {
                    let (bvh, kernels) = opaque((&bvh, &kernels));
                    let mut which = 0;
                    let hit = bvh.closest(r, Interval::POSITIVE, |i, range| {
                        let h = kernels[i as usize].intersect(r, range)?;
                        which = i as usize;
                        Some(h)
                    })?;
                    Some(kernels[which].surface(r, &hit))
                })
            })
        });
    }
    g.finish();

    let mut g = c.benchmark_group("compiled/bunny75k");
    let bunny = dir.join("../../assets/bunny75k.obj");
    let text = format!(
        "[camera]\neye = [0.0, 0.1, 0.3]\nlook_at = [0.0, 0.1, 0.0]\n[[object]]\nshape = \"mesh\"\npath = {:?}\n",
        bunny.display().to_string()
    );
    let scene = Scene::parse(&text, "bunny", dir).unwrap();
    let (bounds, _) = scene.world.geometry.bounds();
    let rs = rays(
        bounds.center() + Vec3A::new(0.0, 0.0, 2.5 * bounds.extent().max_element()),
        bounds.center(),
    );
    g.throughput(Throughput::Elements(rs.len() as u64));
    let geometry = &scene.world.geometry;
    g.bench_function("scene", |b| {
        b.iter(|| {
            trace(&rs, |r| {
                opaque(geometry).closest(r, Interval::POSITIVE).map(|h| h.0)
            })
        })
    });
    let data = raycast_mesh::load_file(&bunny).unwrap().meshes.remove(0);
    let mesh = Mesh::new(data, MeshOptions::default()).unwrap();
    g.bench_function("mesh", |b| {
        b.iter(|| {
            trace(&rs, |r| {
                let mesh = opaque(&mesh);
                let h = mesh.intersect(r, Interval::POSITIVE)?;
                Some(mesh.surface(r, &h))
            })
        })
    });
    g.finish();

    let mut g = c.benchmark_group("scene/compile");
    let text = scene_text(&spheres(10_000));
    g.bench_function("spheres10000", |b| {
        b.iter(|| black_box(Scene::parse(&text, "spheres", dir).unwrap()))
    });
    // The default scene as the CLI embeds it, the Cornell box (eight objects, two mesh
    // files read from disk each time) and the showcase.
    let scenes = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    for name in ["default", "cornell", "showcase"] {
        let file = scenes.join(format!("{name}.toml"));
        let text = std::fs::read_to_string(&file).unwrap();
        g.bench_function(name, |b| {
            b.iter(|| black_box(Scene::parse(&text, name, &scenes).unwrap()))
        });
    }
    g.finish();
}

criterion_group! {
    name = group;
    config = Criterion::default().sample_size(20);
    targets = benches
}
criterion_main!(group);
