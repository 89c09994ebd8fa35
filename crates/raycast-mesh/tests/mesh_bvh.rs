//! Triangle tests, BVH and mesh queries: watertightness, direction-scale invariance, BVH
//! against brute force for every preset and layout, self-intersection after `spawn_ray`,
//! degenerate input, refit and instancing.
use std::path::Path;
use std::sync::Arc;

use glam::{Vec3, Vec3A};
use proptest::prelude::*;
use raycast_core::{
    Aabb, Accuracy, Crossings, Hit, Intersect, Interval, Ray, Transform, gamma, next_down,
};
use raycast_mesh::{
    BuildConfig, Bvh, InstanceSet, Layout, Mesh, MeshData, MeshInstance, MeshOptions, Triangle,
    WideConversion,
};
use raycast_mesh::{PreparedRay, intersect_moller_trumbore, intersect_watertight};

use raycast_testkit::Rng;

#[path = "support/needles.rs"]
mod needles;

/// A closed sphere: the testkit's octahedron subdivided `levels` times (shared midpoints,
/// no jitter), scaled and moved.
fn sphere(levels: u32, center: Vec3A, radius: f32) -> MeshData {
    let p = raycast_testkit::MeshParams::star_sphere(levels, 0, 0.0);
    MeshData {
        name: "sphere".into(),
        positions: p.positions.iter().map(|&v| center + radius * v).collect(),
        indices: p.indices,
        ..Default::default()
    }
}

fn mesh(data: MeshData, accuracy: Accuracy, build: BuildConfig) -> Mesh {
    Mesh::new(data, MeshOptions { accuracy, build }).unwrap()
}

fn bunny() -> MeshData {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/bunny.obj");
    let mut file = raycast_mesh::load_file(&path).unwrap();
    file.meshes.swap_remove(0)
}

/// The leaf histogram counts every primitive once: on the 3.6k bunny the sizes times their
/// counts sum to the triangle count, and a one-box tree is one leaf of one.
#[test]
fn leaf_histogram_counts_every_primitive() {
    let one = Bvh::build(
        &[Aabb::new(Vec3A::ZERO, Vec3A::ONE)],
        &BuildConfig::binned(),
    );
    assert_eq!(one.leaf_histogram(), vec![0, 1]);
    assert!(
        Bvh::build(&[], &BuildConfig::binned())
            .leaf_histogram()
            .is_empty()
    );
    let data = bunny();
    let tris = data.indices.len();
    let hist = mesh(data, Accuracy::Robust, BuildConfig::binned())
        .bvh()
        .leaf_histogram();
    assert_eq!(hist[0], 0);
    assert_eq!(
        hist.iter().enumerate().map(|(n, c)| n * c).sum::<usize>(),
        tris
    );
    assert!(hist.len() > 2, "{hist:?}");
}

/// The surface area cost: exact on a one-box tree, and on the 3.6k bunny the binned
/// builder's tree costs no more than PLOC's `medium` and within 10 % of `very_slow`'s (node
/// 1, triangle 0.25: a four-wide leaf test costs about a node visit).
#[test]
fn sah_costs_rank_the_trees() {
    let one = Bvh::build(
        &[Aabb::new(Vec3A::ZERO, Vec3A::ONE)],
        &BuildConfig::binned(),
    );
    assert_eq!(one.sah_cost(1.0, 0.5), 1.5);
    assert_eq!(
        Bvh::build(&[], &BuildConfig::binned()).sah_cost(1.0, 0.5),
        0.0
    );
    let cost = |build| {
        mesh(bunny(), Accuracy::Robust, build)
            .bvh()
            .sah_cost(1.0, 0.25)
    };
    let (binned, medium) = (cost(BuildConfig::binned()), cost(BuildConfig::medium()));
    let very_slow = cost(BuildConfig::very_slow());
    assert!(binned <= medium, "binned {binned} vs medium {medium}");
    assert!(
        binned <= 1.1 * very_slow,
        "binned {binned} vs very_slow {very_slow}"
    );
}

/// Closest hit by testing every triangle.
fn brute_force(data: &MeshData, ray: &Ray, range: Interval, accuracy: Accuracy) -> Option<Hit> {
    let r = PreparedRay::new(ray);
    let mut best: Option<Hit> = None;
    for (i, t) in data.indices.iter().enumerate() {
        let p = t.map(|v| data.positions[v as usize]);
        let max = best.map_or(range.max, |b| b.t);
        let h = match accuracy {
            Accuracy::Fast => intersect_moller_trumbore(ray, &p, range.with_max(max)),
            _ => intersect_watertight(&r, &p, range.with_max(max)),
        };
        if let Some((t, uv)) = h
            && best.is_none_or(|b| t < b.t)
        {
            best = Some(Hit::on_prim(t, uv, i as u32));
        }
    }
    best
}

/// The tree shapes of a preset: binary, compact wide, wide by the optimal conversion, wide
/// by the greedy one; then the binned SAH builder's three layouts.
fn tree_shapes(base: BuildConfig) -> [BuildConfig; 7] {
    let binned = BuildConfig::binned();
    [
        base.with_layout(Layout::Bvh2),
        base.with_layout(Layout::WideCompact),
        base.with_layout(Layout::Wide)
            .with_wide(WideConversion::Optimal),
        base.with_layout(Layout::Wide)
            .with_wide(WideConversion::Greedy),
        binned.with_layout(Layout::Bvh2),
        binned.with_layout(Layout::WideCompact),
        binned.with_layout(Layout::Wide),
    ]
}

/// Rays from inside a closed sphere at random points, vertices and edge points: the
/// watertight test never lets one through; Möller–Trumbore's leak count is reported.
#[test]
fn watertight_sphere_has_no_leaks() {
    let mut rng = Rng::new(7);
    let mut report = Vec::new();
    for scale in [1e-4f32, 1.0, 1e2] {
        for c in [0.0f32, 1e5, 1e7] {
            // f32 cannot hold a sphere smaller than a few dozen ulps of its centre.
            let ulp = if c == 0.0 { 0.0 } else { c.next_up() - c };
            if scale < 64.0 * ulp {
                continue;
            }
            let center = Vec3A::splat(c);
            let data = sphere(3, center, scale);
            let wt = mesh(data.clone(), Accuracy::Robust, BuildConfig::medium());
            let mt = mesh(data.clone(), Accuracy::Fast, BuildConfig::medium());
            let mut targets: Vec<Vec3A> = data.positions.clone();
            for t in &data.indices {
                let [a, b, _] = t.map(|v| data.positions[v as usize]);
                targets.push(a.lerp(b, rng.f32()));
                targets.push(a.lerp(b, 0.5));
            }
            for _ in 0..500 {
                targets.push(center + scale * rng.dir_f32());
            }
            let (mut leaks_wt, mut leaks_mt) = (0, 0);
            for &target in &targets {
                let origin = center + 0.3 * scale * rng.f32() * rng.dir_f32();
                let ray = Ray::new(origin, target - origin);
                leaks_wt += usize::from(wt.intersect(&ray, Interval::POSITIVE).is_none());
                leaks_mt += usize::from(mt.intersect(&ray, Interval::POSITIVE).is_none());
            }
            assert_eq!(
                leaks_wt, 0,
                "watertight leaked at scale {scale}, centre {c}"
            );
            report.push(format!(
                "scale {scale:e} centre {c:e}: MT leaks {leaks_mt}/{}",
                targets.len()
            ));
        }
    }
    println!("{}", report.join("\n"));
}

/// Scaling `d` scales `t` inversely: bit-exactly for powers of two, and for any factor
/// in 1e-6..1e4 rays from inside a closed mesh still hit, at the same point.
#[test]
fn direction_scale_invariance() {
    let mut rng = Rng::new(11);
    let m = mesh(
        sphere(3, Vec3A::new(0.3, -0.2, 0.1), 2.0),
        Accuracy::Robust,
        BuildConfig::medium(),
    );
    for _ in 0..300 {
        let o = Vec3A::new(0.3, -0.2, 0.1) + rng.dir_f32() * rng.f32();
        let d = rng.dir_f32();
        let base = m.intersect(&Ray::new(o, d), Interval::POSITIVE).unwrap();
        for e in -20..=13 {
            let s = 2f32.powi(e);
            let h = m
                .intersect(&Ray::new(o, d * s), Interval::POSITIVE)
                .unwrap();
            assert_eq!(
                (h.t * s, h.prim, h.uv),
                (base.t, base.prim, base.uv),
                "scale 2^{e}"
            );
        }
        let s = 10f32.powf(rng.range(-6.0, 4.0));
        let h = m
            .intersect(&Ray::new(o, d * s), Interval::POSITIVE)
            .unwrap();
        assert!(
            ((h.t * s) - base.t).abs() <= 1e-5 * base.t,
            "scale {s}: {} vs {}",
            h.t * s,
            base.t
        );
    }
}

fn random_soup(rng: &mut Rng, n: usize) -> MeshData {
    let mut positions = Vec::new();
    for _ in 0..n {
        let c = Vec3A::new(
            rng.range(-5.0, 5.0),
            rng.range(-5.0, 5.0),
            rng.range(-5.0, 5.0),
        );
        for _ in 0..3 {
            positions.push(c + rng.dir_f32() * rng.range(0.05, 1.5));
        }
    }
    let indices = (0..n as u32)
        .map(|i| [3 * i, 3 * i + 1, 3 * i + 2])
        .collect();
    MeshData {
        name: "soup".into(),
        positions,
        indices,
        ..Default::default()
    }
}

/// The BVH answer equals brute force (t and triangle) for every preset and layout, and
/// any-hit agrees with closest-hit; also on meshes of a few triangles, whose tree is one
/// leaf under the root (the walk hands it over without testing the root node).
#[test]
fn bvh_equals_brute_force() {
    let mut rng = Rng::new(3);
    let meshes = [
        random_soup(&mut rng, 300),
        random_soup(&mut rng, 2),
        random_soup(&mut rng, 4),
        random_soup(&mut rng, 12),
        bunny(),
    ];
    for data in &meshes {
        let b = Aabb::from_points(data.positions.iter().copied());
        let rays: Vec<Ray> = (0..200)
            .map(|_| {
                let o = b.center() + 2.0 * b.extent().length() * rng.dir_f32();
                let target = b.min + b.extent() * Vec3A::new(rng.f32(), rng.f32(), rng.f32());
                Ray::new(o, (target - o) * rng.range(0.1, 10.0))
            })
            .collect();
        let expect: Vec<_> = rays
            .iter()
            .map(|r| brute_force(data, r, Interval::POSITIVE, Accuracy::Robust))
            .collect();
        for name in BuildConfig::NAMES {
            for build in tree_shapes(BuildConfig::from_name(name).unwrap()) {
                let layout = (build.layout, build.wide());
                let m = mesh(data.clone(), Accuracy::Robust, build);
                for (ray, want) in rays.iter().zip(&expect) {
                    let got = m.intersect(ray, Interval::POSITIVE);
                    assert_eq!(got.map(|h| h.t), want.map(|h| h.t), "{name}/{layout:?}");
                    assert_eq!(m.intersect_any(ray, Interval::POSITIVE), got.is_some());
                    if let (Some(g), Some(w)) = (got, want) {
                        // Same triangle unless two share the hit distance (an edge).
                        let tie = brute_force(data, ray, Interval::new(0.0, g.t), Accuracy::Robust)
                            .is_some_and(|h| h.prim != g.prim);
                        assert!(
                            g.prim == w.prim || tie,
                            "{name}/{layout:?}: {} vs {}",
                            g.prim,
                            w.prim
                        );
                        // Shadow rays stopping short of the hit see nothing.
                        assert!(
                            !m.intersect_any(ray, Interval::up_to(g.t.next_down().next_down()))
                                || tie
                        );
                    }
                }
            }
        }
        // Möller–Trumbore through the BVH agrees with Möller–Trumbore brute force.
        let m = mesh(data.clone(), Accuracy::Fast, BuildConfig::fast());
        for ray in &rays {
            let want = brute_force(data, ray, Interval::POSITIVE, Accuracy::Fast);
            assert_eq!(
                m.intersect(ray, Interval::POSITIVE).map(|h| h.t),
                want.map(|h| h.t)
            );
        }
    }
}

/// The generic tree: all-hits (sorted), box and point queries equal brute force.
#[test]
fn generic_bvh_queries_equal_brute_force() {
    let mut rng = Rng::new(5);
    // Trees of one node (every child a leaf, walked without a stack) and deep ones.
    for n in [2, 5, 8, 500] {
        generic_queries_equal_brute_force(&mut rng, n);
    }
}

fn generic_queries_equal_brute_force(rng: &mut Rng, n: usize) {
    let boxes: Vec<Aabb> = (0..n)
        .map(|_| {
            let c = Vec3A::new(
                rng.range(-10.0, 10.0),
                rng.range(-10.0, 10.0),
                rng.range(-10.0, 10.0),
            );
            Aabb::new(c, c + Vec3A::new(rng.f32(), rng.f32(), rng.f32()) * 2.0)
        })
        .collect();
    for config in tree_shapes(BuildConfig::fast()) {
        let bvh = Bvh::build(&boxes, &config);
        for _ in 0..100 {
            let ray = Ray::new(rng.dir_f32() * 30.0, rng.dir_f32());
            // Each box reports its entry distance as a hit.
            let test = |i: u32, r: Interval| {
                boxes[i as usize].intersect_ray(&ray, r).map(|s| Hit {
                    prim: i,
                    ..Hit::at(s.min)
                })
            };
            let mut all = Vec::new();
            bvh.all_hits(&ray, Interval::POSITIVE, &mut all, |i, r, out| {
                out.extend(test(i, r))
            });
            let mut want: Vec<Hit> = (0..boxes.len() as u32)
                .filter_map(|i| test(i, Interval::POSITIVE))
                .collect();
            want.sort_by(|a, b| a.t.total_cmp(&b.t).then(a.prim.cmp(&b.prim)));
            assert_eq!(all, want);
            assert_eq!(
                bvh.closest(&ray, Interval::POSITIVE, test).map(|h| h.t),
                want.first().map(|h| h.t)
            );
            assert_eq!(
                bvh.any(&ray, Interval::POSITIVE, |i, r| test(i, r).is_some()),
                !want.is_empty()
            );
            let q = Aabb::new(rng.dir_f32() * 8.0, rng.dir_f32() * 8.0 + Vec3A::splat(3.0));
            let mut got = Vec::new();
            bvh.query_box(&q, |i| got.push(i));
            // Leaf candidates: a superset, exact once each primitive is tested.
            got.retain(|&i| boxes[i as usize].overlaps(&q));
            got.sort_unstable();
            let want: Vec<u32> = (0..boxes.len() as u32)
                .filter(|&i| boxes[i as usize].overlaps(&q))
                .collect();
            assert_eq!(got, want);
            let p = rng.dir_f32() * 9.0;
            let mut got = Vec::new();
            bvh.query_point(p, |i| got.push(i));
            got.retain(|&i| boxes[i as usize].contains(p));
            got.sort_unstable();
            let want: Vec<u32> = (0..boxes.len() as u32)
                .filter(|&i| boxes[i as usize].contains(p))
                .collect();
            assert_eq!(got, want);
        }
    }
}

/// Empty, single, 1e5 identical, infinite, `f32::MAX`, NaN and empty boxes: no panic, and
/// the queries still answer correctly.
#[test]
fn extreme_primitive_sets() {
    let ray = Ray::new(Vec3A::new(0.5, 0.5, -10.0), Vec3A::Z);
    for config in tree_shapes(BuildConfig::medium()) {
        let empty = Bvh::build(&[], &config);
        assert!(empty.is_empty() && !empty.any(&ray, Interval::POSITIVE, |_, _| true));
        let mut one = Bvh::build(&[Aabb::new(Vec3A::ZERO, Vec3A::ONE)], &config);
        assert!(one.refit(&[]).is_err());
        assert!(one.any(&ray, Interval::POSITIVE, |i, _| i == 0));
        let same = vec![Aabb::new(Vec3A::ZERO, Vec3A::ONE); 100_000];
        let t0 = std::time::Instant::now();
        let bvh = Bvh::build(&same, &config);
        eprintln!("build {:?}", t0.elapsed());
        let mut n = 0;
        bvh.query_point(Vec3A::splat(0.5), |_| n += 1);
        assert_eq!(n, 100_000);
        let mut seen = Vec::new();
        bvh.all_hits(&ray, Interval::POSITIVE, &mut seen, |i, _, out| {
            out.push(Hit {
                prim: i,
                ..Hit::at(1.0)
            })
        });
        assert_eq!(seen.len(), 100_000);
        let max = Aabb::new(Vec3A::splat(-f32::MAX), Vec3A::splat(f32::MAX));
        let far = Aabb::new(Vec3A::splat(1e30), Vec3A::splat(2e30));
        let nan = Aabb::new(Vec3A::NAN, Vec3A::ONE);
        let odd = [
            Aabb::INFINITE,
            max,
            Aabb::EMPTY,
            nan,
            far,
            Aabb::new(Vec3A::ZERO, Vec3A::ONE),
        ];
        let bvh = Bvh::build(&odd, &config);
        let mut hit = Vec::new();
        // A leaf may hold several boxes: the test checks its primitive's own box (a box with
        // a NaN corner is never hit).
        bvh.all_hits(&ray, Interval::POSITIVE, &mut hit, |i, r, out| {
            let b = odd[i as usize];
            let nan = b.min.is_nan_mask().any() || b.max.is_nan_mask().any();
            if !nan && b.intersect_ray(&ray, r).is_some() {
                out.push(Hit {
                    prim: i,
                    ..Hit::at(i as f32)
                });
            }
        });
        let ids: Vec<u32> = hit.iter().map(|h| h.prim).collect();
        assert_eq!(ids, [0, 1, 5], "{config:?}");
        let up = Ray::new(Vec3A::splat(0.0), Vec3A::ONE);
        assert!(bvh.any(&up, Interval::POSITIVE, |i, _| i == 4));
    }
}

/// Degenerate and non-finite triangles never hit and never panic; meshes refuse NaN.
#[test]
fn degenerate_triangles_never_hit() {
    let rays = [
        Ray::new(Vec3A::new(0.2, 0.2, -1.0), Vec3A::Z),
        Ray::new(Vec3A::new(-1.0, 0.0, 0.0), Vec3A::X),
        Ray::new(Vec3A::new(0.5, -1.0, 0.0), Vec3A::Y),
        Ray::new(Vec3A::ZERO, Vec3A::new(1.0, 1.0, 0.0)),
    ];
    let (o, x, n) = (Vec3A::ZERO, Vec3A::X, Vec3A::NAN);
    let bad = [
        [o, o, o],
        [o, x, x],
        [o, x, 2.0 * x],
        [o, x, Vec3A::new(0.5, 1e-30, 0.0)],
        [n, x, Vec3A::Y],
        [Vec3A::INFINITY, x, Vec3A::Y],
    ];
    for p in bad {
        for acc in Accuracy::ALL {
            let t = Triangle { p, accuracy: acc };
            for r in &rays {
                let h = t.intersect(r, Interval::POSITIVE);
                // A needle may be hit only where the ray truly crosses its (tiny) area.
                assert!(
                    h.is_none() || (p[2].y == 1e-30 && r.dir == Vec3A::Z),
                    "{p:?} {acc:?} {h:?}"
                );
            }
        }
    }
    let data = MeshData {
        positions: vec![o, x, n],
        indices: vec![[0, 1, 2]],
        ..Default::default()
    };
    assert!(Mesh::new(data, MeshOptions::default()).is_err());
    // Invalid rays miss.
    let t = Triangle::new(
        Vec3A::new(-1.0, -1.0, 0.0),
        Vec3A::new(1.0, -1.0, 0.0),
        Vec3A::new(0.0, 1.0, 0.0),
    );
    assert!(
        t.intersect(&Ray::new(Vec3A::NAN, Vec3A::Z), Interval::POSITIVE)
            .is_none()
    );
    assert!(
        t.intersect(&Ray::new(-Vec3A::Z, Vec3A::ZERO), Interval::POSITIVE)
            .is_none()
    );
    assert!(
        t.intersect(&Ray::new(-Vec3A::Z, Vec3A::Z), Interval::POSITIVE)
            .is_some()
    );
}

/// Refit after moving every vertex equals a fresh build.
#[test]
fn refit_matches_rebuild() {
    let mut rng = Rng::new(9);
    let data = sphere(3, Vec3A::ZERO, 1.0);
    for build in tree_shapes(BuildConfig::fast()) {
        let mut m = mesh(data.clone(), Accuracy::Robust, build);
        let moved: Vec<Vec3A> = data
            .positions
            .iter()
            .map(|p| *p * Vec3A::new(3.0, 1.0, 0.5) + Vec3A::X)
            .collect();
        m.refit(moved.clone()).unwrap();
        let fresh = MeshData {
            positions: moved,
            ..data.clone()
        };
        for _ in 0..200 {
            let ray = Ray::new(rng.dir_f32() * 6.0, rng.dir_f32());
            let want = brute_force(&fresh, &ray, Interval::POSITIVE, Accuracy::Robust);
            assert_eq!(
                m.intersect(&ray, Interval::POSITIVE).map(|h| h.t),
                want.map(|h| h.t)
            );
        }
        assert!(m.refit(vec![Vec3A::ZERO]).is_err());
        assert!(m.refit(vec![Vec3A::NAN; data.positions.len()]).is_err());
    }
}

/// Closedness, inside test and crossings of a closed mesh; an open mesh is not closed.
#[test]
fn closed_mesh_queries() {
    let m = mesh(
        sphere(2, Vec3A::ZERO, 1.0),
        Accuracy::Robust,
        BuildConfig::medium(),
    );
    assert!(m.is_closed());
    assert!(m.contains(Vec3A::new(0.1, 0.2, -0.3)) && !m.contains(Vec3A::new(1.2, 0.0, 0.0)));
    let mut out = Crossings::new();
    m.crossings(
        &Ray::new(Vec3A::new(-3.0, 0.01, 0.02), Vec3A::X),
        Interval::POSITIVE,
        &mut out,
    )
    .unwrap();
    assert_eq!(
        out.iter().map(|c| c.entering).collect::<Vec<_>>(),
        [true, false]
    );
    // Through a vertex (±x is one): still one entry and one exit.
    let mut out = Crossings::new();
    m.crossings(
        &Ray::new(Vec3A::new(-3.0, 0.0, 0.0), Vec3A::X),
        Interval::POSITIVE,
        &mut out,
    )
    .unwrap();
    assert_eq!(
        out.iter().map(|c| c.entering).collect::<Vec<_>>(),
        [true, false]
    );
    let mut open = sphere(2, Vec3A::ZERO, 1.0);
    open.indices.pop();
    assert!(!mesh(open, Accuracy::Robust, BuildConfig::medium()).is_closed());
    // Surface record: outward normal, point on the sphere, shading normal = geometric here.
    let s = m
        .intersect_surface(
            &Ray::new(Vec3A::new(0.1, 0.2, -5.0), Vec3A::Z),
            Interval::POSITIVE,
        )
        .unwrap();
    assert!(s.normal.z < -0.9 && (s.p.length() - 1.0).abs() < 0.05 && s.shading_normal == s.normal);
}

/// Instances in a top-level BVH answer as the transformed meshes do, and move by refit.
#[test]
fn instances_match_transformed_meshes() {
    for config in [BuildConfig::medium(), BuildConfig::binned()] {
        instances_match(config);
    }
}

/// One mesh placed 20 times, in both levels built with `config`.
fn instances_match(config: BuildConfig) {
    let mut rng = Rng::new(13);
    let m = Arc::new(mesh(sphere(2, Vec3A::ZERO, 1.0), Accuracy::Robust, config));
    let xfs: Vec<Transform> = (0..20)
        .map(|i| {
            let t = Vec3::new((i % 5) as f32 * 3.0, (i / 5) as f32 * 3.0, 0.0);
            Transform::try_from_srt(
                Vec3::splat(0.5 + 0.05 * i as f32),
                Vec3::new(10.0 * i as f32, 0.0, 5.0),
                t,
            )
            .unwrap()
        })
        .collect();
    let instances: Vec<MeshInstance> = xfs
        .iter()
        .map(|&transform| MeshInstance { mesh: 0, transform })
        .collect();
    let mut set = InstanceSet::new(vec![m.clone()], instances, &config).unwrap();
    let check = |set: &InstanceSet, xfs: &[Transform], rng: &mut Rng| {
        for _ in 0..200 {
            let ray = Ray::new(
                Vec3A::new(rng.range(-2.0, 14.0), rng.range(-2.0, 11.0), -10.0),
                Vec3A::Z + rng.dir_f32() * 0.2,
            );
            let want = xfs
                .iter()
                .enumerate()
                .filter_map(|(i, xf)| {
                    m.as_ref()
                        .transformed(*xf)
                        .intersect(&ray, Interval::POSITIVE)
                        .map(|h| (i, h))
                })
                .min_by(|a, b| a.1.t.total_cmp(&b.1.t));
            let got = set.intersect_instance(&ray, Interval::POSITIVE);
            assert_eq!(got.map(|(i, h)| (i, h.t)), want.map(|(i, h)| (i, h.t)));
            if let Some((i, h)) = got {
                let s = set.intersect_surface(&ray, Interval::POSITIVE).unwrap();
                assert_eq!(set.locate(s.prim), (i, h.prim));
                assert!((s.p - ray.at(h.t)).length() < 1e-3);
            }
        }
    };
    check(&set, &xfs, &mut rng);
    let mut xfs = xfs;
    xfs[7] = Transform::translate(Vec3::new(20.0, 20.0, 0.0)).unwrap();
    set.set_transform(7, xfs[7]).unwrap();
    assert!(set.set_transform(20, xfs[7]).is_err());
    check(&set, &xfs, &mut rng);
    assert!(
        InstanceSet::new(
            vec![m],
            vec![MeshInstance {
                mesh: 1,
                transform: Transform::IDENTITY
            }],
            &BuildConfig::fast()
        )
        .is_err()
    );
}

fn magnitude() -> impl Strategy<Value = f32> {
    (-8.0f32..8.0, any::<bool>())
        .prop_map(|(e, neg)| if neg { -10f32.powf(e) } else { 10f32.powf(e) })
}

fn arb_point() -> impl Strategy<Value = Vec3A> {
    (magnitude(), magnitude(), magnitude()).prop_map(|(x, y, z)| Vec3A::new(x, y, z))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, rng_algorithm: proptest::test_runner::RngAlgorithm::ChaCha, rng_seed: proptest::test_runner::RngSeed::Fixed(0x7261_7963), ..ProptestConfig::default() })]

    /// A ray spawned from a hit with the error-bounded offset never re-hits its triangle,
    /// for vertices spread over 10^±8 of both signs, whichever way it leaves.
    #[test]
    fn spawned_rays_do_not_self_intersect(
        p0 in arb_point(), p1 in arb_point(), p2 in arb_point(),
        b in (0.01f32..0.98, 0.01f32..0.98), from in (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0),
        out in (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0),
    ) {
        let (b1, b2) = if b.0 + b.1 < 1.0 { b } else { (1.0 - b.0, 1.0 - b.1) };
        let data = MeshData { positions: vec![p0, p1, p2], indices: vec![[0, 1, 2]], ..Default::default() };
        let m = mesh(data, Accuracy::Robust, BuildConfig::fastest());
        let target = (1.0 - b1 - b2) * p0 + b1 * p1 + b2 * p2;
        let dir = Vec3A::new(from.0, from.1, from.2);
        prop_assume!(dir.length() > 1e-3);
        let scale = p0.abs().max(p1.abs()).max(p2.abs()).max_element();
        let ray = Ray::new(target - dir * scale, dir * scale);
        if let Some(s) = m.intersect_surface(&ray, Interval::POSITIVE) {
            for w in [Vec3A::new(out.0, out.1, out.2), s.normal, -s.normal, ray.dir] {
                prop_assume!(w.length() > 1e-3);
                let again = m.intersect(&s.spawn_ray(w), Interval::POSITIVE);
                prop_assert!(again.is_none(), "re-hit {:?} leaving along {:?}", again, w);
            }
        }
    }

    /// The watertight test agrees with an f64 oracle (Cramer's rule on the actual f32 ray)
    /// wherever the oracle is clearly inside or clearly outside.
    #[test]
    fn watertight_agrees_with_f64(p0 in arb_point(), p1 in arb_point(), p2 in arb_point(), b in (-0.5f32..1.5, -0.5f32..1.5), tilt in (-0.5f32..0.5, -0.5f32..0.5)) {
        let tri = [p0, p1, p2];
        let target = (1.0 - b.0 - b.1) * p0 + b.0 * p1 + b.1 * p2;
        let n = (p1 - p0).cross(p2 - p0);
        prop_assume!(n.is_finite() && n.length() > 0.0);
        let d = (n.normalize() + Vec3A::new(tilt.0, tilt.1, 0.0)) * target.abs().max_element().max(1.0);
        let ray = Ray::new(target - d, d);
        let [o, dd, q0, q1, q2] = [ray.origin, ray.dir, p0, p1, p2].map(|v| v.as_dvec3());
        let (e1, e2, s) = (q1 - q0, q2 - q0, o - q0);
        let pv = dd.cross(e2);
        let det = e1.dot(pv);
        prop_assume!(det.abs() > 1e-12 * e1.length() * e2.length() * dd.length());
        let qv = s.cross(e1);
        let (b1, b2, t) = (s.dot(pv) / det, dd.dot(qv) / det, e2.dot(qv) / det);
        let got = intersect_watertight(&PreparedRay::new(&ray), &tri, Interval::POSITIVE);
        // "Clearly" means farther from every edge than f32 rounding can move the ray there,
        // by the test's own error bounds (module docs of `triangle`). Its edge functions take
        // the vertices relative to the ray origin: each is off by up to γ(26)·r² (r: the
        // largest vertex distance from the origin), which moves the point across edge k by
        // up to that over |edge k|: large only for slivers seen from far away. A hit nearer
        // than its conservative `t` bound (about 3γ(26)·r³ over twice the area, plus smaller
        // terms) is refused on purpose. Besides, a margin of 1e-5·r.
        let r = [q0, q1, q2].iter().map(|q| (*q - o).abs().max_element()).fold(0.0, f64::max);
        let (margin, ulps) = (1e-5 * r, f64::from(gamma(26)) * r * r);
        let area2 = e1.cross(e2).length();
        let edge = |k: usize| [q2 - q1, q0 - q2, q1 - q0][k].length();
        let height = |k: usize| area2 / edge(k);
        let slack = |k: usize| margin + ulps / edge(k);
        let t_slack = margin + 4.0 * ulps * r / area2;
        let b = [1.0 - b1 - b2, b1, b2];
        let dist = |k: usize| b[k] * height(k);
        if (0..3).all(|k| dist(k) > slack(k)) && t * dd.length() > t_slack {
            let (gt, uv) = got.expect("clearly inside, but missed");
            prop_assert!((f64::from(gt) - t).abs() * dd.length() <= t_slack, "t {gt} vs {t}");
            prop_assert!((f64::from(uv.x) - b1).abs() * height(1) <= slack(1), "b1 {} vs {b1}", uv.x);
            prop_assert!((f64::from(uv.y) - b2).abs() * height(2) <= slack(2), "b2 {} vs {b2}", uv.y);
        }
        if (0..3).any(|k| dist(k) < -slack(k)) || t * dd.length() < -t_slack {
            prop_assert!(got.is_none(), "clearly outside, but hit {got:?}");
        }
    }
}

/// Meshes and instance sets are shared across render threads.
#[test]
fn meshes_are_send_and_sync() {
    fn check<T: Send + Sync>() {}
    check::<Mesh>();
    check::<InstanceSet>();
    check::<Bvh>();
    // And an instance through Arc is a shape.
    let m = Arc::new(mesh(
        sphere(1, Vec3A::ZERO, 1.0),
        Accuracy::Robust,
        BuildConfig::fast(),
    ));
    let placed = m.transformed(Transform::translate(Vec3::new(0.0, 0.0, 5.0)).unwrap());
    let hit = placed
        .intersect(&Ray::new(Vec3A::ZERO, Vec3A::Z), Interval::POSITIVE)
        .unwrap();
    assert!((hit.t - 4.0).abs() < 1e-5);
}

/// A closed multi-part model: two overlapping unit spheres and a separate one. It is
/// closed; its crossings are the union's (the overlap merges into one interval) and each
/// names the instance it lies on; a ray starting inside sees the exit first.
#[test]
fn instance_sets_of_closed_meshes_are_solids() {
    let config = BuildConfig::medium();
    let m = Arc::new(mesh(sphere(3, Vec3A::ZERO, 1.0), Accuracy::Robust, config));
    let at = |x: f32| MeshInstance {
        mesh: 0,
        transform: Transform::translate(Vec3::new(x, 0.0, 0.0)).unwrap(),
    };
    let set = InstanceSet::new(vec![m.clone()], vec![at(0.0), at(1.0), at(5.0)], &config).unwrap();
    assert!(set.is_closed());
    let ray = Ray::new(Vec3A::new(-3.0, 0.01, 0.02), Vec3A::X);
    let mut out = Crossings::new();
    set.crossings(&ray, Interval::POSITIVE, &mut out).unwrap();
    let got: Vec<(bool, u32)> = out.iter().map(|c| (c.entering, c.hit.part)).collect();
    assert_eq!(
        got,
        [(true, 0), (false, 1), (true, 2), (false, 2)],
        "{out:?}"
    );
    // Entry of sphere 0 at x ≈ −1, exit of sphere 1 at x ≈ 2 (the mesh is a subdivided
    // sphere, within 2 % of the radius at this level).
    assert!((out[0].hit.t - 2.0).abs() < 0.02 && (out[1].hit.t - 5.0).abs() < 0.02);
    // From inside the overlap: the first crossing is the exit of sphere 1.
    let mut out = Crossings::new();
    set.crossings(
        &Ray::new(Vec3A::new(0.5, 0.01, 0.02), Vec3A::X),
        Interval::POSITIVE,
        &mut out,
    )
    .unwrap();
    assert_eq!((out[0].entering, out[0].hit.part), (false, 1));
    assert!(set.contains(Vec3A::new(0.5, 0.0, 0.0)) && !set.contains(Vec3A::new(3.0, 0.0, 0.0)));
    // An open mesh in the set makes it open.
    let mut open = sphere(2, Vec3A::ZERO, 1.0);
    open.indices.pop();
    let o = Arc::new(mesh(open, Accuracy::Robust, config));
    assert!(
        !InstanceSet::new(
            vec![m, o],
            vec![at(0.0), MeshInstance { mesh: 1, ..at(3.0) }],
            &config
        )
        .unwrap()
        .is_closed()
    );
}

/// Far rays (200 from their target) at random points of the faces of `needles`' subdivided
/// tetrahedron, whose faces in the planes x = 1.5, y = −1.5 and z = 0 make leaf boxes that
/// are flat in their triangles' plane, for every tree shape, on the whole mesh (a deep
/// tree), on the tetrahedron alone (a root of leaves) and on four of its triangles (a lone
/// leaf). A range cut to end exactly at a ray's own closest hit finds that hit again
/// (closest and any hit, the mesh's walk and the generic tree's): the box test's entry
/// distance may round past the hit's `t`; one ending a step short of it finds what the
/// brute force finds there; the same from −∞ (to the hit, and to ∞), across 0. Rays that
/// have the tetrahedron behind them find, with ranges reaching to −∞ (ending at 0, at ∞, or
/// exactly at the hit), the closest hit the brute force finds: there a flat box's far
/// distance is negative, where widening it by a factor would tighten it.
#[test]
fn range_cut_at_the_hit_keeps_it() {
    let data = needles::needles(4, 2);
    // The tetrahedron's triangles come first, then the tube's 4 sides × 4.
    let tet = data.indices.len() - 16;
    let first = |n: usize| MeshData {
        indices: data.indices[..n].to_vec(),
        ..data.clone()
    };
    let ray_at = |o: [u32; 3], d: [u32; 3]| {
        Ray::new(
            Vec3A::from_array(o.map(f32::from_bits)),
            Vec3A::from_array(d.map(f32::from_bits)),
        )
    };
    // A ray known to lose its hit on triangle 20 at t = 205.26038 under a cut range.
    let known = ray_at(
        [0x4295_8c76, 0xc33e_bd19, 0x41ff_e598],
        [0xbeb5_9951, 0x3f6c_048c, 0xbe1f_5a49],
    );
    let (cut, behind) = far_rays_keep_hits(&data, tet, 4000, Some(known));
    // Most rays reach the tetrahedron (some target points are hidden behind other faces,
    // which the ray then hits first).
    assert!(cut > 7 * 2000 && behind > 7 * 1800, "{cut} {behind}");
    for n in [tet, 4] {
        let (cut, behind) = far_rays_keep_hits(&first(n), n, 1000, None);
        assert!(cut > 7 * 450 && behind > 7 * 400, "{n}: {cut} {behind}");
    }
}

/// [`range_cut_at_the_hit_keeps_it`] on `data` for `rays` rays (and `known`) at its first
/// `targets` triangles: the number of rays that hit in front and behind, over the tree
/// shapes.
fn far_rays_keep_hits(
    data: &MeshData,
    targets: usize,
    rays: usize,
    known: Option<Ray>,
) -> (usize, usize) {
    let mut rng = Rng::new(25);
    let mut all: Vec<(Ray, bool)> = known.map(|r| (r, false)).into_iter().collect();
    for k in 0..rays {
        let [a, b, c] = data.indices[rng.below(targets)].map(|v| data.positions[v as usize]);
        let (u, v) = (rng.f32(), rng.f32());
        let (u, v) = if u + v > 1.0 {
            (1.0 - u, 1.0 - v)
        } else {
            (u, v)
        };
        let p = a + u * (b - a) + v * (c - a);
        let dir = rng.dir_f32();
        // Even rays come from 200 away towards `p`; odd ones start 200 beyond `p`, going away.
        let behind = k % 2 == 1;
        let ray = if behind {
            Ray::new(p + 200.0 * dir, dir)
        } else {
            Ray::new(p - 200.0 * dir, dir)
        };
        all.push((ray, behind));
    }
    let triangle = |i: u32| data.indices[i as usize].map(|v| data.positions[v as usize]);
    let (mut cut, mut behind_hits) = (0, 0);
    for config in tree_shapes(BuildConfig::default()) {
        let m = mesh(data.clone(), Accuracy::Robust, config);
        for &(ray, behind) in &all {
            let r = PreparedRay::new(&ray);
            let generic = |i: u32, range: Interval| {
                intersect_watertight(&r, &triangle(i), range).map(|(t, uv)| Hit::on_prim(t, uv, i))
            };
            let ranges = if behind {
                let Some(h) = brute_force(data, &ray, Interval::ALL, Accuracy::Robust) else {
                    continue;
                };
                assert!(h.t < 0.0, "{ray:?}: {h:?}");
                behind_hits += 1;
                [
                    Interval::new(f32::NEG_INFINITY, 0.0),
                    Interval::ALL,
                    Interval::new(f32::NEG_INFINITY, h.t),
                ]
                .map(|range| (range, h.t))
                .to_vec()
            } else {
                let Some(h) = brute_force(data, &ray, Interval::POSITIVE, Accuracy::Robust) else {
                    continue;
                };
                cut += 1;
                // Ending one step short of the hit, the range holds it no more.
                let short = Interval::new(0.0, next_down(h.t));
                let want = brute_force(data, &ray, short, Accuracy::Robust).map(|h| h.t);
                let what = format!("{config:?}, {ray:?} in {short:?}");
                assert_eq!(m.intersect(&ray, short).map(|h| h.t), want, "{what}");
                let b = m.bvh();
                assert_eq!(b.closest(&ray, short, generic).map(|h| h.t), want, "{what}");
                // Cut at the hit, from 0 and from −∞ (the range then reaches across 0, where
                // the part above 0 holds the hit).
                [
                    Interval::new(0.0, h.t),
                    Interval::new(f32::NEG_INFINITY, h.t),
                    Interval::ALL,
                ]
                .map(|range| (range, h.t))
                .to_vec()
            };
            for (range, t) in ranges {
                let what = format!("{config:?}, {ray:?} in {range:?}");
                assert_eq!(m.intersect(&ray, range).map(|h| h.t), Some(t), "{what}");
                assert!(m.intersect_any(&ray, range), "{what}");
                let b = m.bvh();
                assert_eq!(
                    b.closest(&ray, range, generic).map(|h| h.t),
                    Some(t),
                    "{what}"
                );
                assert!(b.any(&ray, range, |i, r| generic(i, r).is_some()), "{what}");
            }
        }
    }
    (cut, behind_hits)
}
