//! Bounding spheres, k-DOPs and the guard wrapper: volumes hold their points, rays that
//! hit the shape pass the volume (also rays leaving exactly from the extreme points), rays
//! that miss the volume never reach the shape.

use glam::Vec3A;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use raycast_core::{Aabb, Accuracy, Hit, Intersect, Interval, Ray, SurfaceHit};
use raycast_mesh::bvolume::{BoundingSphere, Dop14, Dop26, Guarded, Kdop, Volume};

#[path = "support/chain.rs"]
mod chain;
use chain::SphereChain;
use std::cell::Cell;

fn config() -> Config {
    Config {
        cases: 256,
        rng_seed: RngSeed::Fixed(0x00B0_0D1E),
        failure_persistence: None,
        ..Config::default()
    }
}

/// A magnitude `10^uniform(lo, hi)` with a random sign.
fn magnitude(lo: f32, hi: f32) -> impl Strategy<Value = f32> {
    (lo..hi, any::<bool>()).prop_map(|(e, neg)| if neg { -(10f32.powf(e)) } else { 10f32.powf(e) })
}

/// A cloud of 1–40 points: a centre of any magnitude, a spread of any magnitude.
fn cloud() -> impl Strategy<Value = Vec<Vec3A>> {
    (
        prop::array::uniform3(magnitude(-8.0, 8.0)),
        magnitude(-8.0, 8.0),
        any::<u64>(),
        1usize..40,
    )
        .prop_map(|(c, spread, seed, n)| {
            let mut rng = raycast_testkit::Rng::new(seed);
            let mut unit = move || rng.range(-1.0, 1.0);
            let c = Vec3A::from_array(c);
            (0..n)
                .map(|_| c + spread.abs() * Vec3A::new(unit(), unit(), unit()))
                .collect()
        })
}

fn volumes(points: &[Vec3A]) -> Vec<(&'static str, Box<dyn Volume>)> {
    vec![
        (
            "sphere",
            Box::new(BoundingSphere::from_points(points).unwrap()),
        ),
        ("aabb", Box::new(Aabb::from_points(points.iter().copied()))),
        ("dop6", Box::new(Kdop::<3>::from_points(points).unwrap())),
        ("dop14", Box::new(Dop14::from_points(points).unwrap())),
        ("dop26", Box::new(Dop26::from_points(points).unwrap())),
    ]
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn volumes_contain_their_points(points in cloud()) {
        for (name, v) in volumes(&points) {
            for &p in &points {
                prop_assert!(v.contains(p), "{name} lost {p}");
                prop_assert!(v.bounds().contains(p), "{name}'s box lost {p}");
            }
        }
    }

    /// The sharpest case: a ray that starts exactly on an extreme point (on the volume's
    /// boundary) passes the volume at t = 0, whichever way it points. (A ray aimed *at* a
    /// point from afar would not do: `p − o` rounds, and the ray misses `p`.)
    #[test]
    fn rays_from_the_points_pass(points in cloud(), dir in prop::array::uniform3(magnitude(-8.0, 8.0))) {
        let dir = Vec3A::from_array(dir);
        for (name, v) in volumes(&points) {
            for &p in &points {
                for d in [dir, -dir] {
                    let ray = Ray::new(p, d);
                    let clip = v.clip(&ray, Interval::new(0.0, 1.0));
                    prop_assert!(clip.is_some_and(|c| c.contains(0.0)), "{name}: ray {ray:?} clipped to {clip:?}");
                }
            }
        }
    }

    /// Rays that hit the chain pass every volume around it, at the hit's t, and the guarded
    /// chain answers exactly as the bare chain does.
    #[test]
    fn hits_always_pass_the_volume(
        from in prop::array::uniform3(-10f32..10.0),
        to in prop::array::uniform3(-10f32..10.0),
        scale in magnitude(-6.0, 6.0),
        radius in 0.01f32..1.0,
        target in 0usize..12,
        origin in prop::array::uniform3(-30f32..30.0),
        dir_scale in magnitude(-6.0, 4.0),
    ) {
        let s = scale.abs();
        let (a, b) = (Vec3A::from_array(from) * s, Vec3A::from_array(to) * s);
        let chain = SphereChain::new(a, b, 12, radius * s);
        let o = Vec3A::from_array(origin) * s;
        // Aimed at a sphere's centre: always a hit.
        let ray = Ray::new(o, (a.lerp(b, target as f32 / 11.0) - o) * dir_scale.abs());
        let bare = chain.intersect(&ray, Interval::POSITIVE);
        prop_assert!(bare.is_some() || !ray.is_valid(), "{ray:?} missed");
        let pts = chain.hull_points();
        for (name, v) in volumes(&pts) {
            if let Some(h) = bare {
                let clip = v.clip(&ray, Interval::POSITIVE);
                prop_assert!(clip.is_some_and(|c| c.contains(h.t)), "{name} rejected a hit at {}: {clip:?}", h.t);
            }
        }
        let guarded = Guarded::new(Dop26::from_points(&pts).unwrap(), &chain);
        prop_assert_eq!(guarded.intersect(&ray, Interval::POSITIVE), bare);
        let sphere = Guarded::new(BoundingSphere::from_points(&pts).unwrap(), &chain);
        prop_assert_eq!(sphere.intersect_any(&ray, Interval::POSITIVE), bare.is_some());
    }
}

/// A shape that counts how often it is asked.
struct Counted<'a> {
    inner: &'a SphereChain,
    calls: Cell<usize>,
}

impl Intersect for Counted<'_> {
    fn bounds(&self) -> Aabb {
        self.inner.bounds()
    }
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        self.calls.set(self.calls.get() + 1);
        self.inner.intersect(ray, range)
    }
    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        self.inner.surface(ray, hit)
    }
}

#[test]
fn rays_that_miss_the_volume_never_test_the_shape() {
    let chain = SphereChain::new(
        Vec3A::new(-4.0, -3.0, -2.0),
        Vec3A::new(4.0, 3.0, 2.0),
        32,
        0.2,
    );
    let pts = chain.hull_points();
    let dop = Dop26::from_points(&pts).unwrap();
    let guarded = Guarded::new(
        dop,
        Counted {
            inner: &chain,
            calls: Cell::new(0),
        },
    );
    let (mut passed, mut hits) = (0, 0);
    for i in 0..400 {
        // Parallel rays along +x swept over a grid in y and z.
        let (y, z) = ((i % 20) as f32 * 0.5 - 5.0, (i / 20) as f32 * 0.5 - 5.0);
        let ray = Ray::new(Vec3A::new(-20.0, y, z), Vec3A::X);
        passed += usize::from(dop.clip(&ray, Interval::POSITIVE).is_some());
        hits += usize::from(guarded.intersect(&ray, Interval::POSITIVE).is_some());
    }
    assert_eq!(
        guarded.shape.calls.get(),
        passed,
        "the shape is asked exactly for the rays that pass"
    );
    assert!(
        passed < 300 && hits > 10 && passed >= hits,
        "passed {passed}, hits {hits}"
    );
}

#[test]
fn ritter_sphere_is_tight_on_simple_sets() {
    // The cube's corners: the optimum is the circumsphere, radius √3/2.
    let cube = Aabb::new(Vec3A::ZERO, Vec3A::ONE).corners();
    let s = BoundingSphere::from_points(&cube).unwrap();
    assert!(s.radius <= 3f32.sqrt() / 2.0 * (1.0 + 1e-6), "{s:?}");
    // A segment: the sphere on it as diameter.
    let s = BoundingSphere::from_points(&[
        Vec3A::new(-2.0, 0.0, 0.0),
        Vec3A::new(2.0, 0.0, 0.0),
        Vec3A::X,
    ])
    .unwrap();
    assert!(
        (s.radius - 2.0).abs() < 1e-6 && s.center.length() < 1e-6,
        "{s:?}"
    );
    // One point: radius zero (rounded up to at most one ulp).
    let s = BoundingSphere::from_points(&[Vec3A::splat(3.0)]).unwrap();
    assert!(s.radius <= f32::from_bits(1) && s.contains(Vec3A::splat(3.0)));
}

#[test]
fn k_dops_tighten_with_axes() {
    // A thin diagonal rod: the AABB is a fat cube, the 14-DOP cuts its corners.
    let rod: Vec<Vec3A> = (0..=10).map(|i| Vec3A::splat(i as f32 * 0.1)).collect();
    let (d6, d14) = (
        Kdop::<3>::from_points(&rod).unwrap(),
        Dop14::from_points(&rod).unwrap(),
    );
    let off_axis = Vec3A::new(0.9, 0.1, 0.1);
    assert!(d6.contains(off_axis) && !d14.contains(off_axis));
    let ray = Ray::new(Vec3A::new(0.9, 0.1, -5.0), Vec3A::Z);
    assert!(
        d6.clip(&ray, Interval::POSITIVE).is_some() && d14.clip(&ray, Interval::POSITIVE).is_none()
    );
}

#[test]
fn bad_input_misses_or_is_refused() {
    assert!(BoundingSphere::from_points(&[]).is_none());
    assert!(BoundingSphere::from_points(&[Vec3A::new(f32::NAN, 0.0, 0.0)]).is_none());
    assert!(Dop14::from_points(&[Vec3A::new(0.0, f32::INFINITY, 0.0)]).is_none());
    assert!(BoundingSphere::new(Vec3A::ZERO, -1.0).is_none());
    let s = BoundingSphere::new(Vec3A::ZERO, 1.0).unwrap();
    let d = Dop26::from_points(&[Vec3A::splat(-1.0), Vec3A::ONE]).unwrap();
    for ray in [
        Ray::new(Vec3A::ZERO, Vec3A::ZERO),
        Ray::new(Vec3A::NAN, Vec3A::X),
        Ray::new(Vec3A::ZERO, Vec3A::new(f32::INFINITY, 0.0, 0.0)),
    ] {
        assert!(
            s.clip(&ray, Interval::POSITIVE).is_none()
                && d.clip(&ray, Interval::POSITIVE).is_none()
        );
    }
    // Empty range; a range behind the volume.
    let ray = Ray::new(Vec3A::new(0.0, 0.0, -5.0), Vec3A::Z);
    assert!(s.clip(&ray, Interval::EMPTY).is_none() && d.clip(&ray, Interval::EMPTY).is_none());
    assert!(
        s.clip(&ray, Interval::new(7.0, 9.0)).is_none()
            && d.clip(&ray, Interval::new(7.0, 9.0)).is_none()
    );
    // Huge but finite coordinates do not overflow into a miss.
    let big = Ray::new(Vec3A::new(0.0, 0.0, -3e38), Vec3A::new(0.0, 0.0, 1e38));
    assert!(
        s.clip(&big, Interval::POSITIVE)
            .is_some_and(|c| c.contains(3.0))
    );
    assert!(
        d.clip(&big, Interval::POSITIVE)
            .is_some_and(|c| c.contains(3.0))
    );
}

#[test]
fn fast_tests_agree_on_clear_cases() {
    let pts = Aabb::new(Vec3A::splat(-1.0), Vec3A::ONE).corners();
    let s = BoundingSphere::from_points(&pts).unwrap();
    let d = Dop26::from_points(&pts).unwrap();
    let through = Ray::new(Vec3A::new(0.0, 0.0, -10.0), Vec3A::Z);
    let past = Ray::new(Vec3A::new(5.0, 5.0, -10.0), Vec3A::Z);
    for acc in [Accuracy::Fast, Accuracy::Robust, Accuracy::Exact] {
        let (s, d) = (s.with_accuracy(acc), d.with_accuracy(acc));
        let (cs, cd) = (
            s.clip(&through, Interval::POSITIVE).unwrap(),
            d.clip(&through, Interval::POSITIVE).unwrap(),
        );
        // Enters before z = -1 (t = 9) and leaves after z = 1 (t = 11).
        assert!(
            cs.min <= 9.0 && cs.max >= 11.0 && cd.min <= 9.0 && cd.max >= 11.0,
            "{acc:?}: {cs:?} {cd:?}"
        );
        assert!(
            s.clip(&past, Interval::POSITIVE).is_none()
                && d.clip(&past, Interval::POSITIVE).is_none()
        );
        let bad = Ray::new(Vec3A::NAN, Vec3A::X);
        assert!(
            s.clip(&bad, Interval::POSITIVE).is_none()
                && d.clip(&bad, Interval::POSITIVE).is_none()
        );
    }
}
