//! The suite tested: a correct sphere and plane pass every check; each deliberately broken
//! variant is caught by the check meant for it.

use raycast_core::glam::{DVec3, Vec2, Vec3A};
use raycast_core::{
    Aabb, Crossing, Crossings, CrossingsError, Hit, Intersect, Interval, NO_PRIM, Ray, SurfaceHit,
    gamma,
};
use raycast_testkit::params::{SphereParams, unit_from_uv};
use raycast_testkit::{Check, Config, Conformance, check_conformance};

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
    /// The upper end of the interval ignored.
    OutsideInterval,
    /// One hit in a thousand dropped (by a hash of the ray, so reproducible).
    DropRare,
    /// The near root biased later by `1e-6` of the distance: a ray leaving the surface
    /// finds it again just in front of its origin.
    SelfHit,
    /// Bounds that stop at the equator.
    ShortBounds,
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
        if !ray.is_valid() || range.is_empty() {
            return Vec::new();
        }
        let f = ray.origin - self.c;
        let a = ray.dir.length_squared();
        let b = -f.dot(ray.dir);
        let l = f + (b / a) * ray.dir;
        let disc = a * (self.r * self.r - l.length_squared());
        if !(disc >= 0.0) {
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
        let keep = |t: f32| {
            if self.fault == Fault::OutsideInterval {
                t >= range.min
            } else {
                range.contains(t)
            }
        };
        let t = self.roots(ray, range).into_iter().find(|t| keep(*t))?;
        Some(Hit::at(if self.fault == Fault::ScaleT {
            t * (1.0 + 1e-4)
        } else {
            t
        }))
    }

    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        let d = ray.at(hit.t) - self.c;
        let d = d * (self.r / d.length());
        let p = self.c + d;
        let n = match self.fault {
            Fault::Unnormalised => d,
            Fault::Flipped => -d / self.r,
            _ => d / self.r,
        };
        SurfaceHit {
            t: hit.t,
            p,
            p_error: gamma(5) * d.abs() + gamma(1) * p.abs(),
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
    fn crossings(
        &self,
        ray: &Ray,
        range: Interval,
        out: &mut Crossings,
    ) -> Result<(), CrossingsError> {
        for (t, entering) in self.roots(ray, range).into_iter().zip([true, false]) {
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
    for (check, cases, hits) in &summary.checks {
        if *check != Check::InvalidRays {
            assert!(
                *hits * 8 >= *cases,
                "{check:?} hit only {hits} of {cases} cases"
            );
        }
    }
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

fn caught(fault: Fault, check: Check) {
    let failures = check_conformance(&Ball::broken(fault), &Config::default())
        .expect_err("a broken shape passed");
    assert!(
        failures.caught(check),
        "{fault:?} not caught by {check:?}; got:\n{failures}"
    );
    // The report names the seed and gives the case as exact bits.
    let f = failures.0.iter().find(|f| f.check == check).unwrap();
    assert!(
        f.to_string().contains("seed 0x") && f.case.contains("(0x"),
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
