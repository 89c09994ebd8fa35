//! `TopLevel`, the one structure of items under a BVH: the part numbering across items,
//! unbounded items, closest and any hit against a loop over every item, the empty top
//! level, moving items, and the crossings of a union.

use glam::{Vec2, Vec3A};
use raycast_core::{Aabb, Crossings, Hit, Intersect, Interval, NO_PRIM, Ray, SurfaceHit};
use raycast_mesh::{Mesh, MeshData, MeshOptions, TopLevel, Triangle};
use raycast_testkit::Rng;

type Item = Box<dyn Intersect>;

/// The plane z = `height`, normal +z (unbounded).
struct Ground {
    height: f32,
}

impl Intersect for Ground {
    fn bounds(&self) -> Aabb {
        Aabb::INFINITE
    }
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        let t = (self.height - ray.origin.z) / ray.dir.z;
        range.contains(t).then(|| Hit::at(t))
    }
    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        SurfaceHit {
            t: hit.t,
            p: ray.at(hit.t),
            p_error: Vec3A::ZERO,
            normal: Vec3A::Z,
            shading_normal: Vec3A::Z,
            uv: Vec2::ZERO,
            prim: NO_PRIM,
            part: hit.part,
        }
    }
}

/// A small triangle facing +z around `c`.
fn tri(c: Vec3A, size: f32) -> Triangle {
    Triangle::new(
        c + Vec3A::new(-size, -size, 0.0),
        c + Vec3A::new(size, -size, 0.0),
        c + Vec3A::new(0.0, size, 0.0),
    )
}

/// A ray straight down onto `c` from above.
fn down_onto(c: Vec3A) -> Ray {
    Ray::new(c + Vec3A::new(0.0, 0.0, 10.0), -Vec3A::Z)
}

#[test]
fn each_item_owns_the_parts_after_the_items_before_it() {
    // Items of 1, 3, 1 (a plane), 2 and 1 parts, side by side in x (groups spread in y).
    let group = |x: f32, n: usize| -> Item {
        let tris = (0..n).map(|j| tri(Vec3A::new(x, 3.0 * j as f32, 0.0), 0.5));
        Box::new(TopLevel::new(tris.collect()).unwrap())
    };
    let items: Vec<Item> = vec![
        Box::new(tri(Vec3A::new(0.0, 0.0, 1.0), 0.5)),
        group(3.0, 3),
        Box::new(Ground { height: -5.0 }),
        group(6.0, 2),
        Box::new(tri(Vec3A::new(9.0, 0.0, 1.0), 0.5)),
    ];
    let top = TopLevel::new(items).unwrap();
    assert_eq!(top.parts(), 8);
    let offsets: Vec<u32> = (0..5).map(|k| top.parts_table().offset(k)).collect();
    assert_eq!(offsets, [0, 1, 4, 5, 7]);
    let targets = [
        (Vec3A::new(0.0, 0.0, 1.0), 0, 0),
        (Vec3A::new(3.0, 0.0, 0.0), 1, 0),
        (Vec3A::new(3.0, 3.0, 0.0), 1, 1),
        (Vec3A::new(3.0, 6.0, 0.0), 1, 2),
        (Vec3A::new(20.0, 20.0, 0.0), 2, 0),
        (Vec3A::new(6.0, 0.0, 0.0), 3, 0),
        (Vec3A::new(6.0, 3.0, 0.0), 3, 1),
        (Vec3A::new(9.0, 0.0, 1.0), 4, 0),
    ];
    for (c, item, own) in targets {
        let ray = down_onto(c);
        let (k, local) = top.closest(&ray, Interval::POSITIVE).unwrap();
        assert_eq!((k, local.part), (item, own), "{c}");
        let hit = top.intersect(&ray, Interval::POSITIVE).unwrap();
        assert_eq!(hit.part, offsets[item] + own, "{c}");
        let s = top.surface(&ray, &hit);
        assert_eq!(s.part, hit.part, "{c}");
        assert!((s.p - ray.at(hit.t)).length() < 1e-4, "{c}");
    }
}

#[test]
fn closest_and_any_agree_with_a_loop_over_every_item() {
    let mut rng = Rng::new(29);
    let mut items: Vec<Item> = (0..300)
        .map(|_| {
            let c = Vec3A::new(
                rng.range(-10.0, 10.0),
                rng.range(-10.0, 10.0),
                rng.range(-10.0, 10.0),
            );
            Box::new(tri(c, rng.range(0.2, 1.5))) as Item
        })
        .collect();
    items.insert(120, Box::new(Ground { height: -3.0 }));
    items.push(Box::new(Ground { height: 12.0 }));
    let top = TopLevel::new(items).unwrap();
    assert_eq!(top.unbounded(), [120, 301]);
    let mut hits = 0;
    for _ in 0..3000 {
        let o = Vec3A::new(
            rng.range(-14.0, 14.0),
            rng.range(-14.0, 14.0),
            rng.range(-14.0, 14.0),
        );
        let ray = Ray::new(o, rng.dir_f32());
        let range = Interval::new(0.0, rng.range(1.0, 40.0));
        let want = (top.items().iter().enumerate())
            .filter_map(|(k, item)| item.intersect(&ray, range).map(|h| (k, h.t)))
            .min_by(|a, b| a.1.total_cmp(&b.1));
        let got = top.closest(&ray, range).map(|(k, h)| (k, h.t));
        assert_eq!(got, want, "{ray:?} {range:?}");
        let any = top
            .items()
            .iter()
            .any(|item| item.intersect_any(&ray, range));
        assert_eq!(top.any(&ray, range), any, "{ray:?} {range:?}");
        assert_eq!(top.intersect_any(&ray, range), any, "{ray:?} {range:?}");
        hits += usize::from(got.is_some());
    }
    // Both outcomes were exercised.
    assert!(hits > 300 && hits < 2700, "{hits}");
}

#[test]
fn unbounded_items_are_met_outside_every_box() {
    let items: Vec<Item> = vec![
        Box::new(tri(Vec3A::new(0.0, 0.0, 0.0), 1.0)),
        Box::new(Ground { height: -1.0 }),
        Box::new(tri(Vec3A::new(5.0, 0.0, 0.0), 1.0)),
    ];
    let top = TopLevel::new(items).unwrap();
    assert_eq!(top.unbounded(), [1]);
    let boxed = top.bounded_bounds();
    assert!(
        boxed.is_finite() && boxed.max.x <= 6.0 && boxed.min.z >= -1e-3,
        "{boxed:?}"
    );
    assert!(!top.bounds().is_finite());
    // Far from both triangles: only the plane is there.
    let ray = down_onto(Vec3A::new(50.0, 50.0, 0.0));
    let (k, h) = top.closest(&ray, Interval::POSITIVE).unwrap();
    assert_eq!((k, h.t), (1, 11.0));
    assert!(top.any(&ray, Interval::POSITIVE));
    assert!(!top.any(&ray, Interval::new(0.0, 10.5)));
    // Over a triangle, the triangle is nearer than the plane.
    let ray = down_onto(Vec3A::new(5.0, 0.0, 0.0));
    assert_eq!(
        top.closest(&ray, Interval::POSITIVE).map(|(k, h)| (k, h.t)),
        Some((2, 10.0))
    );
}

#[test]
fn an_empty_top_level_holds_nothing() {
    for top in [
        TopLevel::<Triangle>::new(Vec::new()).unwrap(),
        TopLevel::default(),
    ] {
        let ray = down_onto(Vec3A::ZERO);
        assert!(top.is_empty() && top.closest(&ray, Interval::POSITIVE).is_none());
        assert!(!top.any(&ray, Interval::POSITIVE) && !top.is_closed());
        assert_eq!((top.parts(), top.bounds()), (0, Aabb::EMPTY));
        assert!(!top.contains(Vec3A::ZERO));
    }
}

#[test]
fn moved_items_are_found_where_they_went() {
    let items: Vec<Triangle> = (0..20)
        .map(|i| tri(Vec3A::new(2.0 * i as f32, 0.0, 0.0), 0.5))
        .collect();
    let mut top = TopLevel::new(items).unwrap();
    let (from, to) = (Vec3A::new(14.0, 0.0, 0.0), Vec3A::new(3.0, 30.0, 2.0));
    assert_eq!(
        top.closest(&down_onto(from), Interval::POSITIVE)
            .map(|h| h.0),
        Some(7)
    );
    top.modify(|items| items[7] = tri(to, 0.5)).unwrap();
    assert!(top.closest(&down_onto(from), Interval::POSITIVE).is_none());
    let (k, h) = top.closest(&down_onto(to), Interval::POSITIVE).unwrap();
    assert_eq!((k, h.t), (7, 10.0));
    top.rebuild();
    assert_eq!(
        top.closest(&down_onto(to), Interval::POSITIVE).map(|h| h.0),
        Some(7)
    );
    assert!(top.bounds().max.y >= 30.0);
}

/// A closed tetrahedron with its base at `c` (z = c.z) and its apex 2 above.
fn tetra(c: Vec3A) -> Mesh {
    let data = MeshData {
        positions: vec![
            c + Vec3A::new(-2.0, -2.0, 0.0),
            c + Vec3A::new(2.0, -2.0, 0.0),
            c + Vec3A::new(0.0, 2.0, 0.0),
            c + Vec3A::new(0.0, 0.0, 2.0),
        ],
        indices: vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]],
        ..Default::default()
    };
    Mesh::new(data, MeshOptions::default()).unwrap()
}

#[test]
fn crossings_of_overlapping_items_merge_and_name_their_item() {
    // Two tetrahedra stacked on the z axis (overlapping in z ∈ [1, 2]), one apart.
    let top = TopLevel::new(vec![
        tetra(Vec3A::ZERO),
        tetra(Vec3A::new(0.0, 0.0, 1.0)),
        tetra(Vec3A::new(10.0, 0.0, 0.0)),
    ])
    .unwrap();
    assert!(top.is_closed());
    assert!(top.contains(Vec3A::new(0.0, 0.0, 2.5)) && !top.contains(Vec3A::new(5.0, 0.0, 1.0)));
    let ray = Ray::new(Vec3A::new(0.2, 0.1, -5.0), Vec3A::Z);
    let mut out = Crossings::new();
    top.crossings(&ray, Interval::POSITIVE, &mut out).unwrap();
    let got: Vec<(f32, u32, bool)> = out
        .iter()
        .map(|c| (c.hit.t, c.hit.part, c.entering))
        .collect();
    assert_eq!(got.len(), 2, "{got:?}");
    assert_eq!((got[0].1, got[0].2), (0, true));
    assert_eq!((got[1].1, got[1].2), (1, false));
    // In at the first one's base (z = 0), out of the second one near its apex (z < 3).
    assert!(
        (got[0].0 - 5.0).abs() < 1e-4 && got[1].0 > 7.0 && got[1].0 < 8.0,
        "{got:?}"
    );
}

#[test]
fn one_item_answers_as_itself_and_follows_its_moves() {
    let at = Vec3A::new(1.0, 2.0, 0.0);
    let mut top = TopLevel::new(vec![tri(at, 0.5)]).unwrap();
    let item = top.items()[0];
    for c in [at, at + Vec3A::new(0.3, 0.2, 0.0), at + Vec3A::X] {
        let ray = down_onto(c);
        let want = item.intersect(&ray, Interval::POSITIVE).map(|h| h.t);
        assert_eq!(
            top.closest(&ray, Interval::POSITIVE).map(|(k, h)| (k, h.t)),
            want.map(|t| (0, t))
        );
        assert_eq!(top.any(&ray, Interval::POSITIVE), want.is_some());
    }
    let to = Vec3A::new(-4.0, 0.0, 3.0);
    top.modify(|items| items[0] = tri(to, 0.5)).unwrap();
    assert_eq!(
        top.closest(&down_onto(to), Interval::POSITIVE)
            .map(|(k, h)| (k, h.t)),
        Some((0, 10.0))
    );
    assert!(!top.any(&down_onto(at), Interval::POSITIVE));
    assert_eq!(top.bounds(), top.items()[0].bounds());
}
