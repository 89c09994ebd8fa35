//! BVH build presets and layouts: build time against trace time (a BVH never changes the
//! hit a ray finds; the report checks that against brute force).

use crate::report::{Area, Check, Ctx, Point, time};
use raycast::core::{Accuracy, Intersect, Interval, Ray};
use raycast::mesh::{BuildConfig, Layout, Mesh, MeshData, MeshOptions};
use raycast_testkit::{MeshParams, Rng, oracle};
use std::fmt::Write as _;
use std::hint::black_box;

pub fn area(ctx: Ctx) -> Area {
    let file = ctx.pick("assets/bunny75k.obj", "assets/bunny.obj");
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(file);
    let mut loaded = raycast::mesh::load_file(&path).expect("the bunny loads");
    let data: MeshData = loaded.meshes.swap_remove(0);
    let plain = MeshParams {
        positions: data.positions.clone(),
        indices: data.indices.clone(),
        closed: true,
    };
    let b = plain.bounds();
    let mut rng = Rng::new(0xB0B);
    let rays: Vec<Ray> = (0..ctx.pick(20_000, 500))
        .map(|_| {
            let o = b.center() + 2.0 * b.extent().length() * rng.dir_f32();
            let target = rng.in_box(&b).as_vec3a();
            Ray::new(o, target - o)
        })
        .collect();
    // The brute-force reference on a subset (every triangle in f64).
    let checked = ctx.pick(300, 100);
    let reference: Vec<Option<f64>> = rays[..checked]
        .iter()
        .map(|r| oracle::mesh(&plain, r, Interval::POSITIVE).map(|h| h.0))
        .collect();
    let mut table = String::from(
        "| preset | layout | accuracy presets using it | build ms median (min–max) | trace ns/ray median (min–max) | hits ≠ brute force |\n|---|---|---|---:|---:|---:|\n",
    );
    let (mut points, mut checks) = (Vec::new(), Vec::new());
    let layouts: &[Layout] = if ctx.quick {
        &[Layout::Wide]
    } else {
        &Layout::ALL
    };
    for name in BuildConfig::NAMES {
        let Some(base) = BuildConfig::from_name(name) else {
            continue;
        };
        for &layout in layouts {
            let build = base.with_layout(layout);
            let options = MeshOptions {
                accuracy: Accuracy::Robust,
                build,
            };
            let mut mesh = None;
            let build_ms = time(ctx.pick(3, 1), 1e-6, || {
                mesh = Some(Mesh::new(data.clone(), options).expect("valid mesh"));
                1
            });
            let mesh = mesh.expect("built");
            let trace = time(ctx.repeats(), 1.0, || {
                for r in &rays {
                    black_box(mesh.intersect(black_box(r), Interval::POSITIVE));
                }
                rays.len()
            });
            // A hit differs when hit/miss disagrees or t is off by more than f32 rounding.
            let differ = rays[..checked]
                .iter()
                .zip(&reference)
                .filter(
                    |(r, t_ref)| match (mesh.intersect(r, Interval::POSITIVE), t_ref) {
                        (Some(h), Some(t)) => (f64::from(h.t) - t).abs() > 1e-5 * t.abs(),
                        (None, None) => false,
                        _ => true,
                    },
                )
                .count();
            let users: Vec<&str> = Accuracy::ALL
                .into_iter()
                .filter(|a| BuildConfig::from_accuracy(*a) == build)
                .map(Accuracy::name)
                .collect();
            let _ = writeln!(
                table,
                "| {name} | {} | {} | {build_ms} | {trace} | {differ} / {checked} |",
                layout.name(),
                if users.is_empty() {
                    "-".to_owned()
                } else {
                    users.join(", ")
                }
            );
            checks.push(Check {
                preset: Accuracy::Robust,
                what: format!(
                    "BVH {name} {}: hits differing from brute force",
                    layout.name()
                ),
                count: differ,
            });
            points.push(Point {
                label: format!("{name} {}", layout.name()),
                x: build_ms.median,
                y: trace.median,
            });
        }
    }
    Area {
        name: "bvh",
        title: "BVH build presets and layouts: build against trace",
        about: format!(
            "The Stanford bunny ({} triangles, `{file}`), {} seeded rays from 2 box diagonals away aimed into its box; build: `Mesh::new` (tree and packed leaves, parallel where the `parallel` feature is on), median of {} builds; trace: closest hit. Hit/miss and `t` checked against f64 brute force over every triangle on the first {checked} rays (a difference is a miss/hit disagreement or `t` off by more than 10⁻⁵ relative). The plot has two costs instead of an error: build ms (x) against trace ns/ray (y); the Pareto front is the presets worth choosing.",
            data.indices.len(),
            rays.len(),
            ctx.pick(3, 1)
        ),
        table,
        points,
        x_label: "build ms",
        y_label: "trace ns per ray",
        checks,
    }
}
