//! Property-test a custom shape with `raycast-testkit`: implement `Conformance` (the shape,
//! its implicit function, points on it) and call `check_conformance`. Run with
//! `cargo run --example custom_shape`.
//!
//! The shape is a ball solved with the stable quadratic (its `Intersect` impl is the part
//! you already have); the test itself is the 15 lines under "The test".

use raycast::prelude::*;
use raycast_core::glam::DVec3;
use raycast_core::{NO_PRIM, gamma};
use raycast_testkit::{Config, Conformance, check_conformance};

/// A ball of radius `r` at the origin.
#[derive(Debug)]
struct Ball {
    r: f32,
}

impl Intersect for Ball {
    fn bounds(&self) -> Aabb {
        Aabb::new(Vec3A::splat(-self.r), Vec3A::splat(self.r))
    }

    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        if !ray.is_valid() {
            return None;
        }
        // Ray Tracing Gems ch. 7: discriminant from the centre's distance to the line.
        let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
        let (a, b) = (d.length_squared(), -o.dot(d));
        let l = o + (b / a) * d;
        let r = f64::from(self.r);
        let disc = a * (r - l.length()) * (r + l.length());
        if !(disc >= 0.0) {
            return None;
        }
        let q = b + disc.sqrt().copysign(b);
        let (t0, t1) = ((o.length_squared() - r * r) / q, q / a);
        let mut ts = [t0.min(t1) as f32, t0.max(t1) as f32];
        ts.sort_by(f32::total_cmp);
        ts.into_iter().find(|t| range.contains(*t)).map(Hit::at)
    }

    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        // Project onto the sphere: what is left is the rounding of the coordinates.
        let q = (ray.origin.as_dvec3() + f64::from(hit.t) * ray.dir.as_dvec3()).normalize();
        let p = (q * f64::from(self.r)).as_vec3a();
        let n = q.as_vec3a();
        let p_error = gamma(4) * p.abs();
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
        p.as_dvec3().length_squared() <= f64::from(self.r).powi(2)
    }
}

// The test: one trait, one call.
impl Conformance for Ball {
    type Shape = Self;
    fn shape(&self) -> &Self {
        self
    }
    fn implicit(&self, p: DVec3) -> f64 {
        p.length_squared() - f64::from(self.r).powi(2)
    }
    fn sample_surface(&self, uv: Vec2) -> Vec3A {
        raycast_testkit::params::unit_from_uv(uv).as_vec3a() * self.r
    }
}

fn main() {
    match check_conformance(&Ball { r: 2.5 }, &Config::default()) {
        // Per check: cases and hits; then anything skipped, with its reason, and the run
        // seed (PROPTEST_RNG_SEED replays it).
        Ok(summary) => println!("{summary}"),
        Err(failures) => {
            eprintln!("{failures}");
            std::process::exit(1);
        }
    }
}
