//! Pre-split trees (`BuildConfig::high_quality`): a triangle in several leaves changes no
//! answer. Closest hits (t, triangle, uv), any hits, crossings, inside tests, the generic
//! all-hits and box queries agree with the unsplit tree, each triangle reported once; a
//! tree refit is refused and a mesh refit recomputes the splits; the watertight test lets
//! no ray through a split tube.
use std::path::Path;

use glam::Vec3A;
use raycast_core::{Accuracy, Crossings, Hit, Intersect, Interval, Ray};
use raycast_mesh::{
    BuildConfig, Layout, Mesh, MeshData, MeshOptions, PreparedRay, RefitError, intersect_watertight,
};
use raycast_testkit::Rng;

#[path = "support/needles.rs"]
mod needles;
use needles::needles;

fn mesh(data: &MeshData, build: BuildConfig) -> Mesh {
    let options = MeshOptions {
        accuracy: Accuracy::Robust,
        build,
    };
    Mesh::new(data.clone(), options).unwrap()
}

fn bunny75k() -> MeshData {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/bunny75k.obj");
    let mut file = raycast_mesh::load_file(&path).unwrap();
    file.meshes.swap_remove(0)
}

/// Rays from a sphere of radius `3r` about `c` at random points of the box `c ± r`.
fn rays(rng: &mut Rng, n: usize, c: Vec3A, r: f32) -> Vec<Ray> {
    (0..n)
        .map(|_| {
            let o = c + 3.0 * r * rng.dir_f32();
            let target = c + r * Vec3A::new(
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
            );
            Ray::new(o, target - o)
        })
        .collect()
}

/// Every query of `split` answers as `plain`'s over the same data; returns the hits.
fn agree(plain: &Mesh, split: &Mesh, rays: &[Ray]) -> usize {
    let mut hits = 0;
    for ray in rays {
        for range in [Interval::POSITIVE, Interval::new(0.5, 4.0)] {
            let (a, b) = (plain.intersect(ray, range), split.intersect(ray, range));
            let key = |h: Option<Hit>| {
                h.map(|h| (h.t.to_bits(), h.prim, h.uv.to_array().map(f32::to_bits)))
            };
            assert_eq!(key(a), key(b), "closest hit of {ray:?} in {range:?}");
            hits += usize::from(a.is_some());
            assert_eq!(
                plain.intersect_any(ray, range),
                split.intersect_any(ray, range)
            );
        }
    }
    hits
}

#[test]
fn bunny_hits_are_unchanged() {
    let data = bunny75k();
    let plain = mesh(&data, BuildConfig::binned());
    let split = mesh(&data, BuildConfig::high_quality());
    assert_eq!(split.bvh().len(), data.indices.len());
    let b = plain.bounds();
    let rays = rays(
        &mut Rng::new(11),
        2000,
        b.center(),
        0.5 * (b.max - b.min).max_element(),
    );
    let hits = agree(&plain, &split, &rays);
    assert!(
        hits > 1000,
        "only {hits} hits: the comparison would prove little"
    );
}

#[test]
fn split_needles_answer_as_unsplit() {
    let data = needles(12, 4);
    let tris = data.indices.len();
    let mut rng = Rng::new(5);
    for layout in Layout::ALL {
        let plain = mesh(&data, BuildConfig::binned().with_layout(layout));
        let split = mesh(&data, BuildConfig::high_quality().with_layout(layout));
        let bvh = split.bvh();
        assert_eq!(bvh.len(), tris);
        assert!(
            bvh.is_pre_split() && bvh.references() > tris + 4 * 12,
            "{} references for {tris} triangles: the long ones were not split",
            bvh.references()
        );
        assert!(!plain.bvh().is_pre_split() && plain.bvh().references() == tris);
        // Rays at the tube (random points along it) and at the whole mesh.
        let mut all = rays(&mut rng, 1000, Vec3A::ZERO, 2.2);
        for _ in 0..1000 {
            let p = Vec3A::splat(rng.range(-1.9, 1.9)) + 0.04 * rng.dir_f32();
            let o = p + 3.0 * rng.dir_f32();
            all.push(Ray::new(o, p - o));
        }
        let hits = agree(&plain, &split, &all);
        assert!(
            hits > 1500,
            "only {hits} hits: the comparison would prove little"
        );

        // Crossings and inside tests of the closed mesh; the generic walks over the
        // mesh's own tree report each triangle once.
        assert!(split.is_closed());
        let (mut crossed, mut twice) = (0, 0);
        for ray in &all {
            let (mut a, mut b) = (Crossings::new(), Crossings::new());
            plain.crossings(ray, Interval::POSITIVE, &mut a).unwrap();
            split.crossings(ray, Interval::POSITIVE, &mut b).unwrap();
            assert_eq!(a, b, "crossings of {ray:?}");
            crossed += a.len();
            let p = ray.at(rng.range(1.0, 4.0));
            assert_eq!(plain.contains(p), split.contains(p), "inside test at {p}");

            let r = PreparedRay::new(ray);
            let test = |i: u32, range: Interval, out: &mut Vec<Hit>| {
                let t = data.indices[i as usize].map(|v| data.positions[v as usize]);
                let hit = intersect_watertight(&r, &t, range);
                out.extend(hit.map(|(t, uv)| Hit::on_prim(t, uv, i)));
            };
            let (mut a, mut b) = (Vec::new(), Vec::new());
            plain.bvh().all_hits(ray, Interval::POSITIVE, &mut a, test);
            split.bvh().all_hits(ray, Interval::POSITIVE, &mut b, test);
            assert_eq!(a, b, "all hits of {ray:?}");
            twice += usize::from(a.len() >= 2);

            let q = raycast_core::Aabb::new(p - 0.3, p + 0.3);
            let (mut a, mut b) = (Vec::new(), Vec::new());
            plain.bvh().query_box(&q, |i| a.push(i));
            split.bvh().query_box(&q, |i| b.push(i));
            let n = b.len();
            b.sort_unstable();
            b.dedup();
            assert_eq!(n, b.len(), "a triangle reported twice by query_box at {p}");
            // Both report every triangle with a corner in the box (a part of it is there).
            for (i, t) in data.indices.iter().enumerate() {
                if t.iter().any(|&v| q.contains(data.positions[v as usize])) {
                    let i = i as u32;
                    assert!(a.contains(&i) && b.contains(&i), "triangle {i} in {q:?}");
                }
            }
        }
        assert!(
            crossed > 2000 && twice > 500,
            "{crossed} crossings, {twice} rays with two hits"
        );
    }
}

/// `Bvh::refit` refuses a pre-split tree; `Mesh::refit` of a pre-split mesh recomputes
/// the splits, and answers as a mesh built over the moved vertices.
#[test]
fn pre_split_refits_recompute_the_splits() {
    let data = needles(8, 4);
    let mut split = mesh(&data, BuildConfig::high_quality());
    let mut tree = split.bvh().clone();
    let boxes: Vec<_> = (0..data.indices.len())
        .map(|i| {
            raycast_core::Aabb::from_points(data.indices[i].map(|v| data.positions[v as usize]))
        })
        .collect();
    assert_eq!(
        tree.refit(&boxes),
        Err(RefitError::PreSplit {
            primitives: data.indices.len(),
            references: split.bvh().references()
        })
    );
    // Stretched along x: other triangles are long against the average, other cuts.
    let moved: Vec<Vec3A> = data
        .positions
        .iter()
        .map(|p| *p * Vec3A::new(3.0, 1.0, 0.5) + Vec3A::X)
        .collect();
    split.refit(moved.clone()).unwrap();
    let fresh = MeshData {
        positions: moved,
        ..data.clone()
    };
    let rebuilt = mesh(&fresh, BuildConfig::high_quality());
    let plain = mesh(&fresh, BuildConfig::binned());
    assert!(split.bvh().is_pre_split());
    assert_eq!(split.bvh().references(), rebuilt.bvh().references());
    // Rays at random points along the moved tube and at the moved tetrahedron.
    let mut rng = Rng::new(8);
    let rays: Vec<Ray> = (0..1000)
        .map(|k| {
            let p = if k % 2 == 0 {
                Vec3A::splat(rng.range(-1.9, 1.9)) * Vec3A::new(3.0, 1.0, 0.5) + Vec3A::X
            } else {
                Vec3A::new(5.5, -1.3, 0.1)
            } + 0.03 * rng.dir_f32();
            let o = p + 5.0 * rng.dir_f32();
            Ray::new(o, p - o)
        })
        .collect();
    let hits = agree(&plain, &split, &rays);
    assert!(
        hits > 200,
        "only {hits} hits: the comparison would prove little"
    );
}

/// Rays from inside the split tube at its vertices, at points on its long edges and at
/// random points of its wall: the watertight test misses none (the pieces' boxes are
/// padded by the clip's rounding).
#[test]
fn split_tube_has_no_leaks() {
    let mut rng = Rng::new(3);
    for scale in [1e-3f32, 1.0, 1e3] {
        let mut data = needles(16, 4);
        for p in &mut data.positions {
            *p *= scale;
        }
        let split = mesh(&data, BuildConfig::high_quality());
        assert!(split.bvh().is_pre_split());
        let tube = &data.indices[data.indices.len() - 64..];
        let mut leaks = 0;
        let mut targets = Vec::new();
        for t in tube {
            let [a, b, c] = t.map(|v| data.positions[v as usize]);
            targets.extend([a, b, c, a.lerp(b, rng.f32()), b.lerp(c, rng.f32())]);
            let (u, v) = (rng.f32(), rng.f32());
            let (u, v) = if u + v > 1.0 {
                (1.0 - u, 1.0 - v)
            } else {
                (u, v)
            };
            targets.push(a + u * (b - a) + v * (c - a));
        }
        for &target in &targets {
            // Origins on the tube's axis, away from the caps.
            let origin = Vec3A::splat(rng.range(-1.5, 1.5) * scale);
            if (target - origin).length() < 1e-3 * scale {
                continue;
            }
            let ray = Ray::new(origin, target - origin);
            leaks += usize::from(split.intersect(&ray, Interval::POSITIVE).is_none());
        }
        assert_eq!(
            leaks,
            0,
            "{leaks} of {} rays leaked at scale {scale}",
            targets.len()
        );
    }
}
