//! The triangle test: Möller–Trumbore (`Fast`) against the watertight test (`Robust`,
//! `Exact`), through the mesh BVH, on closed meshes near and far from the origin.

use crate::report::{Area, Check, Ctx, Point, median_max, time};
use raycast::core::glam::{DVec3, Vec3A};
use raycast::core::{Accuracy, Intersect, Interval, Ray};
use raycast::mesh::{Mesh, MeshData, MeshOptions};
use raycast_testkit::{MeshParams, Rng, oracle};
use std::fmt::Write as _;
use std::hint::black_box;

/// A closed test mesh with its name.
struct Case {
    name: String,
    mesh: MeshParams,
}

fn cases(ctx: Ctx) -> Vec<Case> {
    let mut out = Vec::new();
    for (scale, offset) in [(1.0f32, 0.0f32), (1e-3, 0.0), (1e3, 0.0), (1.0, 1e5)] {
        out.push(Case {
            name: format!("sphere 2k tris, size {scale:e} at {offset:e}"),
            mesh: MeshParams::star_sphere(4, 0, 0.0).place(scale, Vec3A::splat(offset)),
        });
    }
    if !ctx.quick {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/bunny.obj");
        let mut file = raycast::mesh::load_file(&path).expect("assets/bunny.obj loads");
        let data = file.meshes.swap_remove(0);
        for offset in [0.0f32, 1e4] {
            out.push(Case {
                name: format!("bunny 3.7k tris at {offset:e}"),
                mesh: MeshParams {
                    positions: data.positions.iter().map(|&p| p + offset).collect(),
                    indices: data.indices.clone(),
                    closed: true,
                },
            });
        }
    }
    out
}

/// Rays from inside points toward the mesh's vertices, edge midpoints and random points of
/// its box: every one must hit (the mesh is closed).
fn inside_rays(m: &MeshParams, n: usize, rng: &mut Rng) -> Vec<Ray> {
    let b = m.bounds();
    let mut rays = Vec::with_capacity(n);
    let mut tries = 0;
    while rays.len() < n && tries < 50 * n {
        tries += 1;
        // Inside points: near the centre of the box, kept when the f64 parity says inside.
        let c = b.center().as_dvec3();
        let o = c + 0.25 * b.extent().as_dvec3() * DVec3::new(rng.sym(), rng.sym(), rng.sym());
        if !m.contains(o) {
            continue;
        }
        let tri = m.indices[rng.below(m.indices.len())];
        let [p0, p1, _] = tri.map(|i| m.positions[i as usize].as_dvec3());
        let target = match rays.len() % 3 {
            0 => p0,
            1 => 0.5 * (p0 + p1),
            _ => rng.in_box(&b),
        };
        rays.push(Ray::new(o.as_vec3a(), (target - o).as_vec3a()));
    }
    rays
}

pub fn area(ctx: Ctx) -> Area {
    let mut rng = Rng::new(0x7121);
    let mut table = String::from(
        "| mesh | preset | ns/ray median (min–max) | median rel. t error | max rel. t error | leaks | false hits | false misses | rays |\n|---|---|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    let (mut points, mut checks) = (Vec::new(), Vec::new());
    let mut sums = [(0.0f64, 0usize, 0usize); 3];
    for case in cases(ctx) {
        let rays = inside_rays(&case.mesh, ctx.pick(3000, 300), &mut rng);
        let reference: Vec<Option<f64>> = rays
            .iter()
            .map(|r| oracle::mesh(&case.mesh, r, Interval::POSITIVE).map(|h| h.0))
            .collect();
        for (k, accuracy) in Accuracy::ALL.into_iter().enumerate() {
            let data = MeshData {
                name: case.name.clone(),
                positions: case.mesh.positions.clone(),
                indices: case.mesh.indices.clone(),
                ..Default::default()
            };
            let mesh = Mesh::new(data, MeshOptions::from_accuracy(accuracy)).expect("valid mesh");
            let t = time(ctx.repeats(), 1.0, || {
                for r in &rays {
                    black_box(mesh.intersect(black_box(r), Interval::POSITIVE));
                }
                rays.len()
            });
            let (mut errors, mut leaks, mut false_hits, mut false_misses) = (vec![], 0, 0, 0);
            for (r, t_ref) in rays.iter().zip(&reference) {
                let got = mesh.intersect(r, Interval::POSITIVE);
                leaks += usize::from(got.is_none());
                match (got, t_ref) {
                    (Some(h), Some(t_ref)) => {
                        errors.push((f64::from(h.t) - t_ref).abs() / t_ref.abs().max(1e-300));
                    }
                    (Some(_), None) => false_hits += 1,
                    (None, Some(_)) => false_misses += 1,
                    (None, None) => {}
                }
            }
            let (med, max) = median_max(errors);
            let _ = writeln!(
                table,
                "| {} | {} | {t} | {med:.1e} | {max:.1e} | {leaks} | {false_hits} | {false_misses} | {} |",
                case.name,
                accuracy.name(),
                rays.len()
            );
            if accuracy != Accuracy::Fast {
                checks.push(Check {
                    preset: accuracy,
                    what: format!("triangles, {}: leaks", case.name),
                    count: leaks,
                });
            }
            let s = &mut sums[k];
            s.0 += t.median * rays.len() as f64;
            s.1 += rays.len();
            s.2 += leaks;
        }
    }
    for (accuracy, (ns, n, leaks)) in Accuracy::ALL.into_iter().zip(sums) {
        points.push(Point {
            label: format!(
                "{} ({})",
                accuracy.name(),
                if accuracy == Accuracy::Fast {
                    "Möller–Trumbore"
                } else {
                    "watertight"
                }
            ),
            x: ns / n.max(1) as f64,
            y: leaks as f64 / n.max(1) as f64,
        });
    }
    Area {
        name: "triangles",
        title: "Triangle test: leaks through closed meshes",
        about: "Closed meshes (a subdivided octahedron sphere of 2,048 triangles at sizes 10⁻³, 1 and 10³ and at 10⁵ from the origin; the 3,674-triangle bunny at the origin and at 10⁴), rays from inside points (f64 parity) aimed at vertices, edge midpoints and random points: every ray must hit, so a miss is a leak. Time: closest hit through the mesh's BVH (`MeshOptions::from_accuracy`). Reference: f64 brute force over every triangle (the testkit's oracle). The plot's y is the fraction of rays that leak.".to_owned(),
        table,
        points,
        x_label: "ns per ray (closest hit, BVH)",
        y_label: "fraction of rays leaking",
        checks,
    }
}
