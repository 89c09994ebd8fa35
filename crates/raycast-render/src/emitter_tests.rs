//! The real emitters against their densities: χ² tests of the directions that light
//! sampling draws from spheres (the cone they subtend), quads, disks, cuboids, triangle sets
//! (`raycast-shapes`, `raycast-mesh`) and the importance-sampled environment map, and the
//! path tracer's three strategies (light sampling, BSDF sampling, both by MIS) each against
//! the analytic direct lighting of a lambert floor under each emitter.

use crate::light_tests::{assert_estimate, chi2_check, mean_se};
use crate::*;
use glam::{Vec2, Vec3, Vec3A};
use raycast_core::{
    Frame, Intersect, Interval, Ray, SampleShape, ShapeSample, Transform, Transformed,
};
use raycast_mesh::{MeshData, MeshOptions, TriangleLight};
use raycast_shapes::{Cuboid, Disk, Plane, Quad, Sphere};
use std::f64::consts::{PI, TAU};
use std::sync::Arc;

/// Directions in the cap `1 − cos θ ≤ h` around `frame.z`, binned in `nt` rings of equal
/// solid angle by `np` sectors, and one last bin for every other outcome (a sample outside
/// the cap, on the far side of the emitter, or none at all).
struct Cap {
    frame: Frame,
    h: f64,
    nt: usize,
    np: usize,
}

impl Cap {
    /// The cap around the direction from `r` to the centre of `b` that holds every corner
    /// of `b` (so every point of the box: the cap is convex), widened by 2 %.
    fn around(r: Vec3A, b: raycast_core::Aabb, nt: usize, np: usize) -> Self {
        let frame = Frame::from_z((b.center() - r).normalize());
        let mut h = 0.0f64;
        for k in 0..8 {
            let c = Vec3A::new(
                if k & 1 == 0 { b.min.x } else { b.max.x },
                if k & 2 == 0 { b.min.y } else { b.max.y },
                if k & 4 == 0 { b.min.z } else { b.max.z },
            );
            h = h.max(Self::one_minus_cos(&frame, c - r));
        }
        let h = h * 1.02;
        assert!(h < 1.0, "the box is not within a hemisphere of {r}");
        Self { frame, h, nt, np }
    }

    /// `1 − cos θ` of `d` against the axis, from the sine so that narrow caps keep their
    /// precision.
    fn one_minus_cos(frame: &Frame, d: Vec3A) -> f64 {
        let l = frame.to_local(d).as_dvec3().normalize();
        let s2 = l.x * l.x + l.y * l.y;
        if l.z > 0.0 { s2 / (1.0 + l.z) } else { 2.0 }
    }

    fn bins(&self) -> usize {
        self.nt * self.np + 1
    }

    fn bin(&self, d: Vec3A) -> usize {
        let h = Self::one_minus_cos(&self.frame, d);
        if !(h < self.h) {
            return self.nt * self.np;
        }
        let l = self.frame.to_local(d);
        let phi = f64::from(l.y).atan2(f64::from(l.x)).rem_euclid(TAU);
        let i = ((h / self.h * self.nt as f64) as usize).min(self.nt - 1);
        let j = ((phi / TAU * self.np as f64) as usize).min(self.np - 1);
        i * self.np + j
    }

    /// The counts `n` draws of `density` (per solid angle) are expected to give in each bin
    /// of the cap, by the midpoint rule on 8 × 8 cells per bin, refined to 48 × 48 in bins
    /// the emitter's outline may cross (the density zero in some cells and not in others,
    /// or zero in all beside a bin where it is not); the last bin expects `n·outside`.
    fn expected(&self, n: usize, outside: f64, density: impl Fn(Vec3A) -> f64) -> Vec<f64> {
        let mut e = vec![0f64; self.bins()];
        let cell = |i: usize, j: usize, sub: usize| {
            let mut sum = 0.0;
            let mut zero = 0;
            for a in 0..sub {
                for b in 0..sub {
                    let h = (i as f64 + (a as f64 + 0.5) / sub as f64) * self.h / self.nt as f64;
                    let phi = (j as f64 + (b as f64 + 0.5) / sub as f64) * TAU / self.np as f64;
                    let sin = (h * (2.0 - h)).sqrt();
                    let l = Vec3A::new(
                        (sin * phi.cos()) as f32,
                        (sin * phi.sin()) as f32,
                        (1.0 - h) as f32,
                    );
                    let p = density(self.frame.to_world(l));
                    zero += usize::from(p == 0.0);
                    sum += p;
                }
            }
            let dw = self.h / (self.nt * sub) as f64 * TAU / (self.np * sub) as f64;
            // The mass, whether the density is nonzero somewhere, and everywhere.
            (sum * dw, zero < sub * sub, zero == 0)
        };
        let coarse: Vec<(f64, bool, bool)> = (0..self.nt * self.np)
            .map(|k| cell(k / self.np, k % self.np, 8))
            .collect();
        for i in 0..self.nt {
            for j in 0..self.np {
                let (mass, some, all) = coarse[i * self.np + j];
                // A bin the outline may cross: mixed, or empty beside a lit neighbour.
                let lit_beside = (-1i64..=1).any(|di| {
                    (-1i64..=1).any(|dj| {
                        let ii = i as i64 + di;
                        let jj = (j as i64 + dj).rem_euclid(self.np as i64) as usize;
                        (0..self.nt as i64).contains(&ii) && coarse[ii as usize * self.np + jj].1
                    })
                });
                let edge = (some && !all) || (!some && lit_beside);
                let mass = if edge { cell(i, j, 48).0 } else { mass };
                e[i * self.np + j] = mass * n as f64;
            }
        }
        e[self.nt * self.np] = outside * n as f64;
        e
    }
}

/// The χ² test of `light`'s solid-angle sampling seen from `r`: each draw binned by its
/// direction when it faces `r` (what light sampling keeps), in the last bin otherwise;
/// expected counts from `pdf_solid_angle` at the first point a ray from `r` meets on
/// `surface` (zero where it shows its back), and `back` of them in the last bin (the share
/// of the emitter's area turned away from `r`). Every draw's own density must equal
/// `pdf_solid_angle` there too. 200 000 draws over 16 × 32 bins.
fn check_light(what: &str, light: &dyn SampleShape, surface: &dyn Intersect, r: Vec3A, back: f64) {
    let n = 200_000;
    let cap = Cap::around(r, surface.bounds(), 16, 32);
    let mut counts = vec![0f64; cap.bins()];
    let mut sampler = Sampler::new(17, 3, 2024);
    for _ in 0..n {
        let Some(s) = light.sample_solid_angle(r, sampler.next_2d()) else {
            counts[cap.bins() - 1] += 1.0;
            continue;
        };
        let to = s.p - r;
        if s.n.dot(to) < 0.0 {
            let pdf = light.pdf_solid_angle(r, s.p, s.n);
            assert!(
                (s.pdf - pdf).abs() <= 1e-3 * pdf,
                "{what}: drawn with density {} but pdf_solid_angle says {pdf}",
                s.pdf
            );
            counts[cap.bin(to)] += 1.0;
        } else {
            counts[cap.bins() - 1] += 1.0;
        }
    }
    let density = |d: Vec3A| match surface.intersect_surface(&Ray::new(r, d), Interval::POSITIVE) {
        Some(h) if h.normal.dot(d) < 0.0 => f64::from(light.pdf_solid_angle(r, h.p, h.normal)),
        _ => 0.0,
    };
    let expected = cap.expected(n, back, density);
    // Many draws land in the cap's bins: the test is about their spread.
    let inside: f64 = counts[..cap.bins() - 1].iter().sum();
    assert!(
        inside > 0.2 * n as f64,
        "{what}: only {inside} draws face {r}"
    );
    chi2_check(what, &counts, &expected);
}

#[test]
fn sphere_cone_sampling_matches_its_density() {
    let s = Sphere::new(Vec3A::new(0.3, -0.2, 4.0), 1.2).unwrap();
    for r in [Vec3A::ZERO, Vec3A::new(0.9, 1.0, 2.4)] {
        check_light(&format!("sphere from {r}"), &s, &s, r, 0.0);
    }
    // A small far sphere: the series branch of 1 − cos θ_max.
    let far = Sphere::new(Vec3A::new(2.0, 1.0, -3.0), 0.05).unwrap();
    check_light("far sphere", &far, &far, Vec3A::new(0.0, 0.5, 0.5), 0.0);
}

/// A point `d` in front of the centre of a flat emitter of normal `n`, shifted sideways by
/// `side` (a vector across the normal).
fn in_front(centre: Vec3A, n: Vec3A, d: f32, side: Vec3A) -> Vec3A {
    centre + d * n + side
}

#[test]
fn quad_sampling_matches_its_density() {
    let q = Quad::new(
        Vec3A::new(-1.0, -0.5, 3.0),
        Vec3A::new(2.0, 0.3, 0.5),
        Vec3A::new(-0.2, 1.5, 0.4),
    )
    .unwrap();
    let (eu, ev) = q.edges();
    let c = q.corner() + 0.5 * (eu + ev);
    let n = q.normal();
    for r in [
        in_front(c, n, 2.0, Vec3A::ZERO),
        in_front(c, n, 1.0, 0.8 * eu),
    ] {
        check_light(&format!("quad from {r}"), &q, &q, r, 0.0);
    }
}

#[test]
fn disk_sampling_matches_its_density_under_a_stretching_transform() {
    // A disk with a hole, cut at 300°, stretched into an ellipse and turned: its density by
    // area is 1 / area in its own frame divided by the stretch, |det M|·|M⁻ᵀn| (Nanson's
    // formula: 2.1 × ½ here, so both factors count).
    let disk = Disk::new(1.0, 0.3, 0.5, 300.0).unwrap();
    let xf = Transform::translate(Vec3::new(0.5, 1.0, 4.0))
        .unwrap()
        .then_after(&Transform::rotate(Vec3::new(1.0, 0.5, 0.0).normalize(), 40.0).unwrap())
        .then_after(&Transform::scale(Vec3::new(1.5, 0.7, 2.0)).unwrap());
    let placed = Transformed {
        shape: disk,
        transform: xf,
    };
    let c = xf.point(Vec3A::new(0.0, 0.0, 0.5));
    let n = xf.normal(Vec3A::Z).normalize();
    let side = xf.vector(Vec3A::X);
    for r in [in_front(c, n, 2.0, Vec3A::ZERO), in_front(c, n, 1.2, side)] {
        check_light(&format!("disk from {r}"), &placed, &placed, r, 0.0);
    }
}

/// The share of the area of `triangles` (outward normals by winding) turned away from `r`.
fn back_share(triangles: &[[Vec3A; 3]], r: Vec3A) -> f64 {
    let (mut back, mut total) = (0.0f64, 0.0f64);
    for t in triangles {
        let n = (t[1] - t[0]).cross(t[2] - t[0]);
        let a = f64::from(n.length()) / 2.0;
        total += a;
        if n.dot(r - t[0]) <= 0.0 {
            back += a;
        }
    }
    back / total
}

#[test]
fn cuboid_sampling_matches_its_density() {
    // Seen from a corner direction (three faces in view) and face on (one): draws on the
    // faces turned away belong to the last bin, with the share their area has.
    let (lo, hi) = (Vec3A::new(-0.5, 1.0, 2.0), Vec3A::new(0.7, 1.6, 3.5));
    let b = Cuboid::new(lo, hi).unwrap();
    // The six faces as pairs of outward triangles, for their shares.
    let faces: Vec<[Vec3A; 3]> = (0..3)
        .flat_map(|axis| {
            let (v, w) = ((axis + 1) % 3, (axis + 2) % 3);
            [false, true].into_iter().flat_map(move |max| {
                let corner = |dv: bool, dw: bool| {
                    let mut p = lo;
                    p[axis] = if max { hi[axis] } else { lo[axis] };
                    p[v] = if dv { hi[v] } else { lo[v] };
                    p[w] = if dw { hi[w] } else { lo[w] };
                    p
                };
                let (a, b, c, d) = (
                    corner(false, false),
                    corner(true, false),
                    corner(true, true),
                    corner(false, true),
                );
                // Counter-clockwise seen from outside: v then w on the max side.
                if max {
                    [[a, b, c], [a, c, d]]
                } else {
                    [[a, c, b], [a, d, c]]
                }
            })
        })
        .collect();
    for r in [Vec3A::new(-1.5, -0.5, 0.5), Vec3A::new(0.1, 3.0, 2.75)] {
        let back = back_share(&faces, r);
        assert!(back > 0.4 && back < 0.9, "{back}");
        check_light(&format!("cuboid from {r}"), &b, &b, r, back);
    }
}

/// A pyramid of four triangles of unequal area over the rectangle `[−1, 1.4] × [−0.6, 0.6]`
/// at `y = 0`, its apex at `(0.3, −0.8, 0.1)` below it (normals outward, away from the
/// base), and the two base triangles facing `+y`.
fn pyramid() -> MeshData {
    MeshData {
        positions: vec![
            Vec3A::new(-1.0, 0.0, -0.6),
            Vec3A::new(1.4, 0.0, -0.6),
            Vec3A::new(1.4, 0.0, 0.6),
            Vec3A::new(-1.0, 0.0, 0.6),
            Vec3A::new(0.3, -0.8, 0.1),
        ],
        indices: vec![
            [0, 1, 4],
            [1, 2, 4],
            [2, 3, 4],
            [3, 0, 4],
            [0, 2, 1],
            [0, 3, 2],
        ],
        ..MeshData::default()
    }
}

#[test]
fn triangle_sampling_matches_its_density() {
    let mesh = raycast_mesh::Mesh::new(pyramid(), MeshOptions::default()).unwrap();
    let xf = Transform::translate(Vec3::new(0.0, 3.0, 0.5)).unwrap();
    let light = TriangleLight::from_mesh(&mesh, &xf, None);
    let placed = Transformed {
        shape: mesh,
        transform: xf,
    };
    // From below the apex the four sides face the point; the base draws land in the last
    // bin.
    for r in [Vec3A::new(0.2, 0.0, 0.0), Vec3A::new(1.5, 0.8, -1.0)] {
        let back = back_share(light.triangles(), r);
        check_light(&format!("pyramid from {r}"), &light, &placed, r, back);
    }
}

/// `w × h` texels: a smooth gradient (`step` a texel in x, twice that in y), one texel of
/// `bright` at `lit` and one black one at `dark` (which the sampler's floor still reaches).
fn gradient(w: u32, h: u32, step: f32, bright: f32, lit: (u32, u32), dark: (u32, u32)) -> Texture {
    let texels = (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            if (x, y) == lit {
                Vec3::new(1.0, 0.7, 0.4) * bright
            } else if (x, y) == dark {
                Vec3::ZERO
            } else {
                Vec3::new(0.2 + step * x as f32, 0.5, 0.3 + 2.0 * step * y as f32)
            }
        })
        .collect();
    Texture::new(w, h, texels).unwrap()
}

/// An equirectangular map of 12 × 6 texels ([`gradient`]).
fn env_map(bright: f32) -> Environment {
    let texels = gradient(12, 6, 0.1, bright, (4, 2), (9, 4));
    Environment::Map(Box::new(EnvMap::new(texels, 1.5)))
}

/// The map coordinates of a direction (the convention of [`crate::emitter`]).
fn env_uv(d: Vec3A) -> (f64, f64) {
    let d = d.as_dvec3();
    let u = (0.5 + d.x.atan2(-d.z) / TAU).rem_euclid(1.0);
    (u, d.y.clamp(-1.0, 1.0).acos() / PI)
}

#[test]
fn environment_map_sampling_matches_its_density() {
    // Bins of half a texel each way, so the density (constant per texel in u, v) never
    // changes inside one and the midpoint rule on sin θ dθ dφ is exact.
    let env = env_map(30.0);
    let (nu, nv, n) = (24usize, 12usize, 200_000usize);
    let mut counts = vec![0f64; nu * nv];
    let mut sampler = Sampler::new(5, 8, 77);
    let mut none = 0;
    for _ in 0..n {
        // A draw on a pole (zero density per solid angle) is no draw.
        let Some((d, pdf)) = env.sample(sampler.next_2d()) else {
            none += 1;
            continue;
        };
        let p = env.pdf(d);
        assert!(
            (pdf - p).abs() <= 1e-3 * p,
            "drawn with {pdf}, pdf says {p}"
        );
        let (u, v) = env_uv(d);
        let i = ((v * nv as f64) as usize).min(nv - 1);
        let j = ((u * nu as f64) as usize).min(nu - 1);
        counts[i * nu + j] += 1.0;
    }
    assert!(none < 10, "{none} draws failed");
    let sub = 6;
    let mut expected = vec![0f64; nu * nv];
    for i in 0..nv {
        for j in 0..nu {
            let mut e = 0.0;
            for a in 0..sub {
                for b in 0..sub {
                    let v = (i as f64 + (a as f64 + 0.5) / sub as f64) / nv as f64;
                    let u = (j as f64 + (b as f64 + 0.5) / sub as f64) / nu as f64;
                    let (theta, phi) = (v * PI, (u - 0.5) * TAU);
                    let d = Vec3A::new(
                        (theta.sin() * phi.sin()) as f32,
                        theta.cos() as f32,
                        (-theta.sin() * phi.cos()) as f32,
                    );
                    let dw = theta.sin() * (PI / (nv * sub) as f64) * (TAU / (nu * sub) as f64);
                    e += f64::from(env.pdf(d)) * dw;
                }
            }
            expected[i * nu + j] = e * n as f64;
        }
    }
    expected_sum_and_chi2("environment map", &counts, &expected, n);
}

/// An equal-area map of 16 × 16 texels ([`gradient`]).
fn equal_area_map(bright: f32) -> Environment {
    let texels = gradient(16, 16, 0.05, bright, (5, 3), (11, 12));
    let map = EnvMap::with_layout(texels, 1.5, EnvLayout::EqualArea);
    Environment::Map(Box::new(map.unwrap()))
}

/// `∫ f(ω, θ) dω` over the directions with polar angle (about `y`) below `theta_max`, by
/// the midpoint rule on an `nt × np` grid in (θ, φ).
fn midpoint(theta_max: f64, nt: usize, np: usize, mut f: impl FnMut(Vec3A, f64) -> f64) -> f64 {
    let mut sum = 0.0f64;
    for i in 0..nt {
        let theta = (i as f64 + 0.5) / nt as f64 * theta_max;
        for j in 0..np {
            let phi = (j as f64 + 0.5) / np as f64 * TAU;
            let d = Vec3A::new(
                (theta.sin() * phi.cos()) as f32,
                theta.cos() as f32,
                (theta.sin() * phi.sin()) as f32,
            );
            sum += f(d, theta) * theta.sin() * (theta_max / nt as f64) * (TAU / np as f64);
        }
    }
    sum
}

/// `∫ pdf dω` over the sphere ([`midpoint`], in a frame about `y` that shares no seam with
/// the equal-area square's).
fn pdf_integral(env: &Environment, nt: usize, np: usize) -> f64 {
    midpoint(PI, nt, np, |d, _| f64::from(env.pdf(d)))
}

#[test]
fn equal_area_map_sampling_matches_its_density() {
    // Bins of half a texel each way in the square: the density per unit square area,
    // pdf·4π, is constant in each, so the midpoint rule is exact; ∫ pdf dω over the sphere,
    // by a (θ, φ) grid that knows nothing of the square, is 1.
    let env = equal_area_map(30.0);
    let integral = pdf_integral(&env, 400, 800);
    assert!((integral - 1.0).abs() < 2e-3, "∫ pdf dω = {integral}");
    let (nb, n) = (32usize, 200_000usize);
    let mut counts = vec![0f64; nb * nb];
    let mut sampler = Sampler::new(5, 8, 78);
    for _ in 0..n {
        let (d, pdf) = env
            .sample(sampler.next_2d())
            .expect("every square point has density");
        let p = env.pdf(d);
        assert!(
            (pdf - p).abs() <= 1e-3 * p,
            "drawn with {pdf}, pdf says {p}"
        );
        let uv = equal_area_sphere_to_square(d);
        let i = ((uv.y * nb as f32) as usize).min(nb - 1);
        let j = ((uv.x * nb as f32) as usize).min(nb - 1);
        counts[i * nb + j] += 1.0;
    }
    let mut expected = vec![0f64; nb * nb];
    for i in 0..nb {
        for j in 0..nb {
            let uv = Vec2::new((j as f32 + 0.5) / nb as f32, (i as f32 + 0.5) / nb as f32);
            let density = f64::from(env.pdf(equal_area_square_to_sphere(uv))) * 4.0 * PI;
            expected[i * nb + j] = density / (nb * nb) as f64 * n as f64;
        }
    }
    expected_sum_and_chi2("equal-area map", &counts, &expected, n);
}

/// The expected counts of `n` draws add up to `n` (the density integrates to 1 over the
/// bins), and the drawn `counts` pass the χ² test against them.
fn expected_sum_and_chi2(name: &str, counts: &[f64], expected: &[f64], n: usize) {
    let total: f64 = expected.iter().sum();
    assert!(
        (total - n as f64).abs() < 1e-3 * n as f64,
        "{name}: ∫ pdf = {}",
        total / n as f64
    );
    chi2_check(name, counts, expected);
}

#[test]
fn a_constant_equal_area_map_lights_as_a_constant_sky() {
    // Every texel c: the map is c in every direction, and the floor under it is ρ·c by
    // every strategy, as under `Environment::Constant(c)`.
    let c = Vec3::new(0.8, 0.5, 0.3);
    let make_env = || {
        let t = Texture::new(8, 8, vec![c; 64]).unwrap();
        Environment::Map(Box::new(
            EnvMap::with_layout(t, 1.0, EnvLayout::EqualArea).unwrap(),
        ))
    };
    let env = make_env();
    for k in 0..200 {
        let u = Vec2::new((k as f32 * 0.618_034) % 1.0, (k as f32 + 0.5) / 200.0);
        assert_eq!(env.radiance(raycast_core::uniform_sphere(u)), c);
    }
    strategies_agree(
        "constant equal-area map",
        |mode| floor_under_sky(make_env(), mode),
        40_000,
        0.5 * 0.8,
    );
    let sky = |mode| floor_under_sky(Environment::Constant(c), mode);
    let (a, b) = (
        at_origin(&sky(PathMode::Mis), 20_000),
        at_origin(&floor_under_sky(make_env(), PathMode::Mis), 20_000),
    );
    assert!(
        (a.0 - b.0).abs() <= 4.0 * (a.1 * a.1 + b.1 * b.1).sqrt() + 1e-5,
        "{a:?} {b:?}"
    );
}

#[test]
fn an_equal_area_map_resampled_from_a_lat_long_one_lights_alike() {
    // Each texel of a 64 × 64 equal-area square is the mean of the lat-long map over 4 × 4
    // points of it; the floor under it by every strategy is the floor under the lat-long
    // map (the f64 quadrature of `strategies_agree_under_the_environment_map`), within the
    // noise.
    let lat_long = env_map(4.0);
    let (n, sub) = (64u32, 4u32);
    let texels = (0..n * n)
        .map(|i| {
            let (x, y) = (i % n, i / n);
            let mut sum = Vec3::ZERO;
            for a in 0..sub {
                for b in 0..sub {
                    let uv = Vec2::new(
                        (x as f32 + (b as f32 + 0.5) / sub as f32) / n as f32,
                        (y as f32 + (a as f32 + 0.5) / sub as f32) / n as f32,
                    );
                    sum += lat_long.radiance(equal_area_square_to_sphere(uv));
                }
            }
            sum / (sub * sub) as f32
        })
        .collect::<Vec<_>>();
    let resampled = move || {
        let t = Texture::new(n, n, texels.clone()).unwrap();
        Environment::Map(Box::new(
            EnvMap::with_layout(t, 1.0, EnvLayout::EqualArea).unwrap(),
        ))
    };
    let expect = floor_radiance(&lat_long);
    strategies_agree(
        "resampled equal-area map",
        |mode| floor_under_sky(resampled(), mode),
        45_000,
        expect,
    );
}

/// A lambert floor (`y = 0`, albedo 0.5) and one emitter of radiance `le` above it, drawn by
/// `mode` to depth 2 (direct light only).
fn floor_under(
    emitter: raycast_core::Solid,
    light: Option<Arc<dyn SampleShape + Send + Sync>>,
    le: f32,
    mode: PathMode,
) -> World {
    let camera =
        Camera::perspective(Vec3A::new(4.0, 1.0, 0.5), Vec3A::ZERO, Vec3A::Y, 30.0).unwrap();
    let mut objects = ObjectList::new();
    objects.push(Box::new(Plane::new(Vec3A::ZERO, Vec3A::Y).unwrap()));
    objects.push(emitter);
    let mut w = World::new(camera, objects);
    w.materials = vec![
        Material::lambert(Vec3::splat(0.5)).unwrap(),
        Material::emissive(Vec3::splat(le)).unwrap(),
    ];
    w.object_materials = vec![0, 1];
    if let Some(shape) = light {
        w.area_lights.push(AreaLight {
            object: ObjectId(1),
            prims: 0..=u32::MAX,
            shape,
            radiance: Vec3::splat(le),
            two_sided: false,
        });
    }
    w.integrator = Integrator::Path;
    w.path = PathSettings {
        max_depth: 2,
        rr_depth: 2,
        mode,
    };
    w
}

/// `n` estimates of the radiance leaving the floor's origin toward a low camera.
fn at_origin(w: &World, n: u32) -> (f64, f64) {
    let ray = Ray::new(Vec3A::new(4.0, 1.0, 0.5), Vec3A::new(-4.0, -1.0, -0.5));
    let mut stats = RayStats::default();
    let v: Vec<f32> = (0..n)
        .map(|k| w.trace(&ray, &mut Sampler::new(3, k, 11), &mut stats).0.x)
        .collect();
    assert!(stats.secondary > 0 || stats.shadow > 0);
    mean_se(&v)
}

/// The form factor from a point to a parallel `a × b` rectangle centred `h` above it,
/// `(1/π)∫ cos θ dω`: four rectangles with a corner above the point (Howell's catalogue of
/// configuration factors, a differential area to a parallel rectangle); the floor's
/// radiance is `ρ·L` times it.
fn rectangle_factor(a: f64, b: f64, h: f64) -> f64 {
    let (x, y) = (a / 2.0 / h, b / 2.0 / h);
    let (sx, sy) = ((1.0 + x * x).sqrt(), (1.0 + y * y).sqrt());
    4.0 / TAU * (x / sx * (y / sx).atan() + y / sy * (x / sy).atan())
}

/// Every strategy's estimate of the floor's radiance under `make(mode)` against `expect`
/// (`n` samples each).
fn strategies_agree(what: &str, make: impl Fn(PathMode) -> World, n: u32, expect: f64) {
    for mode in [PathMode::Mis, PathMode::NeeOnly, PathMode::BsdfOnly] {
        let est = at_origin(&make(mode), n);
        assert_estimate(&format!("{what}, {mode:?}"), est, expect, 1e-4 * expect);
    }
}

#[test]
fn strategies_agree_under_a_sphere_light() {
    // A sphere of radius R centred h above: the floor's radiance is ρ·L·(R/h)².
    let make = |mode| {
        let s = Sphere::new(Vec3A::new(0.0, 1.0, 0.0), 0.6).unwrap();
        floor_under(raycast_core::Solid::new(s), Some(Arc::new(s)), 2.0, mode)
    };
    strategies_agree("sphere", make, 40_000, 0.5 * 2.0 * 0.36);
}

#[test]
fn strategies_agree_under_a_quad_light() {
    // A 2 × 1.6 quad one unit up, facing down (e_u × e_v along −y).
    let make = |mode| {
        let q = Quad::new(
            Vec3A::new(-1.0, 1.0, -0.8),
            Vec3A::new(2.0, 0.0, 0.0),
            Vec3A::new(0.0, 0.0, 1.6),
        )
        .unwrap();
        assert!(q.normal().y < -0.99);
        floor_under(raycast_core::Solid::new(q), Some(Arc::new(q)), 2.0, mode)
    };
    strategies_agree(
        "quad",
        make,
        30_000,
        0.5 * 2.0 * rectangle_factor(2.0, 1.6, 1.0),
    );
}

/// The 2 × 1.6 quad of `strategies_agree_under_a_quad_light`, one unit up, facing `+y`
/// (away from the floor) or `−y`, of radiance 2, one- or two-sided: its area light made by
/// [`World::add_area_light`] from its material.
fn floor_under_quad(up: bool, two_sided: bool, mode: PathMode) -> World {
    let (corner, eu, ev) = (
        Vec3A::new(-1.0, 1.0, -0.8),
        Vec3A::new(2.0, 0.0, 0.0),
        Vec3A::new(0.0, 0.0, 1.6),
    );
    let q = if up {
        Quad::new(corner, ev, eu)
    } else {
        Quad::new(corner, eu, ev)
    }
    .unwrap();
    assert_eq!(q.normal().y > 0.99, up);
    let mut w = floor_under(raycast_core::Solid::new(q), None, 2.0, mode);
    if two_sided {
        w.materials[1] = Material::emissive_two_sided(Vec3::splat(2.0)).unwrap();
    }
    assert!(w.add_area_light(ObjectId(1), 0..=u32::MAX, Arc::new(q)));
    w
}

#[test]
fn a_two_sided_quad_light_lights_the_floor_from_behind_as_from_the_front() {
    // Facing away from the floor, a two-sided quad lights it as one facing it does, by
    // light sampling, BSDF sampling and MIS alike; one-sided and facing away, not at all.
    let expect = 0.5 * 2.0 * rectangle_factor(2.0, 1.6, 1.0);
    for up in [true, false] {
        let what = format!("two-sided quad facing {}", if up { "up" } else { "down" });
        strategies_agree(
            &what,
            |mode| floor_under_quad(up, true, mode),
            30_000,
            expect,
        );
    }
    for mode in [PathMode::Mis, PathMode::NeeOnly, PathMode::BsdfOnly] {
        let (mean, _) = at_origin(&floor_under_quad(true, false, mode), 2_000);
        assert_eq!(mean, 0.0, "{mode:?}: a one-sided quad facing away");
    }
    let w = floor_under_quad(true, true, PathMode::Mis);
    assert!(w.area_lights()[0].two_sided && w.materials[1].two_sided());
    assert!(!floor_under_quad(true, false, PathMode::Mis).area_lights()[0].two_sided);
}

#[test]
fn strategies_agree_under_a_disk_light() {
    // A disk of radius R facing down h above, coaxial: the factor is R²/(R² + h²).
    let make = |mode| {
        let placed = Transformed {
            // The disk at local z = −1 turned a quarter about x: at y = 1, normal −y.
            shape: Disk::new(1.0, 0.0, -1.0, 360.0).unwrap(),
            transform: Transform::rotate(Vec3::X, 90.0).unwrap(),
        };
        floor_under(
            raycast_core::Solid::new(placed),
            Some(Arc::new(placed)),
            2.0,
            mode,
        )
    };
    strategies_agree("disk", make, 30_000, 0.5 * 2.0 * 0.5);
}

#[test]
fn strategies_agree_under_a_cuboid_light() {
    // Only the bottom face (2 × 1.6, one unit up) is in view of the point below its centre;
    // light sampling draws on all six.
    let make = |mode| {
        let b = Cuboid::new(Vec3A::new(-1.0, 1.0, -0.8), Vec3A::new(1.0, 1.5, 0.8)).unwrap();
        floor_under(raycast_core::Solid::new(b), Some(Arc::new(b)), 2.0, mode)
    };
    strategies_agree(
        "cuboid",
        make,
        60_000,
        0.5 * 2.0 * rectangle_factor(2.0, 1.6, 1.0),
    );
}

#[test]
fn strategies_agree_under_a_triangle_light() {
    // The same rectangle as the quad's, as three triangles of unequal area (a fan from a
    // point on one edge), facing down.
    let make = |mode| {
        let data = MeshData {
            positions: vec![
                Vec3A::new(-1.0, 1.0, -0.8),
                Vec3A::new(1.0, 1.0, -0.8),
                Vec3A::new(1.0, 1.0, 0.8),
                Vec3A::new(-1.0, 1.0, 0.8),
                Vec3A::new(0.3, 1.0, -0.8),
            ],
            indices: vec![[4, 1, 2], [4, 2, 3], [4, 3, 0]],
            ..MeshData::default()
        };
        let mesh = raycast_mesh::Mesh::new(data, MeshOptions::default()).unwrap();
        let light = TriangleLight::from_mesh(&mesh, &Transform::IDENTITY, None);
        assert!(mesh.data().indices.len() == 3 && light.area() > 3.19);
        floor_under(
            raycast_core::Solid::new(mesh),
            Some(Arc::new(light)),
            2.0,
            mode,
        )
    };
    strategies_agree(
        "triangles",
        make,
        30_000,
        0.5 * 2.0 * rectangle_factor(2.0, 1.6, 1.0),
    );
}

/// The red radiance of a lambert floor (`y = 0`, albedo ½) under `env`, ρ/π ∫ L(ω) cos θ dω
/// over the upper hemisphere: by the midpoint rule on a fine (θ, φ) grid in f64 (a map is
/// constant per texel, so the rule converges as the grid's step).
fn floor_radiance(env: &Environment) -> f64 {
    let e = midpoint(PI / 2.0, 600, 1200, |d, theta| {
        f64::from(env.radiance(d).x) * theta.cos()
    });
    0.5 / PI * e
}

#[test]
fn strategies_agree_under_the_environment_map() {
    let expect = floor_radiance(&env_map(4.0));
    let make = |mode| floor_under_sky(env_map(4.0), mode);
    strategies_agree("environment map", make, 45_000, expect);
}

#[test]
fn strategies_agree_under_two_lights() {
    // The sphere light of the test above under a constant sky of radiance c: each is
    // chosen with probability ½, and the floor sees the sky wherever the sphere does not
    // hide it, ρ·(L·sin²α + c·(1 − sin²α)) with sin²α = (R/h)².
    let (le, sky, s2) = (2.0f64, 0.5f64, 0.36f64);
    let make = |mode| {
        let s = Sphere::new(Vec3A::new(0.0, 1.0, 0.0), 0.6).unwrap();
        let mut w = floor_under(
            raycast_core::Solid::new(s),
            Some(Arc::new(s)),
            le as f32,
            mode,
        );
        w.environment = Some(Environment::Constant(Vec3::splat(sky as f32)));
        w
    };
    let expect = 0.5 * (le * s2 + sky * (1.0 - s2));
    strategies_agree("sphere and sky", make, 40_000, expect);
}

/// A lambert floor (`y = 0`, albedo 0.5) under the environment `env` alone, drawn by `mode`
/// to depth 2 (direct light only).
fn floor_under_sky(env: Environment, mode: PathMode) -> World {
    let camera =
        Camera::perspective(Vec3A::new(4.0, 1.0, 0.5), Vec3A::ZERO, Vec3A::Y, 30.0).unwrap();
    let mut objects = ObjectList::new();
    objects.push(Box::new(Plane::new(Vec3A::ZERO, Vec3A::Y).unwrap()));
    let mut w = World::new(camera, objects);
    w.materials = vec![Material::lambert(Vec3::splat(0.5)).unwrap()];
    w.object_materials = vec![0];
    w.environment = Some(env);
    w.integrator = Integrator::Path;
    w.path = PathSettings {
        max_depth: 2,
        rr_depth: 2,
        mode,
    };
    w
}

#[test]
fn only_a_lit_environment_is_light_sampled() {
    // A constant sky or a map is lit unless it is zero or scaled to zero; what is lit gets
    // light-sampling draws (shadow rays toward it: about half of a sky's uniform draws
    // arrive above the floor), what is black gets none, and its sky stays black.
    let texture = || Texture::new(2, 1, vec![Vec3::ONE, Vec3::splat(0.5)]).unwrap();
    let map = |scale: f32| Environment::Map(Box::new(EnvMap::new(texture(), scale)));
    for (name, env, lit) in [
        ("sky", Environment::Constant(Vec3::new(0.0, 0.0, 0.3)), true),
        ("map", map(1.5), true),
        ("black sky", Environment::Constant(Vec3::ZERO), false),
        ("map scaled to zero", map(0.0), false),
    ] {
        assert_eq!(env.is_black(), !lit, "{name}");
        let w = floor_under_sky(env, PathMode::NeeOnly);
        let ray = Ray::new(Vec3A::new(4.0, 1.0, 0.5), Vec3A::new(-4.0, -1.0, -0.5));
        let mut stats = RayStats::default();
        let mut sum = Vec3::ZERO;
        for k in 0..400 {
            sum += w.trace(&ray, &mut Sampler::new(3, k, 11), &mut stats).0;
        }
        if lit {
            assert!(
                (100..300).contains(&stats.shadow) && sum.max_element() > 0.0,
                "{name}: {stats:?} {sum}"
            );
        } else {
            assert!(
                stats.shadow == 0 && sum == Vec3::ZERO,
                "{name}: {stats:?} {sum}"
            );
        }
    }
}

#[test]
fn what_a_mirror_shows_counts_whole_under_every_strategy() {
    // Light sampling cannot reach a light across a mirror's delta bounce, so a light or
    // the sky seen in a mirror weighs 1 under every strategy: reflectance × radiance,
    // the same for every sample. The ray goes straight down onto the mirror floor, under
    // the sphere light's centre (radius 0.6 at y = 1), and back up.
    let ray = Ray::new(Vec3A::new(0.1, 0.3, 0.0), -Vec3A::Y);
    for mode in [PathMode::Mis, PathMode::NeeOnly, PathMode::BsdfOnly] {
        let s = Sphere::new(Vec3A::new(0.0, 1.0, 0.0), 0.6).unwrap();
        let mut lit = floor_under(raycast_core::Solid::new(s), Some(Arc::new(s)), 2.0, mode);
        lit.materials[0] = Material::mirror(Vec3::splat(0.9)).unwrap();
        let mut sky = floor_under_sky(Environment::Constant(Vec3::splat(0.5)), mode);
        sky.materials[0] = Material::mirror(Vec3::splat(0.9)).unwrap();
        for (w, want) in [(&lit, 1.8f32), (&sky, 0.45)] {
            for k in 0..8 {
                let (c, _) = w.trace(&ray, &mut Sampler::new(1, k, 2), &mut RayStats::default());
                assert!(
                    (c - Vec3::splat(want)).abs().max_element() < 1e-5,
                    "{mode:?}: {c}, want {want}"
                );
            }
        }
    }
}

#[test]
fn point_and_area_lights_are_sampled_together() {
    // The sphere light of `strategies_agree_under_a_sphere_light` and a point light of
    // intensity I at (2, 1.5, 0), whose ray to the origin passes the sphere 0.8 from its
    // centre (radius 0.6): ρ·L·(R/h)² + ρ/π·I·cos θ/d² with cos θ = 0.6, d² = 6.25. Each
    // light is chosen with probability ½. BSDF sampling cannot find a point light, so
    // only the strategies that sample lights are compared.
    let (le, i) = (2.0f64, 10.0f64);
    let expect = 0.5 * le * 0.36 + 0.5 / PI * i * 0.6 / 6.25;
    for mode in [PathMode::Mis, PathMode::NeeOnly] {
        let s = Sphere::new(Vec3A::new(0.0, 1.0, 0.0), 0.6).unwrap();
        let mut w = floor_under(
            raycast_core::Solid::new(s),
            Some(Arc::new(s)),
            le as f32,
            mode,
        );
        w.lights = vec![Light::point(Vec3A::new(2.0, 1.5, 0.0), Vec3::splat(i as f32)).unwrap()];
        let est = at_origin(&w, 40_000);
        assert_estimate(
            &format!("point and sphere, {mode:?}"),
            est,
            expect,
            1e-4 * expect,
        );
    }
}

/// The sphere light of `floor_under`'s tests with solid-angle samples of density 0, as a
/// user's shape may return (the trait does not forbid it): such a sample cannot be weighed.
struct ZeroDensity(Sphere);

impl SampleShape for ZeroDensity {
    fn area(&self) -> f32 {
        self.0.area()
    }
    fn sample_area(&self, u: Vec2) -> Option<ShapeSample> {
        self.0.sample_area(u)
    }
    fn pdf_area(&self, p: Vec3A, n: Vec3A) -> f32 {
        self.0.pdf_area(p, n)
    }
    fn sample_solid_angle(&self, reference: Vec3A, u: Vec2) -> Option<ShapeSample> {
        let s = self.0.sample_solid_angle(reference, u)?;
        Some(ShapeSample { pdf: 0.0, ..s })
    }
}

#[test]
fn light_samples_of_zero_density_are_skipped() {
    // By light sampling alone, a light whose every sample has density 0 gives the floor
    // nothing (and no infinity from dividing by it).
    let s = Sphere::new(Vec3A::new(0.0, 1.0, 0.0), 0.6).unwrap();
    let w = floor_under(
        raycast_core::Solid::new(s),
        Some(Arc::new(ZeroDensity(s))),
        2.0,
        PathMode::NeeOnly,
    );
    let ray = Ray::new(Vec3A::new(4.0, 1.0, 0.5), Vec3A::new(-4.0, -1.0, -0.5));
    for k in 0..200 {
        let (c, _) = w.trace(&ray, &mut Sampler::new(3, k, 11), &mut RayStats::default());
        assert_eq!(c, Vec3::ZERO, "sample {k}");
    }
}

#[test]
fn the_phong_model_is_lit_by_area_lights_as_its_formula_says() {
    // The Phong integrator weighs one solid-angle sample of each area light by the model's
    // terms over its density, an estimate of k_d·∫ L_e cos θ dω: under the sphere light
    // (radius R, h above) that is k_d·L_e·π·(R/h)², one shadow ray per sample. The point
    // seen, (0.5, 0, 0.2), is off the origin, so a direction taken from the wrong
    // difference of points shows; the ray to it passes the sphere 0.96 from its centre.
    let phong = Material::Phong(Phong::new(Vec3::ZERO, Vec3::splat(0.5), Vec3::ZERO, 1.0).unwrap());
    let lit = |light: Arc<dyn SampleShape + Send + Sync>, emitter: raycast_core::Solid| {
        let mut w = floor_under(emitter, Some(light), 2.0, PathMode::Mis);
        w.materials[0] = phong;
        w.integrator = Integrator::Phong;
        let ray = Ray::new(Vec3A::new(4.0, 1.0, 0.5), Vec3A::new(-3.5, -1.0, -0.3));
        let mut stats = RayStats::default();
        let v: Vec<f32> = (0..4_000)
            .map(|k| w.trace(&ray, &mut Sampler::new(3, k, 11), &mut stats).0.x)
            .collect();
        (v, stats)
    };
    let s = Sphere::new(Vec3A::new(0.5, 1.0, 0.2), 0.6).unwrap();
    let (v, stats) = lit(Arc::new(s), raycast_core::Solid::new(s));
    assert_estimate(
        "phong under a sphere",
        mean_se(&v),
        0.5 * 2.0 * PI * 0.36,
        1e-4,
    );
    assert_eq!(stats.shadow, 4_000, "{stats:?}");
    // A quad light facing away from the floor (e_u × e_v along +y) sends it nothing; nor
    // does a light whose samples have density 0.
    let q = Quad::new(
        Vec3A::new(-0.5, 1.0, -0.6),
        Vec3A::new(0.0, 0.0, 1.6),
        Vec3A::new(2.0, 0.0, 0.0),
    )
    .unwrap();
    assert!(q.normal().y > 0.99);
    let (v, _) = lit(Arc::new(q), raycast_core::Solid::new(q));
    assert!(v.iter().all(|&x| x == 0.0), "quad's back");
    let (v, _) = lit(Arc::new(ZeroDensity(s)), raycast_core::Solid::new(s));
    assert!(v.iter().all(|&x| x == 0.0), "zero density");
}
