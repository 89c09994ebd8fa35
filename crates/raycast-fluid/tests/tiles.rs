//! Tiles: the blocks the surface cannot reach, stored as their value range only. The tiled
//! grid must give the same hits, normals, crossings and inside tests bit for bit as the
//! untiled one, and a tank's interior must be stored as tiles.

use glam::{DVec3, I64Vec3, Vec3, Vec3A};
use raycast_core::{Crossings, Intersect, Interval, Ray};
use raycast_fluid::{DensityGrid, Fluid, FluidError, FluidParams, Method, Volume, read_particles};
use raycast_testkit::{Rng, tank_frame};
use std::path::PathBuf;

fn dam_break() -> Vec<Vec3> {
    let file = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/fluid/dam_break_frame_23_24389_particles.bgeo");
    read_particles(file).unwrap()
}

/// The untiled and the tiled grid of `p` at `params`.
fn both(p: &[Vec3], params: &FluidParams) -> (DensityGrid, DensityGrid) {
    let (r, c, k, v) = (
        params.radius,
        params.cell_size,
        params.kernel_radius,
        params.volume,
    );
    (
        DensityGrid::build(p, r, c, k, v).unwrap(),
        DensityGrid::build_tiled(p, r, c, k, v, params.iso).unwrap(),
    )
}

/// Rays from three cameras around the box and from points inside it outwards.
fn rays(lo: Vec3A, hi: Vec3A, n: usize, seed: u64) -> Vec<Ray> {
    let (c, ext) = (0.5 * (lo + hi), hi - lo);
    let mut out = Vec::new();
    for eye in [
        c + Vec3A::new(0.3, 0.6, 1.8) * ext,
        c + Vec3A::new(-1.7, 0.4, -0.5) * ext,
        c + Vec3A::new(0.2, 2.0, 0.1) * ext,
    ] {
        let (w, up) = ((c - eye).normalize(), Vec3A::Y);
        let u = w.cross(up).normalize();
        let v = u.cross(w);
        for j in 0..n {
            for i in 0..n {
                let (x, y) = (
                    (i as f32 + 0.5) / n as f32 - 0.5,
                    (j as f32 + 0.5) / n as f32 - 0.5,
                );
                out.push(Ray::new(eye, (w + 0.9 * (x * u + y * v)).normalize()));
            }
        }
    }
    let mut rng = Rng::new(seed);
    for _ in 0..n * n {
        let o = lo + ext * Vec3A::new(rng.f32(), rng.f32(), rng.f32());
        let d = Vec3A::new(rng.sym() as f32, rng.sym() as f32, rng.sym() as f32);
        if let Some(d) = d.try_normalize() {
            out.push(Ray::new(o, d));
        }
    }
    out
}

/// Everything a render reads from a fluid along `rays`, and at points of its box, as bits;
/// and how many hits lie within a block and three points of a tile of `tiles`.
fn trace(f: &Fluid, tiles: &DensityGrid, rays: &[Ray]) -> (Vec<u32>, usize) {
    let mut bits = Vec::new();
    let mut near_tiles = 0;
    let s = f.grid().spacing();
    let mut out = Crossings::new();
    for r in rays {
        match f.intersect(r, Interval::POSITIVE) {
            Some(h) => {
                let sh = f.surface(r, &h);
                bits.push(h.t.to_bits());
                bits.extend(sh.p.to_array().map(f32::to_bits));
                bits.extend(sh.p_error.to_array().map(f32::to_bits));
                bits.extend(sh.normal.to_array().map(f32::to_bits));
                let p = sh.p.as_dvec3();
                for smooth in [false, true] {
                    bits.extend(
                        f.gradient(p, smooth)
                            .to_array()
                            .map(|g| (g as f32).to_bits()),
                    );
                }
                let g = (p / s).floor().as_i64vec3();
                let reach = raycast_fluid::BLOCK + 3;
                if (0..27).any(|e| {
                    let e = I64Vec3::new(e % 3, e / 3 % 3, e / 9) - 1;
                    tiles.is_tile(g + e * reach)
                }) {
                    near_tiles += 1;
                }
            }
            None => bits.push(u32::MAX),
        }
        for macro_cells in [true, false] {
            let (h, st) = f.first_hit_with(r, 0.0, 1e30, Method::Marmitt, macro_cells);
            bits.push(h.map_or(u32::MAX, |(t, _)| (t as f32).to_bits()));
            bits.push(st.cells as u32);
        }
        out.clear();
        f.crossings(r, Interval::POSITIVE, &mut out).unwrap();
        for c in out.iter() {
            bits.push(c.hit.t.to_bits());
            bits.push(u32::from(c.entering));
        }
        bits.push(u32::MAX - 1);
        // The inside test along the ray, in and out of tiles.
        for k in 0..16 {
            let p = r.at(0.05 * k as f32);
            bits.push(u32::from(f.contains(p)));
        }
    }
    (bits, near_tiles)
}

/// The tiled grid gives `untiled`'s hits, points, error bounds, normals (both gradients),
/// crossings and inside tests bit for bit.
fn same_surface(p: &[Vec3], params: &FluidParams, min_tiles: usize) {
    let (plain, tiled) = both(p, params);
    let (ps, ts) = (plain.stats(), tiled.stats());
    assert_eq!(ps.tiles, 0);
    assert!(ts.tiles >= min_tiles, "{ts:?}");
    assert_eq!(ps.blocks, ts.blocks);
    assert_eq!(plain.world_box(), tiled.world_box());
    for smooth in [false, true] {
        let a = Fluid::from_grid(plain.clone(), params.iso, Method::Marmitt, smooth).unwrap();
        let b = Fluid::from_grid(tiled.clone(), params.iso, Method::Marmitt, smooth).unwrap();
        assert_eq!(a.bounds(), b.bounds());
        let bx = a.bounds();
        let rays = rays(bx.min, bx.max, 40, 11);
        let (ta, near) = trace(&a, &tiled, &rays);
        let (tb, _) = trace(&b, &tiled, &rays);
        assert!(near > 50, "only {near} hits near a tile");
        let first = ta.iter().zip(&tb).position(|(x, y)| x != y);
        assert!(
            ta.len() == tb.len() && first.is_none(),
            "differ at {first:?}"
        );
    }
    // No cell the surface crosses reads a tile: the points its normals read (within three
    // of it, one more for safety) lie in dense blocks. Its neighbours' gradients agree bit
    // for bit, and some of these cells lie near tiles.
    let iso32 = params.iso;
    let (lo, hi) = plain.world_box();
    let s = plain.spacing();
    let (glo, ghi) = ((lo / s).round().as_i64vec3(), (hi / s).round().as_i64vec3());
    let f = |g: &DensityGrid| Fluid::from_grid(g.clone(), params.iso, Method::Marmitt, false);
    let (fa, fb) = (f(&plain).unwrap(), f(&tiled).unwrap());
    let (mut crossing, mut near) = (0, 0);
    for z in glo.z..ghi.z {
        for y in glo.y..ghi.y {
            for x in glo.x..ghi.x {
                let c = I64Vec3::new(x, y, z);
                if tiled.is_tile(c) {
                    continue;
                }
                let k: Vec<f32> = (0..8)
                    .map(|n| plain.point(c + I64Vec3::new(n & 1, (n >> 1) & 1, n >> 2)))
                    .collect();
                let (mn, mx) = k
                    .iter()
                    .fold((f32::INFINITY, 0.0f32), |(a, b), &v| (a.min(v), b.max(v)));
                if !(mn <= iso32 && mx >= iso32) {
                    continue;
                }
                crossing += 1;
                // A tile meets the box c − 3 ..= c + 4: blocks are eight points wide, so
                // one of the box's corners lies in it.
                let reads_tile = (0..8)
                    .any(|n| tiled.is_tile(c - 3 + I64Vec3::new(n & 1, (n >> 1) & 1, n >> 2) * 7));
                assert!(!reads_tile, "crossing cell {c} reads a tile");
                // A tile a block away.
                if (0..27)
                    .any(|d| tiled.is_tile(c + (I64Vec3::new(d % 3, d / 3 % 3, d / 9) - 1) * 8))
                {
                    near += 1;
                    for e in [I64Vec3::ZERO, I64Vec3::X, I64Vec3::NEG_Y, I64Vec3::Z] {
                        let q = ((c + e).as_dvec3() + DVec3::new(0.5, 0.37, 0.61)) * s;
                        for smooth in [false, true] {
                            let (ga, gb) = (fa.gradient(q, smooth), fb.gradient(q, smooth));
                            assert_eq!(
                                ga.to_array().map(f64::to_bits),
                                gb.to_array().map(f64::to_bits),
                                "{q}"
                            );
                        }
                    }
                }
            }
        }
    }
    assert!(
        crossing > 1000 && near > 100,
        "{crossing} crossing cells, {near} near tiles"
    );
    // The field itself agrees wherever it is stored; in a tile the tile's value lies on
    // the side of the iso value the field lies on.
    let (lo, hi) = plain.world_box();
    let mut rng = Rng::new(5);
    let iso = f64::from(params.iso);
    for _ in 0..20_000 {
        let q = lo + (hi - lo) * DVec3::new(rng.unit(), rng.unit(), rng.unit());
        let (x, y) = (plain.sample(q), tiled.sample(q));
        let g = (q / plain.spacing()).floor().as_i64vec3();
        if tiled.is_tile(g) {
            assert_eq!(x > iso, y > iso, "{q}");
        } else {
            assert_eq!(x.to_bits(), y.to_bits(), "{q}");
        }
    }
}

#[test]
fn tiled_dam_break_is_bit_identical() {
    let p = dam_break();
    let mut params = FluidParams::new(0.025);
    params.cell_size = 1.0;
    same_surface(&p, &params, 1);
}

#[test]
fn tiled_tank_is_bit_identical() {
    let p = tank_frame(30_000, 0.01, 3);
    let mut params = FluidParams::new(0.01);
    params.cell_size = 1.0;
    same_surface(&p, &params, 10);
    params.cell_size = 0.6;
    params.volume = Volume::Rest;
    params.iso = 0.45;
    same_surface(&p, &params, 10);
}

#[test]
fn a_tank_interior_is_stored_as_tiles() {
    // The tank's body alone: cut flat below the troughs of its waves, without the spray.
    let p = tank_frame(200_000, 0.01, 4);
    let (lo, hi) = p
        .iter()
        .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(a, b), q| {
            (a.min(*q), b.max(*q))
        });
    let top = lo.y + 0.43 * (hi.x - lo.x);
    let p: Vec<Vec3> = p.into_iter().filter(|q| q.y < top).collect();
    let mut params = FluidParams::new(0.01);
    params.cell_size = 1.0;
    let (plain, tiled) = both(&p, &params);
    let (ps, ts) = (plain.stats(), tiled.stats());
    assert_eq!(ps.bytes, ps.untiled_bytes);
    assert_eq!(ts.untiled_bytes, ps.bytes);
    assert_eq!(ts.bytes, ts.block_bytes + ts.tile_bytes + ts.table_bytes);
    assert!(
        3 * ts.bytes < 2 * ps.bytes,
        "{} of {} bytes",
        ts.bytes,
        ps.bytes
    );
    // Every point two blocks in from the tank's walls, floor and top is in a tile.
    let s = tiled.spacing();
    let b = 2.0 * raycast_fluid::BLOCK as f64;
    let (glo, ghi) = (
        (lo.as_dvec3() / s + b).ceil().as_i64vec3(),
        (DVec3::new(f64::from(hi.x), f64::from(top), f64::from(hi.z)) / s - b).as_i64vec3(),
    );
    let mut n = 0;
    for z in (glo.z..ghi.z).step_by(3) {
        for y in (glo.y..ghi.y).step_by(3) {
            for x in (glo.x..ghi.x).step_by(3) {
                let g = I64Vec3::new(x, y, z);
                assert!(tiled.is_tile(g) && !plain.is_tile(g), "{g}");
                n += 1;
            }
        }
    }
    assert!(n > 1000, "{n}");
    // The mapping holds less at its peak when the tiles are chosen as it goes.
    assert!(
        ts.memory.mapping < ps.memory.mapping,
        "{:?} {:?}",
        ts.memory,
        ps.memory
    );
    // One sorted copy of the positions, nothing more.
    assert!(ts.memory.neighbours > 0 && ts.memory.particles == 12 * p.len());
}

#[test]
fn tiled_grid_is_the_same_for_any_thread_count() {
    let p = tank_frame(20_000, 0.01, 9);
    let build = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| DensityGrid::build_tiled(&p, 0.01, 1.0, 4.0, Volume::Sph, 0.6).unwrap())
    };
    let (a, b) = (build(1), build(2));
    assert_eq!(a.stats(), b.stats());
    let (lo, hi) = a.world_box();
    let (lo, hi) = (
        (lo / a.spacing()).as_i64vec3(),
        (hi / a.spacing()).as_i64vec3(),
    );
    let mut n = 0;
    for z in lo.z..hi.z {
        for y in lo.y..hi.y {
            for x in lo.x..hi.x {
                let g = I64Vec3::new(x, y, z);
                assert_eq!(a.point(g).to_bits(), b.point(g).to_bits(), "{g}");
                n += usize::from(a.is_tile(g));
            }
        }
    }
    assert!(n > 0);
}

#[test]
fn a_grid_tiled_for_one_iso_refuses_another() {
    let p = tank_frame(3_000, 0.01, 1);
    let g = DensityGrid::build_tiled(&p, 0.01, 1.0, 4.0, Volume::Sph, 0.6).unwrap();
    assert_eq!(g.tiled_for(), Some(0.6));
    let e = Fluid::from_grid(g.clone(), 0.5, Method::Marmitt, false).unwrap_err();
    assert_eq!(
        e,
        FluidError::TiledForIso {
            tiled: 0.6,
            iso: 0.5
        }
    );
    assert_eq!(e.parameter(), Some("iso"));
    assert!(Fluid::from_grid(g, 0.6, Method::Marmitt, false).is_ok());
    let e = DensityGrid::build_tiled(&p, 0.01, 1.0, 4.0, Volume::Sph, f32::NAN).unwrap_err();
    assert!(matches!(e, FluidError::BadIso(v) if v.is_nan()), "{e}");
}
