//! The fluid surface `{x : ρ(x)/ρ₀ = iso}` of a [`DensityGrid`] as a closed solid (inside:
//! density above iso), walked by a three-level DDA: blocks (8³ cells) whose value range
//! excludes the iso value are skipped whole (with the cube of such blocks their distance
//! field clears), then likewise the sub-blocks (2³ cells) of the others (the two min/max
//! macro-cell levels), and the cells of the remaining sub-blocks walked one by one, those
//! whose corner range holds the iso value (a bit of the block's mask) solved by
//! [`first_root`].

use crate::cell::{CellRoot, Method, all_roots, cell_cubic, first_root};
use crate::dda::{Step, walk, walk_inside, walk_skip};
use crate::grid::{BLOCK, Block, DensityGrid, SUB, SUBS, Volume, trilinear};
use crate::{FluidError, ReadError};
use glam::{DVec3, I64Vec3, Vec2, Vec3, Vec3A};
use raycast_core::{
    Aabb, Crossing, Crossings, CrossingsError, Hit, Intersect, Interval, NO_PRIM, Ray, SurfaceHit,
    gamma, gamma_f64,
};
use std::path::Path;

/// Everything that makes a fluid surface from particles, with the defaults of splashsurf.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FluidParams {
    /// Particle radius `r`, world units.
    pub radius: f32,
    /// Grid spacing in units of `r` (default 0.5).
    pub cell_size: f32,
    /// Kernel support `h` in units of `r` (default 4).
    pub kernel_radius: f32,
    /// Iso value as a fraction of the rest density (default 0.6).
    pub iso: f32,
    /// Particle volumes (default [`Volume::Sph`]).
    pub volume: Volume,
    /// Per-cell root finder (default [`Method::Marmitt`]).
    pub method: Method,
    /// Normals from the gradient interpolated from central differences at the grid points
    /// (continuous across cells) instead of the cell's own analytic gradient.
    pub smooth_normals: bool,
}

impl FluidParams {
    /// The defaults for particles of radius `radius`.
    #[must_use]
    pub const fn new(radius: f32) -> Self {
        Self {
            radius,
            cell_size: 0.5,
            kernel_radius: 4.0,
            iso: 0.6,
            volume: Volume::Sph,
            method: Method::Marmitt,
            smooth_normals: false,
        }
    }
}

/// The least block distance worth a skip: a skip's set-up (the cube's exit and the cell at
/// it, a dozen divisions) costs about what stepping through three or four blocks does, so
/// nearer empty blocks are stepped through (the distances tried are in BENCHMARKS.md, "The
/// fluid cast in a path tracer's rays").
const MIN_SKIP: u8 = 4;

/// Walk statistics of one ray (for the benches).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct WalkStats {
    /// Cells visited.
    pub cells: u64,
    /// Blocks visited (the coarse macro-cell level, 8³ cells).
    pub blocks: u64,
    /// Sub-blocks visited (the fine macro-cell level, 2³ cells).
    pub sub_blocks: u64,
    /// Cells whose corner range holds the iso value: the cells handed to the root finder.
    pub root_tests: u64,
}

/// A fluid isosurface: a closed solid.
#[derive(Clone, Debug)]
pub struct Fluid {
    grid: DensityGrid,
    iso: f64,
    method: Method,
    smooth: bool,
    bounds: Aabb,
    /// Per block of the table, the Chebyshev distance (in blocks) to the nearest block that
    /// can hold the surface ([`DensityGrid::skip_distances`]).
    skip: Vec<u8>,
    /// Per dense block, which of its cells can hold the surface
    /// ([`DensityGrid::cell_masks`]).
    masks: Vec<[u8; SUBS]>,
}

impl Fluid {
    /// The surface of `particles` with `params`.
    ///
    /// # Errors
    /// [`FluidError`] for bad parameters or no particles.
    pub fn from_particles(particles: &[Vec3], params: &FluidParams) -> Result<Self, FluidError> {
        if !(params.iso.is_finite() && params.iso > 0.0) {
            return Err(FluidError::BadIso(params.iso));
        }
        let grid = DensityGrid::build_tiled(
            particles,
            params.radius,
            params.cell_size,
            params.kernel_radius,
            params.volume,
            params.iso,
        )?;
        Self::from_grid(grid, params.iso, params.method, params.smooth_normals)
    }

    /// The surface of a particle file (any [`crate::Format`]) with `params`.
    ///
    /// # Errors
    /// [`FluidLoadError`] when the file or the parameters fail.
    pub fn load(path: impl AsRef<Path>, params: &FluidParams) -> Result<Self, FluidLoadError> {
        let p = crate::read_particles(path)?;
        Ok(Self::from_particles(&p, params)?)
    }

    /// The surface `iso` of an existing grid.
    ///
    /// # Errors
    /// [`FluidError::BadIso`] for an iso value that is not finite and positive, and
    /// [`FluidError::TiledForIso`] for a grid whose tiles were chosen for another iso value
    /// (see [`DensityGrid::build_tiled`]).
    pub fn from_grid(
        grid: DensityGrid,
        iso: f32,
        method: Method,
        smooth: bool,
    ) -> Result<Self, FluidError> {
        if !(iso.is_finite() && iso > 0.0) {
            return Err(FluidError::BadIso(iso));
        }
        if let Some(tiled) = grid.tiled_for().filter(|&t| t.to_bits() != iso.to_bits()) {
            return Err(FluidError::TiledForIso { tiled, iso });
        }
        let (lo, hi) = grid.world_box();
        let bounds = if lo.x <= hi.x {
            let b = Aabb::new(lo.as_vec3a(), hi.as_vec3a());
            b.expand(gamma(2) * b.min.abs().max(b.max.abs()) + Vec3A::splat(f32::MIN_POSITIVE))
        } else {
            Aabb::EMPTY
        };
        Ok(Self {
            skip: grid.skip_distances(iso),
            masks: grid.cell_masks(iso),
            grid,
            iso: f64::from(iso),
            method,
            smooth,
            bounds,
        })
    }

    /// The same surface found by `method`.
    #[must_use]
    pub const fn with_method(mut self, method: Method) -> Self {
        self.method = method;
        self
    }

    /// The density grid.
    #[must_use]
    pub const fn grid(&self) -> &DensityGrid {
        &self.grid
    }

    /// The iso value.
    #[must_use]
    pub const fn iso(&self) -> f64 {
        self.iso
    }

    /// The ray in lattice units (`t` unchanged).
    #[inline]
    fn lattice_ray(&self, ray: &Ray) -> (DVec3, DVec3) {
        let s = self.grid.spacing;
        (ray.origin.as_dvec3() / s, ray.dir.as_dvec3() / s)
    }

    /// Walks the cells of sub-blocks of blocks whose ranges hold the iso value
    /// (`macro_cells`), or every cell of the table (`!macro_cells`), calling
    /// `cell(c, corners, t_in, t_out)` until it returns true. Returns the walk statistics
    /// and whether `cell` stopped it.
    pub(crate) fn walk_cells(
        &self,
        ray: &Ray,
        t0: f64,
        t1: f64,
        macro_cells: bool,
        mut cell: impl FnMut(I64Vec3, &[f32; 8], f64, f64) -> bool,
    ) -> (WalkStats, bool) {
        let g = &self.grid;
        let (o, d) = self.lattice_ray(ray);
        // Lattice coordinates relative to the table's first point: exact power-of-two
        // scalings between the two levels keep their boundary times identical.
        let oc = o - g.base.as_dvec3();
        let mut st = WalkStats::default();
        let iso = self.iso as f32;
        if macro_cells {
            // Blocks, then the sub-blocks of a block whose range holds the iso value, then
            // the cells of such a sub-block, each level's test read from the cell masks.
            let (b, sb) = (BLOCK as f64, SUB as f64);
            let n = BLOCK / SUB;
            let mut stopped = false;
            // A block away from every block that holds the iso value skips the cube of
            // blocks its distance clears.
            let dims = g.dims;
            walk_skip(oc / b, d / b, t0, t1, I64Vec3::ZERO, dims, |k, ta, tb| {
                st.blocks += 1;
                let far = self.skip[(k.x + dims.x * (k.y + dims.y * k.z)) as usize];
                if far >= MIN_SKIP {
                    return Step::Skip(u32::from(far));
                }
                if far > 0 {
                    return Step::Next;
                }
                let Some(Block::Dense(i)) = g.block(k) else {
                    return Step::Next;
                };
                let mask = &self.masks[i];
                let lo = k * n;
                let go = |stop: bool| if stop { Step::Stop } else { Step::Next };
                stopped = walk_inside(oc / sb, d / sb, ta, tb, lo, lo + n, |q, tc, td| {
                    st.sub_blocks += 1;
                    let s = q - lo;
                    let bits = mask[(s.x + n * (s.y + n * s.z)) as usize];
                    if bits == 0 {
                        return Step::Next;
                    }
                    let c = q * SUB;
                    go(walk_inside(
                        oc,
                        d,
                        tc,
                        td,
                        c,
                        c + SUB,
                        |cell_at, t_in, t_out| {
                            st.cells += 1;
                            let l = cell_at - c;
                            if bits >> (l.x + 2 * l.y + 4 * l.z) & 1 == 0 {
                                return Step::Next;
                            }
                            st.root_tests += 1;
                            let gc = cell_at + g.base;
                            go(g.corners(gc).is_some_and(|k| cell(gc, &k, t_in, t_out)))
                        },
                    ))
                });
                if stopped { Step::Stop } else { Step::Next }
            });
            (st, stopped)
        } else {
            // Every cell of the table, each tested by its corners.
            let stopped = walk(
                oc,
                d,
                t0,
                t1,
                I64Vec3::ZERO,
                g.dims * BLOCK,
                |c, t_in, t_out| {
                    st.cells += 1;
                    let gc = c + g.base;
                    match g.corners(gc) {
                        Some(k) => {
                            let (mn, mx) = k
                                .iter()
                                .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &v| {
                                    (a.min(v), b.max(v))
                                });
                            if mn <= iso && mx >= iso {
                                st.root_tests += 1;
                                cell(gc, &k, t_in, t_out)
                            } else {
                                false
                            }
                        }
                        None => false,
                    }
                },
            );
            (st, stopped)
        }
    }

    /// The local segment of the ray in cell `c` from `t_in` to `t_out`: entry point `a` in
    /// the cell's own coordinates and the step `b` to the exit.
    #[inline]
    fn local(&self, ray: &Ray, c: I64Vec3, t_in: f64, t_out: f64) -> (DVec3, DVec3) {
        let (o, d) = self.lattice_ray(ray);
        let oc = o - c.as_dvec3();
        (oc + t_in * d, (t_out - t_in) * d)
    }

    /// The first hit in `[t0, t1]` with `method`, and the walk statistics.
    #[must_use]
    pub fn first_hit_with(
        &self,
        ray: &Ray,
        t0: f64,
        t1: f64,
        method: Method,
        macro_cells: bool,
    ) -> (Option<(f64, CellRoot)>, WalkStats) {
        let mut found = None;
        let (st, _) = self.walk_cells(ray, t0, t1, macro_cells, |c, k, t_in, t_out| {
            let (a, b) = self.local(ray, c, t_in, t_out);
            let cu = cell_cubic(k, self.iso, a, b);
            match first_root(&cu, method) {
                Some(r) => {
                    found = Some((
                        t_in + r.u * (t_out - t_in),
                        CellRoot {
                            u: r.u,
                            width: r.width * (t_out - t_in),
                        },
                    ));
                    true
                }
                None => false,
            }
        });
        (found, st)
    }

    /// The field's gradient (lattice units) at world point `p`: the cell's analytic
    /// trilinear gradient, or with `smooth` the trilinear interpolation of central
    /// differences at the cell's corners.
    #[must_use]
    pub fn gradient(&self, p: DVec3, smooth: bool) -> DVec3 {
        let g = p / self.grid.spacing;
        let cf = g.floor();
        let f = g - cf;
        let c = cf.as_i64vec3();
        if smooth {
            let mut corner = [DVec3::ZERO; 8];
            for (n, v) in corner.iter_mut().enumerate() {
                let q = c + I64Vec3::new((n & 1) as i64, ((n >> 1) & 1) as i64, (n >> 2) as i64);
                let val = |e: I64Vec3| f64::from(self.grid.point(q + e));
                *v = 0.5
                    * DVec3::new(
                        val(I64Vec3::X) - val(-I64Vec3::X),
                        val(I64Vec3::Y) - val(-I64Vec3::Y),
                        val(I64Vec3::Z) - val(-I64Vec3::Z),
                    );
            }
            let comp = |i: usize| -> f64 {
                let k: [f32; 8] = std::array::from_fn(|n| corner[n][i] as f32);
                trilinear(&k, f)
            };
            return DVec3::new(comp(0), comp(1), comp(2));
        }
        let Some(k) = self.grid.corners(c) else {
            return DVec3::ZERO;
        };
        let k = k.map(f64::from);
        let l = |i: usize, x: f64| if i == 0 { 1.0 - x } else { x };
        let s = |i: usize| if i == 0 { -1.0 } else { 1.0 };
        let mut gr = DVec3::ZERO;
        for (n, v) in k.iter().enumerate() {
            let (i, j, m) = (n & 1, (n >> 1) & 1, n >> 2);
            gr.x += v * s(i) * l(j, f.y) * l(m, f.z);
            gr.y += v * l(i, f.x) * s(j) * l(m, f.z);
            gr.z += v * l(i, f.x) * l(j, f.y) * s(m);
        }
        gr
    }

    /// The unit outward normal at `p` (against the gradient). A zero gradient falls back
    /// to the smooth gradient, then to the analytic one, then to `−d` (pointing back along
    /// the ray): never NaN.
    #[must_use]
    pub fn normal(&self, p: DVec3, d: Vec3A) -> Vec3A {
        for smooth in [self.smooth, !self.smooth] {
            let n = (-self.gradient(p, smooth)).as_vec3a();
            if let Some(n) = n.try_normalize() {
                return n;
            }
        }
        (-d).try_normalize().unwrap_or(Vec3A::Z)
    }
}

/// A fluid file that could not become a surface.
#[derive(Debug, thiserror::Error)]
pub enum FluidLoadError {
    /// The particle file failed.
    #[error(transparent)]
    Read(#[from] ReadError),
    /// The parameters failed.
    #[error(transparent)]
    Params(#[from] FluidError),
}

/// Clips a ray's range to a box, widened in f64 by a few f32 ulps on both sides so a root
/// whose f32 rounding lies in the range is not lost to the f64 cell bounds (hits are then
/// kept by their f32 `t`).
fn clip(b: &Aabb, ray: &Ray, range: Interval) -> Option<(f64, f64)> {
    let i = b.intersect_ray(ray, range)?;
    let slack = |t: f32| 4.0 * f64::from(f32::EPSILON) * f64::from(t.abs()) + 1e-300;
    Some((
        f64::from(i.min) - slack(i.min),
        f64::from(i.max) + slack(i.max),
    ))
}

impl Intersect for Fluid {
    fn bounds(&self) -> Aabb {
        self.bounds
    }

    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        if !ray.is_valid() || range.is_empty() {
            return None;
        }
        let (t0, t1) = clip(&self.bounds, ray, range)?;
        let mut found = None;
        self.walk_cells(ray, t0, t1, true, |c, k, t_in, t_out| {
            let (a, b) = self.local(ray, c, t_in, t_out);
            let cu = cell_cubic(k, self.iso, a, b);
            let at = |u: f64, width: f64| {
                let mut hit = Hit::at_f64(t_in + u * (t_out - t_in), 0);
                hit.data.value = (width * (t_out - t_in)) as f32;
                hit
            };
            let Some(r) = first_root(&cu, self.method) else {
                return false;
            };
            let hit = at(r.u, r.width);
            if hit.t > range.max {
                return true;
            }
            if hit.t >= range.min {
                found = Some(hit);
                return true;
            }
            // The first root fell before the range (in the slack): the next root of the
            // cell in range, if any.
            let (roots, n) = all_roots(&cu);
            for &(u, _) in &roots[..n] {
                let h = at(u, crate::cell::U_TOL);
                if range.contains(h.t) {
                    found = Some(h);
                    return true;
                }
            }
            false
        });
        found
    }

    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        let t = hit.t_f64();
        let o = ray.origin.as_dvec3();
        let d = ray.dir.as_dvec3();
        let p = o + t * d;
        let pf = p.as_vec3a();
        // The root lies within the bracket (`value`, in t) of t; the f64 evaluation of the
        // point adds a few roundings of |o| + |t·d|; then the f32 rounding itself (exact).
        let w = f64::from(hit.data.value) + gamma_f64(8) * t.abs();
        let err = (pf.as_dvec3() - p).abs()
            + d.abs() * w
            + (o.abs() + (t * d).abs()) * gamma_f64(8)
            + p.abs() * 2f64.powi(-30);
        let p_error = err.as_vec3a() * (1.0 + gamma(1)) + Vec3A::splat(f32::MIN_POSITIVE);
        let n = self.normal(p, ray.dir);
        SurfaceHit {
            t: hit.t,
            p: pf,
            p_error,
            normal: n,
            shading_normal: n,
            uv: Vec2::ZERO,
            prim: NO_PRIM,
            part: hit.part,
        }
    }

    fn is_closed(&self) -> bool {
        true
    }

    fn contains(&self, p: Vec3A) -> bool {
        self.grid.sample(p.as_dvec3()) > self.iso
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
        let Some((t0, t1)) = clip(&self.bounds, ray, range) else {
            return Ok(());
        };
        // Every root of every cell, each classified by the field's slope; a root repeating
        // the previous crossing's direction (the same root seen from both cells at a
        // shared face) is dropped, so crossings alternate.
        let mut last: Option<bool> = None;
        self.walk_cells(ray, t0, t1, true, |c, k, t_in, t_out| {
            let (a, b) = self.local(ray, c, t_in, t_out);
            let cu = cell_cubic(k, self.iso, a, b);
            let (roots, n) = all_roots(&cu);
            for &(u, rising) in &roots[..n] {
                if last == Some(rising) {
                    continue;
                }
                let hit = Hit::at_f64(t_in + u * (t_out - t_in), 0);
                if !range.contains(hit.t) {
                    continue;
                }
                last = Some(rising);
                out.push(Crossing {
                    hit,
                    entering: rising,
                });
            }
            false
        });
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The macro-cell walk (blocks skipped by distance, sub-blocks and cells by their mask
    /// bits, the inner walks unclipped) hands the root finder the cells the flat walk of
    /// every cell hands it, in the same order with the same `t` intervals bit for bit: rays
    /// into the bunny frame at two cell sizes, a quarter of them from lattice points and a
    /// quarter along an axis or a face diagonal, so that they run through planes, edges
    /// and vertices of blocks, sub-blocks and cells; and into the dam break frame at 0.5r,
    /// whose tall, half-empty table has blocks far enough from the surface to be skipped.
    #[test]
    fn macro_walk_hands_the_flat_walks_cells_bit_for_bit() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/fluid/");
        let bunny = crate::read_particles(format!("{dir}bunny_frame_14_7705_particles.vtk"));
        let dam = crate::read_particles(format!("{dir}dam_break_frame_23_24389_particles.bgeo"));
        let (bunny, dam) = (bunny.unwrap(), dam.unwrap());
        let mut rng = raycast_testkit::Rng::new(17);
        let mut skipped = 0;
        for (p, cell) in [(&bunny, 1.0), (&bunny, 0.5), (&dam, 0.5)] {
            let mut params = FluidParams::new(0.025);
            params.cell_size = cell;
            let f = Fluid::from_particles(p, &params).unwrap();
            let (b, s) = (f.bounds(), f.grid.spacing);
            let mut tested = 0;
            for i in 0..600 {
                let target = b.min + (b.max - b.min) * rng.dir_f32().abs();
                let d = match i % 4 {
                    0 => [Vec3A::X, -Vec3A::Y, Vec3A::Z][i / 4 % 3],
                    1 => Vec3A::new(0.0, 1.0, -1.0).normalize(),
                    _ => rng.dir_f32(),
                };
                let mut o = target - d * b.extent().length();
                if i % 4 == 3 {
                    o = ((o.as_dvec3() / s).round() * s).as_vec3a();
                }
                let ray = Ray::new(o, d);
                let cells = |macro_cells: bool| {
                    let mut out = vec![];
                    f.walk_cells(&ray, 0.0, 1e30, macro_cells, |c, _, t_in, t_out| {
                        out.push((c, t_in.to_bits(), t_out.to_bits()));
                        false
                    });
                    out
                };
                let flat = cells(false);
                tested += flat.len();
                assert_eq!(cells(true), flat, "cell {cell}r, ray {i}");
                // The blocks the plain block walk visits, against the skipping walk's.
                let (st, _) = f.walk_cells(&ray, 0.0, 1e30, true, |_, _, _, _| false);
                let (o, d) = f.lattice_ray(&ray);
                let oc = (o - f.grid.base.as_dvec3()) / BLOCK as f64;
                let mut plain = 0;
                walk(
                    oc,
                    d / BLOCK as f64,
                    0.0,
                    1e30,
                    I64Vec3::ZERO,
                    f.grid.dims,
                    |_, _, _| {
                        plain += 1;
                        false
                    },
                );
                skipped += usize::from(st.blocks < plain);
            }
            assert!(tested > 1000, "{tested} cells tested at {cell}r");
        }
        assert!(skipped > 50, "only {skipped} rays skipped blocks");
    }
}
