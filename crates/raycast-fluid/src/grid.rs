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
//! **Tiles.** Built for an iso value ([`DensityGrid::build_tiled`]), a block the surface
//! cannot reach keeps its range alone (8 bytes instead of 3,428), as OpenVDB's tiles do
//! (Museth, "VDB: High-resolution sparse volumes with dynamic topology", ACM TOG 32(3),
//! 2013): the interior of a tank, and the empty blocks around spray. A block is a tile when
//! its range excludes the iso value by more than `64ε·max(|max|, iso)` (an f64 trilinear
//! interpolation of its values rounds by less, so it lies on the same side of the iso
//! value) and no block around it, itself included, has among its points within four of
//! the tile (per axis: `0..=3` towards a lower neighbour, `4..=8` towards an upper one) a
//! range holding the iso value. A crossing cell's normals read at most one point beyond
//! the cell its hit point falls in (the smooth gradient's central differences), and that
//! cell is the crossing cell or one next to it, so everything a root or a normal reads is
//! stored, and the walk skips a tile by its range exactly as it would skip its values:
//! hits, normals and images are the same bit for bit as on the untiled grid.
//!
//! **How it is computed.** Both sums are gathers, with no hashing. The SPH density of a
//! particle sums the particles of the 3×3×3 bins of edge ≥ `h` around it, the particles
//! counting-sorted by bin so that each of the nine rows of three bins is contiguous in
//! memory. The blocks are computed in runs: the stored blocks next to each other along x
//! in one row of the table. A run computes only the `8³` points each of its blocks owns
//! (`kB..kB+B−1` per axis), as one slab whose rows span the whole run, from the list of
//! particles whose support box reaches them (the particles counting-sorted by the first z
//! layer of blocks they reach; a layer's lists by a counting sort of the candidates, merged
//! in ascending particle index, when the layer is computed). Each particle is clipped to
//! the run's row by its support box, with its squared distances to the run's eight y and
//! eight z lattice planes computed once, the rows its support reaches found as the bits of
//! a 64-bit mask, and each such row added as rows of eight points from the box's first
//! point on: a particle's row of points is one stretch of memory, not split where blocks
//! meet. The slab is then copied into the blocks, and their far faces from the next blocks,
//! so every point is computed once. The kernel is evaluated on the squared distance without
//! branches over rows of eight points, so the loops vectorise; both kernels are also
//! compiled with AVX2 (no FMA, so they round exactly as the portable build; a unit test
//! compares them) and chosen at run time. The blocks are computed one z layer of the table
//! at a time, in place in their 9³ arrays: a layer's own points, one layer later its far
//! faces and ranges, one more layer later its tiles chosen and its dense blocks appended to
//! the grid's one allocation. Besides the finished grid at most three layers are held;
//! [`GridStats::memory`] reports the peak of each stage.
//!
//! **Determinism.** Every sum runs in a fixed order that depends on the particles alone: a
//! point adds the particles that reach it in ascending index (a unit test holds every point
//! to that sum bit for bit), a particle's density its
//! neighbours in sorted order with eight partial sums by position within each row, added in
//! a fixed tree; every distance is computed from the global integer lattice coordinate in
//! f64, and a point two blocks share is computed by one and copied into the other. The
//! grid is therefore the same bit for bit whatever the thread count (`parallel` feature:
//! blocks and SPH densities are spread over rayon's threads) and whatever the CPU.

use crate::FluidError;
use crate::dda::{ceil_i64, floor_i64};
use glam::{DVec3, I64Vec3, Vec3};
use raycast_core::simd::Avx2;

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
/// Sub-blocks per block edge.
pub(crate) const SPB: usize = (BLOCK / SUB) as usize;
/// Sub-blocks per block.
pub(crate) const SUBS: usize = SPB * SPB * SPB;
/// Marks an absent block in the block table.
const NONE: u32 = u32::MAX;
/// Marks a tile in the block table (the low bits index the tiles).
const TILE: u32 = 1 << 31;
/// Partial sums kept by the SPH density summation.
const LANES: usize = 8;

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
    /// Block table, x fastest: a dense block's index, [`TILE`] plus a tile's index, or
    /// [`NONE`].
    pub(crate) table: Vec<u32>,
    /// The dense blocks' point values, [`BPOINTS`] per block, x fastest.
    values: Vec<f32>,
    /// Each dense block's value range (min, max).
    ranges: Vec<[f32; 2]>,
    /// Each dense block's sub-block ranges, [`SUBS`] per block, x fastest.
    sub_ranges: Vec<[f32; 2]>,
    /// Each tile's value range (min, max), the only thing a tile keeps.
    tiles: Vec<[f32; 2]>,
    /// The iso value the tiles were chosen for (`None`: every block is dense).
    tiled_for: Option<f32>,
    /// What the build held, stage by stage.
    memory: BuildMemory,
}

/// A stored block of the table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Block {
    /// A block with its values: index into the dense blocks.
    Dense(usize),
    /// A tile (its range only): index into the tiles.
    Tile(usize),
}

/// Bytes the density mapping held, stage by stage (each the sum of the live allocations
/// at the stage's peak, the caller's particle slice excluded).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BuildMemory {
    /// The working copy of the particles: the finite positions, sorted by the rows of blocks
    /// their support boxes start in (12 bytes a particle).
    pub particles: usize,
    /// The SPH density summation's neighbour structure (bins, sorted positions, sums);
    /// zero with [`Volume::Rest`].
    pub neighbours: usize,
    /// The peak of the mapping itself: the block tables, the particles sorted by layer,
    /// the volumes, the current layer's particle lists, the blocks being computed (three
    /// layers of the table at most) and what the finished grid holds so far.
    pub mapping: usize,
}

/// Statistics of a grid, for the benches, `raycast info` and the docs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GridStats {
    /// Blocks stored (dense blocks and tiles).
    pub blocks: usize,
    /// Blocks stored with their values.
    pub dense_blocks: usize,
    /// Blocks stored as tiles (their value range only).
    pub tiles: usize,
    /// Bytes of the sparse grid: `block_bytes + tile_bytes + table_bytes`.
    pub bytes: usize,
    /// Bytes of the dense blocks (values and both range levels).
    pub block_bytes: usize,
    /// Bytes of the tiles.
    pub tile_bytes: usize,
    /// Bytes of the block table.
    pub table_bytes: usize,
    /// Bytes the same blocks would take were every one of them dense.
    pub untiled_bytes: usize,
    /// Bytes of a dense f32 grid over the same box of points.
    pub dense_bytes: usize,
    /// What the build held, stage by stage.
    pub memory: BuildMemory,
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
struct Neighbours {
    /// The instruction set the sums are compiled for, chosen once per build.
    simd: Option<Avx2>,
    bins: Bins,
    xs: Vec<f32>,
    ys: Vec<f32>,
    zs: Vec<f32>,
    lo: DVec3,
    edge: f64,
    dims: I64Vec3,
    inv: f32,
}

impl Neighbours {
    /// The bin of a finite position. `p − lo` is never negative (`lo` is the least
    /// coordinate), so truncation is the floor.
    #[inline]
    fn bin_of(&self, p: Vec3) -> I64Vec3 {
        ((p.as_dvec3() - self.lo) / self.edge)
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
        // The sorted copies, read in order (the same values as `pos[order[i]]`).
        let p = Vec3::new(self.xs[i], self.ys[i], self.zs[i]);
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

    /// [`Neighbours::sum`] for the sorted places `first..first + out.len()`, compiled with
    /// AVX2 when the build's token says the CPU has it (eight lanes in one operation). No
    /// FMA: the roundings are those of the portable build, so the sums are bit-identical.
    fn sums(&self, first: usize, out: &mut [f32]) {
        raycast_core::dispatch!(self.simd, |_s| self.sums_body(first, out));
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
    sph_volumes_sized(pos, w, Avx2::detect()).0
}

/// [`sph_volumes`] and the bytes its neighbour structure held at its peak (the bins, the
/// sorted positions, the sums and the volumes).
fn sph_volumes_sized(pos: &[Vec3], w: &CubicSpline, simd: Option<Avx2>) -> (Vec<f32>, usize) {
    let n = pos.len();
    let (mut lo, mut hi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
    for p in pos.iter().filter(|p| p.is_finite()) {
        lo = lo.min(p.as_dvec3());
        hi = hi.max(p.as_dvec3());
    }
    if !(lo.x <= hi.x) {
        return (vec![f32::INFINITY; n], 4 * n);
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
        simd,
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
    let bytes = 4 * (nb.bins.starts.capacity() + nb.bins.order.capacity())
        + 4 * (nb.xs.capacity() + nb.ys.capacity() + nb.zs.capacity())
        + size_of::<usize>() * keys.capacity()
        + 4 * (by_sorted.capacity() + out.capacity());
    (out, bytes)
}

/// What the blocks gather from.
struct Splat<'a> {
    /// The instruction set the splat is compiled for, chosen once per build.
    simd: Option<Avx2>,
    /// The particles.
    pos: &'a [Vec3],
    /// `V_j W(0)`.
    amp: &'a [f32],
    spacing: f64,
    reach: f64,
    base: I64Vec3,
    r2: f32,
    inv: f32,
}

impl Splat<'_> {
    /// Particle `j`'s position in lattice units.
    #[inline(always)]
    fn lattice(&self, j: usize) -> DVec3 {
        self.pos[j].as_dvec3() / self.spacing
    }

    /// Particle `j`'s support box: the first and last lattice points within reach along
    /// each axis, relative to the table's first point (so never negative).
    #[inline(always)]
    fn support_box(&self, j: usize) -> [I64Vec3; 2] {
        self.support_box_at(self.lattice(j))
    }

    /// [`Splat::support_box`] of a particle at lattice point `p`.
    #[inline(always)]
    fn support_box_at(&self, p: DVec3) -> [I64Vec3; 2] {
        let (a, b) = (p - self.reach, p + self.reach);
        [
            I64Vec3::new(ceil_i64(a.x), ceil_i64(a.y), ceil_i64(a.z)) - self.base,
            I64Vec3::new(floor_i64(b.x), floor_i64(b.y), floor_i64(b.z)) - self.base,
        ]
    }
}

/// The blocks of one z layer of the table while they are computed: `values` holds the
/// 9³ points of blocks `first..first + values.len() / BPOINTS` (block numbers in table
/// order).
struct Layer {
    first: usize,
    values: Vec<f32>,
}

/// Whether a value range holds `iso`, as the walk tests it.
#[inline]
fn holds(r: [f32; 2], iso: f32) -> bool {
    r[0] <= iso && r[1] >= iso
}

/// Points of a block near enough to a neighbour in direction `−1`, `0` or `+1` (along one
/// axis) that a cell with corners among them, crossed by a ray, has normals reading the
/// neighbour's points: a hit lies in its cell up to rounding (so the gradient's cell is
/// within one of it) and the smooth gradient reads one point beyond that cell's corners,
/// so three points back from the face at most; one more is taken for safety.
const NEAR: [std::ops::RangeInclusive<usize>; 3] = [0..=3, 0..=B8, 4..=B8];

/// A block's value range over its 9³ points `v`, and (for an iso value) the bits `d =
/// (ex + 1) + 3(ey + 1) + 9(ez + 1)` of the directions `e ∈ {−1, 0, 1}³` whose [`NEAR`]
/// points hold `iso` in their range: a neighbour that way may need the block's values.
fn range_and_reach(v: &[f32], iso: Option<f32>) -> ([f32; 2], u32) {
    const EMPTY: [f32; 2] = [f32::INFINITY, f32::NEG_INFINITY];
    // Compare and select (the values are never NaN): one instruction each.
    let join = |m: [f32; 2], r: [f32; 2]| {
        [
            if r[0] < m[0] { r[0] } else { m[0] },
            if r[1] > m[1] { r[1] } else { m[1] },
        ]
    };
    let Some(iso) = iso else {
        return (v.iter().fold(EMPTY, |m, &x| join(m, [x, x])), 0);
    };
    // The ranges are separable: a box's range joins the ranges of its rows, and [`NEAR`]'s
    // middle range is the union of the other two (`0..=3` and `4..=8`). So each level keeps
    // the two halves of one more axis: `halves[..][0]` over `0..=3`, `[1]` over `4..=8`.
    let of = |h: [[f32; 2]; 2], e: usize| match e {
        0 => h[0],
        1 => join(h[0], h[1]),
        _ => h[1],
    };
    let half = |i: usize| usize::from(i > *NEAR[0].end());
    const {
        assert!(*NEAR[0].start() == 0 && *NEAR[0].end() + 1 == *NEAR[2].start());
        assert!(*NEAR[1].start() == 0 && *NEAR[1].end() == B8 && *NEAR[2].end() == B8);
    }
    let mut rows = [[EMPTY; 2]; BP * BP];
    for (r, row) in rows.iter_mut().zip(v.chunks_exact(BP)) {
        for (x, &value) in row.iter().enumerate() {
            r[half(x)] = join(r[half(x)], [value, value]);
        }
    }
    // `planes[z][ex]`: the halves along y of the rows' `ex` ranges.
    let mut planes = [[[EMPTY; 2]; 3]; BP];
    for (z, plane) in planes.iter_mut().enumerate() {
        for y in 0..BP {
            for (ex, p) in plane.iter_mut().enumerate() {
                p[half(y)] = join(p[half(y)], of(rows[y + BP * z], ex));
            }
        }
    }
    // `cube[ex][ey]`: the halves along z.
    let mut cube = [[[EMPTY; 2]; 3]; 3];
    for (z, plane) in planes.iter().enumerate() {
        for (ex, c) in cube.iter_mut().enumerate() {
            for (ey, c) in c.iter_mut().enumerate() {
                c[half(z)] = join(c[half(z)], of(plane[ex], ey));
            }
        }
    }
    let mut reach = 0;
    for d in 0..27 {
        let (ex, ey, ez) = (d % 3, d / 3 % 3, d / 9);
        if holds(of(cube[ex][ey], ez), iso) {
            reach |= 1 << d;
        }
    }
    (of(cube[1][1], 1), reach)
}

/// Whether a block of range `r` that no crossing block touches can be a tile for `iso`:
/// its range excludes `iso` by more than the rounding of a trilinear interpolation in f64
/// (three levels of `a + f·(b − a)`, each within a few ulps of the largest value), so every
/// interpolated value inside it lies on the same side of `iso` as its corners.
#[inline]
fn tileable(r: [f32; 2], iso: f32) -> bool {
    let (mn, mx, iso) = (f64::from(r[0]), f64::from(r[1]), f64::from(iso));
    let tol = 64.0 * f64::EPSILON * mx.abs().max(iso);
    mn - iso > tol || iso - mx > tol
}

impl DensityGrid {
    /// Maps `particles` of radius `r` onto a grid of spacing `cell_size·r` with kernel
    /// support `kernel_radius·r`, every block dense.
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
        let simd = Avx2::detect();
        Self::build_impl(particles, r, cell_size, kernel_radius, volume, None, simd)
    }

    /// [`DensityGrid::build`] with the blocks the surface `iso` cannot reach stored as
    /// tiles. A block becomes a tile when its value range excludes `iso` (by more than the
    /// rounding of an interpolation, see the module docs) and none of its 26 neighbours'
    /// ranges holds `iso`. The walk, the roots, the normals (both gradients read at most
    /// three points beyond a crossing cell, which stay in its block or a neighbour) and
    /// [`crate::Fluid`]'s inside test are then the same bit for bit as on the untiled grid.
    ///
    /// # Errors
    /// As [`DensityGrid::build`], and [`FluidError::BadIso`] for an iso value that is not
    /// finite and positive.
    pub fn build_tiled(
        particles: &[Vec3],
        r: f32,
        cell_size: f32,
        kernel_radius: f32,
        volume: Volume,
        iso: f32,
    ) -> Result<Self, FluidError> {
        if !(iso.is_finite() && iso > 0.0) {
            return Err(FluidError::BadIso(iso));
        }
        let simd = Avx2::detect();
        Self::build_impl(
            particles,
            r,
            cell_size,
            kernel_radius,
            volume,
            Some(iso),
            simd,
        )
    }

    #[allow(clippy::too_many_lines)]
    /// The build, its kernels compiled for `simd` (AVX2 when detected, the portable build
    /// for `None`: the unit test compares the two).
    fn build_impl(
        particles: &[Vec3],
        r: f32,
        cell_size: f32,
        kernel_radius: f32,
        volume: Volume,
        iso: Option<f32>,
        simd: Option<Avx2>,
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
        // Particles with a non-finite position are left out; the rest are copied once, sorted
        // (below).
        let finite = particles.iter().filter(|p| p.is_finite()).count();
        if finite == 0 {
            return Err(FluidError::NoParticles);
        }
        let mut memory = BuildMemory::default();
        let kernel = CubicSpline::new(kernel_radius * r);
        let spacing = f64::from(cell_size) * f64::from(r);
        // Particle positions in lattice units, and the reach of the kernel there.
        let reach = f64::from(kernel.support()) / spacing;
        let mut lo = DVec3::INFINITY;
        let mut hi = DVec3::NEG_INFINITY;
        for p in particles.iter().filter(|p| p.is_finite()) {
            let p = p.as_dvec3() / spacing;
            lo = lo.min(p);
            hi = hi.max(p);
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
        // The table and the sort's bins are indexed by u32, the table's top bit marking
        // tiles.
        let n_table = dims
            .x
            .checked_mul(dims.y)
            .and_then(|a| a.checked_mul(dims.z))
            .filter(|&n| n < i64::from(TILE))
            .ok_or(FluidError::TooLarge(span))? as usize;
        // The particles in the order of the rows of blocks (z, then y) their support boxes
        // start in, by a stable counting sort: the particles a run of blocks gathers are
        // then near one another in memory whatever order the frame lists them in (a shuffled
        // 2M-particle tank built 2.4× slower unsorted, its gathers missing the caches). Every
        // sum below adds particles in this order, which depends on the positions alone.
        let pos: Vec<Vec3> = {
            let row = |p: &Vec3| {
                let a = p.as_dvec3() / spacing - reach;
                let k = |x: f64, base: i64| (ceil_i64(x) - base) / BLOCK;
                (k(a.y, base.y) + dims.y * k(a.z, base.z)) as usize
            };
            // A non-finite particle goes to one more bin after the last, so the sort's first
            // `finite` places are the finite particles.
            let rows = (dims.y * dims.z) as usize;
            let keys: Vec<usize> = particles
                .iter()
                .map(|p| if p.is_finite() { row(p) } else { rows })
                .collect();
            let bins = Bins::new(&keys, rows + 1);
            bins.order[..finite]
                .iter()
                .map(|&j| particles[j as usize])
                .collect()
        };
        memory.particles = pos.capacity() * size_of::<Vec3>();
        // The volumes, turned into the amplitudes V_j W(0) in place.
        let mut amp = match volume {
            Volume::Rest => vec![(2.0 * r).powi(3); pos.len()],
            Volume::Sph => {
                let (v, bytes) = sph_volumes_sized(&pos, &kernel, simd);
                memory.neighbours = bytes;
                v
            }
        };
        let w0 = kernel.eval(0.0);
        for a in &mut amp {
            *a *= w0;
        }
        let splat = Splat {
            simd,
            pos: &pos,
            amp: &amp,
            spacing,
            reach,
            base,
            r2: (reach * reach) as f32,
            inv: (1.0 / reach) as f32,
        };
        let lin = |k: I64Vec3| (k.x + dims.x * (k.y + dims.y * k.z)) as usize;
        // Mark every block a support box reaches (any of its 9³ points); number them in
        // table order.
        // The same pass finds each particle's first z layer of blocks it owns points of, and
        // how many layers a particle's points span at most (the sort by first layer below).
        let nz = dims.z as usize;
        let mut ids = vec![NONE; n_table];
        let mut zfirst = Vec::with_capacity(pos.len());
        let mut zstart = vec![0u32; nz + 1];
        let mut span = 1usize;
        for j in 0..pos.len() {
            let [p_lo, p_hi] = splat.support_box(j);
            let z = (p_lo.z / BLOCK) as usize;
            zfirst.push(z as u32);
            zstart[z + 1] += 1;
            span = span.max((p_hi.z / BLOCK) as usize - z + 1);
            // Block k holds points kB..=kB+B: blocks ⌈(p_lo − B)/B⌉ ..= ⌊p_hi/B⌋.
            let k_lo = (p_lo - BLOCK).max(I64Vec3::ZERO);
            let k_lo = I64Vec3::new(
                div_ceil(k_lo.x, BLOCK),
                div_ceil(k_lo.y, BLOCK),
                div_ceil(k_lo.z, BLOCK),
            );
            let k_hi = (p_hi / BLOCK).min(dims - 1);
            for z in k_lo.z..=k_hi.z {
                for y in k_lo.y..=k_hi.y {
                    let row = lin(I64Vec3::new(0, y, z));
                    ids[row + k_lo.x as usize..=row + k_hi.x as usize].fill(0);
                }
            }
        }
        let mut keys = Vec::new();
        // The first block of each z layer (table order is x fastest, z slowest).
        let mut layer_start = vec![0usize; dims.z as usize + 1];
        for (i, t) in ids.iter_mut().enumerate() {
            if *t != NONE {
                *t = keys.len() as u32;
                let i = i as i64;
                let k = I64Vec3::new(i % dims.x, (i / dims.x) % dims.y, i / (dims.x * dims.y));
                layer_start[k.z as usize + 1] = keys.len() + 1;
                keys.push(k);
            }
        }
        for z in 1..layer_start.len() {
            layer_start[z] = layer_start[z].max(layer_start[z - 1]);
        }
        let n_blocks = keys.len();
        let id = |k: I64Vec3| -> Option<usize> {
            if k.cmplt(I64Vec3::ZERO).any() || k.cmpge(dims).any() {
                return None;
            }
            let i = ids[lin(k)];
            (i != NONE).then_some(i as usize)
        };
        // The particles by the first z layer of blocks they own points of (a stable
        // counting sort), and how many layers a particle's points span at most; a layer's
        // particle lists are made from these when the layer is computed.
        for z in 1..=nz {
            zstart[z] += zstart[z - 1];
        }
        let mut zorder = vec![0u32; pos.len()];
        {
            let mut next = zstart.clone();
            for (j, &z) in zfirst.iter().enumerate() {
                zorder[next[z as usize] as usize] = j as u32;
                next[z as usize] += 1;
            }
        }
        memory.mapping = (zfirst.capacity() + zorder.capacity() + zstart.capacity()) * 4
            + ids.capacity() * 4
            + keys.capacity() * size_of::<I64Vec3>();
        drop(zfirst);
        // Layer by layer along z: compute a layer's own points, then (one layer later,
        // when the next layer's own points exist) its far faces and ranges, then (one more
        // layer later, when the ranges of all its neighbours exist) choose its tiles and
        // move its dense blocks into the grid. At most three layers of values are held
        // besides the grid.
        let fixed = ids.capacity() * 4
            + keys.capacity() * size_of::<I64Vec3>()
            + (zstart.capacity() + zorder.capacity() + amp.capacity()) * 4
            + layer_start.capacity() * size_of::<usize>();
        let mut block_range = vec![([0.0f32; 2], 0u32); n_blocks];
        let mut table = vec![NONE; n_table];
        // Room for every block dense: address space only, as pages are resident once
        // written, and no reallocation copies the grid while it grows. Layer buffers are
        // reused for the same reason.
        let mut values: Vec<f32> = Vec::with_capacity(n_blocks * BPOINTS);
        let mut spare: Vec<Vec<f32>> = Vec::new();
        let mut ranges: Vec<[f32; 2]> = Vec::new();
        let mut sub_ranges: Vec<[f32; 2]> = Vec::new();
        let mut tiles: Vec<[f32; 2]> = Vec::new();
        let mut window: std::collections::VecDeque<Layer> = std::collections::VecDeque::new();
        for step in 0..nz + 2 {
            let mut lists_bytes = 0;
            if step < nz {
                let (a, b) = (layer_start[step], layer_start[step + 1]);
                let runs = layer_runs(&splat, &zstart, &zorder, span, step, a, b, &keys, &id);
                lists_bytes = runs.bytes();
                let mut v = spare.pop().unwrap_or_default();
                v.clear();
                v.resize((b - a) * BPOINTS, 0.0);
                // Each run's blocks are contiguous in the layer: one slice of `v` per run.
                let mut parts = Vec::with_capacity(runs.len());
                let mut rest = v.as_mut_slice();
                for r in 0..runs.len() {
                    let (part, tail) = rest.split_at_mut(runs.blocks(r).len() * BPOINTS);
                    parts.push((r, part));
                    rest = tail;
                }
                let run_of = |(r, o): (usize, &mut [f32])| {
                    splat.run(keys[a + runs.blocks(r).start], runs.list(r), o);
                };
                #[cfg(feature = "parallel")]
                {
                    use rayon::prelude::*;
                    parts.into_par_iter().for_each(run_of);
                }
                #[cfg(not(feature = "parallel"))]
                parts.into_iter().for_each(run_of);
                window.push_back(Layer {
                    first: a,
                    values: v,
                });
            }
            // The finished grid counts by what it holds (its spare capacity is never written,
            // so never resident).
            let held = window
                .iter()
                .map(|l| l.values.capacity() * 4)
                .chain(spare.iter().map(|v| v.capacity() * 4))
                .sum::<usize>()
                + values.len() * 4
                + (ranges.len() + sub_ranges.len() + tiles.len()) * 8
                + block_range.capacity() * size_of::<([f32; 2], u32)>()
                + table.capacity() * 4;
            memory.mapping = memory.mapping.max(fixed + held + lists_bytes);
            // Far faces and ranges of layer `step − 1`.
            if (1..=nz).contains(&step) {
                let z = step - 1;
                let wi = window.len() - if step < nz { 2 } else { 1 };
                let (cur, next) = {
                    let (front, back) = window.make_contiguous().split_at_mut(wi + 1);
                    (&mut front[wi], back.first())
                };
                fill_far_faces(cur, next, &keys, &id);
                let (a, b) = (layer_start[z], layer_start[z + 1]);
                let out = &mut block_range[a..b];
                #[cfg(feature = "parallel")]
                {
                    use rayon::prelude::*;
                    out.par_iter_mut()
                        .zip(cur.values.par_chunks(BPOINTS))
                        .for_each(|(o, v)| *o = range_and_reach(v, iso));
                }
                #[cfg(not(feature = "parallel"))]
                for (o, v) in out.iter_mut().zip(cur.values.chunks(BPOINTS)) {
                    *o = range_and_reach(v, iso);
                }
            }
            // Tiles and dense blocks of layer `step − 2`.
            if (2..=nz + 1).contains(&step) {
                let layer = window.pop_front().expect("the layer two steps back");
                let n = layer.values.len() / BPOINTS;
                let dense: Vec<usize> = (0..n)
                    .filter(|&i| {
                        let blk = layer.first + i;
                        let k = keys[blk];
                        let (range, _) = block_range[blk];
                        // No neighbour (nor the block itself) has a crossing cell near
                        // enough to read the block's points: direction `26 − d` is the
                        // way back from neighbour `d`.
                        let tile = iso.is_some_and(|iso| {
                            tileable(range, iso)
                                && (0..27).all(|d| {
                                    let e = I64Vec3::new(d % 3, d / 3 % 3, d / 9) - 1;
                                    id(k + e)
                                        .is_none_or(|nb| block_range[nb].1 & (1 << (26 - d)) == 0)
                                })
                        });
                        if tile {
                            table[lin(k)] = TILE | tiles.len() as u32;
                            tiles.push(range);
                        } else {
                            table[lin(k)] = ranges.len() as u32;
                            ranges.push(range);
                        }
                        !tile
                    })
                    .collect();
                let first_sub = sub_ranges.len();
                sub_ranges.resize(first_sub + dense.len() * SUBS, [0.0; 2]);
                for &i in &dense {
                    values.extend_from_slice(&layer.values[i * BPOINTS..(i + 1) * BPOINTS]);
                }
                let subs = &mut sub_ranges[first_sub..];
                let vals = &values[values.len() - dense.len() * BPOINTS..];
                #[cfg(feature = "parallel")]
                {
                    use rayon::prelude::*;
                    subs.par_chunks_mut(SUBS)
                        .zip(vals.par_chunks(BPOINTS))
                        .for_each(|(s, v)| sub_block_ranges(v, s));
                }
                #[cfg(not(feature = "parallel"))]
                for (s, v) in subs.chunks_mut(SUBS).zip(vals.chunks(BPOINTS)) {
                    sub_block_ranges(v, s);
                }
                spare.push(layer.values);
            }
        }
        values.shrink_to_fit();
        ranges.shrink_to_fit();
        sub_ranges.shrink_to_fit();
        tiles.shrink_to_fit();
        Ok(Self {
            spacing,
            base,
            dims,
            table,
            values,
            ranges,
            sub_ranges,
            tiles,
            tiled_for: iso,
            memory,
        })
    }

    /// Lattice spacing, world units.
    #[must_use]
    pub const fn spacing(&self) -> f64 {
        self.spacing
    }

    /// The iso value the grid's tiles were chosen for, or `None` when every block is dense.
    #[must_use]
    pub const fn tiled_for(&self) -> Option<f32> {
        self.tiled_for
    }

    /// Memory of the sparse grid against a dense one over the same box, and what the
    /// build held.
    #[must_use]
    pub fn stats(&self) -> GridStats {
        let cells = (self.dims * BLOCK + 1).as_dvec3();
        let per_block = BPOINTS * 4 + (1 + SUBS) * 8;
        let block_bytes = self.values.len() * 4 + (self.ranges.len() + self.sub_ranges.len()) * 8;
        let tile_bytes = self.tiles.len() * 8;
        let table_bytes = self.table.len() * 4;
        GridStats {
            blocks: self.ranges.len() + self.tiles.len(),
            dense_blocks: self.ranges.len(),
            tiles: self.tiles.len(),
            bytes: block_bytes + tile_bytes + table_bytes,
            block_bytes,
            tile_bytes,
            table_bytes,
            untiled_bytes: (self.ranges.len() + self.tiles.len()) * per_block + table_bytes,
            dense_bytes: (cells.x * cells.y * cells.z * 4.0) as usize,
            memory: self.memory,
        }
    }

    /// The block holding cell `c` (global lattice coordinates) and the cell's place in it,
    /// if stored.
    #[inline]
    pub(crate) fn block_of_cell(&self, c: I64Vec3) -> Option<(Block, I64Vec3)> {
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
    pub(crate) fn block(&self, k: I64Vec3) -> Option<Block> {
        if k.cmplt(I64Vec3::ZERO).any() || k.cmpge(self.dims).any() {
            return None;
        }
        let i = self.table[(k.x + self.dims.x * (k.y + self.dims.y * k.z)) as usize];
        if i == NONE {
            None
        } else if i & TILE != 0 {
            Some(Block::Tile((i & !TILE) as usize))
        } else {
            Some(Block::Dense(i as usize))
        }
    }

    /// Which cells of each dense block (in the order of the dense blocks) have a corner
    /// range holding `iso` — the cells the walk hands to the root finder — as one byte per
    /// sub-block (`x + 4y + 16z`), one bit per cell of it (`x + 2y + 4z`); all zero for a
    /// block whose range excludes `iso`. The corner ranges are exact (minima and maxima of
    /// the stored values), so a bit is set exactly when the walk's own test of the corners
    /// would pass; and a sub-block's range holds `iso` exactly when one of its cells' does
    /// (neighbouring cells share corners, so their ranges chain from the sub-block's least
    /// value to its greatest), so a zero byte is the sub-block test, and likewise a block.
    pub(crate) fn cell_masks(&self, iso: f32) -> Vec<[u8; SUBS]> {
        let mut masks = vec![[0u8; SUBS]; self.ranges.len()];
        let one = |m: &mut [u8; SUBS], v: &[f32], r: [f32; 2]| {
            if holds(r, iso) {
                *m = block_cell_mask(v, iso);
            }
        };
        #[cfg(feature = "parallel")]
        {
            use rayon::prelude::*;
            masks
                .par_iter_mut()
                .zip(self.values.par_chunks(BPOINTS))
                .zip(self.ranges.par_iter())
                .for_each(|((m, v), &r)| one(m, v, r));
        }
        #[cfg(not(feature = "parallel"))]
        for ((m, v), &r) in masks
            .iter_mut()
            .zip(self.values.chunks(BPOINTS))
            .zip(&self.ranges)
        {
            one(m, v, r);
        }
        masks
    }

    /// The Chebyshev distance, in blocks, from each block of the table (x fastest) to the
    /// nearest dense block whose range holds `iso` (0 for such a block, 255 at most): the
    /// proximity field by which the walk skips the blocks around an empty one. Two raster
    /// passes of the 26-neighbour mask (Rosenfeld & Pfaltz, "Sequential operations in
    /// digital picture processing", J. ACM 13(4), 1966), exact for this metric.
    pub(crate) fn skip_distances(&self, iso: f32) -> Vec<u8> {
        let mut dist: Vec<u8> = self
            .table
            .iter()
            .map(|&e| {
                let active = e != NONE && e & TILE == 0 && holds(self.ranges[e as usize], iso);
                if active { 0 } else { u8::MAX }
            })
            .collect();
        let n = self.dims;
        let at = |x: i64, y: i64, z: i64| (x + n.x * (y + n.y * z)) as usize;
        // The 13 neighbours that come before a block in raster order (z, then y, then x).
        let before: Vec<I64Vec3> = (0..27)
            .map(|e| I64Vec3::new(e % 3 - 1, e / 3 % 3 - 1, e / 9 - 1))
            .filter(|e| (e.z, e.y, e.x) < (0, 0, 0))
            .collect();
        for forward in [true, false] {
            let sign = if forward { 1 } else { -1 };
            for z in 0..n.z {
                for y in 0..n.y {
                    for x in 0..n.x {
                        let k = if forward {
                            I64Vec3::new(x, y, z)
                        } else {
                            n - 1 - I64Vec3::new(x, y, z)
                        };
                        let mut m = dist[at(k.x, k.y, k.z)];
                        for &e in &before {
                            let q = k + sign * e;
                            if q.cmpge(I64Vec3::ZERO).all() && q.cmplt(n).all() {
                                m = m.min(dist[at(q.x, q.y, q.z)].saturating_add(1));
                            }
                        }
                        dist[at(k.x, k.y, k.z)] = m;
                    }
                }
            }
        }
        dist
    }

    /// The value a tile stands for: the end of its range nearest the iso value it was
    /// chosen for (its min when inside, its max when outside), on the same side of it as
    /// every value of the block.
    #[inline]
    fn tile_value(&self, t: usize) -> f32 {
        let [mn, mx] = self.tiles[t];
        if self.tiled_for.is_some_and(|iso| mn > iso) {
            mn
        } else {
            mx
        }
    }

    /// The field at global lattice point `g` (zero off the stored blocks; in a tile, the
    /// tile's value: the end of its range nearest the iso value).
    #[must_use]
    pub fn point(&self, g: I64Vec3) -> f32 {
        match self.block_of_cell(g) {
            Some((Block::Dense(b), l)) => self.values[b * BPOINTS + idx(l)],
            Some((Block::Tile(t), _)) => self.tile_value(t),
            None => 0.0,
        }
    }

    /// Whether global lattice point `g` lies in a tile (as the point a block owns: its
    /// first eight points per axis).
    #[must_use]
    pub fn is_tile(&self, g: I64Vec3) -> bool {
        matches!(self.block_of_cell(g), Some((Block::Tile(_), _)))
    }

    /// The eight corner values of cell `c`, `[x + 2y + 4z]`, or `None` off the dense
    /// blocks.
    #[inline]
    pub(crate) fn corners(&self, c: I64Vec3) -> Option<[f32; 8]> {
        let (Block::Dense(b), l) = self.block_of_cell(c)? else {
            return None;
        };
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

    /// The trilinear field at world point `p`, in f64 (zero off the stored blocks; in a
    /// tile, the tile's value, on the same side of the iso value as the field there).
    #[must_use]
    pub fn sample(&self, p: DVec3) -> f64 {
        let g = p / self.spacing;
        let c = g.floor();
        let f = g - c;
        match self.block_of_cell(c.as_i64vec3()) {
            Some((Block::Tile(t), _)) => f64::from(self.tile_value(t)),
            Some(_) => self
                .corners(c.as_i64vec3())
                .map_or(0.0, |k| trilinear(&k, f)),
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

/// The runs of a z layer: maximal sequences of stored blocks next to each other along x
/// (one row of the table, consecutive `x`), with the particles that own points in each.
/// Every block a support box reaches is stored, so a particle's blocks in one row of the
/// layer lie in one run.
struct Runs {
    /// Run `r` is the layer's blocks `first[r]..first[r + 1]` (indices into the layer).
    first: Vec<u32>,
    /// Run `r` owns points of the particles `lists[starts[r]..starts[r + 1]]`, ascending.
    starts: Vec<u32>,
    lists: Vec<u32>,
}

impl Runs {
    fn len(&self) -> usize {
        self.first.len() - 1
    }

    fn blocks(&self, r: usize) -> std::ops::Range<usize> {
        self.first[r] as usize..self.first[r + 1] as usize
    }

    fn list(&self, r: usize) -> &[u32] {
        &self.lists[self.starts[r] as usize..self.starts[r + 1] as usize]
    }

    fn bytes(&self) -> usize {
        (self.first.capacity() + self.starts.capacity() + self.lists.capacity()) * 4
    }
}

/// The runs of the blocks `a..b` of z layer `z` and their particle lists (each run's own
/// points `kB..kB+B−1` per axis; the far faces belong to the next blocks). The particles
/// whose first layer is `z − span + 1 ..= z` are the candidates.
#[allow(clippy::too_many_arguments)]
fn layer_runs(
    splat: &Splat<'_>,
    zstart: &[u32],
    zorder: &[u32],
    span: usize,
    z: usize,
    a: usize,
    b: usize,
    keys: &[I64Vec3],
    id: &impl Fn(I64Vec3) -> Option<usize>,
) -> Runs {
    let mut first = Vec::new();
    let mut run_of = vec![0u32; b - a];
    for i in a..b {
        let k = keys[i];
        if i == a || k.y != keys[i - 1].y || k.x != keys[i - 1].x + 1 {
            first.push((i - a) as u32);
        }
        run_of[i - a] = (first.len() - 1) as u32;
    }
    first.push((b - a) as u32);
    let n_runs = first.len() - 1;
    let lo = z.saturating_sub(span - 1);
    // The candidates in ascending index: each first layer's particles are ascending (the
    // counting sort is stable), so merging those sorted parts is linear.
    let parts = (lo..=z).map(|l| &zorder[zstart[l] as usize..zstart[l + 1] as usize]);
    let cand = merge_ascending(parts.collect());
    let zi = z as i64;
    // The runs a particle owns points of in this layer: one for each row of blocks its box
    // reaches, found from the row's first block. The box's rows are kept from the counting
    // pass for the filling one.
    let run = |x: i64, y: i64| {
        let blk = id(I64Vec3::new(x, y, zi)).expect("a reached block is stored");
        run_of[blk - a] as usize
    };
    let mut found: Vec<(u32, [i32; 3])> = Vec::with_capacity(cand.len());
    let mut starts = vec![0u32; n_runs + 1];
    for &j in &cand {
        let [p_lo, p_hi] = splat.support_box(j as usize);
        let (k_lo, k_hi) = (p_lo / BLOCK, p_hi / BLOCK);
        if !(k_lo.z..=k_hi.z).contains(&zi) {
            continue;
        }
        for y in k_lo.y..=k_hi.y {
            starts[run(k_lo.x, y) + 1] += 1;
        }
        // Table coordinates are below 2²⁸ (the span is checked), so they fit in i32.
        found.push((j, [k_lo.x as i32, k_lo.y as i32, k_hi.y as i32]));
    }
    for r in 1..starts.len() {
        starts[r] += starts[r - 1];
    }
    let mut lists = vec![0u32; starts[n_runs] as usize];
    let mut next = starts.clone();
    for &(j, [x, y0, y1]) in &found {
        for y in y0..=y1 {
            let n = &mut next[run(i64::from(x), i64::from(y))];
            lists[*n as usize] = j;
            *n += 1;
        }
    }
    Runs {
        first,
        starts,
        lists,
    }
}

/// The union of ascending sequences, ascending, by pairwise merges (linear for the two or
/// three parts a layer has).
fn merge_ascending(mut parts: Vec<&[u32]>) -> Vec<u32> {
    let merge = |a: &[u32], b: &[u32]| {
        let mut out = Vec::with_capacity(a.len() + b.len());
        let (mut i, mut k) = (0, 0);
        while i < a.len() && k < b.len() {
            if a[i] <= b[k] {
                out.push(a[i]);
                i += 1;
            } else {
                out.push(b[k]);
                k += 1;
            }
        }
        out.extend_from_slice(&a[i..]);
        out.extend_from_slice(&b[k..]);
        out
    };
    let Some(first) = parts.pop() else {
        return Vec::new();
    };
    parts
        .into_iter()
        .fold(first.to_vec(), |acc, p| merge(&acc, p))
}

/// The far faces of layer `cur`'s blocks (their points with a local coordinate 8) from the
/// own points of the next blocks, in `cur` or in the next layer `next`; zero where there is
/// no next block (no support box reached those points).
fn fill_far_faces(
    cur: &mut Layer,
    next: Option<&Layer>,
    keys: &[I64Vec3],
    id: &impl Fn(I64Vec3) -> Option<usize>,
) {
    let n = cur.values.len() / BPOINTS;
    for i in 0..n {
        let k = keys[cur.first + i];
        let me = i * BPOINTS;
        for z in 0..BP {
            for y in 0..BP {
                let (ez, ey) = ((z / B8) as i64, (y / B8) as i64);
                let src = BP * (y % B8 + BP * (z % B8));
                let dst = me + BP * (y + BP * z);
                // Where owner block `e` keeps its own point `src + x`, as an index into
                // `cur.values` (`Ok`) or into the next layer's (`Err`).
                let at = |e: I64Vec3| -> Option<Result<usize, usize>> {
                    let o = id(k + e)?;
                    Some(if e.z == 0 {
                        Ok((o - cur.first) * BPOINTS + src)
                    } else {
                        Err((o - next?.first) * BPOINTS + src)
                    })
                };
                if ey == 1 || ez == 1 {
                    match at(I64Vec3::new(0, ey, ez)) {
                        Some(Ok(s)) => cur.values.copy_within(s..s + B8, dst),
                        Some(Err(s)) => cur.values[dst..dst + B8]
                            .copy_from_slice(&next.expect("the next layer").values[s..s + B8]),
                        None => {}
                    }
                }
                match at(I64Vec3::new(1, ey, ez)) {
                    Some(Ok(s)) => cur.values[dst + B8] = cur.values[s],
                    Some(Err(s)) => cur.values[dst + B8] = next.expect("the next layer").values[s],
                    None => {}
                }
            }
        }
    }
}

/// The cell mask of [`DensityGrid::cell_masks`] of one block's 9³ points `v`: each cell's
/// corner minimum and maximum by pairs along x, then y, then z (the 2³ corners' extremes,
/// exactly), a row of eight cells at a time (compare and select lane by lane, as the values
/// are never NaN, so the loops vectorise).
fn block_cell_mask(v: &[f32], iso: f32) -> [u8; SUBS] {
    type Row = [f32; B8];
    let lo = |a: &Row, b: &Row| -> Row {
        std::array::from_fn(|x| if b[x] < a[x] { b[x] } else { a[x] })
    };
    let hi = |a: &Row, b: &Row| -> Row {
        std::array::from_fn(|x| if b[x] > a[x] { b[x] } else { a[x] })
    };
    // Along x: row `y + 9z` of the 9 × 9 rows of points, its eight pairs.
    let px: [[Row; 2]; BP * BP] = std::array::from_fn(|r| {
        let p = &v[r * BP..r * BP + BP];
        let (a, b): (Row, Row) = (
            std::array::from_fn(|x| p[x]),
            std::array::from_fn(|x| p[x + 1]),
        );
        [lo(&a, &b), hi(&a, &b)]
    });
    // Along y: row `y + 8z`, y < 8, z < 9.
    let py: [[Row; 2]; B8 * BP] = std::array::from_fn(|r| {
        let (y, z) = (r % B8, r / B8);
        let (a, b) = (&px[y + BP * z], &px[y + 1 + BP * z]);
        [lo(&a[0], &b[0]), hi(&a[1], &b[1])]
    });
    let mut out = [0u8; SUBS];
    for z in 0..B8 {
        for y in 0..B8 {
            let (a, b) = (&py[y + B8 * z], &py[y + B8 * (z + 1)]);
            let (mn, mx) = (lo(&a[0], &b[0]), hi(&a[1], &b[1]));
            let sub = SPB * (y / 2 + SPB * (z / 2));
            let shift = 2 * (y % 2) + 4 * (z % 2);
            for x in 0..B8 {
                out[sub + x / 2] |= u8::from(holds([mn[x], mx[x]], iso)) << (x % 2 + shift);
            }
        }
    }
    out
}

/// The sub-block ranges `sub` of a block's 9³ points `v`, each over its (SUB + 1)³ points.
fn sub_block_ranges(v: &[f32], sub: &mut [[f32; 2]]) {
    let su = SUB as usize;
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
    }
}

impl Splat<'_> {
    /// The own points (the first eight of each axis of their 9³ points) of a run of blocks
    /// along x, the first at table coordinate `k`, into `out` (their 9³ arrays, in order):
    /// the particles of `list`, in order, each added within its support box clipped to the
    /// run's row of blocks. The run is computed as one slab whose rows run the run's whole
    /// length, so a particle's row of points is one stretch of memory (not split where
    /// blocks meet), then copied into the blocks.
    ///
    /// Compiled with AVX2 when the build's token says the CPU has it (eight points of a row
    /// in one operation). No FMA: the roundings are those of the portable build, so the
    /// values are bit-identical.
    fn run(&self, k: I64Vec3, list: &[u32], out: &mut [f32]) {
        raycast_core::dispatch!(self.simd, |_s| self.run_body(k, list, out));
    }

    #[inline(always)]
    fn run_body(&self, k: I64Vec3, list: &[u32], out: &mut [f32]) {
        let n = out.len() / BPOINTS;
        let first = k * BLOCK;
        let start = self.base + first;
        // The slab: 8 × 8 rows (y + 8z) of `width` points, the last eight a margin that a
        // row of eight starting at a particle's first point may reach into.
        let width = n * B8 + B8;
        let mut slab = vec![0.0f32; B8 * B8 * width];
        let (r2, inv) = (self.r2, self.inv);
        let last = I64Vec3::new((n * B8) as i64 - 1, BLOCK - 1, BLOCK - 1);
        for &j in list {
            let j = j as usize;
            let p = self.lattice(j);
            let [p_lo, p_hi] = self.support_box_at(p);
            let lo = (p_lo - first).max(I64Vec3::ZERO);
            let hi = (p_hi - first).min(last);
            let dy2 = plane(start.y, p.y, lo.y, hi.y);
            let dz2 = plane(start.z, p.z, lo.z, hi.z);
            // The rows `(y, z)` the support reaches, as bits `y + 8z` (the squared distances
            // outside the box are infinite, so the test leaves them out; all eight planes are
            // tested, a fixed count), then one loop over the set bits: its trip count is the
            // one branch a row of blocks costs a particle, where a row-by-row test
            // mispredicts at the circle's edge.
            let mut rows = 0u64;
            for (z, &dz) in dz2.iter().enumerate() {
                // Eight compares and an OR of their bits: lane-wise, so it vectorises.
                let bits: [u32; B8] = std::array::from_fn(|y| u32::from(dy2[y] + dz < r2) << y);
                rows |= u64::from(bits.iter().fold(0, |m, &b| m | b)) << (B8 * z);
            }
            let amp = self.amp[j];
            // Rows of eight points from the box's first point on (one at a cell of 1r,
            // `⌈(2·reach + 1)/8⌉` in general).
            let mut x0 = lo.x;
            while x0 <= hi.x {
                let dx2 = plane(start.x + x0, p.x, 0, hi.x - x0);
                let mut bits = rows;
                while bits != 0 {
                    let bit = bits.trailing_zeros() as usize;
                    bits &= bits - 1;
                    let dyz = dy2[bit % B8] + dz2[bit / B8];
                    let at = bit * width + x0 as usize;
                    let row: &mut [f32; B8] = (&mut slab[at..at + B8]).try_into().expect("a row");
                    for (o, &dx) in row.iter_mut().zip(&dx2) {
                        *o += amp * profile_d2(dx + dyz, inv);
                    }
                }
                x0 += BLOCK;
            }
        }
        for (i, block) in out.chunks_exact_mut(BPOINTS).enumerate() {
            for z in 0..B8 {
                for y in 0..B8 {
                    let from = (y + B8 * z) * width + i * B8;
                    let to = BP * (y + BP * z);
                    block[to..to + B8].copy_from_slice(&slab[from..from + B8]);
                }
            }
        }
    }
}

/// The squared distances along one axis from a particle at lattice coordinate `p` to the
/// block's eight lattice planes `start + l`, infinite outside `lo..=hi`: all eight at once
/// (a fixed count, so it vectorises), then the ones outside the box set infinite.
/// `start + l` is an integer below 2⁵³ in f64, so adding `l` to the converted `start` is
/// exact. Always inlined, so that it is compiled with its caller's target features.
#[inline(always)]
fn plane(start: i64, p: f64, lo: i64, hi: i64) -> [f32; B8] {
    let s = start as f64;
    std::array::from_fn(|l| {
        let e = ((s + l as f64) - p) as f32;
        // `&`, not `&&`: both compares are made, so this is a select, not a branch.
        let inside = (l as i64 >= lo) & (l as i64 <= hi);
        if inside { e * e } else { f32::INFINITY }
    })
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

    /// Every stored point is, bit for bit, the sum of `V_j W(0)·profile(d²)` (SPH volumes),
    /// in the build's particle order (stably by the row of blocks a support box starts in),
    /// over the particles whose support box holds it, each distance
    /// taken as the module docs say (per axis in f64 from the global lattice coordinate,
    /// squared in f32, `dx² + (dy² + dz²)`): the order that makes the grid independent of
    /// the thread count, of the runs and slabs the blocks are computed in, and of the CPU.
    /// A cluster and two far droplets on its rows give rows of blocks with gaps (several
    /// runs a row); at 0.5r a support box is more than one row of eight points wide.
    #[test]
    fn points_are_the_ordered_sums_over_the_particles() {
        let mut rng = raycast_testkit::Rng::new(41);
        let r = 0.01f32;
        let mut p: Vec<Vec3> = (0..300)
            .map(|_| DVec3::new(0.2 * rng.unit(), 0.15 * rng.unit(), 0.1 * rng.unit()).as_vec3())
            .collect();
        p.extend((0..20).map(|i| Vec3::new(0.9 + 0.004 * i as f32, 0.05, 0.05)));
        p.push(Vec3::new(-0.6, 0.1, 0.03));
        for cell in [1.0f32, 0.5] {
            let g = DensityGrid::build(&p, r, cell, 4.0, Volume::Sph).unwrap();
            let kernel = CubicSpline::new(4.0 * r);
            let w0 = kernel.eval(0.0);
            let reach = f64::from(kernel.support()) / g.spacing;
            let inv = (1.0 / reach) as f32;
            // The build's order: stably by the row of blocks (z, then y) a support box starts in.
            let mut order: Vec<usize> = (0..p.len()).collect();
            order.sort_by_key(|&j| {
                let a = p[j].as_dvec3() / g.spacing - reach;
                let k = |x: f64, base: i64| (x.ceil() as i64 - base).div_euclid(BLOCK);
                (k(a.z, g.base.z), k(a.y, g.base.y))
            });
            let sorted: Vec<Vec3> = order.iter().map(|&j| p[j]).collect();
            let amp: Vec<f32> = sph_volumes(&sorted, &kernel)
                .iter()
                .map(|v| v * w0)
                .collect();
            let lattice: Vec<DVec3> = sorted.iter().map(|q| q.as_dvec3() / g.spacing).collect();
            let mut checked = 0;
            for k in (0..g.dims.z).flat_map(|z| {
                (0..g.dims.y).flat_map(move |y| (0..g.dims.x).map(move |x| I64Vec3::new(x, y, z)))
            }) {
                if !matches!(g.block(k), Some(Block::Dense(_))) {
                    continue;
                }
                for l in (0..BLOCK * BLOCK * BLOCK)
                    .map(|i| I64Vec3::new(i % BLOCK, i / BLOCK % BLOCK, i / (BLOCK * BLOCK)))
                {
                    let at = g.base + k * BLOCK + l;
                    let mut sum = 0.0f32;
                    for (q, &amp) in lattice.iter().zip(&amp) {
                        let inside = (0..3).all(|a| {
                            (q[a] - reach).ceil() <= at[a] as f64
                                && at[a] as f64 <= (q[a] + reach).floor()
                        });
                        if inside {
                            let d = |a: usize| ((at[a] as f64) - q[a]) as f32;
                            let (dx, dy, dz) = (d(0), d(1), d(2));
                            sum += amp * profile_d2(dx * dx + (dy * dy + dz * dz), inv);
                        }
                    }
                    assert_eq!(
                        g.point(at).to_bits(),
                        sum.to_bits(),
                        "cell {cell}r, point {at}: {} against {sum}",
                        g.point(at)
                    );
                    checked += usize::from(sum > 0.0);
                }
            }
            assert!(
                checked > 5_000,
                "only {checked} non-zero points checked at {cell}r"
            );
        }
    }

    /// The skip distances are the Chebyshev distances (in blocks) from every block of the
    /// table to the nearest dense block whose range holds the iso value, against brute
    /// force, on the bunny frame and on two drops 6,000r apart (distances capped at 255).
    #[test]
    fn skip_distances_are_chebyshev_distances() {
        let file = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../assets/fluid/bunny_frame_14_7705_particles.vtk"
        );
        let bunny = crate::read_particles(file).unwrap();
        let drops = [Vec3::ZERO, Vec3::new(0.0, 0.0, 60.0)];
        for (p, r, cell) in [(&bunny[..], 0.025, 1.0), (&drops[..], 0.01, 1.0)] {
            let g = DensityGrid::build_tiled(p, r, cell, 4.0, Volume::Sph, 0.6).unwrap();
            let n = g.dims;
            let keys: Vec<I64Vec3> = (0..n.z)
                .flat_map(|z| {
                    (0..n.y).flat_map(move |y| (0..n.x).map(move |x| I64Vec3::new(x, y, z)))
                })
                .collect();
            let active: Vec<I64Vec3> = keys
                .iter()
                .copied()
                .filter(|&k| matches!(g.block(k), Some(Block::Dense(i)) if holds(g.ranges[i], 0.6)))
                .collect();
            assert!(!active.is_empty());
            let dist = g.skip_distances(0.6);
            let mut far = 0;
            for (k, &got) in keys.iter().zip(&dist) {
                let want = active
                    .iter()
                    .map(|&a| (a - *k).abs().max_element())
                    .min()
                    .unwrap();
                assert_eq!(i64::from(got), want.min(255), "block {k}");
                far = far.max(want);
            }
            assert!(
                p.len() > 2 || far > 255,
                "the drops' table reaches past the cap: {far}"
            );
        }
    }

    /// A cell's mask bit is set exactly when the walk's corner test passes, a sub-block's
    /// byte is non-zero exactly when its range holds the iso value, and a block's bytes are
    /// all zero exactly when its range excludes it: every cell of the bunny frame's dense
    /// blocks, at two iso values and two cell sizes.
    #[test]
    fn cell_masks_are_the_corner_and_range_tests() {
        let file = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../assets/fluid/bunny_frame_14_7705_particles.vtk"
        );
        let p = crate::read_particles(file).unwrap();
        for cell in [1.0, 0.5] {
            let g = DensityGrid::build(&p, 0.025, cell, 4.0, Volume::Sph).unwrap();
            for iso in [0.6f32, 0.05] {
                let masks = g.cell_masks(iso);
                let (mut set, mut clear) = (0, 0);
                for (i, m) in masks.iter().enumerate() {
                    assert_eq!(m.iter().any(|&b| b != 0), holds(g.ranges[i], iso));
                    let v = &g.values[i * BPOINTS..(i + 1) * BPOINTS];
                    for (s, &byte) in m.iter().enumerate() {
                        let sub = g.sub_ranges[i * SUBS + s];
                        assert_eq!(byte != 0, holds(sub, iso), "block {i}, sub-block {s}");
                        let base = I64Vec3::new(
                            (s % SPB) as i64,
                            (s / SPB % SPB) as i64,
                            (s / (SPB * SPB)) as i64,
                        ) * SUB;
                        for bit in 0..8 {
                            let l = base + I64Vec3::new(bit & 1, (bit >> 1) & 1, bit >> 2);
                            let k: [f32; 8] = std::array::from_fn(|n| {
                                v[idx(l + I64Vec3::new(
                                    (n & 1) as i64,
                                    ((n >> 1) & 1) as i64,
                                    (n >> 2) as i64,
                                ))]
                            });
                            let (mn, mx) = k
                                .iter()
                                .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &x| {
                                    (a.min(x), b.max(x))
                                });
                            let want = mn <= iso && mx >= iso;
                            assert_eq!(byte >> bit & 1 == 1, want, "block {i}, cell {l}");
                            if want { set += 1 } else { clear += 1 }
                        }
                    }
                }
                assert!(set > 1000 && clear > 1000, "{set} cells set, {clear} clear");
            }
        }
    }

    /// Particles with a non-finite position are left out: a frame with NaN and infinite
    /// positions among its particles gives, bit for bit, the grid of its finite ones, and a
    /// frame of none finite is no particles.
    #[test]
    fn non_finite_particles_are_left_out() {
        let mut rng = raycast_testkit::Rng::new(5);
        let p: Vec<Vec3> = (0..400)
            .map(|_| DVec3::new(0.2 * rng.unit(), 0.1 * rng.unit(), 0.1 * rng.unit()).as_vec3())
            .collect();
        let mut q = p.clone();
        for (i, bad) in [
            Vec3::NAN,
            Vec3::new(f32::INFINITY, 0.0, 0.0),
            Vec3::NEG_INFINITY,
        ]
        .into_iter()
        .enumerate()
        {
            q.insert(100 * i + 7, bad);
        }
        let build = |p: &[Vec3]| DensityGrid::build_tiled(p, 0.01, 1.0, 4.0, Volume::Sph, 0.6);
        let (a, b) = (build(&p).unwrap(), build(&q).unwrap());
        let bits = |g: &DensityGrid| g.values.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert!(!a.values.is_empty() && bits(&a) == bits(&b));
        assert_eq!(
            (a.base, a.dims, a.table.len()),
            (b.base, b.dims, b.table.len())
        );
        assert!(matches!(
            build(&[Vec3::NAN; 3]),
            Err(FluidError::NoParticles)
        ));
    }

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
        let build = |simd| DensityGrid::build_impl(&p, 0.025, 0.75, 4.0, Volume::Sph, None, simd);
        let (a, b) = (build(Avx2::detect()).unwrap(), build(None).unwrap());
        assert_eq!(a.values.len(), b.values.len());
        assert!(a.values.iter().any(|&v| v > 0.0));
        let bits = |g: &DensityGrid| g.values.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert!(bits(&a) == bits(&b), "the two builds differ");
    }
}
