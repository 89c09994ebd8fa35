//! Density mapping: the SPH field `ρ(x)/ρ₀ = Σ_j V_j W(|x − x_j|, h)` sampled at the points
//! of a regular lattice of spacing `s`, stored in sparse blocks of 8³ cells.
//!
//! The kernel is the cubic spline of support radius `h` (Monaghan 1992, in the normalisation
//! splashsurf and SPlisHSPlasH use): `W(r) = 8/(π h³)·(1 − 6q² + 6q³)` for `q = r/h ≤ ½`,
//! `8/(π h³)·2(1 − q)³` for `q ≤ 1`, zero beyond. The field is stored divided by the rest
//! density `ρ₀`, so the iso value is the fraction of the rest density directly and `ρ₀`
//! never appears. Particle volumes are the rest volume `V_j = (2r)³` or the SPH volume
//! `V_j = m/ρ_j = 1 / Σ_k W(|x_j − x_k|, h)` (with `m = (2r)³ρ₀`; the sum includes `k = j`).
//!
//! **Sparse blocks.** A block owns `8³` cells and stores its `9³` corner points (the shared
//! face points are stored in both neighbours). A block exists only when some particle lies
//! within `h` of one of its points; elsewhere the field is zero. A dense table of one `u32`
//! per block (4 bytes per 512 cells) maps block coordinates to blocks.
//!
//! **Determinism.** Each block is computed on its own by gathering, in ascending particle
//! index, every particle whose support reaches it, and every distance is computed from the
//! global integer lattice coordinate in f64, so a point shared by two blocks gets the same
//! value bit for bit in both, and the grid is the same whatever the thread count
//! (`parallel` feature: blocks and SPH densities are spread over rayon's threads).

use crate::FluidError;
use glam::{DVec3, I64Vec3, Vec3};
use std::collections::HashMap;

/// Cells per block edge.
pub const BLOCK: i64 = 8;
/// Points per block edge.
pub(crate) const BP: usize = BLOCK as usize + 1;
/// Points per block.
const BPOINTS: usize = BP * BP * BP;
/// Marks an absent block in the block table.
const NONE: u32 = u32::MAX;

/// The cubic spline kernel of support radius `h`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CubicSpline {
    h: f32,
    norm: f32,
}

impl CubicSpline {
    /// The kernel with support radius `h`.
    #[must_use]
    pub fn new(h: f32) -> Self {
        Self {
            h,
            norm: 8.0 / (std::f32::consts::PI * h * h * h),
        }
    }

    /// The support radius.
    #[must_use]
    pub const fn support(&self) -> f32 {
        self.h
    }

    /// `W(r)`.
    #[inline]
    #[must_use]
    pub fn eval(&self, r: f32) -> f32 {
        self.norm * profile(r / self.h)
    }
}

/// The kernel's shape `W(q·h)·π h³/8` for `q = r/h ≥ 0`: `1 − 6q² + 6q³` up to ½,
/// `2(1 − q)³` up to 1.
#[inline]
#[must_use]
pub fn profile(q: f32) -> f32 {
    if q <= 0.5 {
        1.0 + 6.0 * q * q * (q - 1.0)
    } else if q < 1.0 {
        let a = 1.0 - q;
        2.0 * a * a * a
    } else {
        0.0
    }
}

/// How particle volumes are taken.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Volume {
    /// `V_j = (2r)³`.
    Rest,
    /// `V_j = m/ρ_j` from an SPH density summation (splashsurf's convention).
    #[default]
    Sph,
}

/// One sparse block: its 9³ point values and their range.
#[derive(Clone, Debug)]
pub(crate) struct Block {
    pub(crate) v: Box<[f32]>,
    pub(crate) min: f32,
    pub(crate) max: f32,
}

/// The sparse density grid.
#[derive(Clone, Debug)]
pub struct DensityGrid {
    /// Lattice spacing, world units.
    pub(crate) spacing: f64,
    /// Global lattice index of the first point of block (0, 0, 0).
    pub(crate) base: I64Vec3,
    /// Blocks per axis in the table.
    pub(crate) dims: I64Vec3,
    /// Block table, x fastest.
    pub(crate) table: Vec<u32>,
    pub(crate) blocks: Vec<Block>,
}

/// Statistics of a grid, for the benches and the docs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GridStats {
    /// Blocks stored.
    pub blocks: usize,
    /// Bytes of the sparse grid (block values, ranges and table).
    pub bytes: usize,
    /// Bytes of a dense f32 grid over the same box of points.
    pub dense_bytes: usize,
}

/// SPH volumes `V_j = m/ρ_j = 1 / Σ_k W(|x_j − x_k|)` (the sum includes `k = j`; the
/// density is `ρ_j = (2r)³ρ₀/V_j`), by a cell grid of cell size `h`.
#[must_use]
pub fn sph_volumes(pos: &[Vec3], w: &CubicSpline) -> Vec<f32> {
    let h = f64::from(w.support());
    let key = |p: Vec3| (p.as_dvec3() / h).floor().as_i64vec3();
    let mut cells: HashMap<I64Vec3, Vec<u32>> = HashMap::new();
    for (i, p) in pos.iter().enumerate() {
        cells.entry(key(*p)).or_default().push(i as u32);
    }
    let h2 = w.support() * w.support();
    let one = |j: usize| -> f32 {
        let p = pos[j];
        let c = key(p);
        let mut sum = 0.0f32;
        for dz in -1..=1 {
            for dy in -1..=1 {
                for dx in -1..=1 {
                    if let Some(list) = cells.get(&(c + I64Vec3::new(dx, dy, dz))) {
                        for &k in list {
                            let d2 = (pos[k as usize] - p).length_squared();
                            if d2 < h2 {
                                sum += w.eval(d2.sqrt());
                            }
                        }
                    }
                }
            }
        }
        1.0 / sum
    };
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        (0..pos.len()).into_par_iter().map(one).collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        (0..pos.len()).map(one).collect()
    }
}

impl DensityGrid {
    /// Maps `particles` of radius `r` onto a grid of spacing `cell_size·r` with kernel
    /// support `kernel_radius·r`.
    ///
    /// # Errors
    /// [`FluidError`] for non-positive sizes, no particles, or a grid too large to index.
    pub fn build(
        particles: &[Vec3],
        r: f32,
        cell_size: f32,
        kernel_radius: f32,
        volume: Volume,
    ) -> Result<Self, FluidError> {
        for (name, value) in [
            ("radius", r),
            ("cell_size", cell_size),
            ("kernel_radius", kernel_radius),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(FluidError::NotPositive { name, value });
            }
        }
        let pos: Vec<Vec3> = particles
            .iter()
            .copied()
            .filter(|p| p.is_finite())
            .collect();
        if pos.is_empty() {
            return Err(FluidError::NoParticles);
        }
        let kernel = CubicSpline::new(kernel_radius * r);
        let spacing = f64::from(cell_size) * f64::from(r);
        let vols = match volume {
            Volume::Rest => vec![(2.0 * r).powi(3); pos.len()],
            Volume::Sph => sph_volumes(&pos, &kernel),
        };
        // Particle positions in lattice units, and the reach of the kernel there.
        let reach = f64::from(kernel.support()) / spacing;
        let gp: Vec<DVec3> = pos.iter().map(|p| p.as_dvec3() / spacing).collect();
        let mut lo = DVec3::INFINITY;
        let mut hi = DVec3::NEG_INFINITY;
        for p in &gp {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        let span = (hi - lo).max_element() + 2.0 * reach;
        if !(span < f64::from(1u32 << 28)) {
            return Err(FluidError::TooLarge(span));
        }
        // Block table: blocks of points [kB, kB + B], k from floor((lo − reach)/B).
        let b = BLOCK as f64;
        let base_blk = ((lo - reach) / b).floor().as_i64vec3();
        let top_blk = ((hi + reach) / b).floor().as_i64vec3();
        let dims = top_blk - base_blk + I64Vec3::ONE;
        let base = base_blk * BLOCK;
        // Bin particles (ascending index) into every block their support reaches.
        let mut lists: HashMap<I64Vec3, Vec<u32>> = HashMap::new();
        for (j, p) in gp.iter().enumerate() {
            let p_lo = (*p - reach).ceil().as_i64vec3() - base;
            let p_hi = (*p + reach).floor().as_i64vec3() - base;
            // Block k holds points kB..=kB+B: blocks (p_lo − B)/B ceil .. p_hi/B floor.
            let k_lo = (p_lo - BLOCK).max(I64Vec3::ZERO);
            let k_lo = I64Vec3::new(
                div_ceil(k_lo.x, BLOCK),
                div_ceil(k_lo.y, BLOCK),
                div_ceil(k_lo.z, BLOCK),
            );
            let k_hi = (p_hi / BLOCK).min(dims - 1);
            for z in k_lo.z..=k_hi.z {
                for y in k_lo.y..=k_hi.y {
                    for x in k_lo.x..=k_hi.x {
                        lists
                            .entry(I64Vec3::new(x, y, z))
                            .or_default()
                            .push(j as u32);
                    }
                }
            }
        }
        let mut keys: Vec<I64Vec3> = lists.keys().copied().collect();
        keys.sort_by_key(|k| (k.z, k.y, k.x));
        let compute =
            |k: &I64Vec3| splat_block(base + *k * BLOCK, &lists[k], &gp, &vols, &kernel, reach);
        #[cfg(feature = "parallel")]
        let blocks: Vec<Block> = {
            use rayon::prelude::*;
            keys.par_iter().map(compute).collect()
        };
        #[cfg(not(feature = "parallel"))]
        let blocks: Vec<Block> = keys.iter().map(compute).collect();
        let n_table =
            usize::try_from(dims.x * dims.y * dims.z).map_err(|_| FluidError::TooLarge(span))?;
        let mut table = vec![NONE; n_table];
        for (i, k) in keys.iter().enumerate() {
            table[(k.x + dims.x * (k.y + dims.y * k.z)) as usize] = i as u32;
        }
        Ok(Self {
            spacing,
            base,
            dims,
            table,
            blocks,
        })
    }

    /// Lattice spacing, world units.
    #[must_use]
    pub const fn spacing(&self) -> f64 {
        self.spacing
    }

    /// Memory of the sparse grid against a dense one over the same box.
    #[must_use]
    pub fn stats(&self) -> GridStats {
        let per = BPOINTS * 4 + std::mem::size_of::<Block>();
        let cells = (self.dims * BLOCK + 1).as_dvec3();
        GridStats {
            blocks: self.blocks.len(),
            bytes: self.blocks.len() * per + self.table.len() * 4,
            dense_bytes: (cells.x * cells.y * cells.z * 4.0) as usize,
        }
    }

    /// The block index holding cell `c` (global lattice coordinates), if stored.
    #[inline]
    pub(crate) fn block_of_cell(&self, c: I64Vec3) -> Option<(usize, I64Vec3)> {
        let rel = c - self.base;
        let k = I64Vec3::new(
            rel.x.div_euclid(BLOCK),
            rel.y.div_euclid(BLOCK),
            rel.z.div_euclid(BLOCK),
        );
        self.block(k).map(|b| (b, rel - k * BLOCK))
    }

    /// Block `k` of the table, if stored.
    #[inline]
    pub(crate) fn block(&self, k: I64Vec3) -> Option<usize> {
        if k.cmplt(I64Vec3::ZERO).any() || k.cmpge(self.dims).any() {
            return None;
        }
        let i = self.table[(k.x + self.dims.x * (k.y + self.dims.y * k.z)) as usize];
        (i != NONE).then_some(i as usize)
    }

    /// The field at global lattice point `g` (zero off the stored blocks).
    #[must_use]
    pub fn point(&self, g: I64Vec3) -> f32 {
        match self.block_of_cell(g) {
            Some((b, l)) => self.blocks[b].v[idx(l)],
            None => 0.0,
        }
    }

    /// The eight corner values of cell `c`, `[x + 2y + 4z]`, or `None` off the blocks.
    #[inline]
    pub(crate) fn corners(&self, c: I64Vec3) -> Option<[f32; 8]> {
        let (b, l) = self.block_of_cell(c)?;
        let v = &self.blocks[b].v;
        let i = idx(l);
        Some([
            v[i],
            v[i + 1],
            v[i + BP],
            v[i + BP + 1],
            v[i + BP * BP],
            v[i + BP * BP + 1],
            v[i + BP * BP + BP],
            v[i + BP * BP + BP + 1],
        ])
    }

    /// The trilinear field at world point `p`, in f64.
    #[must_use]
    pub fn sample(&self, p: DVec3) -> f64 {
        let g = p / self.spacing;
        let c = g.floor();
        let f = g - c;
        match self.corners(c.as_i64vec3()) {
            Some(k) => trilinear(&k, f),
            None => 0.0,
        }
    }

    /// The world box of the stored blocks.
    #[must_use]
    pub fn world_box(&self) -> (DVec3, DVec3) {
        let s = self.spacing;
        let mut lo = DVec3::INFINITY;
        let mut hi = DVec3::NEG_INFINITY;
        for z in 0..self.dims.z {
            for y in 0..self.dims.y {
                for x in 0..self.dims.x {
                    let k = I64Vec3::new(x, y, z);
                    if self.block(k).is_some() {
                        let a = (self.base + k * BLOCK).as_dvec3() * s;
                        lo = lo.min(a);
                        hi = hi.max(a + BLOCK as f64 * s);
                    }
                }
            }
        }
        (lo, hi)
    }
}

/// `⌈a / b⌉` for `b > 0`.
#[inline]
fn div_ceil(a: i64, b: i64) -> i64 {
    -((-a).div_euclid(b))
}

/// Index of local point `l` in a block.
#[inline]
pub(crate) fn idx(l: I64Vec3) -> usize {
    l.x as usize + BP * (l.y as usize + BP * l.z as usize)
}

/// Trilinear interpolation of corners `[x + 2y + 4z]` at local `f ∈ [0, 1]³`.
#[inline]
#[must_use]
pub fn trilinear(k: &[f32; 8], f: DVec3) -> f64 {
    let k = k.map(f64::from);
    let x00 = k[0] + f.x * (k[1] - k[0]);
    let x10 = k[2] + f.x * (k[3] - k[2]);
    let x01 = k[4] + f.x * (k[5] - k[4]);
    let x11 = k[6] + f.x * (k[7] - k[6]);
    let y0 = x00 + f.y * (x10 - x00);
    let y1 = x01 + f.y * (x11 - x01);
    y0 + f.z * (y1 - y0)
}

/// One block's points: every listed particle (ascending index) added where it reaches.
fn splat_block(
    start: I64Vec3,
    list: &[u32],
    gp: &[DVec3],
    vols: &[f32],
    kernel: &CubicSpline,
    reach: f64,
) -> Block {
    let mut v = vec![0.0f32; BPOINTS].into_boxed_slice();
    let r2 = (reach * reach) as f32;
    let inv_reach = (1.0 / reach) as f32;
    for &j in list {
        let p = gp[j as usize];
        let amp = vols[j as usize] * kernel.eval(0.0);
        let lo = ((p - reach).ceil().as_i64vec3() - start).max(I64Vec3::ZERO);
        let hi = ((p + reach).floor().as_i64vec3() - start).min(I64Vec3::splat(BLOCK));
        for z in lo.z..=hi.z {
            let dz = ((start.z + z) as f64 - p.z) as f32;
            for y in lo.y..=hi.y {
                let dy = ((start.y + y) as f64 - p.y) as f32;
                let dyz = dy * dy + dz * dz;
                if dyz >= r2 {
                    continue;
                }
                let row = BP * (y as usize + BP * z as usize);
                for x in lo.x..=hi.x {
                    let dx = ((start.x + x) as f64 - p.x) as f32;
                    let d2 = dx * dx + dyz;
                    if d2 < r2 {
                        v[row + x as usize] += amp * profile(d2.sqrt() * inv_reach);
                    }
                }
            }
        }
    }
    let (mut min, mut max) = (f32::INFINITY, f32::NEG_INFINITY);
    for &x in v.iter() {
        min = min.min(x);
        max = max.max(x);
    }
    Block { v, min, max }
}
