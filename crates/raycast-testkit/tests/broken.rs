//! The suite tested: a correct sphere and plane pass every check; each deliberately broken
//! variant is caught by the check meant for it.

use raycast_core::glam::{DVec3, Quat, Vec2, Vec3A};
use raycast_core::{
    Aabb, Crossing, Crossings, CrossingsError, Hit, Intersect, Interval, NO_PRIM, Ray, SurfaceHit,
    gamma,
};
use raycast_testkit::params::{SphereParams, unit_from_uv};
use raycast_testkit::{
    Check, Config, Conformance, ErrorCeiling, Replay, Waiver, check_conformance, replay,
};

/// What is wrong with a [`Ball`].
#[derive(Clone, Copy, Debug, PartialEq)]
enum Fault {
    None,
    /// `t × (1 + 1e-4)`.
    ScaleT,
    /// The normal left unnormalised (`p − c`, radius 2).
    Unnormalised,
    /// The normal flipped inward.
    Flipped,
    /// The normal turned by 0.02 rad (twenty times the normals tolerance) about a fixed axis.
    Tilted,
    /// The upper end of the interval ignored.
    OutsideInterval,
    /// One hit in a thousand dropped (by a hash of the ray, so reproducible).
    DropRare,
    /// The near root biased later by `1e-6` of the distance: a ray leaving the surface
    /// finds it again just in front of its origin.
    SelfHit,
    /// Bounds that stop at the equator.
    ShortBounds,
    /// The point put 1 % of the radius off the sphere, with `p_error` = 3 % of the radius
    /// stated to cover it (so the on-surface test has nothing left to object to).
    Inflated,
    /// The interval test written `!(t < min || t > max)`, which a NaN `t` passes.
    NanPasses,
    /// `intersect_any` that forgets the interval (any real root counts).
    AnyIgnoresRange,
    /// Both crossings flagged as entering.
    BothEntering,
    /// Only the near root is ever reported: a ray from inside never leaves.
    NearRootOnly,
    /// A miss whenever the last bit of the origin's x is set: an answer that flips with the
    /// rounding of the ray, as a transform's rounding shows.
    Unstable,
}

/// A sphere solved like `raycast-shapes` does (Ray Tracing Gems ch. 7 discriminant, stable
/// quadratic, hit point re-projected onto the sphere), with an optional fault.
#[derive(Clone, Copy, Debug)]
struct Ball {
    c: Vec3A,
    r: f32,
    fault: Fault,
}

impl Ball {
    fn new(c: Vec3A, r: f32) -> Self {
        Self {
            c,
            r,
            fault: Fault::None,
        }
    }

    fn broken(fault: Fault) -> Self {
        Self {
            c: Vec3A::new(0.5, -1.0, 2.0),
            r: 2.0,
            fault,
        }
    }
}

fn ray_hash(ray: &Ray) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for v in ray.origin.to_array().into_iter().chain(ray.dir.to_array()) {
        h = (h ^ u64::from(v.to_bits())).wrapping_mul(0x0100_0000_01b3);
    }
    h ^ (h >> 29)
}

impl Ball {
    /// Both roots `t0 ≤ t1`, or none (also for invalid rays and empty intervals).
    fn roots(&self, ray: &Ray, range: Interval) -> Vec<f32> {
        if self.fault != Fault::NanPasses && (!ray.is_valid() || range.is_empty()) {
            return Vec::new();
        }
        let f = ray.origin - self.c;
        let a = ray.dir.length_squared();
        let b = -f.dot(ray.dir);
        let l = f + (b / a) * ray.dir;
        let disc = a * (self.r * self.r - l.length_squared());
        if self.fault == Fault::NanPasses {
            if disc < 0.0 {
                return Vec::new();
            }
        } else if !(disc >= 0.0) {
            return Vec::new();
        }
        let c = f.length_squared() - self.r * self.r;
        let q = b + disc.sqrt().copysign(b);
        let (mut t0, t1) = if c / q <= q / a {
            (c / q, q / a)
        } else {
            (q / a, c / q)
        };
        if self.fault == Fault::SelfHit {
            t0 += 1e-6 * f.length() / a.sqrt();
        }
        vec![t0, t1]
    }
}

impl Intersect for Ball {
    fn bounds(&self) -> Aabb {
        let b = Aabb::new(self.c - self.r, self.c + self.r);
        if self.fault == Fault::ShortBounds {
            Aabb::new(b.min, Vec3A::new(b.max.x, b.max.y, self.c.z))
        } else {
            b
        }
    }

    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        if self.fault == Fault::DropRare && ray_hash(ray).is_multiple_of(1000) {
            return None;
        }
        if self.fault == Fault::Unstable && ray.origin.x.to_bits() & 1 == 1 {
            return None;
        }
        let keep = |t: f32| match self.fault {
            Fault::OutsideInterval => t >= range.min,
            Fault::NanPasses => !(t < range.min || t > range.max),
            _ => range.contains(t),
        };
        let roots = self.roots(ray, range);
        let n = if self.fault == Fault::NearRootOnly {
            1
        } else {
            2
        };
        let t = roots.into_iter().take(n).find(|t| keep(*t))?;
        Some(Hit::at(if self.fault == Fault::ScaleT {
            t * (1.0 + 1e-4)
        } else {
            t
        }))
    }

    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        let d = ray.at(hit.t) - self.c;
        let d = d * (self.r / d.length());
        let n = match self.fault {
            Fault::Unnormalised => d,
            Fault::Flipped => -d / self.r,
            Fault::Tilted => {
                let u = d / self.r;
                let axis = u
                    .cross(Vec3A::new(0.6, 0.0, 0.8))
                    .normalize_or(u.any_orthonormal_vector());
                Quat::from_axis_angle(axis.into(), 0.02) * u
            }
            _ => d / self.r,
        };
        let (p, p_error) = if self.fault == Fault::Inflated {
            (self.c + d * 1.01, Vec3A::splat(0.03 * self.r))
        } else {
            let p = self.c + d;
            (p, gamma(5) * d.abs() + gamma(1) * p.abs())
        };
        SurfaceHit {
            t: hit.t,
            p,
            p_error,
            normal: n,
            shading_normal: n,
            uv: Vec2::ZERO,
            prim: NO_PRIM,
            part: 0,
        }
    }

    fn is_closed(&self) -> bool {
        true
    }

    fn contains(&self, p: Vec3A) -> bool {
        (p - self.c).length_squared() <= self.r * self.r
    }

    /// Both roots, the near one entering: alternation by construction, where the default
    /// (classifying by the sign of `d·n`) can call both ends of a grazing chord "leaving".
    fn intersect_any(&self, ray: &Ray, range: Interval) -> bool {
        if self.fault == Fault::AnyIgnoresRange {
            !self.roots(ray, Interval::ALL).is_empty()
        } else {
            self.intersect(ray, range).is_some()
        }
    }

    fn crossings(
        &self,
        ray: &Ray,
        range: Interval,
        out: &mut Crossings,
    ) -> Result<(), CrossingsError> {
        let flags = if self.fault == Fault::BothEntering {
            [true, true]
        } else {
            [true, false]
        };
        for (t, entering) in self.roots(ray, range).into_iter().zip(flags) {
            if range.contains(t) {
                out.push(Crossing {
                    hit: Hit::at(t),
                    entering,
                });
            }
        }
        Ok(())
    }
}

impl Conformance for Ball {
    type Shape = Self;
    fn shape(&self) -> &Self {
        self
    }
    fn implicit(&self, p: DVec3) -> f64 {
        SphereParams {
            center: self.c,
            radius: self.r,
        }
        .implicit(p)
    }
    fn gradient(&self, p: DVec3) -> DVec3 {
        SphereParams {
            center: self.c,
            radius: self.r,
        }
        .gradient(p)
    }
    fn sample_surface(&self, uv: Vec2) -> Vec3A {
        (self.c.as_dvec3() + f64::from(self.r) * unit_from_uv(uv)).as_vec3a()
    }
}

/// The plane through `point` with unit normal `n`, an open unbounded surface.
#[derive(Clone, Copy, Debug)]
struct Flat {
    point: Vec3A,
    n: Vec3A,
}

impl Intersect for Flat {
    fn bounds(&self) -> Aabb {
        Aabb::INFINITE
    }
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        if !ray.is_valid() {
            return None;
        }
        let t = self.n.dot(self.point - ray.origin) / self.n.dot(ray.dir);
        (t.is_finite() && range.contains(t)).then(|| Hit::at(t))
    }
    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        let p0 = ray.at(hit.t);
        let p = p0 - self.n * self.n.dot(p0 - self.point);
        SurfaceHit {
            t: hit.t,
            p,
            p_error: gamma(7) * (p.abs() + self.point.abs()),
            normal: self.n,
            shading_normal: self.n,
            uv: Vec2::ZERO,
            prim: NO_PRIM,
            part: 0,
        }
    }
}

impl Conformance for Flat {
    type Shape = Self;
    fn shape(&self) -> &Self {
        self
    }
    fn implicit(&self, p: DVec3) -> f64 {
        self.n.as_dvec3().dot(p - self.point.as_dvec3())
    }
    fn gradient(&self, _p: DVec3) -> DVec3 {
        self.n.as_dvec3()
    }
    fn sample_surface(&self, uv: Vec2) -> Vec3A {
        let t = self.n.any_orthonormal_vector();
        let b = self.n.cross(t);
        self.point + (uv.x - 0.5) * 4.0 * t + (uv.y - 0.5) * 4.0 * b
    }
}

fn assert_passes<C: Conformance>(c: &C) {
    let summary = check_conformance(c, &Config::default()).unwrap();
    // The checks must have exercised hits, or passing would mean nothing.
    let thin = summary.thin(1.0 / 8.0);
    assert!(
        thin.is_empty(),
        "checks with few hits (check, cases, hits): {thin:?}"
    );
}

#[test]
fn correct_spheres_pass_every_check() {
    assert_passes(&Ball::broken(Fault::None));
    assert_passes(&Ball::new(Vec3A::new(1.0, 0.0, 0.0), 1e-3));
    assert_passes(&Ball::new(Vec3A::new(-3e4, 1e4, 2e4), 1e2));
}

#[test]
fn a_correct_plane_passes_every_check() {
    assert_passes(&Flat {
        point: Vec3A::new(1.0, 2.0, -3.0),
        n: Vec3A::new(0.3, -0.4, 0.5).normalize(),
    });
    assert_passes(&Flat {
        point: Vec3A::new(0.0, 0.0, 1e4),
        n: Vec3A::Z,
    });
}

/// An axis-aligned box as a user would write it (the slab method in f32, the hit snapped
/// onto its face and clamped into it), with the gradient of the face that attains the `max`.
/// `inset` keeps hit points a few ulps off the edges (the crease-safe recipe of the
/// conformance docs); without it a ray spawned into the box from an edge starts on the
/// adjacent face's plane and may enter the box there at `t = 0`.
#[derive(Clone, Copy, Debug)]
struct UserBox {
    min: Vec3A,
    max: Vec3A,
    inset: bool,
}

impl UserBox {
    /// Entry and exit `(t, axis)` of the line.
    fn slabs(&self, ray: &Ray) -> Option<((f32, usize), (f32, usize))> {
        let (mut t0, mut a0, mut t1, mut a1) = (f32::NEG_INFINITY, 0, f32::INFINITY, 0);
        for i in 0..3 {
            let (o, d) = (ray.origin[i], ray.dir[i]);
            if d == 0.0 {
                if o < self.min[i] || o > self.max[i] {
                    return None;
                }
                continue;
            }
            let (a, b) = ((self.min[i] - o) / d, (self.max[i] - o) / d);
            let (near, far) = if d > 0.0 { (a, b) } else { (b, a) };
            if near > t0 {
                (t0, a0) = (near, i);
            }
            if far < t1 {
                (t1, a1) = (far, i);
            }
        }
        (t0 <= t1).then_some(((t0, a0), (t1, a1)))
    }
}

impl Intersect for UserBox {
    fn bounds(&self) -> Aabb {
        Aabb::new(self.min, self.max)
    }
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        if !ray.is_valid() || range.is_empty() {
            return None;
        }
        let ((t0, a0), (t1, a1)) = self.slabs(ray)?;
        [(t0, a0), (t1, a1)]
            .into_iter()
            .find(|(t, _)| range.contains(*t))
            .map(|(t, a)| {
                let mut h = Hit::at(t);
                h.data.tag = a as u32;
                h
            })
    }
    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        let axis = hit.data.tag as usize;
        let q = ray.at(hit.t);
        // Snap to the nearer plane of the hit axis, clamp into the face.
        let mut p = q.clamp(self.min, self.max);
        let to_max = (q[axis] - self.max[axis]).abs() < (q[axis] - self.min[axis]).abs();
        p[axis] = if to_max {
            self.max[axis]
        } else {
            self.min[axis]
        };
        let mut normal = Vec3A::ZERO;
        normal[axis] = if to_max { 1.0 } else { -1.0 };
        // The slab t has one rounding, o + t·d two more: γ(4) of the magnitudes involved.
        let mut p_error = gamma(4) * (ray.origin.abs() + (hit.t * ray.dir).abs() + p.abs());
        if self.inset {
            for u in [(axis + 1) % 3, (axis + 2) % 3] {
                let m = 4.0 * f32::EPSILON * self.min[u].abs().max(self.max[u].abs());
                let v = p[u].clamp(self.min[u] + m, self.max[u] - m);
                p_error[u] += (v - p[u]).abs() * (1.0 + gamma(1));
                p[u] = v;
            }
        }
        SurfaceHit {
            t: hit.t,
            p,
            p_error,
            normal,
            shading_normal: normal,
            uv: Vec2::ZERO,
            prim: NO_PRIM,
            part: 0,
        }
    }
    fn is_closed(&self) -> bool {
        true
    }
    fn contains(&self, p: Vec3A) -> bool {
        self.bounds().contains(p)
    }
    fn crossings(
        &self,
        ray: &Ray,
        range: Interval,
        out: &mut Crossings,
    ) -> Result<(), CrossingsError> {
        if !ray.is_valid() || range.is_empty() {
            return Ok(());
        }
        if let Some(((t0, a0), (t1, a1))) = self.slabs(ray) {
            for (i, (t, a)) in [(t0, a0), (t1, a1)].into_iter().enumerate() {
                if range.contains(t) {
                    let mut hit = Hit::at(t);
                    hit.data.tag = a as u32;
                    out.push(Crossing {
                        hit,
                        entering: i == 0,
                    });
                }
            }
        }
        Ok(())
    }
}

impl Conformance for UserBox {
    type Shape = Self;
    fn shape(&self) -> &Self {
        self
    }
    fn implicit(&self, p: DVec3) -> f64 {
        let (lo, hi) = (self.min.as_dvec3(), self.max.as_dvec3());
        (lo - p).max(p - hi).max_element()
    }
    fn gradient(&self, p: DVec3) -> DVec3 {
        let (lo, hi) = (self.min.as_dvec3(), self.max.as_dvec3());
        let d = (lo - p).max(p - hi);
        let axis = if d.x >= d.y && d.x >= d.z {
            0
        } else if d.y >= d.z {
            1
        } else {
            2
        };
        let mut g = DVec3::ZERO;
        g[axis] = if p[axis] - hi[axis] >= lo[axis] - p[axis] {
            1.0
        } else {
            -1.0
        };
        g
    }
    fn sample_surface(&self, uv: Vec2) -> Vec3A {
        // Faces by uv.x in sixths; the samples include the edges and corners (uv on 0 or 1).
        let face = ((uv.x * 6.0) as usize).min(5);
        let s = (uv.x * 6.0).fract();
        let (axis, is_max) = (face / 2, face % 2 == 1);
        let mut p = self.min + (self.max - self.min) * Vec3A::new(s, uv.y, s);
        p[axis] = if is_max {
            self.max[axis]
        } else {
            self.min[axis]
        };
        // Every fourth sample on an edge of the face.
        if (uv.y * 4.0) as u32 == 0 {
            let u = (axis + 1) % 3;
            p[u] = self.min[u];
        }
        p
    }
}

/// The user's box of the report: a hit exactly on an edge or corner, spawned inward, may
/// leave through the adjacent face at t ≈ 0, and the suite accepts it.
#[test]
fn a_users_box_passes_self_hit() {
    let b = UserBox {
        min: Vec3A::new(-1.0, -0.5, -2.0),
        max: Vec3A::new(2.0, 0.5, 1.0),
        inset: true,
    };
    // This simple f32 box is not exact enough for two other checks, which is not what the
    // test is about: its f32 slab bounds coincide when a ray grazes a corner (`inside`
    // finds no exit after the entry), and its rounding differs from the f64 world ray's
    // under a transform (`transform`). The built-in `Cuboid` passes them.
    let summary = check_conformance(
        &b,
        &Config::default().skipping(&[Check::Inside, Check::Transform]),
    )
    .unwrap();
    assert!(summary.hits(Check::SelfHit) * 8 >= 256, "{summary:?}");
}

/// The same box with its points left exactly on the edges: a ray spawned into it from an
/// edge, along the adjacent face's plane, enters through that face at `t = 0`.
#[test]
fn a_box_without_the_inset_is_caught_by_self_hit() {
    let b = UserBox {
        min: Vec3A::new(-1.0, -0.5, -2.0),
        max: Vec3A::new(2.0, 0.5, 1.0),
        inset: false,
    };
    let failures = check_conformance(
        &b,
        &Config::default().skipping(&[Check::Inside, Check::Transform]),
    )
    .expect_err("a box that spawns onto the adjacent face passed");
    assert!(failures.caught(Check::SelfHit), "{failures}");
    let f = failures
        .0
        .iter()
        .find(|f| f.check == Check::SelfHit)
        .unwrap();
    assert!(
        f.message.contains("on another face") && f.message.contains("entering"),
        "{f}"
    );
}

fn caught(fault: Fault, check: Check) {
    let failures = check_conformance(&Ball::broken(fault), &Config::default())
        .expect_err("a broken shape passed");
    assert!(
        failures.caught(check),
        "{fault:?} not caught by {check:?}; got:\n{failures}"
    );
    // The report names the seed that replays it and gives the case as exact bits.
    let f = failures.0.iter().find(|f| f.check == check).unwrap();
    assert!(
        f.to_string().contains("PROPTEST_RNG_SEED=") && f.case.contains("(0x"),
        "{f}"
    );
}

#[test]
fn scaled_t_is_caught() {
    caught(Fault::ScaleT, Check::OnSurface);
}

#[test]
fn unnormalised_normal_is_caught() {
    caught(Fault::Unnormalised, Check::Normals);
}

#[test]
fn flipped_normal_is_caught() {
    caught(Fault::Flipped, Check::Normals);
    // And called what it is.
    let failures = check_conformance(&Ball::broken(Fault::Flipped), &Config::default())
        .expect_err("a flipped normal passed");
    let f = failures.of(Check::Normals).unwrap();
    assert!(f.message.contains("is flipped: "), "{f}");
}

/// A normal that is wrong everywhere in the error box is caught in world space too, where
/// `transform` also accepts a normal that fits at the local hit behind the world one.
#[test]
fn a_tilted_normal_is_caught_in_local_and_world_space() {
    caught(Fault::Tilted, Check::Normals);
    caught(Fault::Tilted, Check::Transform);
    caught(Fault::Flipped, Check::Transform);
}

#[test]
fn hit_outside_the_interval_is_caught() {
    caught(Fault::OutsideInterval, Check::Interval);
}

#[test]
fn one_hit_in_a_thousand_dropped_is_caught() {
    // Under several seeds: the default case count must make this reliable, not lucky.
    for seed in [0x5eed_0005, 1, 2, 3] {
        let failures = check_conformance(
            &Ball::broken(Fault::DropRare),
            &Config::default().with_seed(seed),
        )
        .expect_err("a shape dropping hits passed");
        assert!(
            failures.caught(Check::ClosestHit),
            "seed {seed}: {failures}"
        );
    }
}

#[test]
fn self_hit_after_offset_is_caught() {
    caught(Fault::SelfHit, Check::SelfHit);
}

#[test]
fn short_bounds_are_caught() {
    caught(Fault::ShortBounds, Check::Bounds);
}

#[test]
fn an_over_stated_error_bound_is_caught() {
    // Exact roots, the point 1 % of the radius off the sphere and a bound of 3 % to cover
    // it: only the ceiling on stated error can object.
    caught(Fault::Inflated, Check::OnSurface);
    let failures = check_conformance(&Ball::broken(Fault::Inflated), &Config::default())
        .expect_err("an over-stated bound passed");
    let f = failures
        .0
        .iter()
        .find(|f| f.check == Check::OnSurface)
        .unwrap();
    assert!(f.message.contains("ceiling"), "{f}");
}

#[test]
fn a_nan_passing_interval_test_is_caught() {
    caught(Fault::NanPasses, Check::InvalidRays);
}

#[test]
fn an_any_hit_that_ignores_the_interval_is_caught() {
    caught(Fault::AnyIgnoresRange, Check::AnyHit);
}

#[test]
fn crossings_that_do_not_alternate_are_caught() {
    caught(Fault::BothEntering, Check::Crossings);
}

#[test]
fn a_solid_that_rays_from_inside_never_leave_is_caught() {
    caught(Fault::NearRootOnly, Check::Inside);
}

#[test]
fn an_answer_that_flips_with_the_rounding_of_the_ray_is_caught() {
    caught(Fault::Unstable, Check::ClosestHit);
    // `transform` accepts what some local ray nudged by the transform's rounding answers,
    // and the nudge flips the same last bit half the time: it catches this fault at about
    // half of the run seeds (6 of the 12 fixed ones here).
    let by_transform = (0..12u64)
        .filter(|&s| {
            check_conformance(
                &Ball::broken(Fault::Unstable),
                &Config::default().with_fixed_run_seed(s),
            )
            .expect_err("an unstable answer passed")
            .caught(Check::Transform)
        })
        .count();
    assert!(
        by_transform >= 3,
        "transform caught it at {by_transform} of 12 run seeds"
    );
}

#[test]
fn the_error_ceiling_holds_the_correct_shapes() {
    // The correct ball states at most a few γ(1) of |o| + |p| + size: the ceiling's factor 4·γ(16)
    // leaves it room, and a ceiling a hundred times tighter than that catches it.
    let tight = ErrorCeiling { k: 0.04, n: 16 };
    let failures = check_conformance(
        &Ball::broken(Fault::None),
        &Config::default().with_error_ceiling(Some(tight)),
    )
    .expect_err("a ceiling below the honest bound passed");
    assert!(failures.caught(Check::OnSurface), "{failures}");
}

// ---------------------------------------------------------------------------------------
// The kept part

/// The upper half (`z ≥` the centre's) of a [`Ball`]: an open partial shape, bounded by the
/// whole ball's box (conservative bounds, so the bounds check has nothing to say). With
/// `forgets_cut` it reports the lower half's hits too.
#[derive(Clone, Copy, Debug)]
struct HalfBall {
    ball: Ball,
    forgets_cut: bool,
}

impl HalfBall {
    fn new(forgets_cut: bool) -> Self {
        Self {
            ball: Ball::broken(Fault::None),
            forgets_cut,
        }
    }

    fn keeps(&self, p: DVec3) -> bool {
        self.forgets_cut || p.z >= f64::from(self.ball.c.z)
    }
}

impl Intersect for HalfBall {
    fn bounds(&self) -> Aabb {
        self.ball.bounds()
    }
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
        self.ball
            .roots(ray, range)
            .into_iter()
            .find(|&t| range.contains(t) && self.keeps(o + f64::from(t) * d))
            .map(Hit::at)
    }
    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        self.ball.surface(ray, hit)
    }
}

impl Conformance for HalfBall {
    type Shape = Self;
    fn shape(&self) -> &Self {
        self
    }
    fn implicit(&self, p: DVec3) -> f64 {
        self.ball.implicit(p)
    }
    fn gradient(&self, p: DVec3) -> DVec3 {
        self.ball.gradient(p)
    }
    fn keeps(&self, p: DVec3) -> bool {
        p.z >= f64::from(self.ball.c.z)
    }
    fn sample_surface(&self, uv: Vec2) -> Vec3A {
        let u = unit_from_uv(uv);
        let up = DVec3::new(u.x, u.y, u.z.abs());
        (self.ball.c.as_dvec3() + f64::from(self.ball.r) * up).as_vec3a()
    }
}

#[test]
fn a_correct_half_ball_passes_and_reports_its_skipped_checks() {
    let summary = check_conformance(&HalfBall::new(false), &Config::default()).unwrap();
    let thin = summary.thin(1.0 / 8.0);
    assert!(thin.is_empty(), "{thin:?}");
    assert!(summary.hits(Check::Kept) > 0, "{summary}");
    // Open: `inside` and the closed-shape part of `crossings` are skipped, with the reason.
    assert!(!summary.ran(Check::Inside), "{summary}");
    let text = summary.to_string();
    for check in ["inside: skipped: ", "crossings: skipped in part"] {
        assert!(
            text.contains(check) && text.contains("is_closed() is false"),
            "{text}"
        );
    }
}

/// The half ball that forgets its cut: its hits in the lower half lie on the sphere (the
/// on-surface, normals and bounds checks pass them), but not in the kept part, and before
/// the first kept crossing.
#[test]
fn a_half_ball_that_forgets_its_cut_is_caught() {
    let failures = check_conformance(&HalfBall::new(true), &Config::default())
        .expect_err("a half ball reporting the cut-away half passed");
    assert!(failures.caught(Check::Kept), "{failures}");
    assert!(failures.caught(Check::ClosestHit), "{failures}");
    let closest = failures.of(Check::ClosestHit).unwrap();
    assert!(
        closest
            .message
            .contains("before the first crossing of the kept surface"),
        "{closest}"
    );
    // Only these two: every other check passes it.
    assert_eq!(failures.0.len(), 2, "{failures}");
    // The shape and the notes on the case are printed once for the whole report.
    let text = failures.to_string();
    assert_eq!(text.matches("shape: ").count(), 1, "{text}");
    assert_eq!(text.matches("is a random unit vector").count(), 1, "{text}");
    assert_eq!(text.matches("PROPTEST_RNG_SEED=").count(), 1, "{text}");
}

// ---------------------------------------------------------------------------------------
// A closed solid that says it is open

/// The capsule of the points within `r` of the segment `a`–`b`, solved in f64 as the union
/// of two balls and a finite cylinder (convex, so its chord is the hull of their chords).
/// With `says_closed` false it forgets `is_closed()` (the trait's default `false`).
#[derive(Clone, Copy, Debug)]
struct Capsule {
    a: Vec3A,
    b: Vec3A,
    r: f32,
    says_closed: bool,
}

impl Capsule {
    fn new(says_closed: bool) -> Self {
        Self {
            a: Vec3A::new(-1.0, 0.5, 0.25),
            b: Vec3A::new(1.5, -0.5, 1.0),
            r: 0.75,
            says_closed,
        }
    }

    /// The point of the segment closest to `p`.
    fn axis_point(&self, p: DVec3) -> DVec3 {
        let (a, b) = (self.a.as_dvec3(), self.b.as_dvec3());
        let s = ((p - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
        a + s * (b - a)
    }

    fn sdf(&self, p: DVec3) -> f64 {
        (p - self.axis_point(p)).length() - f64::from(self.r)
    }

    /// The chord `[t0, t1]` of the line through the capsule, or `None`.
    fn chord(&self, ray: &Ray) -> Option<(f64, f64)> {
        if !ray.is_valid() {
            return None;
        }
        let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
        let r = f64::from(self.r);
        // The chord of a line `f + t·e` (perpendicular parts) through the circle or ball
        // of radius r about the origin: closest approach, then the half chord.
        let disc = |f: DVec3, e: DVec3| -> Option<(f64, f64)> {
            let a = e.length_squared();
            if !(a > 0.0) {
                return (f.length() <= r).then_some((f64::NEG_INFINITY, f64::INFINITY));
            }
            let tc = -f.dot(e) / a;
            let l = (f + tc * e).length();
            (l <= r).then(|| {
                let h = ((r - l) * (r + l)).sqrt() / a.sqrt();
                (tc - h, tc + h)
            })
        };
        let (a, b) = (self.a.as_dvec3(), self.b.as_dvec3());
        let u = (b - a).normalize();
        let len = (b - a).length();
        let mut hull: Option<(f64, f64)> = None;
        let mut add = |c: Option<(f64, f64)>| {
            if let Some((t0, t1)) = c {
                hull = Some(hull.map_or((t0, t1), |(h0, h1)| (h0.min(t0), h1.max(t1))));
            }
        };
        add(disc(o - a, d));
        add(disc(o - b, d));
        // The finite cylinder: the infinite one's chord within the slab 0 ≤ s ≤ len.
        let (f, du) = (o - a, d.dot(u));
        let side = disc(f - f.dot(u) * u, d - du * u);
        let slab = if du == 0.0 {
            (0.0..=len)
                .contains(&f.dot(u))
                .then_some((f64::NEG_INFINITY, f64::INFINITY))
        } else {
            let (s0, s1) = (-f.dot(u) / du, (len - f.dot(u)) / du);
            Some((s0.min(s1), s0.max(s1)))
        };
        if let (Some((c0, c1)), Some((s0, s1))) = (side, slab) {
            let (t0, t1) = (c0.max(s0), c1.min(s1));
            add((t0 <= t1).then_some((t0, t1)));
        }
        hull.filter(|(t0, t1)| t0.is_finite() && t1.is_finite())
    }

    /// The chord's ends as f32 `t`, each with whether it enters.
    fn ends(&self, ray: &Ray, range: Interval) -> Vec<(f32, bool)> {
        if range.is_empty() {
            return Vec::new();
        }
        self.chord(ray).map_or(Vec::new(), |(t0, t1)| {
            [(t0 as f32, true), (t1 as f32, false)]
                .into_iter()
                .filter(|(t, _)| range.contains(*t))
                .collect()
        })
    }
}

impl Intersect for Capsule {
    fn bounds(&self) -> Aabb {
        Aabb::new(self.a.min(self.b) - self.r, self.a.max(self.b) + self.r)
    }
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        self.ends(ray, range).first().map(|&(t, _)| Hit::at(t))
    }
    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        // Back onto the surface from the nearest axis point, in f64: what is left is the
        // rounding to f32.
        let q = ray.origin.as_dvec3() + f64::from(hit.t) * ray.dir.as_dvec3();
        let c = self.axis_point(q);
        let n = (q - c).normalize();
        let p = (c + f64::from(self.r) * n).as_vec3a();
        let normal = n.as_vec3a();
        SurfaceHit {
            t: hit.t,
            p,
            p_error: gamma(2) * (p.abs() + Vec3A::splat(self.r)),
            normal,
            shading_normal: normal,
            uv: Vec2::ZERO,
            prim: NO_PRIM,
            part: 0,
        }
    }
    fn is_closed(&self) -> bool {
        self.says_closed
    }
    fn contains(&self, p: Vec3A) -> bool {
        self.sdf(p.as_dvec3()) <= 0.0
    }
    fn crossings(
        &self,
        ray: &Ray,
        range: Interval,
        out: &mut Crossings,
    ) -> Result<(), CrossingsError> {
        for (t, entering) in self.ends(ray, range) {
            out.push(Crossing {
                hit: Hit::at(t),
                entering,
            });
        }
        Ok(())
    }
}

impl Conformance for Capsule {
    type Shape = Self;
    fn shape(&self) -> &Self {
        self
    }
    fn implicit(&self, p: DVec3) -> f64 {
        self.sdf(p)
    }
    fn gradient(&self, p: DVec3) -> DVec3 {
        (p - self.axis_point(p)).normalize()
    }
    fn sample_surface(&self, uv: Vec2) -> Vec3A {
        // A point of the segment, then out along a direction to the surface.
        let (a, b) = (self.a.as_dvec3(), self.b.as_dvec3());
        let from = a + (b - a) * (1.4 * f64::from(uv.x) - 0.2).clamp(0.0, 1.0);
        let dir = unit_from_uv(Vec2::new(uv.y, uv.x));
        let (mut lo, mut hi) = (0.0, 4.0 * f64::from(self.r));
        for _ in 0..60 {
            let m = 0.5 * (lo + hi);
            if self.sdf(from + m * dir) < 0.0 {
                lo = m;
            } else {
                hi = m;
            }
        }
        (from + lo * dir).as_vec3a()
    }
}

#[test]
fn a_correct_capsule_passes_every_check() {
    let summary = check_conformance(&Capsule::new(true), &Config::default()).unwrap();
    let thin = summary.thin(1.0 / 8.0);
    assert!(thin.is_empty(), "{thin:?}");
    assert!(summary.skipped.is_empty(), "{summary}");
}

/// The same capsule without `is_closed()`: `inside` would be skipped silently; the suite
/// sees a closed solid in its implicit function and rejects the claim instead.
#[test]
fn a_closed_capsule_that_forgets_is_closed_is_caught() {
    let failures = check_conformance(&Capsule::new(false), &Config::default())
        .expect_err("a closed solid saying it is open passed");
    assert!(failures.caught(Check::Inside), "{failures}");
    assert_eq!(failures.0.len(), 1, "{failures}");
    let f = failures.of(Check::Inside).unwrap();
    assert!(f.message.contains("is_closed() is false"), "{f}");
}

// ---------------------------------------------------------------------------------------
// The crease waiver

/// A ball described as a composite with creases everywhere (`near_crease` true) or nowhere.
#[derive(Debug)]
struct Creased {
    ball: Ball,
    creases: bool,
}

impl Conformance for Creased {
    type Shape = Ball;
    fn shape(&self) -> &Ball {
        &self.ball
    }
    fn implicit(&self, p: DVec3) -> f64 {
        self.ball.implicit(p)
    }
    fn gradient(&self, p: DVec3) -> DVec3 {
        self.ball.gradient(p)
    }
    fn sample_surface(&self, uv: Vec2) -> Vec3A {
        self.ball.sample_surface(uv)
    }
    fn near_crease(&self, _p: DVec3, _reach: f64) -> bool {
        self.creases
    }
}

/// A flipped normal sends every spawned origin behind the surface. `Waiver::Crease` excuses
/// such a case only next to a crease, and only up to its limit: it cannot hide the fault.
#[test]
fn the_crease_waiver_cannot_hide_a_wrong_side_offset() {
    let config = Config::default()
        .only(&[Check::SelfHit])
        .waiving(&[Waiver::Crease]);
    for creases in [false, true] {
        let shape = Creased {
            ball: Ball::broken(Fault::Flipped),
            creases,
        };
        let failures = check_conformance(&shape, &config).expect_err("a wrong-side offset passed");
        let f = failures.of(Check::SelfHit).unwrap();
        let why = if creases {
            "Waiver::Crease excused"
        } else {
            "behind the surface"
        };
        assert!(f.message.contains(why), "creases {creases}: {f}");
    }
    // The correct ball near "creases" everywhere needs no waiver: it excuses nothing.
    let shape = Creased {
        ball: Ball::broken(Fault::None),
        creases: true,
    };
    let summary = check_conformance(&shape, &config).unwrap();
    assert_eq!(summary.waived(Waiver::Crease), 0, "{summary}");
    assert!(summary.to_string().contains("Waiver::Crease"), "{summary}");
}

// ---------------------------------------------------------------------------------------
// In-plane rays under a transform

/// What [`TwinBoxes`] answers for a ray in the plane of their top faces whose origin's x is
/// one ulp off −1 (as the transform's rounding leaves it; the local rays the check nudges by
/// that rounding move further, so none of them answers the same).
#[derive(Clone, Copy, Debug, PartialEq)]
enum InPlane {
    /// The right answer.
    None,
    /// A point on the first box's top face, halfway along it: as right as the side face (the
    /// ray meets the face along a segment).
    AlongFace,
    /// A point on the second box's top face, across the gap: wrong.
    AcrossGap,
}

/// `[0, 1]³` and `[2, 3] × [0, 1]²`, a union of two user boxes whose top faces share the
/// plane z = 1, with an optional fault for rays in that plane.
#[derive(Clone, Copy, Debug)]
struct TwinBoxes {
    boxes: [UserBox; 2],
    fault: InPlane,
}

impl TwinBoxes {
    fn new(fault: InPlane) -> Self {
        let b = |x: f32| UserBox {
            min: Vec3A::new(x, 0.0, 0.0),
            max: Vec3A::new(x + 1.0, 1.0, 1.0),
            inset: true,
        };
        Self {
            boxes: [b(0.0), b(2.0)],
            fault,
        }
    }
}

impl Intersect for TwinBoxes {
    fn bounds(&self) -> Aabb {
        Aabb::new(self.boxes[0].min, self.boxes[1].max)
    }
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        let in_plane =
            (ray.origin.z - 1.0).abs() <= 1e-6 && ray.dir.z.abs() <= 1e-6 * ray.dir.x.abs();
        let x = match self.fault {
            InPlane::AlongFace => 0.5,
            _ => 2.5,
        };
        let one_ulp_off = ray.origin.x != -1.0 && (ray.origin.x + 1.0).abs() < 2e-7;
        if self.fault != InPlane::None && in_plane && one_ulp_off {
            let t = (x - ray.origin.x) / ray.dir.x;
            if range.contains(t) {
                let mut h = Hit::at(t);
                h.data.tag = 2 + 3 * u32::from(x > 2.0);
                return Some(h);
            }
        }
        (0..2)
            .filter_map(|i| {
                self.boxes[i].intersect(ray, range).map(|mut h| {
                    h.data.tag += 3 * i as u32;
                    h
                })
            })
            .min_by(|a, b| a.t.total_cmp(&b.t))
    }
    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        let mut h = *hit;
        h.data.tag %= 3;
        self.boxes[(hit.data.tag / 3) as usize].surface(ray, &h)
    }
}

impl Conformance for TwinBoxes {
    type Shape = Self;
    fn shape(&self) -> &Self {
        self
    }
    fn implicit(&self, p: DVec3) -> f64 {
        self.boxes[0].implicit(p).min(self.boxes[1].implicit(p))
    }
    fn gradient(&self, p: DVec3) -> DVec3 {
        let i = usize::from(self.boxes[1].implicit(p) < self.boxes[0].implicit(p));
        self.boxes[i].gradient(p)
    }
    fn sample_surface(&self, uv: Vec2) -> Vec3A {
        self.boxes[usize::from(uv.x >= 0.5)].sample_surface(uv)
    }
}

/// A ray along x in the plane of the top faces, under rotations about z (which keep it in
/// the plane): where the transform's rounding makes the world cast see the fault and the
/// local one not, `transform` excuses a world hit elsewhere on the face the ray runs along,
/// but not one across the gap between the boxes.
#[test]
fn an_in_plane_world_hit_across_a_gap_is_caught() {
    use raycast_core::glam::Affine3A;
    let (mut caught, mut differ) = (0, 0);
    for k in 1..=64 {
        let xf =
            raycast_core::Transform::try_from_affine(Affine3A::from_rotation_z(0.0937 * k as f32))
                .unwrap();
        let case = Replay {
            ray: Ray::new(Vec3A::new(-1.0, 0.5, 1.0), Vec3A::X),
            range: Interval::POSITIVE,
            extra: Vec3A::X,
            transform: Some(xf),
        };
        let run = |fault| {
            replay(
                &TwinBoxes::new(fault),
                &Config::default(),
                Check::Transform,
                &case,
            )
        };
        assert_eq!(run(InPlane::None), Ok(true), "rotation {k}");
        assert_eq!(run(InPlane::AlongFace), Ok(true), "rotation {k}");
        if let Err(msg) = run(InPlane::AcrossGap) {
            assert!(msg.contains("the world cast hits"), "{msg}");
            caught += 1;
        }
        // Where the world cast sees the fault (its local ray, `Transformed`'s f32 inverse of
        // the world ray, one ulp off −1) and the local cast does not (the check's f64
        // inverse of the world ray, rounded).
        let world = xf.ray(&case.ray);
        let off = |x: f32| x != -1.0 && (x + 1.0).abs() < 2e-7;
        let m = xf.matrix();
        let lin = raycast_core::glam::DMat3::from_cols(
            m.matrix3.x_axis.as_dvec3(),
            m.matrix3.y_axis.as_dvec3(),
            m.matrix3.z_axis.as_dvec3(),
        );
        let local_x = (lin.inverse() * (world.origin.as_dvec3() - m.translation.as_dvec3())).x;
        differ += usize::from(off(xf.inverse_ray(&world).origin.x) && !off(local_x as f32));
    }
    assert!(differ > 0, "no rotation shows the fault to the world cast");
    assert_eq!(
        caught, differ,
        "caught {caught} of the {differ} rotations that show the fault"
    );
}

// ---------------------------------------------------------------------------------------
// A quad

/// A parallelogram `c + u·e_u + v·e_v` as a user would write it: the plane's `t` in f64,
/// then `u, v` by the dual edges. With `boxed` it tests the plane's point against its
/// bounding box instead of its edges, which is right for an axis-aligned rectangle only: a
/// slanted one reports hits on its plane off the parallelogram, all inside its bounds.
#[derive(Clone, Copy, Debug)]
struct UserQuad {
    c: Vec3A,
    eu: Vec3A,
    ev: Vec3A,
    boxed: bool,
}

impl UserQuad {
    fn new(boxed: bool) -> Self {
        Self {
            c: Vec3A::new(-1.0, 0.5, 0.25),
            eu: Vec3A::new(2.0, 0.0, 0.0),
            ev: Vec3A::new(1.0, 1.5, 0.3),
            boxed,
        }
    }

    fn normal(&self) -> DVec3 {
        self.eu.as_dvec3().cross(self.ev.as_dvec3()).normalize()
    }

    /// `(u, v)` of a point of the plane, by the dual edges (exact for any parallelogram).
    fn uv(&self, p: DVec3) -> (f64, f64) {
        let (u, v) = (self.eu.as_dvec3(), self.ev.as_dvec3());
        let n = u.cross(v);
        let q = p - self.c.as_dvec3();
        (
            q.dot(v.cross(n)) / n.length_squared(),
            q.dot(n.cross(u)) / n.length_squared(),
        )
    }
}

impl Intersect for UserQuad {
    fn bounds(&self) -> Aabb {
        let (c, u, v) = (self.c, self.eu, self.ev);
        Aabb::from_points([c, c + u, c + v, c + u + v])
    }
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        if !ray.is_valid() || range.is_empty() {
            return None;
        }
        let (o, d, n) = (ray.origin.as_dvec3(), ray.dir.as_dvec3(), self.normal());
        let t = n.dot(self.c.as_dvec3() - o) / n.dot(d);
        if !(t.is_finite() && range.contains(t as f32)) {
            return None;
        }
        let p = o + t * d;
        let inside = if self.boxed {
            let b = self.bounds();
            p.cmpge(b.min.as_dvec3()).all() && p.cmple(b.max.as_dvec3()).all()
        } else {
            let (a, b) = self.uv(p);
            (0.0..=1.0).contains(&a) && (0.0..=1.0).contains(&b)
        };
        inside.then(|| Hit::at(t as f32))
    }
    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        // Back onto the plane in f64; what is left is the rounding to f32.
        let n = self.normal();
        let q = ray.origin.as_dvec3() + f64::from(hit.t) * ray.dir.as_dvec3();
        let p = (q - n * n.dot(q - self.c.as_dvec3())).as_vec3a();
        let normal = n.as_vec3a();
        SurfaceHit {
            t: hit.t,
            p,
            p_error: gamma(2) * (p.abs() + self.c.abs()),
            normal,
            shading_normal: normal,
            uv: Vec2::ZERO,
            prim: NO_PRIM,
            part: 0,
        }
    }
}

impl Conformance for UserQuad {
    type Shape = Self;
    fn shape(&self) -> &Self {
        self
    }
    fn implicit(&self, p: DVec3) -> f64 {
        self.normal().dot(p - self.c.as_dvec3())
    }
    fn gradient(&self, _p: DVec3) -> DVec3 {
        self.normal()
    }
    fn keeps(&self, p: DVec3) -> bool {
        let (a, b) = self.uv(p);
        (0.0..=1.0).contains(&a) && (0.0..=1.0).contains(&b)
    }
    fn sample_surface(&self, uv: Vec2) -> Vec3A {
        self.c + uv.x * self.eu + uv.y * self.ev
    }
}

#[test]
fn a_correct_quad_passes_every_check() {
    let summary = check_conformance(&UserQuad::new(false), &Config::default()).unwrap();
    let thin = summary.thin(1.0 / 8.0);
    assert!(thin.is_empty(), "{thin:?}");
}

/// The slanted quad tested against its bounding box: its stray hits lie on its plane and
/// inside its bounds and it loses none, so only the kept-part checks see them:
/// `closest_hit` (12 000 cases) at every run; `kept` needs more cases than its default 256,
/// because an aimed ray lands off the quad only when its target is jittered far from it.
#[test]
fn a_slanted_quad_tested_against_its_box_is_caught() {
    let failures = check_conformance(&UserQuad::new(true), &Config::default())
        .expect_err("a quad that tests its box passed");
    let closest = failures.of(Check::ClosestHit).expect("closest_hit");
    assert!(
        closest
            .message
            .contains("before the first crossing of the kept surface"),
        "{closest}"
    );
    assert!(
        failures
            .0
            .iter()
            .all(|f| matches!(f.check, Check::ClosestHit | Check::Kept)),
        "{failures}"
    );
    let many = Config {
        cases: 8192,
        ..Config::default()
    }
    .only(&[Check::Kept]);
    let failures = check_conformance(&UserQuad::new(true), &many)
        .expect_err("a quad that tests its box passed kept");
    assert!(failures.caught(Check::Kept), "{failures}");
}
