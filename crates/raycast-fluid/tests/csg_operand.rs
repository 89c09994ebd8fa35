//! A fluid as a CSG operand: the bunny frame minus a box, and union a sphere, against the
//! f64 brute force of the composed implicit field along random rays; the normal on the cut
//! face is the box's, flipped.

use raycast_core::glam::{DVec3, Vec3A};
use raycast_core::{Aabb, Intersect, Interval, Ray};
use raycast_csg::Csg;
use raycast_fluid::{Fluid, FluidParams, read_particles};
use raycast_shapes::{Cuboid, Sphere};
use raycast_testkit::Rng;
use std::path::PathBuf;

type Solid = Box<dyn Intersect + Send + Sync>;

const R: f32 = 0.025;

fn bunny() -> Fluid {
    let p = read_particles(
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../assets/fluid/bunny_frame_14_7705_particles.vtk"),
    )
    .unwrap();
    let mut params = FluidParams::new(R);
    params.cell_size = 1.0;
    Fluid::from_particles(&p, &params).unwrap()
}

/// Signed distance-like implicit functions, negative inside.
fn fluid_field(f: &Fluid, p: DVec3) -> f64 {
    f.iso() - f.grid().sample(p)
}

fn box_field(lo: DVec3, hi: DVec3, p: DVec3) -> f64 {
    let c = 0.5 * (lo + hi);
    let e = 0.5 * (hi - lo);
    ((p - c).abs() - e).max_element()
}

fn sphere_field(c: DVec3, r: f64, p: DVec3) -> f64 {
    (p - c).length() - r
}

/// The first sign change (outside to inside) of `g` along the ray over `[0, t_max]`, by
/// samples `step` apart and bisection, in f64.
fn brute_first_root(ray: &Ray, t_max: f64, step: f64, g: &dyn Fn(DVec3) -> f64) -> Option<f64> {
    let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
    let at = |t: f64| g(o + t * d);
    let mut t0 = 0.0;
    assert!(at(t0) > 0.0, "the rays start outside");
    while t0 < t_max {
        let t1 = t0 + step;
        if at(t1) <= 0.0 {
            let (mut a, mut b) = (t0, t1);
            for _ in 0..80 {
                let m = 0.5 * (a + b);
                if at(m) > 0.0 { a = m } else { b = m }
            }
            return Some(b);
        }
        t0 = t1;
    }
    None
}

/// A uniform point of the box `lo..hi`, drawn from the testkit's seeded stream.
fn in_box(rng: &mut Rng, lo: Vec3A, hi: Vec3A) -> Vec3A {
    rng.in_box(&Aabb::new(lo, hi)).as_vec3a()
}

/// Rays from a sphere around the scene toward random points of the fluid's box; each
/// compared with the brute force. Returns the hits (ray, t, surface normal) for more checks.
fn compare(
    shape: &Csg<Solid>,
    fluid_box: (Vec3A, Vec3A),
    field: &dyn Fn(DVec3) -> f64,
    seed: u64,
) -> Vec<(Ray, f32, Vec3A)> {
    let (lo, hi) = fluid_box;
    let c = 0.5 * (lo + hi);
    let radius = 2.0 * (hi - lo).length();
    let mut rng = Rng::new(seed);
    let mut hits = Vec::new();
    let (mut agree, mut misses) = (0, 0);
    for i in 0..400 {
        let dir = loop {
            let v = in_box(&mut rng, Vec3A::splat(-1.0), Vec3A::splat(1.0));
            if v.length_squared() > 1e-2 && v.length_squared() <= 1.0 {
                break v.normalize();
            }
        };
        let origin = c + dir * radius;
        let target = in_box(&mut rng, lo, hi);
        let ray = Ray::new(origin, (target - origin).normalize());
        let t_max = 2.0 * f64::from(radius);
        // One sixty-fourth of a cell: a crossing pair closer than that (a sheet thinner than
        // 1/64 of a cell along the ray) could slip between samples; none does on these rays.
        let step = f64::from(R) / 64.0;
        let brute = brute_first_root(&ray, t_max, step, field);
        let hit = shape.intersect(&ray, Interval::POSITIVE);
        match (brute, hit) {
            (None, None) => misses += 1,
            (Some(tb), Some(h)) => {
                // The fluid's roots are exact roots of the trilinear cubic found in f64,
                // the box's and the sphere's closed form in f32; both then rounded to an
                // f32 t. 1e-5 of the ray's length scale covers those roundings (t ≈ 1 here,
                // and f32's epsilon is 1.2e-7) with room, and is far below a cell (0.025).
                let tol = 1e-5 * tb.max(1.0);
                assert!(
                    (f64::from(h.t) - tb).abs() <= tol,
                    "ray {i}: CSG hit at {} but the composed field's first root is at {tb}",
                    h.t
                );
                let s = shape.surface(&ray, &h);
                assert!(
                    (s.normal.length() - 1.0).abs() < 1e-5,
                    "ray {i}: normal {}",
                    s.normal
                );
                hits.push((ray, h.t, s.normal));
                agree += 1;
            }
            (b, h) => panic!("ray {i}: brute force {b:?}, CSG {:?}", h.map(|h| h.t)),
        }
    }
    println!("{agree} hits and {misses} misses agree with the brute force");
    assert!(agree > 100 && misses > 0, "{agree} hits, {misses} misses");
    hits
}

#[test]
fn fluid_minus_a_box_agrees_with_the_composed_field() {
    let fluid = bunny();
    let (lo, hi) = fluid.grid().world_box();
    // A box over the middle third of the fluid's box, reaching out past its top: the cut
    // leaves a notch whose faces lie inside the fluid.
    let mid = 0.5 * (lo + hi);
    let ext = hi - lo;
    let (blo, bhi) = (
        mid - DVec3::new(ext.x / 6.0, ext.y / 6.0, ext.z),
        mid + DVec3::new(ext.x / 6.0, ext.y, ext.z / 6.0),
    );
    let cut = Cuboid::new(blo.as_vec3a(), bhi.as_vec3a()).unwrap();
    let (blo, bhi) = (blo.as_vec3a().as_dvec3(), bhi.as_vec3a().as_dvec3());
    let fb = fluid.bounds();
    let f2 = fluid.clone();
    let shape: Csg<Solid> =
        Csg::difference(Box::new(fluid) as Solid, Box::new(cut) as Solid).unwrap();
    let field = |p: DVec3| fluid_field(&f2, p).max(-box_field(blo, bhi, p));
    let hits = compare(&shape, (fb.min, fb.max), &field, 11);
    // On the cut face (the box's field is the active term at the hit, well inside the
    // fluid) the normal is the box face's, flipped: it points into the box.
    let mut on_cut = 0;
    for (ray, t, n) in &hits {
        let p = ray.origin.as_dvec3() + f64::from(*t) * ray.dir.as_dvec3();
        if fluid_field(&f2, p) > -0.05 || box_field(blo, bhi, p).abs() > 1e-5 {
            continue;
        }
        // The box's outward normal: the axis on which p is farthest out, by its side.
        let c = 0.5 * (blo + bhi);
        let q = (p - c) / (0.5 * (bhi - blo));
        let axis = q.abs().max_position();
        let mut out = Vec3A::ZERO;
        out[axis] = q[axis].signum() as f32;
        assert_eq!(*n, -out, "cut face at {p}: normal {n}, box's outward {out}");
        on_cut += 1;
    }
    println!("{on_cut} hits on the cut face");
    assert!(on_cut > 10, "{on_cut} hits on the cut face");
}

#[test]
fn fluid_union_a_sphere_agrees_with_the_composed_field() {
    let fluid = bunny();
    let (lo, hi) = fluid.grid().world_box();
    // A sphere centred on the fluid box's top face: part inside the fluid, part outside.
    let c = DVec3::new(
        0.5 * (lo.x + hi.x),
        hi.y - 0.25 * (hi.y - lo.y),
        0.5 * (lo.z + hi.z),
    );
    let radius = 0.2 * (hi - lo).min_element();
    let ball = Sphere::new(c.as_vec3a(), radius as f32).unwrap();
    let (c, radius) = (c.as_vec3a().as_dvec3(), f64::from(radius as f32));
    let fb = fluid.bounds();
    let f2 = fluid.clone();
    let shape: Csg<Solid> = Csg::union(Box::new(fluid) as Solid, Box::new(ball) as Solid).unwrap();
    let field = |p: DVec3| fluid_field(&f2, p).min(sphere_field(c, radius, p));
    let hits = compare(&shape, (fb.min, fb.max), &field, 23);
    // On the sphere's part of the surface the normal is the sphere's own.
    let mut on_ball = 0;
    for (ray, t, n) in &hits {
        let p = ray.origin.as_dvec3() + f64::from(*t) * ray.dir.as_dvec3();
        if fluid_field(&f2, p) < 0.05 {
            continue;
        }
        let out = ((p - c) / radius).as_vec3a();
        assert!(
            (*n - out).length() < 1e-4,
            "sphere part at {p}: normal {n}, sphere's {out}"
        );
        on_ball += 1;
    }
    println!("{on_ball} hits on the sphere's part");
    assert!(on_ball > 5, "{on_ball} hits on the sphere's part");
}
