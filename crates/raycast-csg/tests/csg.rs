//! CSG nodes on real shapes: a cube minus a sphere that pokes out of its faces, rays from
//! inside, the coincident-face rule on touching and flush solids, random trees of spheres and boxes
//! against a brute-force f64 answer, `contains` against the children's, and the testkit's
//! conformance suite.

use proptest::prelude::*;
use raycast_core::glam::{DVec3, Vec2, Vec3, Vec3A};
use raycast_core::{Crossings, Intersect, Interval, Ray, Transform, Transformed};
use raycast_csg::{Csg, CsgError, Op, Tolerance};
use raycast_shapes::{Cuboid, Disk, Sphere};
use raycast_testkit::strategy::samples;
use raycast_testkit::{
    Check, Config, Conformance, CsgLeaf, CsgOp, CsgParams, ErrorCeiling, Waiver, arb_csg,
    check_conformance,
};

type Solid = Box<dyn Intersect + Send + Sync>;

fn cube(min: f32, max: f32) -> Solid {
    Box::new(Cuboid::new(Vec3A::splat(min), Vec3A::splat(max)).unwrap())
}

fn ball(c: Vec3A, r: f32) -> Solid {
    Box::new(Sphere::new(c, r).unwrap())
}

fn v(x: f32, y: f32, z: f32) -> Vec3A {
    Vec3A::new(x, y, z)
}

/// A cube minus a sphere that pokes out of its faces (the first solid of `scenes/csg.toml`).
fn cube_minus_sphere() -> Csg<Solid> {
    Csg::difference(cube(-1.0, 1.0), ball(Vec3A::ZERO, 1.3)).unwrap()
}

#[test]
fn cube_minus_sphere_keeps_the_corners_and_cuts_the_faces() {
    let s = cube_minus_sphere();
    // Through the middle of a face: the face lies inside the sphere, nothing is left.
    assert!(
        s.intersect(&Ray::new(v(-5.0, 0.0, 0.0), Vec3A::X), Interval::POSITIVE)
            .is_none()
    );
    // Near a corner the cube's face remains; the normal is the face's.
    let ray = Ray::new(v(-5.0, 0.9, 0.0), Vec3A::X);
    let h = s.intersect_surface(&ray, Interval::POSITIVE).unwrap();
    assert!((h.t - 4.0).abs() < 1e-5, "{h:?}");
    assert_eq!(h.normal, -Vec3A::X);
    assert_eq!(h.part, 0);
    // Then the ray leaves the result into the sphere: the normal there is the sphere's,
    // flipped, so it points out of the result (along the ray, into the sphere's inside).
    let mut xs = Crossings::new();
    s.crossings(&ray, Interval::POSITIVE, &mut xs).unwrap();
    assert_eq!(xs.len(), 4, "{xs:?}");
    assert!(xs[0].entering && !xs[1].entering && xs[2].entering && !xs[3].entering);
    let exit = s.surface(&ray, &xs[1].hit);
    let x = -(1.3f32 * 1.3 - 0.81).sqrt();
    assert!((exit.p - v(x, 0.9, 0.0)).length() < 1e-5, "{exit:?}");
    assert_eq!(exit.part, 1);
    assert!(exit.normal.dot(ray.dir) > 0.0 && (exit.normal + exit.p / 1.3).length() < 1e-5);
    // The inside test agrees.
    assert!(s.contains(v(0.95, 0.95, 0.95)) && !s.contains(Vec3A::ZERO));
    assert!(!s.contains(v(1.0, 1.5, 0.0)));
}

#[test]
fn a_camera_in_a_hollow_sees_the_hollow_from_inside() {
    let shell = Csg::difference(ball(Vec3A::ZERO, 2.0), ball(Vec3A::ZERO, 1.0)).unwrap();
    for d in [Vec3A::X, v(0.3, -0.4, 0.8), -Vec3A::Z] {
        let ray = Ray::new(v(0.1, 0.0, 0.0), d);
        let h = shell.intersect_surface(&ray, Interval::POSITIVE).unwrap();
        assert!((h.p.length() - 1.0).abs() < 1e-5, "{h:?}");
        // The hollow's wall faces the camera: the result's outward normal points inward.
        assert!(h.normal.dot(h.p) < 0.0 && h.normal.dot(d) < 0.0);
    }
    // From inside the solid wall, the first boundary is an exit.
    let ray = Ray::new(v(1.5, 0.0, 0.0), Vec3A::X);
    let h = shell.intersect_surface(&ray, Interval::POSITIVE).unwrap();
    assert!((h.t - 0.5).abs() < 1e-5 && h.normal.dot(ray.dir) > 0.0);
}

#[test]
fn open_operands_are_refused() {
    let disk: Solid = Box::new(Disk::new(1.0, 0.0, 0.0, 360.0).unwrap());
    let e = Csg::union(cube(-1.0, 1.0), disk).unwrap_err();
    assert_eq!(
        e,
        CsgError::OpenOperand {
            op: Op::Union,
            index: 1
        }
    );
    assert!(
        e.to_string()
            .contains("operand 1 of the union is not a closed solid")
    );
    assert!(matches!(
        Csg::<Solid>::union_all([]),
        Err(CsgError::NoOperands { .. })
    ));
}

/// Rays straight down at every point of a fine grid over `[-1.5, 1.5]²`, from z = 5.
fn down_rays(n: usize) -> impl Iterator<Item = Ray> {
    (0..n * n).map(move |i| {
        let (a, b) = ((i % n) as f32 + 0.5, (i / n) as f32 + 0.5);
        let x = -1.5 + 3.0 * a / n as f32;
        let y = -1.5 + 3.0 * b / n as f32;
        Ray::new(v(x, y, 5.0), -Vec3A::Z)
    })
}

/// Placed by a rotation about an oblique axis: rays and faces no longer line up with the
/// axes, so the two operands' `t` differ by their own roundings.
fn tilt() -> Transform {
    Transform::rotate(Vec3::new(1.0, 2.0, 3.0).normalize(), 37.0).expect("a unit axis")
}

#[test]
fn a_flush_cut_removes_the_face_without_speckle() {
    // A − B with B filling the half x < 0 of A flush with A's faces at y, z = ±1, x = −1.
    for xf in [Transform::IDENTITY, tilt()] {
        let a: Solid = Box::new(
            Cuboid::new(Vec3A::splat(-1.0), Vec3A::ONE)
                .unwrap()
                .transformed(xf),
        );
        let b: Solid = Box::new(
            Cuboid::new(Vec3A::splat(-1.0), v(0.0, 1.0, 1.0))
                .unwrap()
                .transformed(xf),
        );
        let s = Csg::difference(a, b).unwrap();
        let (mut hits, mut rays) = (0, 0);
        for local in down_rays(120) {
            let ray = xf.ray(&local);
            let h = s.intersect_surface(&ray, Interval::POSITIVE);
            let x = local.origin.x;
            if x.abs() < 1e-3 || x.abs() > 1.0 - 1e-3 || local.origin.y.abs() > 1.0 - 1e-3 {
                continue; // on an edge of the result: either answer is right
            }
            rays += 1;
            if x < 0.0 {
                assert!(h.is_none(), "flush-cut face seen at x = {x}: {h:?}");
            } else {
                let h = h.unwrap();
                hits += 1;
                // The top face z = 1 (tolerance: 1e-5 of the scene's unit size).
                assert!((h.t - 4.0).abs() < 1e-5, "{h:?}");
                assert!((h.normal - xf.normal(Vec3A::Z).normalize()).length() < 1e-5);
            }
        }
        assert!(hits > rays / 3, "{hits} of {rays}");
    }
}

#[test]
fn touching_solids_union_without_a_seam() {
    for xf in [Transform::IDENTITY, tilt()] {
        let left: Solid = Box::new(
            Cuboid::new(Vec3A::splat(-1.0), v(0.0, 1.0, 1.0))
                .unwrap()
                .transformed(xf),
        );
        let right: Solid = Box::new(
            Cuboid::new(v(0.0, -1.0, -1.0), Vec3A::ONE)
                .unwrap()
                .transformed(xf),
        );
        let u = Csg::union(left, right).unwrap();
        // The union is the box [-1, 1]³. From inside the left box toward and across the
        // shared face x = 0, the first boundary is the whole box's, never the seam.
        let whole = Cuboid::new(Vec3A::splat(-1.0), Vec3A::ONE)
            .unwrap()
            .transformed(xf);
        for local in down_rays(40) {
            let o = v(-0.5, local.origin.x * 0.6, local.origin.y * 0.6);
            for d in [Vec3A::X, v(1.0, 0.3, -0.2), v(1.0, -0.5, 0.4)] {
                let ray = xf.ray(&Ray::new(o, d));
                let h = u.intersect_surface(&ray, Interval::POSITIVE).unwrap();
                let want = whole.intersect(&ray, Interval::POSITIVE).unwrap().t;
                // Tolerance: 1e-5 of the unit scene.
                assert!(
                    (h.t - want).abs() < 1e-5,
                    "seam hit at t = {} (want {want}) for {ray:?}",
                    h.t
                );
                assert!(xf.inverse().point(h.p).x.abs() > 1e-3 || h.t > 1.0);
            }
        }
        // Rays lying in the shared face itself, from above: the top, once.
        for y in [-0.7f32, 0.0, 0.3, 0.9] {
            let ray = xf.ray(&Ray::new(v(0.0, y, 5.0), -Vec3A::Z));
            let mut xs = Crossings::new();
            u.crossings(&ray, Interval::POSITIVE, &mut xs).unwrap();
            assert_eq!(xs.len(), 2, "{xs:?}");
            assert!((xs[0].hit.t - 4.0).abs() < 1e-5 && (xs[1].hit.t - 6.0).abs() < 1e-5);
        }
    }
}

#[test]
fn a_union_with_itself_is_itself() {
    let a = || -> Solid {
        Box::new(
            Sphere::new(v(0.2, 0.1, 0.0), 1.0)
                .unwrap()
                .transformed(tilt()),
        )
    };
    let aa = Csg::union(a(), a()).unwrap();
    let ii = Csg::intersection(a(), a()).unwrap();
    let dd = Csg::difference(a(), a()).unwrap();
    let one = a();
    for ray in samples(&raycast_testkit::strategy::arb_ray(), 2000, 7) {
        let want = one.intersect(&ray, Interval::POSITIVE).map(|h| h.t);
        // The tangent case may drop a double root; otherwise equal.
        for s in [&aa, &ii] {
            let got = s.intersect(&ray, Interval::POSITIVE).map(|h| h.t);
            if got != want {
                // Allowed only for a sphere the ray crosses within the coincidence tolerance
                // (the crate docs' rule: such slivers vanish).
                let mut xs = Crossings::new();
                one.crossings(&ray, Interval::ALL, &mut xs).unwrap();
                let tol = Tolerance::for_ray(&ray);
                assert!(
                    xs.len() == 2 && xs[1].hit.t - xs[0].hit.t <= tol.slack(xs[0].hit.t),
                    "{ray:?}: {got:?} vs {want:?}"
                );
            }
        }
        assert!(dd.intersect(&ray, Interval::POSITIVE).is_none());
    }
}

/// The real tree for `p`: leaves and nodes each under their own transform.
fn build(p: &CsgParams) -> Solid {
    match p {
        CsgParams::Leaf { leaf, transform } => match leaf {
            CsgLeaf::Sphere(s) => Box::new(
                Sphere::new(s.center, s.radius)
                    .unwrap()
                    .transformed(*transform),
            ),
            CsgLeaf::Cuboid { min, max } => {
                Box::new(Cuboid::new(*min, *max).unwrap().transformed(*transform))
            }
        },
        CsgParams::Node { .. } => Box::new(build_root(p)),
    }
}

fn op_of(op: CsgOp) -> Op {
    match op {
        CsgOp::Union => Op::Union,
        CsgOp::Intersection => Op::Intersection,
        CsgOp::Difference => Op::Difference,
    }
}

/// The tree's root as a transformed node (a lone leaf becomes a one-child union).
fn build_root(p: &CsgParams) -> Transformed<Csg<Solid>> {
    match p {
        CsgParams::Node {
            op,
            left,
            right,
            transform,
        } => Csg::new(op_of(*op), [build(left), build(right)])
            .unwrap()
            .transformed(*transform),
        CsgParams::Leaf { .. } => Csg::union_all([build(p)])
            .unwrap()
            .transformed(Transform::IDENTITY),
    }
}

/// The Boolean of the leaves' own `contains` over the tree's structure.
fn contains_ref(p: &CsgParams, pt: Vec3A) -> bool {
    let local = p.transform().inverse().point(pt);
    match p {
        CsgParams::Leaf { .. } => build(p).contains(pt),
        CsgParams::Node {
            op, left, right, ..
        } => op_of(*op).apply(contains_ref(left, local), contains_ref(right, local)),
    }
}

struct Tree {
    params: CsgParams,
    shape: Transformed<Csg<Solid>>,
}

impl Conformance for Tree {
    type Shape = Transformed<Csg<Solid>>;
    fn shape(&self) -> &Self::Shape {
        &self.shape
    }
    fn implicit(&self, p: DVec3) -> f64 {
        self.params.implicit(p)
    }
    fn sample_surface(&self, uv: Vec2) -> Vec3A {
        self.params.sample_surface(uv)
    }
    fn gradient(&self, p: DVec3) -> DVec3 {
        self.params.gradient(p)
    }
    fn near_crease(&self, p: DVec3, reach: f64) -> bool {
        self.params.near_seam(p, reach)
    }
}

#[test]
fn random_trees_pass_the_conformance_suite() {
    let (mut waived, mut empty) = (0, 0);
    let mut totals: Vec<(Check, u32, u32)> = Vec::new();
    for (i, params) in samples(&arb_csg(3), 48, 11).into_iter().enumerate() {
        let shape = build_root(&params);
        let tree = Tree { params, shape };
        // Every check. A node widens a surface record by its coincidence tolerance γ(8)
        // (taken in the node's own frame) only where another child crosses the ray within
        // it; the root's transform stretches that by up to its condition number κ (here
        // bounded by ‖M‖_F·‖M⁻¹‖_F, up to a few hundred for the strategy's scales of
        // 10^±1), so the default ceiling 4·γ(16) is raised by κ, and by nothing else.
        let m = tree.params.transform().matrix().matrix3;
        let kappa = f64::from(frobenius(m) * frobenius(m.inverse()));
        let ceiling = ErrorCeiling {
            k: ErrorCeiling::F32.k * kappa.max(1.0),
            ..ErrorCeiling::F32
        };
        // Waived: spawned origins on the wrong side of a seam between two leaves, within
        // four p_error of both leaves' surfaces (see `Waiver::Crease`; about one tree in
        // eighty meets one), at most `crease_waiver_limit` cases a run.
        let config = Config::quick()
            .with_seed(i as u64)
            .with_error_ceiling(Some(ceiling))
            .waiving(&[Waiver::Crease]);
        let summary = check_conformance(&tree, &config)
            .unwrap_or_else(|f| panic!("tree {i} ({:?}):\n{f}", tree.params));
        waived += summary.waived(Waiver::Crease);
        // An empty result (an intersection of disjoint solids, say) has nothing to hit:
        // counted, and checked to be empty, rather than asserted on.
        if summary.checks.iter().all(|&(_, _, hits)| hits == 0) && is_empty(&tree) {
            empty += 1;
            continue;
        }
        // Every check of every tree saw a hit (`transform` aside: its translations reach
        // 10^8, where f32 loses a small tree), so a run whose cases all miss or are waived
        // cannot pass silently; a sliver left by a difference may draw only a few.
        let thin: Vec<_> = summary
            .checks
            .iter()
            .filter(|&&(c, _, hits)| c != Check::InvalidRays && c != Check::Transform && hits == 0)
            .collect();
        assert!(
            thin.is_empty(),
            "tree {i} ({:?}): checks without a hit (check, cases, hits): {thin:?}",
            tree.params
        );
        for &(c, cases, hits) in &summary.checks {
            match totals.iter_mut().find(|t| t.0 == c) {
                Some(t) => (t.1, t.2) = (t.1 + cases, t.2 + hits),
                None => totals.push((c, cases, hits)),
            }
        }
    }
    // Over all trees, each check's share of hits as the single shapes' (1/8, `transform`
    // 1/32).
    let thin = raycast_testkit::Summary {
        checks: totals,
        ..raycast_testkit::Summary::default()
    }
    .thin(1.0 / 32.0);
    let thin: Vec<_> = thin
        .into_iter()
        .filter(|&(c, cases, hits)| {
            c == Check::Transform || f64::from(hits) < f64::from(cases) / 8.0
        })
        .collect();
    assert!(
        thin.is_empty(),
        "checks with few hits over all trees (check, cases, hits): {thin:?}"
    );
    println!("Waiver::Crease excused {waived} cases over 48 trees; {empty} trees empty");
    assert!(empty <= 8, "{empty} of 48 trees are empty");
}

/// True when no point of a 32³ grid over the tree's bounds lies inside it.
fn is_empty(tree: &Tree) -> bool {
    let b = tree.shape.bounds();
    if b.is_empty() {
        return true;
    }
    let (lo, hi) = (b.min.as_dvec3(), b.max.as_dvec3());
    (0..32 * 32 * 32).all(|i| {
        let f = DVec3::new(
            f64::from(i % 32),
            f64::from(i / 32 % 32),
            f64::from(i / 1024),
        ) / 31.0;
        tree.params.implicit(lo + (hi - lo) * f) >= 0.0
    })
}

/// The Frobenius norm of `m`.
fn frobenius(m: raycast_core::glam::Mat3A) -> f32 {
    (m.x_axis.length_squared() + m.y_axis.length_squared() + m.z_axis.length_squared()).sqrt()
}

/// The first boundary of the tree along the ray in `[0, t_max]` from its f64 implicit
/// function sampled at `n` points and bisected, or `None`.
fn brute_force(p: &CsgParams, ray: &Ray, t_max: f64, n: usize) -> Option<f64> {
    let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
    let f = |t: f64| p.implicit(o + t * d) < 0.0;
    let start = f(0.0);
    let step = t_max / n as f64;
    let k = (1..=n).find(|&k| f(k as f64 * step) != start)?;
    let (mut lo, mut hi) = ((k - 1) as f64 * step, k as f64 * step);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if f(mid) == start { lo = mid } else { hi = mid }
    }
    Some(0.5 * (lo + hi))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// Stated tolerance: the brute force samples 20 000 points along the ray's span
    /// (`3 + |bounds|`), so it resolves features down to 1/20 000 of it; the hit may differ
    /// from it by two steps plus 1e-5 of the scene's magnitude (f32 rounding of the
    /// transforms). Where the two disagree beyond that, the feature must be a sliver the
    /// other side cannot resolve (shorter along the ray than 1e-3 of the span, in the CSG's
    /// own crossings or in the f64 inside test), or the ray must be ill-posed: one of
    /// the rays whose origin lies 2e-6·(|bounds| + |o|) to the side of it (about 16 f32
    /// ulps of the input, which the f32 transforms of a tree placed 10³ from the origin do
    /// lose) gets the CSG's answer from the brute force. A ray that passes a sphere that
    /// close to tangent crosses it along a chord of length 2·√(2rδ), far longer than any
    /// fraction of the span, so a length rule cannot tell a graze from a miss.
    #[test]
    fn random_trees_agree_with_brute_force(
        params in arb_csg(3),
        a in (0.0f32..1.0, 0.0f32..1.0),
        b in (0.0f32..1.0, 0.0f32..1.0),
        from_inside in any::<bool>(),
    ) {
        let shape = build_root(&params);
        let bounds = shape.bounds();
        prop_assume!(!bounds.is_empty());
        let size = bounds.extent().length();
        // Aim from outside the bounds (or from a point inside them) through a surface point.
        let target = params.sample_surface(Vec2::new(a.0, a.1));
        let origin = if from_inside {
            bounds.min + bounds.extent() * Vec3A::new(b.0, b.1, 0.5)
        } else {
            target + (raycast_testkit::params::unit_from_uv(Vec2::new(b.0, b.1)).as_vec3a()) * size * 2.0
        };
        let ray = Ray::new(origin, target - origin);
        let t_max = 3.0 + f64::from(size);
        let n = 20_000;
        let step = t_max / n as f64;
        let want = brute_force(&params, &ray, t_max, n);
        let got = shape.intersect_surface(&ray, Interval::new(0.0, t_max as f32));
        let tol = 2.0 * step + 1e-5 * (f64::from(size) + f64::from(origin.length())) / f64::from(ray.dir.length());
        let agrees = |w: Option<f64>| match (got, w) {
            (None, None) => true,
            (Some(h), Some(w)) => (f64::from(h.t) - w).abs() <= tol,
            _ => false,
        };
        let g = 1e-3 * t_max;
        let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
        let inside = |t: f64| params.implicit(o + t * d) < 0.0;
        let brute_sliver = want.is_some_and(|w| inside((w - g * 1e-3).max(0.0)) == inside(w + g));
        let mut xs = Crossings::new();
        shape.crossings(&ray, Interval::new(0.0, t_max as f32), &mut xs).unwrap();
        let csg_sliver = xs.len() >= 2 && f64::from(xs[1].hit.t - xs[0].hit.t) < g;
        if !agrees(want) && !brute_sliver && !csg_sliver {
            let delta = 2e-6 * (size + origin.length());
            let side = raycast_core::Frame::from_z(ray.dir.normalize());
            let nearby = [side.x, -side.x, side.y, -side.y].map(|u| {
                let moved = Ray::new(origin + u * delta, ray.dir);
                brute_force(&params, &moved, t_max, n)
            });
            prop_assert!(
                nearby.into_iter().any(agrees),
                "{got:?} vs brute force {want:?} (tol {tol}); rays {delta} aside: {nearby:?}"
            );
        }
        if let Some(h) = got {
            // The hit lies on the surface of the leaf its part names.
            let leaves = params.leaves();
            let (leaf, xf) = &leaves[h.part as usize];
            let local = xf.inverse().point(h.p).as_dvec3();
            // Tolerance: 1e-4 of the point's magnitude, in the leaf's units.
            let dist = leaf.implicit(local).abs() / (1.0 + local.length());
            let scale = 1.0 + f64::from(h.p.length()) / f64::from(xf.matrix().matrix3.determinant().abs().cbrt());
            prop_assert!(dist < 1e-4 * scale, "hit {h:?} is {dist} off leaf {}", h.part);
        }
    }

    #[test]
    fn contains_is_the_boolean_of_the_children(params in arb_csg(3), u in (0.0f32..1.0, 0.0f32..1.0, 0.0f32..1.0)) {
        let shape = build_root(&params);
        let b = shape.bounds();
        prop_assume!(!b.is_empty());
        let p = b.min + b.extent() * Vec3A::new(u.0, u.1, u.2) * 1.2 - b.extent() * 0.1;
        prop_assert_eq!(shape.contains(p), contains_ref(&params, p));
    }
}

/// A solid that counts the crossing queries it answers.
struct Counted {
    inner: Cuboid,
    calls: std::sync::Arc<std::sync::atomic::AtomicUsize>,
}

impl Intersect for Counted {
    fn bounds(&self) -> raycast_core::Aabb {
        self.inner.bounds()
    }
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<raycast_core::Hit> {
        self.inner.intersect(ray, range)
    }
    fn surface(&self, ray: &Ray, hit: &raycast_core::Hit) -> raycast_core::SurfaceHit {
        self.inner.surface(ray, hit)
    }
    fn is_closed(&self) -> bool {
        true
    }
    fn contains(&self, p: Vec3A) -> bool {
        self.inner.contains(p)
    }
    fn crossings(
        &self,
        ray: &Ray,
        range: Interval,
        out: &mut Crossings,
    ) -> Result<(), raycast_core::CrossingsError> {
        self.calls
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        self.inner.crossings(ray, range, out)
    }
}

/// A tree 64 levels deep (the extremes suite checks its answers under every preset): its
/// cost is linear, one crossing query per leaf the ray's line meets and none for the
/// others, so a closest hit costs as many leaf queries as a plain list would.
#[test]
fn a_deep_tree_asks_each_leaf_once() {
    let calls = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
    let leaf = |x: f32| -> Solid {
        Box::new(Counted {
            inner: Cuboid::new(v(x - 0.5, -0.5, -0.5), v(x + 0.5, 0.5, 0.5)).unwrap(),
            calls: calls.clone(),
        })
    };
    let mut node = leaf(0.0);
    for i in 1..64 {
        node = Box::new(Csg::union(node, leaf(i as f32)).unwrap());
    }
    let count = |ray: Ray| {
        calls.store(0, std::sync::atomic::Ordering::Relaxed);
        assert!(node.intersect(&ray, Interval::POSITIVE).is_some());
        calls.load(std::sync::atomic::Ordering::Relaxed)
    };
    assert_eq!(
        count(Ray::new(v(-10.0, 0.1, 0.2), Vec3A::X)),
        64,
        "along the row"
    );
    assert_eq!(
        count(Ray::new(v(17.0, 0.0, 5.0), -Vec3A::Z)),
        1,
        "across box 17"
    );
}
