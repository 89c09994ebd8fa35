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
//! face points are stored in both neighbours). A block exists only when the box of some
//! particle's support (the lattice points within `h` of it along each axis) reaches one of
//! its points; elsewhere the field is zero. A dense table of one `u32` per block (4 bytes
//! per 512 cells) maps block coordinates to blocks. Each block keeps the range (min, max)
//! of its values, and the range of each of its `4³` sub-blocks of `2³` cells: the two
//! macro-cell levels the traversal skips by.
//!
//! **How it is computed.** Both sums are gathers, with no hashing. The SPH density of a
//! particle sums the particles of the 3×3×3 bins of edge ≥ `h` around it, the particles
//! counting-sorted by bin so that each of the nine rows of three bins is contiguous in
//! memory. A block computes only the `8³` points it owns (`kB..kB+B−1` per axis) from the
//! list of particles whose support box reaches them (the (block, particle) pairs
//! counting-sorted by block), each particle clipped to the block by its support box with its
//! squared distances to the block's eight lattice planes computed once per axis; the far
//! faces are then copied from the next blocks, so every point is computed once. The kernel
//! is evaluated on the squared distance without branches over rows of eight points, so the
//! loops vectorise; both kernels are also compiled with AVX2 (no FMA, so they round exactly
//! as the portable build; a unit test compares them) and chosen at run time. The blocks'
//! values live in one allocation.
//!
//! **Determinism.** Every sum runs in a fixed order that depends on the particles alone: a
//! block's own points add its particles in ascending index, a particle's density its
//! neighbours in sorted order with eight partial sums by position within each row, added in
//! a fixed tree; every distance is computed from the global integer lattice coordinate in
//! f64, and a point two blocks share is computed by one and copied into the other. The
//! grid is therefore the same bit for bit whatever the thread count (`parallel` feature:
//! blocks and SPH densities are spread over rayon's threads) and whatever the CPU.

use crate::FluidError;
use glam::{DVec3, I64Vec3, Vec3};

/// Cells per block edge.
pub const BLOCK: i64 = 8;
/// Points per block edge.
pub(crate) const BP: usize = BLOCK as usize + 1;
/// Points per block.
const BPOINTS: usize = BP * BP * BP;
/// Cells per sub-block edge (the finer min/max level inside a block).
pub const SUB: i64 = 2;
/// Cells (own points) per block edge, as a `usize`.
const B8: usize = BLOCK as usize;
/// Points a block owns: `[kB, kB + B)` per axis.
const OWN: usize = B8 * B8 * B8;
/// Sub-blocks per block edge.
pub(crate) const SPB: usize = (BLOCK / SUB) as usize;
/// Sub-blocks per block.
const SUBS: usize = SPB * SPB * SPB;
/// Marks an absent block in the block table.
const NONE: u32 = u32::MAX;
/// Partial sums kept by the SPH density summation.
const LANES: usize = 8;

/// The portable kernels only, for the unit test that compares them with the AVX2 builds.
#[cfg(test)]
static PORTABLE_ONLY: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Whether the kernels' AVX2 builds may run.
#[cfg(target_arch = "x86_64")]
#[inline]
fn avx2() -> bool {
    #[cfg(test)]
    if PORTABLE_ONLY.load(std::sync::atomic::Ordering::Relaxed) {
        return false;
    }
    std::is_x86_feature_detected!("avx2")
}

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

/// [`profile`]`(√d2 · inv)`, zero for `d2 ≥ 1/inv²` (and for an infinite `d2`), written
/// without branches or selects so that loops over it vectorise: for `q ≤ 1` the spline is
/// `2(1 − q)³ − 8(½ − q)³₊` (expanding gives `1 − 6q² + 6q³` below ½), and `max(·, 0)` on
/// both bases makes it zero beyond the support. Equal to `profile` up to a few roundings.
#[inline(always)]
fn profile_d2(d2: f32, inv: f32) -> f32 {
    // `max(x, 0)` as a compare and select (no NaN can reach it), which is one instruction.
    let pos = |x: f32| if x > 0.0 { x } else { 0.0 };
    let q = d2.sqrt() * inv;
    let (a, b) = (pos(1.0 - q), pos(0.5 - q));
    2.0 * (a * a * a) - 8.0 * (b * b * b)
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
    /// The blocks' point values, [`BPOINTS`] per block, x fastest.
    values: Vec<f32>,
    /// Each block's value range (min, max).
    ranges: Vec<[f32; 2]>,
    /// Each block's sub-block ranges, [`SUBS`] per block, x fastest.
    sub_ranges: Vec<[f32; 2]>,
}

/// Statistics of a grid, for the benches and the docs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GridStats {
    /// Blocks stored.
    pub blocks: usize,
    /// Bytes of the sparse grid (block values, both range levels and the table).
    pub bytes: usize,
    /// Bytes of a dense f32 grid over the same box of points.
    pub dense_bytes: usize,
}

/// Particles sorted into a dense lattice of bins by a stable counting sort: the sorted
/// places of bin `b` are `starts[b]..starts[b + 1]`, in ascending particle index.
struct Bins {
    starts: Vec<u32>,
    order: Vec<u32>,
}

impl Bins {
    /// Sorts particles by their bins `keys` (each `< n_bins`).
    fn new(keys: &[usize], n_bins: usize) -> Self {
        let mut starts = vec![0u32; n_bins + 1];
        for &k in keys {
            starts[k] += 1;
        }
        // Exclusive prefix sums: starts[b] is where bin b begins.
        let mut sum = 0u32;
        for s in &mut starts {
            let c = *s;
            *s = sum;
            sum += c;
        }
        let mut order = vec![0u32; keys.len()];
        for (j, &k) in keys.iter().enumerate() {
            order[starts[k] as usize] = j as u32;
            starts[k] += 1;
        }
        // Each starts[b] now holds the end of bin b, which is the beginning of bin b + 1.
        starts.copy_within(0..n_bins, 1);
        starts[0] = 0;
        Self { starts, order }
    }

    /// The sorted places of the bins `first..=last`.
    #[inline]
    fn run(&self, first: usize, last: usize) -> std::ops::Range<usize> {
        self.starts[first] as usize..self.starts[last + 1] as usize
    }
}

/// Adds `profile` of the squared distances from `p` to the particles `xs, ys, zs` within the
/// support into the partial sums `acc`, particle `i` into `acc[i % LANES]`.
#[inline(always)]
fn accumulate(acc: &mut [f32; LANES], xs: &[f32], ys: &[f32], zs: &[f32], p: Vec3, inv: f32) {
    let d2 = |x: f32, y: f32, z: f32| {
        let (dx, dy, dz) = (x - p.x, y - p.y, z - p.z);
        dx * dx + dy * dy + dz * dz
    };
    let (cx, cy, cz) = (
        xs.chunks_exact(LANES),
        ys.chunks_exact(LANES),
        zs.chunks_exact(LANES),
    );
    let (rx, ry, rz) = (cx.remainder(), cy.remainder(), cz.remainder());
    for ((x, y), z) in cx.zip(cy).zip(cz) {
        for l in 0..LANES {
            acc[l] += profile_d2(d2(x[l], y[l], z[l]), inv);
        }
    }
    for l in 0..rx.len() {
        acc[l] += profile_d2(d2(rx[l], ry[l], rz[l]), inv);
    }
}

/// The particles sorted by bin for the SPH density summation, with their positions in that
/// order one array per axis.
struct Neighbours<'a> {
    pos: &'a [Vec3],
    bins: Bins,
    xs: Vec<f32>,
    ys: Vec<f32>,
    zs: Vec<f32>,
    lo: DVec3,
    edge: f64,
    dims: I64Vec3,
    inv: f32,
}

impl Neighbours<'_> {
    /// The bin of a finite position.
    #[inline]
    fn bin_of(&self, p: Vec3) -> I64Vec3 {
        ((p.as_dvec3() - self.lo) / self.edge)
            .floor()
            .as_i64vec3()
            .clamp(I64Vec3::ZERO, self.dims - 1)
    }

    #[inline]
    fn lin(&self, c: I64Vec3) -> usize {
        (c.x + self.dims.x * (c.y + self.dims.y * c.z)) as usize
    }

    /// `Σ_k profile(|x_j − x_k|/h)` for the particle at sorted place `i`: over the nine
    /// rows of three bins around it, each contiguous in the sorted order.
    #[inline(always)]
    fn sum(&self, i: usize) -> f32 {
        let p = self.pos[self.bins.order[i] as usize];
        if !p.is_finite() {
            return 0.0;
        }
        let c = self.bin_of(p);
        let d = self.dims;
        let (x0, x1) = ((c.x - 1).max(0), (c.x + 1).min(d.x - 1));
        let mut acc = [0.0f32; LANES];
        for z in (c.z - 1).max(0)..=(c.z + 1).min(d.z - 1) {
            for y in (c.y - 1).max(0)..=(c.y + 1).min(d.y - 1) {
                let row = self.bins.run(
                    self.lin(I64Vec3::new(x0, y, z)),
                    self.lin(I64Vec3::new(x1, y, z)),
                );
                let (a, b) = (row.start, row.end);
                accumulate(
                    &mut acc,
                    &self.xs[a..b],
                    &self.ys[a..b],
                    &self.zs[a..b],
                    p,
                    self.inv,
                );
            }
        }
        ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]))
    }

    /// [`Neighbours::sum`] for the sorted places `first..first + out.len()`.
    fn sums(&self, first: usize, out: &mut [f32]) {
        #[cfg(target_arch = "x86_64")]
        if avx2() {
            // SAFETY: the CPU supports AVX2, checked just above.
            return unsafe { self.sums_avx2(first, out) };
        }
        self.sums_body(first, out);
    }

    /// [`Neighbours::sums`] compiled with AVX2 (eight lanes in one operation). No FMA: the
    /// roundings are those of the portable build, so the sums are bit-identical.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn sums_avx2(&self, first: usize, out: &mut [f32]) {
        self.sums_body(first, out);
    }

    #[inline(always)]
    fn sums_body(&self, first: usize, out: &mut [f32]) {
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.sum(first + i);
        }
    }
}

/// SPH volumes `V_j = m/ρ_j = 1 / Σ_k W(|x_j − x_k|)` (the sum includes `k = j`; the
/// density is `ρ_j = (2r)³ρ₀/V_j`), by a cell list of cell size `h`. A particle with a
/// non-finite position has no neighbours and an infinite volume.
#[must_use]
pub fn sph_volumes(pos: &[Vec3], w: &CubicSpline) -> Vec<f32> {
    let n = pos.len();
    let (mut lo, mut hi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
    for p in pos.iter().filter(|p| p.is_finite()) {
        lo = lo.min(p.as_dvec3());
        hi = hi.max(p.as_dvec3());
    }
    if !(lo.x <= hi.x) {
        return vec![f32::INFINITY; n];
    }
    // Bins of edge a little over h, so that two particles within h lie in bins at most one
    // apart along each axis whatever the rounding of their bin coordinates. On spread-out
    // data whose box would need a dense table far larger than the particle count the bins
    // grow, which only adds candidates that the distance test rejects.
    let ext = hi - lo;
    let mut edge = f64::from(w.support()) * (1.0 + 1e-5);
    let cap = (4 * n + 4096) as f64;
    let count = |e: f64| {
        let d = (ext / e).floor() + 1.0;
        d.x * d.y * d.z
    };
    while count(edge) > cap {
        edge *= 1.25f64.max((count(edge) / cap).cbrt());
    }
    let mut nb = Neighbours {
        pos,
        bins: Bins {
            starts: Vec::new(),
            order: Vec::new(),
        },
        xs: Vec::new(),
        ys: Vec::new(),
        zs: Vec::new(),
        lo,
        edge,
        dims: ((ext / edge).floor() + 1.0).as_i64vec3(),
        inv: 1.0 / w.support(),
    };
    let keys: Vec<usize> = pos
        .iter()
        .map(|p| {
            if p.is_finite() {
                nb.lin(nb.bin_of(*p))
            } else {
                0
            }
        })
        .collect();
    let d = nb.dims;
    let bins = Bins::new(&keys, (d.x * d.y * d.z) as usize);
    // The positions in sorted order, one array per axis.
    let sorted = |f: fn(&Vec3) -> f32| -> Vec<f32> {
        bins.order.iter().map(|&j| f(&pos[j as usize])).collect()
    };
    (nb.xs, nb.ys, nb.zs) = (sorted(|p| p.x), sorted(|p| p.y), sorted(|p| p.z));
    nb.bins = bins;
    let mut by_sorted = vec![0.0f32; n];
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        const CHUNK: usize = 256;
        by_sorted
            .par_chunks_mut(CHUNK)
            .enumerate()
            .for_each(|(c, out)| nb.sums(c * CHUNK, out));
    }
    #[cfg(not(feature = "parallel"))]
    nb.sums(0, &mut by_sorted);
    let mut out = vec![0.0f32; n];
    for (i, &j) in nb.bins.order.iter().enumerate() {
        out[j as usize] = 1.0 / (w.norm * by_sorted[i]);
    }
    out
}

/// What the blocks gather from.
struct Splat<'a> {
    /// Lattice positions.
    gp: &'a [DVec3],
    /// `V_j W(0)`.
    amp: Vec<f32>,
    /// Each support box (relative to the table's first point).
    pbox: &'a [[I64Vec3; 2]],
    base: I64Vec3,
    r2: f32,
    inv: f32,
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
        // The table and the sort's bins are indexed by u32.
        let n_table = dims
            .x
            .checked_mul(dims.y)
            .and_then(|a| a.checked_mul(dims.z))
            .filter(|&n| n < i64::from(u32::MAX))
            .ok_or(FluidError::TooLarge(span))? as usize;
        let vols = match volume {
            Volume::Rest => vec![(2.0 * r).powi(3); pos.len()],
            Volume::Sph => sph_volumes(&pos, &kernel),
        };
        let lin = |k: I64Vec3| (k.x + dims.x * (k.y + dims.y * k.z)) as usize;
        // Each support box: the first and last lattice points within reach along each axis,
        // relative to the table's first point (so never negative).
        let pbox: Vec<[I64Vec3; 2]> = gp
            .iter()
            .map(|p| {
                [
                    (*p - reach).ceil().as_i64vec3() - base,
                    (*p + reach).floor().as_i64vec3() - base,
                ]
            })
            .collect();
        // Mark every block a support box reaches (any of its 9³ points); number them in
        // table order.
        let mut table = vec![NONE; n_table];
        for [p_lo, p_hi] in &pbox {
            // Block k holds points kB..=kB+B: blocks ⌈(p_lo − B)/B⌉ ..= ⌊p_hi/B⌋.
            let k_lo = (*p_lo - BLOCK).max(I64Vec3::ZERO);
            let k_lo = I64Vec3::new(
                div_ceil(k_lo.x, BLOCK),
                div_ceil(k_lo.y, BLOCK),
                div_ceil(k_lo.z, BLOCK),
            );
            let k_hi = (*p_hi / BLOCK).min(dims - 1);
            for z in k_lo.z..=k_hi.z {
                for y in k_lo.y..=k_hi.y {
                    let row = lin(I64Vec3::new(0, y, z));
                    table[row + k_lo.x as usize..=row + k_hi.x as usize].fill(0);
                }
            }
        }
        let mut keys = Vec::new();
        for (i, t) in table.iter_mut().enumerate() {
            if *t != NONE {
                *t = keys.len() as u32;
                let i = i as i64;
                keys.push(I64Vec3::new(
                    i % dims.x,
                    (i / dims.x) % dims.y,
                    i / (dims.x * dims.y),
                ));
            }
        }
        // The particles each block owns points of (its 8³ points kB..kB+B−1 per axis; the
        // far faces belong to the next blocks), by a counting sort of (block, particle)
        // pairs: each block's list in ascending particle index.
        let mut pairs: Vec<(u32, u32)> = Vec::with_capacity(2 * pbox.len());
        for (j, [p_lo, p_hi]) in pbox.iter().enumerate() {
            let (k_lo, k_hi) = (*p_lo / BLOCK, *p_hi / BLOCK);
            for z in k_lo.z..=k_hi.z {
                for y in k_lo.y..=k_hi.y {
                    for x in k_lo.x..=k_hi.x {
                        pairs.push((table[lin(I64Vec3::new(x, y, z))], j as u32));
                    }
                }
            }
        }
        let mut starts = vec![0u32; keys.len() + 1];
        for &(b, _) in &pairs {
            starts[b as usize] += 1;
        }
        let mut sum = 0u32;
        for s in &mut starts {
            let c = *s;
            *s = sum;
            sum += c;
        }
        let mut lists = vec![0u32; pairs.len()];
        let mut next = starts.clone();
        for &(b, j) in &pairs {
            lists[next[b as usize] as usize] = j;
            next[b as usize] += 1;
        }
        drop((next, pairs));
        let splat = Splat {
            gp: &gp,
            amp: vols.iter().map(|v| v * kernel.eval(0.0)).collect(),
            pbox: &pbox,
            base,
            r2: (reach * reach) as f32,
            inv: (1.0 / reach) as f32,
        };
        // Each block's own points, then its 9³ points with the far faces from the next
        // blocks (zero where there is none: no support box reached those points).
        let mut own = vec![0.0f32; keys.len() * OWN];
        let mut values = vec![0.0f32; keys.len() * BPOINTS];
        let mut sub_ranges = vec![[0.0f32; 2]; keys.len() * SUBS];
        let own_of = |(b, (o, k)): (usize, (&mut [f32], &I64Vec3))| {
            let list = &lists[starts[b] as usize..starts[b + 1] as usize];
            splat.own(*k, list, o.try_into().expect("a block's own points"));
        };
        #[cfg(feature = "parallel")]
        {
            use rayon::prelude::*;
            own.par_chunks_mut(OWN)
                .zip(keys.par_iter())
                .enumerate()
                .for_each(own_of);
        }
        #[cfg(not(feature = "parallel"))]
        own.chunks_mut(OWN)
            .zip(keys.iter())
            .enumerate()
            .for_each(own_of);
        let grid = Self {
            spacing,
            base,
            dims,
            table,
            values: Vec::new(),
            ranges: Vec::new(),
            sub_ranges: Vec::new(),
        };
        let assemble = |((v, s), k): ((&mut [f32], &mut [[f32; 2]]), &I64Vec3)| {
            grid.assemble(*k, &own, v.try_into().expect("a block's points"), s)
        };
        #[cfg(feature = "parallel")]
        let ranges: Vec<[f32; 2]> = {
            use rayon::prelude::*;
            values
                .par_chunks_mut(BPOINTS)
                .zip(sub_ranges.par_chunks_mut(SUBS))
                .zip(keys.par_iter())
                .map(assemble)
                .collect()
        };
        #[cfg(not(feature = "parallel"))]
        let ranges: Vec<[f32; 2]> = values
            .chunks_mut(BPOINTS)
            .zip(sub_ranges.chunks_mut(SUBS))
            .zip(keys.iter())
            .map(assemble)
            .collect();
        Ok(Self {
            values,
            ranges,
            sub_ranges,
            ..grid
        })
    }
    /// Block `k`'s 9³ points `v` from the own points of it and of the next blocks, then the
    /// sub-block ranges `sub`, each over its (SUB + 1)³ points. Returns the block's range,
    /// their union.
    fn assemble(
        &self,
        k: I64Vec3,
        own: &[f32],
        v: &mut [f32; BPOINTS],
        sub: &mut [[f32; 2]],
    ) -> [f32; 2] {
        let owner = |e: I64Vec3| -> Option<&[f32]> {
            let b = self.block(k + e)?;
            Some(&own[b * OWN..(b + 1) * OWN])
        };
        for z in 0..BP {
            for y in 0..BP {
                let (ez, ey) = ((z / B8) as i64, (y / B8) as i64);
                let (lz, ly) = (z % B8, y % B8);
                let row = &mut v[BP * (y + BP * z)..BP * (y + BP * z) + BP];
                match owner(I64Vec3::new(0, ey, ez)) {
                    Some(o) => row[..B8].copy_from_slice(&o[B8 * (ly + B8 * lz)..][..B8]),
                    None => row[..B8].fill(0.0),
                }
                row[B8] = owner(I64Vec3::new(1, ey, ez)).map_or(0.0, |o| o[B8 * (ly + B8 * lz)]);
            }
        }
        let su = SUB as usize;
        let mut all = [f32::INFINITY, f32::NEG_INFINITY];
        for (i, r) in sub.iter_mut().enumerate() {
            let (sx, sy, sz) = (i % SPB * su, i / SPB % SPB * su, i / (SPB * SPB) * su);
            let mut m = [f32::INFINITY, f32::NEG_INFINITY];
            for z in sz..=sz + su {
                for y in sy..=sy + su {
                    let row = BP * (y + BP * z);
                    for &x in &v[row + sx..=row + sx + su] {
                        // Compare and select (the values are never NaN): one instruction.
                        m = [
                            if x < m[0] { x } else { m[0] },
                            if x > m[1] { x } else { m[1] },
                        ];
                    }
                }
            }
            *r = m;
            all = [all[0].min(m[0]), all[1].max(m[1])];
        }
        all
    }

    /// Lattice spacing, world units.
    #[must_use]
    pub const fn spacing(&self) -> f64 {
        self.spacing
    }

    /// Memory of the sparse grid against a dense one over the same box.
    #[must_use]
    pub fn stats(&self) -> GridStats {
        let cells = (self.dims * BLOCK + 1).as_dvec3();
        GridStats {
            blocks: self.ranges.len(),
            bytes: self.values.len() * 4
                + (self.ranges.len() + self.sub_ranges.len()) * 8
                + self.table.len() * 4,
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

    /// The value range (min, max) of block `b`.
    #[inline]
    pub(crate) fn range(&self, b: usize) -> [f32; 2] {
        self.ranges[b]
    }

    /// The value range of sub-block `s` (in `[0, SPB)³`) of block `b`.
    #[inline]
    pub(crate) fn sub_range(&self, b: usize, s: I64Vec3) -> [f32; 2] {
        self.sub_ranges[b * SUBS + s.x as usize + SPB * (s.y as usize + SPB * s.z as usize)]
    }

    /// The field at global lattice point `g` (zero off the stored blocks).
    #[must_use]
    pub fn point(&self, g: I64Vec3) -> f32 {
        match self.block_of_cell(g) {
            Some((b, l)) => self.values[b * BPOINTS + idx(l)],
            None => 0.0,
        }
    }

    /// The eight corner values of cell `c`, `[x + 2y + 4z]`, or `None` off the blocks.
    #[inline]
    pub(crate) fn corners(&self, c: I64Vec3) -> Option<[f32; 8]> {
        let (b, l) = self.block_of_cell(c)?;
        let v = &self.values[b * BPOINTS..(b + 1) * BPOINTS];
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

impl Splat<'_> {
    /// Block `k`'s own points `out` (`[x + 8(y + 8z)]`): the particles of `list`, in order,
    /// each added within its support box clipped to the block. The squared distances to the
    /// block's lattice planes are computed once per axis; those outside the box are
    /// infinite, so every row is a full row of eight points that adds exactly zero where
    /// the kernel does not reach, the same as skipping them.
    fn own(&self, k: I64Vec3, list: &[u32], out: &mut [f32; OWN]) {
        #[cfg(target_arch = "x86_64")]
        if avx2() {
            // SAFETY: the CPU supports AVX2, checked just above.
            return unsafe { self.own_avx2(k, list, out) };
        }
        self.own_body(k, list, out);
    }

    /// [`Splat::own`] compiled with AVX2 (a row of eight points in one operation). No FMA:
    /// the roundings are those of the portable build, so the values are bit-identical.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn own_avx2(&self, k: I64Vec3, list: &[u32], out: &mut [f32; OWN]) {
        self.own_body(k, list, out);
    }

    #[inline(always)]
    fn own_body(&self, k: I64Vec3, list: &[u32], out: &mut [f32; OWN]) {
        let first = k * BLOCK;
        let start = self.base + first;
        let (r2, inv) = (self.r2, self.inv);
        for &j in list {
            let j = j as usize;
            let [p_lo, p_hi] = self.pbox[j];
            let lo = (p_lo - first).max(I64Vec3::ZERO);
            let hi = (p_hi - first).min(I64Vec3::splat(BLOCK - 1));
            let p = self.gp[j];
            // All eight planes at once (a fixed count, so it vectorises), then the ones
            // outside the box set infinite. `start + l` is an integer below 2⁵³ in f64, so
            // adding `l` to the converted `start` is exact.
            let plane = |i: usize| -> [f32; B8] {
                let s = start[i] as f64;
                std::array::from_fn(|l| {
                    let e = ((s + l as f64) - p[i]) as f32;
                    let inside = l as i64 >= lo[i] && l as i64 <= hi[i];
                    if inside { e * e } else { f32::INFINITY }
                })
            };
            let (dx2, dy2, dz2) = (plane(0), plane(1), plane(2));
            let amp = self.amp[j];
            let (lo, hi) = (lo.as_usizevec3(), hi.as_usizevec3());
            for (z, &dz) in (lo.z..).zip(&dz2[lo.z..=hi.z]) {
                for (y, &dy) in (lo.y..).zip(&dy2[lo.y..=hi.y]) {
                    let dyz = dy + dz;
                    if dyz >= r2 {
                        continue;
                    }
                    let row = B8 * (y + B8 * z);
                    let row: &mut [f32; B8] = (&mut out[row..row + B8]).try_into().expect("a row");
                    for (o, &dx) in row.iter_mut().zip(&dx2) {
                        *o += amp * profile_d2(dx + dyz, inv);
                    }
                }
            }
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The AVX2 builds of the kernels give the same grid bit for bit as the portable ones
    /// (no FMA, the same operations lane by lane). On a CPU without AVX2 both runs take the
    /// portable path and the test compares it with itself.
    #[test]
    fn avx2_kernels_match_the_portable_ones() {
        let file = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../assets/fluid/bunny_frame_14_7705_particles.vtk"
        );
        let p = crate::read_particles(file).unwrap();
        let build = |portable: bool| {
            PORTABLE_ONLY.store(portable, std::sync::atomic::Ordering::Relaxed);
            let g = DensityGrid::build(&p, 0.025, 0.75, 4.0, Volume::Sph).unwrap();
            PORTABLE_ONLY.store(false, std::sync::atomic::Ordering::Relaxed);
            g
        };
        let (a, b) = (build(false), build(true));
        assert_eq!(a.values.len(), b.values.len());
        assert!(a.values.iter().any(|&v| v > 0.0));
        let bits = |g: &DensityGrid| g.values.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert!(bits(&a) == bits(&b), "the two builds differ");
    }
}
