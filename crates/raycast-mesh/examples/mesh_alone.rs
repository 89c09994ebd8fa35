//! A mesh with nothing but `raycast-core` and `raycast-mesh`: load an OBJ from `assets/`
//! (or the file given as the first argument), merge its objects into one mesh, build the
//! BVH with a named preset, trace a grid of pinhole rays in one batch call and time it, then
//! place the mesh twice as instances and trace the same grid again.
//!
//! `cargo run --release -p raycast-mesh --example mesh_alone [-- path/to/mesh.obj]`
//! (add `--features parallel` to build and trace on every core).

use std::sync::Arc;
use std::time::Instant;

use raycast_core::glam::Vec3A;
use raycast_core::{Hit, Intersect, Interval, Pinhole, Ray, Transform};
use raycast_mesh::{BuildConfig, InstanceSet, Mesh, MeshOptions, load_file, trace_batch};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args().nth(1).unwrap_or_else(|| {
        concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/bunny.obj").to_string()
    });
    let file = load_file(std::path::Path::new(&path))?;
    let data = file.merged(&path)?;

    // The BVH, built with a named preset.
    let start = Instant::now();
    let options = MeshOptions {
        build: BuildConfig::binned(),
        ..MeshOptions::default()
    };
    let mesh = Arc::new(Mesh::new(data, options)?);
    println!(
        "{path}: {} triangles, BVH (binned preset) built in {:.2} ms",
        mesh.triangle_count(),
        start.elapsed().as_secs_f64() * 1e3
    );

    // A grid of rays from a pinhole camera looking at the mesh.
    let b = mesh.bounds();
    let eye = b.center() + Vec3A::new(0.0, 0.2, 1.0) * (1.6 * b.extent().length());
    let cam = Pinhole::look_at(eye, b.center(), Vec3A::Y, 40.0, 256, 256)?;
    let rays: Vec<Ray> = cam.rays().collect();
    let mut hits = vec![None::<Hit>; rays.len()];
    let start = Instant::now();
    trace_batch(&*mesh, &rays, Interval::POSITIVE, &mut hits)?;
    let secs = start.elapsed().as_secs_f64();
    println!(
        "one mesh: {} rays, {} hits, {:.2} Mrays/s",
        rays.len(),
        hits.iter().flatten().count(),
        rays.len() as f64 / secs / 1e6
    );

    // The same mesh placed twice, side by side, sharing its BVH.
    let w = b.extent().x * 0.6;
    let set = InstanceSet::place(
        [
            (
                mesh.clone(),
                Transform::translate(Vec3A::new(-w, 0.0, 0.0))?,
            ),
            (
                mesh,
                Transform::translate(Vec3A::new(w, 0.0, 0.0))?
                    * Transform::rotate(Vec3A::Y, 180.0)?,
            ),
        ],
        &BuildConfig::default(),
    )?;
    let start = Instant::now();
    trace_batch(&set, &rays, Interval::POSITIVE, &mut hits)?;
    let secs = start.elapsed().as_secs_f64();
    let per = |k: u32| hits.iter().flatten().filter(|h| h.part == k).count();
    println!(
        "two instances: {} hits on the left one, {} on the right, {:.2} Mrays/s",
        per(0),
        per(1),
        rays.len() as f64 / secs / 1e6
    );
    Ok(())
}
