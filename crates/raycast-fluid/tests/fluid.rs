//! The fluid crate's tests: readers on the real frames, the kernel and the density field,
//! per-cell roots on hard cells against an f64 reference, the walk against brute force,
//! and the conformance suite.

use glam::{DVec3, I64Vec3, Vec2, Vec3, Vec3A};
use proptest::prelude::*;
use raycast_core::{Crossings, Intersect, Interval, Ray};
use raycast_fluid::{
    CubicSpline, DensityGrid, Fluid, FluidParams, Format, ReadError, Volume, parse_particles,
    profile, read_particles,
};
use raycast_fluid::{Method, cell_cubic, eval, first_root};
use raycast_testkit::fluid::{ParticleSet, arb_particle_set};
use raycast_testkit::{Check, Config, Conformance, check_conformance};
use std::path::PathBuf;

const R: f32 = 0.025;

fn asset(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/fluid")
        .join(name)
}

// ---------------------------------------------------------------------------------------
// Readers

#[test]
fn real_frames_read_with_their_particle_counts() {
    for (file, n) in [
        ("bunny_frame_14_7705_particles.vtk", 7706),
        ("dam_break_frame_23_24389_particles.bgeo", 24389),
        ("cube_2366_particles.vtk", 2366),
    ] {
        let p = read_particles(asset(file)).unwrap();
        assert_eq!(p.len(), n, "{file}");
        // Real data: a box of a few dozen radii, nothing at the origin by accident.
        let lo = p.iter().fold(Vec3::INFINITY, |a, b| a.min(*b));
        let hi = p.iter().fold(Vec3::NEG_INFINITY, |a, b| a.max(*b));
        let ext = (hi - lo).max_element();
        assert!(ext > 10.0 * R && ext < 1000.0 * R, "{file}: extent {ext}");
    }
}

#[test]
fn lattice_cube_is_a_lattice_at_spacing_2r() {
    let p = read_particles(asset("cube_2366_particles.vtk")).unwrap();
    // Nearest-neighbour distance of a few particles is 2r.
    for a in p.iter().step_by(97) {
        let d = p
            .iter()
            .filter(|b| *b != a)
            .map(|b| (*b - *a).length())
            .fold(f32::INFINITY, f32::min);
        assert!((d - 2.0 * R).abs() < 1e-4, "{d}");
    }
}

/// Every truncation of a file is an error naming the file, never a panic.
fn truncations_fail_cleanly(name: &str, format: Format) {
    let bytes = std::fs::read(asset(name)).unwrap();
    let full = parse_particles(name, format, &bytes).unwrap();
    // Every cut in the header, then cuts spread over the data (not on a whole record).
    let mut cuts: Vec<usize> = (0..300.min(bytes.len())).collect();
    cuts.extend((1..200).map(|k| k * bytes.len() / 200 + 1));
    for cut in cuts {
        if cut >= bytes.len() {
            continue;
        }
        match parse_particles(name, format, &bytes[..cut]) {
            Err(e) => {
                let msg = e.to_string();
                assert!(msg.starts_with(name), "{msg}");
                assert!(msg.contains("byte") || msg.contains("line"), "{msg}");
            }
            // A cut inside the trailing bytes after the last point may still read whole.
            Ok(p) => assert_eq!(p.len(), full.len(), "cut {cut} of {name} read {}", p.len()),
        }
    }
}

#[test]
fn truncated_vtk_is_an_error_with_offset() {
    truncations_fail_cleanly("cube_2366_particles.vtk", Format::Vtk);
    let bytes = std::fs::read(asset("cube_2366_particles.vtk")).unwrap();
    let e = parse_particles("c.vtk", Format::Vtk, &bytes[..1000]).unwrap_err();
    let ReadError::At { offset, .. } = e else {
        panic!("{e}")
    };
    // The cut point record starts at a multiple of 12 bytes after the header.
    assert!(offset <= 1000 && offset + 12 > 1000, "{offset}");
}

#[test]
fn truncated_bgeo_is_an_error() {
    truncations_fail_cleanly("dam_break_frame_23_24389_particles.bgeo", Format::Bgeo);
}

#[test]
fn malformed_headers_are_errors() {
    let e = parse_particles(
        "x.vtk",
        Format::Vtk,
        b"# vtk DataFile Version 4.1\nt\nBINARY\nDATASET POLYDATA\nPOINTS many float\n",
    )
    .unwrap_err();
    assert!(matches!(e, ReadError::At { offset: 53, .. }), "{e}");
    let e = parse_particles("x.bgeo", Format::Bgeo, b"BgeoV\0\0\0\x04").unwrap_err();
    assert!(e.to_string().contains("version 4"), "{e}");
    let e = parse_particles(
        "x.ply",
        Format::Ply,
        b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n",
    )
    .unwrap_err();
    assert!(matches!(e, ReadError::Line { line: 5, .. }), "{e}");
    let e = parse_particles("x.xyz", Format::Xyz, b"1 2 3\n\n# c\n4 five 6\n").unwrap_err();
    assert!(matches!(e, ReadError::Line { line: 4, .. }), "{e}");
    let e = read_particles("/nonexistent/particles.vtk").unwrap_err();
    assert!(e.to_string().contains("/nonexistent/particles.vtk"));
}

fn ply_bytes(p: &[Vec3], format: &str) -> Vec<u8> {
    // A face element after the vertices and an extra property, so the reader must skip.
    let mut out = format!(
        "ply\nformat {format} 1.0\ncomment test\nelement vertex {}\nproperty float x\nproperty double y\nproperty uchar id\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n",
        p.len()
    )
    .into_bytes();
    for v in p {
        match format {
            "ascii" => out.extend(format!("{} {} 7 {}\n", v.x, v.y, v.z).bytes()),
            "binary_little_endian" => {
                out.extend(v.x.to_le_bytes());
                out.extend(f64::from(v.y).to_le_bytes());
                out.push(7);
                out.extend(v.z.to_le_bytes());
            }
            _ => {
                out.extend(v.x.to_be_bytes());
                out.extend(f64::from(v.y).to_be_bytes());
                out.push(7);
                out.extend(v.z.to_be_bytes());
            }
        }
    }
    match format {
        "ascii" => out.extend(b"3 0 1 2\n"),
        "binary_little_endian" => {
            out.push(3);
            for i in 0..3i32 {
                out.extend(i.to_le_bytes());
            }
        }
        _ => {
            out.push(3);
            for i in 0..3i32 {
                out.extend(i.to_be_bytes());
            }
        }
    }
    out
}

#[test]
fn ply_and_xyz_read_back_the_bunny_frame() {
    let p = read_particles(asset("bunny_frame_14_7705_particles.vtk")).unwrap();
    let p = &p[..500];
    for f in ["ascii", "binary_little_endian", "binary_big_endian"] {
        let bytes = ply_bytes(p, f);
        let q = parse_particles("b.ply", Format::detect("b.ply".as_ref(), &bytes), &bytes).unwrap();
        assert_eq!(q.as_slice(), p, "{f}");
        // Truncated in the data.
        let e = parse_particles("b.ply", Format::Ply, &bytes[..bytes.len() - 40]).unwrap_err();
        assert!(e.to_string().starts_with("b.ply: "), "{e}");
    }
    let text: String = p
        .iter()
        .map(|v| format!("{} {} {}\n", v.x, v.y, v.z))
        .collect();
    let q = parse_particles("b.xyz", Format::Xyz, text.as_bytes()).unwrap();
    assert_eq!(q.as_slice(), p);
}

// ---------------------------------------------------------------------------------------
// Kernel and density

#[test]
fn kernel_integrates_to_one() {
    for h in [0.1f32, 1.0, 4.0 * R] {
        let w = CubicSpline::new(h);
        // 4π ∫₀ʰ r² W(r) dr by Simpson's rule on 20 000 intervals (f64 sum).
        let n = 20_000;
        let step = f64::from(h) / f64::from(n);
        let mut sum = 0.0;
        for i in 0..=n {
            let r = f64::from(i) * step;
            let k = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            sum += k * r * r * f64::from(w.eval(r as f32));
        }
        let integral = 4.0 * std::f64::consts::PI * sum * step / 3.0;
        assert!((integral - 1.0).abs() < 1e-5, "h = {h}: {integral}");
    }
}

/// The root of the kernel profile at 0.6: `1 − 6q² + 6q³ = 0.6`, by bisection in f64.
fn profile_root(iso: f64) -> f64 {
    let (mut a, mut b) = (0.0f64, 0.5f64);
    for _ in 0..100 {
        let m = 0.5 * (a + b);
        let v = 1.0 + 6.0 * m * m * (m - 1.0);
        if v > iso { a = m } else { b = m }
    }
    0.5 * (a + b)
}

#[test]
fn isolated_particle_is_a_sphere_of_radius_1_2444_r() {
    let q = profile_root(0.6);
    assert!((4.0 * q - 1.2444).abs() < 1e-4, "{}", 4.0 * q);
    assert!((f64::from(profile(q as f32)) - 0.6).abs() < 1e-6);
    let c = Vec3::new(0.31, -0.17, 0.05);
    let mut errs = vec![];
    for cell in [0.5f32, 0.25, 0.125] {
        let mut params = FluidParams::new(R);
        params.cell_size = cell;
        let f = Fluid::from_particles(&[c], &params).unwrap();
        let mut worst = 0.0f64;
        for i in 0..200 {
            let uv = Vec2::new((i % 20) as f32 / 20.0 + 0.02, (i / 20) as f32 / 10.0 + 0.03);
            let dir = raycast_testkit::params::unit_from_uv(uv).as_vec3a();
            let o = Vec3A::from(c) + dir * (10.0 * R);
            let hit = f.intersect(&Ray::new(o, -dir), Interval::POSITIVE).unwrap();
            let radius = 10.0 * f64::from(R) - f64::from(hit.t);
            worst = worst.max((radius / f64::from(R) - 4.0 * q).abs());
        }
        errs.push(worst);
    }
    // The trilinear interpolant's error is second order in the cell size: a few percent
    // of r at the default 0.5r, falling about fourfold per halving.
    println!("radius error at cell 0.5r, 0.25r, 0.125r: {errs:?} (units of r)");
    assert!(errs[0] < 0.08, "{errs:?}");
    assert!(
        errs[1] < errs[0] / 2.5 && errs[2] < errs[1] / 2.5,
        "{errs:?}"
    );
}

#[test]
fn lattice_cube_interior_is_flat() {
    let p = read_particles(asset("cube_2366_particles.vtk")).unwrap();
    let lo = p.iter().fold(Vec3::INFINITY, |a, b| a.min(*b));
    let hi = p.iter().fold(Vec3::NEG_INFINITY, |a, b| a.max(*b));
    for volume in [Volume::Rest, Volume::Sph] {
        let g = DensityGrid::build(&p, R, 0.5, 4.0, volume).unwrap();
        let s = g.spacing();
        // Grid points farther than h + r from the cube's faces see a full neighbourhood.
        let margin = 5.0 * R;
        let (mut mn, mut mx, mut n) = (f32::INFINITY, f32::NEG_INFINITY, 0);
        let a = ((lo + margin).as_dvec3() / s).ceil().as_i64vec3();
        let b = ((hi - margin).as_dvec3() / s).floor().as_i64vec3();
        for z in a.z..=b.z {
            for y in a.y..=b.y {
                for x in a.x..=b.x {
                    let v = g.point(I64Vec3::new(x, y, z));
                    mn = mn.min(v);
                    mx = mx.max(v);
                    n += 1;
                }
            }
        }
        assert!(n > 100, "{n} interior points");
        assert!((mx - mn) / mx < 0.02, "{volume:?}: interior {mn}..{mx}");
        assert!(
            (0.95..1.05).contains(&mn),
            "{volume:?}: interior {mn}..{mx}"
        );
    }
}

#[test]
fn density_grid_is_the_same_for_any_thread_count() {
    let p = read_particles(asset("bunny_frame_14_7705_particles.vtk")).unwrap();
    let build = |threads| {
        rayon_pool(threads).install(|| DensityGrid::build(&p, R, 1.5, 4.0, Volume::Sph).unwrap())
    };
    let (a, b) = (build(1), build(3));
    let s = a.spacing();
    let (lo, hi) = a.world_box();
    let (l, h) = ((lo / s).as_i64vec3(), (hi / s).as_i64vec3());
    let mut n = 0;
    for z in l.z..=h.z {
        for y in l.y..=h.y {
            for x in l.x..=h.x {
                let g = I64Vec3::new(x, y, z);
                assert_eq!(a.point(g).to_bits(), b.point(g).to_bits(), "{g}");
                n += usize::from(a.point(g) > 0.0);
            }
        }
    }
    assert!(n > 1000);
}

fn rayon_pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

#[test]
fn sparse_grid_of_a_tall_domain_is_small() {
    // Two drops 4000 r apart: the dense box is tall, the blocks only the drops'.
    let mut p = vec![Vec3::ZERO];
    p.push(Vec3::new(0.0, 4000.0 * R, 0.0));
    let g = DensityGrid::build(&p, R, 0.5, 4.0, Volume::Sph).unwrap();
    let st = g.stats();
    assert!(st.bytes * 50 < st.dense_bytes, "{st:?}");
}

/// Agreement with splashsurf's own implementation: figures computed with pysplashsurf
/// 0.14.1.0 by `assets/fluid/splashsurf_reference.py` (the command is in its docstring).
#[test]
fn densities_agree_with_splashsurf() {
    let text = std::fs::read_to_string(asset("splashsurf_reference.txt")).unwrap();
    let rest = 1000.0f64;
    let (mut n_rho, mut n_field, mut worst_rho, mut worst_field) = (0, 0, 0.0f64, 0.0f64);
    for (name, file) in [
        ("bunny", "bunny_frame_14_7705_particles.vtk"),
        ("dam_break", "dam_break_frame_23_24389_particles.bgeo"),
        ("cube", "cube_2366_particles.vtk"),
    ] {
        let p = read_particles(asset(file)).unwrap();
        let vols = raycast_fluid::sph_volumes(&p, &CubicSpline::new(4.0 * R));
        let grid = DensityGrid::build(&p, R, 0.5, 4.0, Volume::Sph).unwrap();
        for line in text.lines().filter(|l| l.starts_with(&format!("{name} "))) {
            let w: Vec<&str> = line.split_whitespace().collect();
            match w[1] {
                "rho" => {
                    let i: usize = w[2].parse().unwrap();
                    let theirs: f64 = w[3].parse().unwrap();
                    let ours = (2.0 * f64::from(R)).powi(3) * rest / f64::from(vols[i]);
                    worst_rho = worst_rho.max((ours - theirs).abs() / theirs);
                    n_rho += 1;
                }
                _ => {
                    let g = I64Vec3::new(
                        w[2].parse().unwrap(),
                        w[3].parse().unwrap(),
                        w[4].parse().unwrap(),
                    );
                    let theirs: f64 = w[5].parse().unwrap();
                    let ours = f64::from(grid.point(g));
                    worst_field = worst_field.max((ours - theirs).abs() / (theirs.abs() + 1e-3));
                    n_field += 1;
                }
            }
        }
    }
    assert!(n_rho > 300 && n_field == 900, "{n_rho} {n_field}");
    println!("worst relative difference: particle densities {worst_rho:e}, field {worst_field:e}");
    // f32 sums of a few hundred terms against splashsurf's own f64.
    assert!(
        worst_rho < 1e-4,
        "particle densities off by {worst_rho:e} (relative)"
    );
    assert!(worst_field < 1e-4, "field off by {worst_field:e}");
}

// ---------------------------------------------------------------------------------------
// Per-cell roots against an f64 reference

/// The first root of the trilinear field minus iso along `a + u·b`, `u ∈ [0, 1]`, by dense
/// sampling in f64 of the interpolant itself (not the cubic) and bisection.
fn reference_first_root(k: &[f32; 8], iso: f64, a: DVec3, b: DVec3) -> Option<f64> {
    let f = |u: f64| raycast_fluid::trilinear(k, a + u * b) - iso;
    let n = 20_000;
    let mut fa = f(0.0);
    if fa == 0.0 {
        return Some(0.0);
    }
    for i in 1..=n {
        let (u0, u1) = (f64::from(i - 1) / f64::from(n), f64::from(i) / f64::from(n));
        let fb = f(u1);
        if fb == 0.0 {
            return Some(u1);
        }
        if (fa < 0.0) != (fb < 0.0) {
            let (mut lo, mut hi) = (u0, u1);
            for _ in 0..80 {
                let m = 0.5 * (lo + hi);
                if (f(m) < 0.0) == (fa < 0.0) {
                    lo = m
                } else {
                    hi = m
                }
            }
            return Some(0.5 * (lo + hi));
        }
        fa = fb;
    }
    None
}

/// Corners of a cell whose field along the main diagonal is `iso + p(u)` for the cubic
/// `p` given by its values' Bernstein coefficients `[b0, b1, b2, b3]`.
fn diagonal_cell(bern: [f64; 4], iso: f64) -> [f32; 8] {
    let c = |b: f64| (b + iso) as f32;
    // Along x = y = z = u the trilinear field is Σ_k (sum of corners with k ones)·u^k(1−u)^(3−k).
    [
        c(bern[0]),
        c(bern[1]),
        c(bern[1]),
        c(bern[2]),
        c(bern[1]),
        c(bern[2]),
        c(bern[2]),
        c(bern[3]),
    ]
}

/// Bernstein coefficients of `(u − r0)(u − r1)(u − r2)·s`.
fn bernstein_of_roots(r: [f64; 3], s: f64) -> [f64; 4] {
    // Monomial coefficients, then the basis change b_k = Σ_{i≤k} C(k,i)/C(3,i)·a_i.
    let a = [
        -r[0] * r[1] * r[2] * s,
        (r[0] * r[1] + r[0] * r[2] + r[1] * r[2]) * s,
        -(r[0] + r[1] + r[2]) * s,
        s,
    ];
    [
        a[0],
        a[0] + a[1] / 3.0,
        a[0] + 2.0 * a[1] / 3.0 + a[2] / 3.0,
        a[0] + a[1] + a[2] + a[3],
    ]
}

/// One hard case: corners, iso, local segment.
struct Case {
    name: &'static str,
    k: [f32; 8],
    iso: f64,
    a: DVec3,
    b: DVec3,
}

fn hard_cases() -> Vec<Case> {
    let diag = (DVec3::ZERO, DVec3::ONE);
    let mut v = vec![];
    // Corner clip: only the (1,1,1) corner is dense; the ray passes near it, entering and
    // leaving below iso.
    v.push(Case {
        name: "corner clip",
        k: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
        iso: 0.5,
        a: DVec3::new(1.0, 0.6, 1.0),
        b: DVec3::new(-0.5, 0.4, -0.5) * 2.0 * 0.5,
    });
    // Three roots on the diagonal at 0.2, 0.5, 0.8.
    v.push(Case {
        name: "three roots",
        k: diagonal_cell(bernstein_of_roots([0.2, 0.5, 0.8], 1.0), 0.5),
        iso: 0.5,
        a: diag.0,
        b: diag.1,
    });
    // A double root at 0.5 swept by ±1e-7: (u − 0.5)² ∓ 1e-7 on the diagonal (degree 2).
    for (name, e) in [("tangent +1e-7", 1e-7), ("tangent −1e-7", -1e-7)] {
        let a = [0.25 - e, -1.0, 1.0, 0.0]; // (u − ½)² − e in monomials
        let bern = [
            a[0],
            a[0] + a[1] / 3.0,
            a[0] + 2.0 * a[1] / 3.0 + a[2] / 3.0,
            a[0] + a[1] + a[2],
        ];
        v.push(Case {
            name,
            k: diagonal_cell(bern, 0.5),
            iso: 0.5,
            a: diag.0,
            b: diag.1,
        });
    }
    // Axis-parallel ray (the cubic degenerates to a line) and a ray in the face z = 0.
    v.push(Case {
        name: "axis-parallel",
        k: [0.1, 0.9, 0.1, 0.9, 0.1, 0.9, 0.1, 0.9],
        iso: 0.4,
        a: DVec3::new(0.0, 0.3, 0.6),
        b: DVec3::X,
    });
    v.push(Case {
        name: "in a face",
        k: [0.0, 1.0, 1.0, 0.0, 0.5, 0.5, 0.5, 0.5],
        iso: 0.3,
        a: DVec3::new(0.0, 0.1, 0.0),
        b: DVec3::new(1.0, 0.8, 0.0),
    });
    // The iso value equal to a corner value, the ray starting at that corner.
    v.push(Case {
        name: "iso at a corner",
        k: [0.6, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2],
        iso: 0.6,
        a: DVec3::ZERO,
        b: DVec3::new(1.0, 0.5, 0.25),
    });
    // A saddle face: values 1, 0, 0, 1 on z = 0 and the same on z = 1; a ray across it
    // crossing both branches of the hyperbola.
    v.push(Case {
        name: "saddle",
        k: [1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0],
        iso: 0.5,
        a: DVec3::new(0.0, 0.0, 0.5),
        b: DVec3::new(1.0, 1.0, 0.0),
    });
    v.push(Case {
        name: "saddle, off the diagonal",
        k: [1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0],
        iso: 0.45,
        a: DVec3::new(0.0, 0.2, 0.3),
        b: DVec3::new(1.0, 0.7, 0.2),
    });
    v
}

#[test]
fn hard_cells_default_method_misses_nothing() {
    let methods = [
        Method::Linear,
        Method::Neubauer(3),
        Method::Cubic,
        Method::Marmitt,
    ];
    let mut misses = [0; 4];
    for c in hard_cases() {
        let reference = reference_first_root(&c.k, c.iso, c.a, c.b);
        let cu = cell_cubic(&c.k, c.iso, c.a, c.b);
        for (m, method) in methods.iter().enumerate() {
            let got = first_root(&cu, *method).map(|r| r.u);
            let ok = match (got, reference) {
                (Some(g), Some(r)) => (g - r).abs() < 1e-6,
                (None, None) => true,
                _ => false,
            };
            if !ok {
                misses[m] += 1;
            }
            if *method == Method::Marmitt {
                assert!(ok, "{}: marmitt {got:?}, reference {reference:?}", c.name);
            }
        }
        // The cubic is the interpolant: same values along the segment.
        for i in 0..=10 {
            let u = f64::from(i) / 10.0;
            let t = raycast_fluid::trilinear(&c.k, c.a + u * c.b) - c.iso;
            assert!((eval(&cu, u) - t).abs() < 1e-12, "{}", c.name);
        }
    }
    // The cheap methods do miss some of these (counted, reported by the benches).
    println!("misses of linear, neubauer(3), cubic, marmitt: {misses:?}");
    assert!(
        misses[0] > 0,
        "the corner clip and three-root cells defeat one linear step"
    );
}

#[test]
fn grid_far_from_the_origin_is_as_accurate() {
    // One particle 1e5 cells from the origin against the same at the origin.
    let params = FluidParams::new(R);
    let far = Vec3::new(1e5 * 0.5 * R, 0.0, 0.0);
    let mut radii = vec![];
    for c in [Vec3::ZERO, far] {
        let f = Fluid::from_particles(&[c], &params).unwrap();
        let o = Vec3A::from(c) + Vec3A::new(0.013, 0.007, 10.0 * R);
        let hit = f
            .intersect_surface(&Ray::new(o, -Vec3A::Z), Interval::POSITIVE)
            .unwrap();
        let d = (hit.p - Vec3A::from(c)).as_dvec3();
        radii.push(d.length());
        let radial = d.normalize().as_vec3a();
        assert!(
            hit.normal.is_normalized() && hit.normal.dot(radial) > 0.98,
            "{}",
            hit.normal
        );
    }
    // The same surface, to the f32 spacing of the coordinates out there (1250 world
    // units: 1.2e-4), not to the cell size.
    let ulp = f64::from(far.x) * f64::from(f32::EPSILON);
    assert!((radii[0] - radii[1]).abs() < 4.0 * ulp, "{radii:?}");
}

// ---------------------------------------------------------------------------------------
// Traversal against brute force

/// Brute force: every cell of `[lo, hi)` in which `floor(o + t·d)` spends a positive
/// length of `[t0, t1]`, ordered by entry time.
fn brute_cells(o: DVec3, d: DVec3, t0: f64, t1: f64, lo: I64Vec3, hi: I64Vec3) -> Vec<I64Vec3> {
    let mut out = vec![];
    for z in lo.z..hi.z {
        for y in lo.y..hi.y {
            for x in lo.x..hi.x {
                let c = I64Vec3::new(x, y, z);
                let (mut a, mut b) = (t0, t1);
                let mut inside = true;
                for i in 0..3 {
                    if d[i] == 0.0 {
                        inside &= o[i].floor() as i64 == c[i];
                    } else {
                        let (p, q) = (
                            (c[i] as f64 - o[i]) / d[i],
                            ((c[i] + 1) as f64 - o[i]) / d[i],
                        );
                        a = a.max(p.min(q));
                        b = b.min(p.max(q));
                    }
                }
                if inside && b - a > 1e-9 {
                    out.push((a, c));
                }
            }
        }
    }
    out.sort_by(|p, q| p.0.total_cmp(&q.0));
    out.into_iter().map(|p| p.1).collect()
}

fn arb_lattice_ray() -> impl Strategy<Value = (DVec3, DVec3)> {
    // Origins on lattice planes, edges and vertices mixed with general ones; directions
    // with zero components, along diagonals, and general.
    let coord = prop_oneof![
        2 => (-2i32..10).prop_map(f64::from),
        3 => -2.0f64..10.0,
    ];
    let comp = prop_oneof![
        1 => Just(0.0f64),
        1 => Just(1.0f64),
        1 => Just(-1.0f64),
        3 => -1.0f64..1.0,
    ];
    (
        (coord.clone(), coord.clone(), coord),
        (comp.clone(), comp.clone(), comp),
    )
        .prop_map(|((x, y, z), (a, b, c))| (DVec3::new(x, y, z), DVec3::new(a, b, c)))
        .prop_filter("a direction", |(_, d)| d != &DVec3::ZERO)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, failure_persistence: None, rng_seed: proptest::test_runner::RngSeed::Fixed(11), ..ProptestConfig::default() })]

    #[test]
    fn walk_equals_brute_force((o, d) in arb_lattice_ray(), t1 in 0.5f64..20.0) {
        let (lo, hi) = (I64Vec3::ZERO, I64Vec3::new(8, 7, 6));
        let mut got = vec![];
        let mut last_out: Option<f64> = None;
        raycast_fluid::dda::walk(o, d, 0.0, t1, lo, hi, |c, t_in, t_out| {
            // No NaN, no gaps: each interval starts where the last ended.
            assert!(t_in <= t_out && t_in.is_finite() && t_out.is_finite());
            if let Some(l) = last_out {
                assert_eq!(l, t_in);
            }
            last_out = Some(t_out);
            if t_out - t_in > 1e-9 {
                got.push(c);
            }
            false
        });
        let want = brute_cells(o, d, 0.0, t1, lo, hi);
        prop_assert_eq!(got, want);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, failure_persistence: None, rng_seed: proptest::test_runner::RngSeed::Fixed(12), ..ProptestConfig::default() })]

    /// `walk_skip` driven by a distance field visits the cells the plain walk visits that
    /// the field does not let it skip, with the same intervals bit for bit: the visitor
    /// skips by the Chebyshev distance to the nearest of a seeded set of cells (or by less,
    /// `cap`), on rays through lattice planes, edges and vertices and along axes.
    #[test]
    fn walk_skip_is_the_walk_without_the_skipped_cells(
        (o, d) in arb_lattice_ray(),
        t1 in 0.5f64..40.0,
        seed in 0u64..1_000_000,
        cap in 1u32..40,
    ) {
        let (lo, hi) = (I64Vec3::new(-2, -1, 0), I64Vec3::new(14, 11, 10));
        let mut rng = raycast_testkit::Rng::new(seed);
        let n = 1 + rng.below(12);
        let active: Vec<I64Vec3> = (0..n)
            .map(|_| {
                let e = hi - lo;
                lo + I64Vec3::new(
                    rng.below(e.x as usize) as i64,
                    rng.below(e.y as usize) as i64,
                    rng.below(e.z as usize) as i64,
                )
            })
            .collect();
        let dist = |c: I64Vec3| {
            active.iter().map(|&a| (a - c).abs().max_element()).min().unwrap_or(i64::MAX)
        };
        let mut want = vec![];
        raycast_fluid::dda::walk(o, d, 0.0, t1, lo, hi, |c, t_in, t_out| {
            if dist(c) == 0 {
                want.push((c, t_in.to_bits(), t_out.to_bits()));
            }
            false
        });
        let mut got = vec![];
        raycast_fluid::dda::walk_skip(o, d, 0.0, t1, lo, hi, |c, t_in, t_out| {
            match dist(c) {
                0 => {
                    got.push((c, t_in.to_bits(), t_out.to_bits()));
                    raycast_fluid::dda::Step::Next
                }
                r => raycast_fluid::dda::Step::Skip((r.min(i64::from(cap))) as u32),
            }
        });
        prop_assert_eq!(got, want);
    }
}

// ---------------------------------------------------------------------------------------
// The fluid as a solid, and the conformance suite

/// A particle set's surface, for the conformance suite.
#[derive(Debug)]
struct FluidCase {
    fluid: Fluid,
    set: ParticleSet,
}

impl FluidCase {
    fn new(set: ParticleSet) -> Self {
        let mut p = FluidParams::new(set.radius);
        p.cell_size = set.cell_size;
        p.kernel_radius = set.kernel_radius;
        let fluid = Fluid::from_particles(&set.positions, &p).unwrap();
        Self { fluid, set }
    }
}

impl Conformance for FluidCase {
    type Shape = Fluid;
    fn shape(&self) -> &Fluid {
        &self.fluid
    }
    // The trilinear field minus iso, negated so that the inside (field above iso) is
    // negative as the suite wants.
    fn implicit(&self, p: DVec3) -> f64 {
        self.fluid.iso() - self.fluid.grid().sample(p)
    }
    /// Finite differences of the f64 field itself (`Grid::sample`), not the fluid's own
    /// gradient, so a wrong normal in the fluid cannot agree with a wrong reference. Inside
    /// the cell of `p` the trilinear field is a cubic polynomial: central differences with a
    /// step of `1e-6` of the spacing, one-sided next to a cell face (the field is only C⁰
    /// across it, and the fluid takes the gradient of the cell `p` lies in).
    fn gradient(&self, p: DVec3) -> DVec3 {
        let s = self.fluid.grid().spacing();
        let h = 1e-6 * s;
        let lo = (p / s).floor() * s;
        let mut g = DVec3::ZERO;
        for i in 0..3 {
            let (mut a, mut b) = (p, p);
            if p[i] - h < lo[i] {
                b[i] += h;
            } else if p[i] + h >= lo[i] + s {
                a[i] -= h;
            } else {
                a[i] -= h;
                b[i] += h;
            }
            g[i] = (self.implicit(b) - self.implicit(a)) / (b[i] - a[i]);
        }
        g
    }
    fn sample_surface(&self, uv: Vec2) -> Vec3A {
        // Out from a particle (inside) along a direction, bisecting the field.
        let i = ((uv.x * 7919.0) as usize) % self.set.positions.len();
        let c = self.set.positions[i].as_dvec3();
        let dir = raycast_testkit::params::unit_from_uv(uv);
        let (mut a, mut b) = (0.0, 8.0 * f64::from(self.set.radius));
        if self.implicit(c) >= 0.0 {
            return c.as_vec3a();
        }
        for _ in 0..60 {
            let m = 0.5 * (a + b);
            if self.implicit(c + m * dir) < 0.0 {
                a = m
            } else {
                b = m
            }
        }
        (c + a * dir).as_vec3a()
    }
}

#[test]
fn single_drop_conforms() {
    let case = FluidCase::new(ParticleSet {
        positions: vec![Vec3::new(0.1, 0.2, -0.05)],
        radius: R,
        cell_size: 0.5,
        kernel_radius: 4.0,
    });
    let s = check_conformance(&case, &Config::quick()).unwrap_or_else(|e| panic!("{e}"));
    assert_hits(&s);
}

/// Every check saw at least 1/8 of its cases hit the drop (`transform` 1/32: its
/// translations reach 10^8, where f32 loses a small drop), so a run whose cases all miss
/// cannot pass silently.
fn assert_hits(s: &raycast_testkit::Summary) {
    let mut thin = s.thin(1.0 / 8.0);
    thin.retain(|&(c, cases, hits)| c != Check::Transform || hits * 32 < cases);
    assert!(
        thin.is_empty(),
        "checks with few hits (check, cases, hits): {thin:?}\n{s}"
    );
}

#[test]
fn random_particle_sets_conform() {
    let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig {
        cases: 6,
        rng_seed: proptest::test_runner::RngSeed::Fixed(7),
        failure_persistence: None,
        ..ProptestConfig::default()
    });
    runner
        .run(&arb_particle_set(), |set| {
            let case = FluidCase::new(set);
            let s = check_conformance(&case, &Config::quick())
                .map_err(|e| TestCaseError::fail(e.to_string()))?;
            assert_hits(&s);
            Ok(())
        })
        .unwrap();
}

#[test]
fn crossings_alternate_and_agree_with_contains() {
    let p = read_particles(asset("dam_break_frame_23_24389_particles.bgeo")).unwrap();
    let f = Fluid::from_particles(&p, &FluidParams::new(R)).unwrap();
    assert!(f.is_closed());
    let b = f.bounds();
    let mut total = 0;
    for i in 0..200 {
        let fi = i as f32;
        let o = b.center()
            + Vec3A::new((fi * 0.37).sin(), (fi * 0.11).cos(), (fi * 0.23).sin())
                * b.extent()
                * 0.45;
        let d = Vec3A::new((fi * 1.3).cos(), (fi * 0.7).sin(), (fi * 2.1).cos()).normalize();
        let ray = Ray::new(o, d);
        let mut xs = Crossings::new();
        f.crossings(&ray, Interval::POSITIVE, &mut xs).unwrap();
        let mut inside = f.contains(o);
        for w in xs.windows(2) {
            assert!(w[0].hit.t <= w[1].hit.t);
        }
        for x in &xs {
            assert_eq!(
                x.entering, !inside,
                "ray {i}: crossings out of step with contains"
            );
            inside = x.entering;
            total += 1;
        }
        // The first crossing is the closest hit.
        if let (Some(x), Some(h)) = (xs.first(), f.intersect(&ray, Interval::POSITIVE)) {
            assert!(
                (x.hit.t - h.t).abs() <= 1e-5 * h.t.max(1.0),
                "{} vs {}",
                x.hit.t,
                h.t
            );
        }
    }
    assert!(total > 50, "{total} crossings");
}

#[test]
fn macro_cells_change_no_hit_and_skip_cells() {
    // The same rays with and without the block and sub-block levels: the same first hit
    // (bit for bit: the same cell, the same cubic), and fewer cells walked with them.
    let p = read_particles(asset("bunny_frame_14_7705_particles.vtk")).unwrap();
    for cell in [1.5, 0.5] {
        let mut params = FluidParams::new(R);
        params.cell_size = cell;
        let f = Fluid::from_particles(&p, &params).unwrap();
        let b = f.bounds();
        let (mut with, mut without, mut hits) = (0, 0, 0);
        for i in 0..300 {
            let fi = i as f32;
            // From outside the box toward a point of its middle; along the axes, in lattice
            // planes and from lattice points too.
            let target = b.center()
                + Vec3A::new((fi * 0.37).sin(), (fi * 0.11).cos(), (fi * 0.23).sin())
                    * b.extent()
                    * 0.3;
            let d = match i % 4 {
                0 => Vec3A::X,
                1 => Vec3A::new(0.0, 1.0, -1.0).normalize(),
                _ => Vec3A::new((fi * 1.3).cos(), (fi * 0.7).sin(), (fi * 2.1).cos()).normalize(),
            };
            let mut o = target - d * 2.0 * b.extent().length();
            if i % 4 == 3 {
                let s = f.grid().spacing();
                o = ((o.as_dvec3() / s).round() * s).as_vec3a();
            }
            let ray = Ray::new(o, d);
            let (h1, s1) = f.first_hit_with(&ray, 0.0, 1e30, Method::Marmitt, true);
            let (h2, s2) = f.first_hit_with(&ray, 0.0, 1e30, Method::Marmitt, false);
            assert_eq!(
                h1.map(|h| h.0.to_bits()),
                h2.map(|h| h.0.to_bits()),
                "cell {cell}, ray {i}"
            );
            hits += usize::from(h1.is_some());
            with += s1.cells;
            without += s2.cells;
        }
        println!(
            "cell {cell}r: {hits} hits; cells walked {with} with macro-cells, {without} without"
        );
        assert!(hits > 50, "{hits} hits");
        assert!(
            with * 3 < without,
            "cells {with} with macro-cells, {without} without"
        );
    }
}
