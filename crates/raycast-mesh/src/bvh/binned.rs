//! A binned SAH builder that writes `W`-wide nodes directly (Wald 2007, "On fast
//! Construction of SAH-based Bounding Volume Hierarchies"; wide nodes as in Embree's
//! builders and Wald et al. 2008: a node starts as one range and keeps splitting its child
//! of largest surface area until it has `W` children or only leaves).
//!
//! Each split bins the primitives' centroids into up to 32 bins per axis (fewer for small
//! ranges, as Embree does: `4 + n/20`) on all three axes, or on the longest only
//! ([`BinAxes::Longest`]). It sweeps the bins for the cheapest surface area cost
//! `A_L·N_L + A_R·N_R` (ties go to the more even split, so flat or point-like sets still
//! halve), partitions the range in place without branches, and takes both sides' boxes in
//! one more pass. Primitives whose centroids all fall in one bin are halved by position;
//! beyond a depth no sane tree reaches (a pathological spread of sizes), splits become
//! centroid medians, so the depth stays logarithmic.
//!
//! Children split down to one leaf group of [`GROUP`] primitives while their node has a
//! free slot; once it is full, children of up to `max_leaf` stay leaves rather than become
//! nodes. Leaves are ranges of the final primitive order, so the leaf slots are that order.
//! Nodes are written by as many threads as rayon gives (the `parallel` feature): every
//! node reserves consecutive indices for its inner children from one atomic counter, so
//! siblings are adjacent and children always follow their parent.
use std::ops::Range;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use glam::Vec4;
use raycast_core::Aabb;
use smallvec::SmallVec;

use super::BinAxes;
use super::node::Node;

/// Most bins per axis.
const MAX_BINS: usize = 32;
/// Ranges larger than this are binned and partitioned in parallel.
#[cfg(feature = "parallel")]
const PARALLEL_BINNING: usize = 1 << 14;
/// Subtrees larger than this are built as tasks of their own.
#[cfg(feature = "parallel")]
const PARALLEL_SUBTREE: usize = 1 << 12;
/// Primitives tested at once in a leaf (the four-wide triangle tests).
const GROUP: usize = 4;
/// Binary split depth past which splits are centroid medians.
const MEDIAN_DEPTH: u32 = 96;
/// Node arrays of fewer bytes than this give back their unused capacity.
const SHRINK_BELOW: usize = 1 << 20;

/// A primitive's box, its index hidden in the `w` lanes as two normal floats in `[1, 2)`
/// (23 low bits in `lo.w`, 9 high bits in `hi.w`): the lanes ride along in the SIMD
/// arithmetic without ever being NaN or subnormal.
#[derive(Clone, Copy, Debug)]
struct PrimRef {
    lo: Vec4,
    hi: Vec4,
}

const ONE_BITS: u32 = 0x3F80_0000;
const LOW_BITS: u32 = (1 << 23) - 1;

impl PrimRef {
    #[inline]
    fn new(b: &Aabb, id: u32) -> Self {
        let w = |bits: u32| f32::from_bits(ONE_BITS | bits);
        Self {
            lo: b.min.extend(w(id & LOW_BITS)),
            hi: b.max.extend(w(id >> 23)),
        }
    }

    #[inline]
    fn id(&self) -> u32 {
        (self.lo.w.to_bits() & LOW_BITS) | ((self.hi.w.to_bits() & LOW_BITS) << 23)
    }

    /// Twice the centroid (the factor cancels in every use).
    #[inline(always)]
    fn centroid2(&self) -> Vec4 {
        self.lo + self.hi
    }
}

/// A box, or a box of centroids (doubled), as two SIMD rows.
#[derive(Clone, Copy, Debug)]
struct Bounds {
    lo: Vec4,
    hi: Vec4,
}

impl Bounds {
    const EMPTY: Self = Self {
        lo: Vec4::INFINITY,
        hi: Vec4::NEG_INFINITY,
    };

    #[inline(always)]
    fn grow(&mut self, lo: Vec4, hi: Vec4) {
        self.lo = self.lo.min(lo);
        self.hi = self.hi.max(hi);
    }

    #[inline(always)]
    fn union(self, o: Self) -> Self {
        Self {
            lo: self.lo.min(o.lo),
            hi: self.hi.max(o.hi),
        }
    }

    /// Half the surface area (of a non-empty box).
    #[inline(always)]
    fn half_area(&self) -> f32 {
        let d = self.hi - self.lo;
        d.x * (d.y + d.z) + d.y * d.z
    }

    fn aabb(&self) -> Aabb {
        Aabb::new(self.lo.truncate().into(), self.hi.truncate().into())
    }
}

/// The boxes of a range and of its centroids, gathered in one pass.
#[derive(Clone, Copy, Debug)]
struct Extent {
    geom: Bounds,
    cent: Bounds,
}

impl Extent {
    const EMPTY: Self = Self {
        geom: Bounds::EMPTY,
        cent: Bounds::EMPTY,
    };

    #[inline(always)]
    fn add(&mut self, p: &PrimRef) {
        self.geom.grow(p.lo, p.hi);
        let c = p.centroid2();
        self.cent.grow(c, c);
    }

    fn of(prims: &[PrimRef]) -> Self {
        let mut e = Self::EMPTY;
        prims.iter().for_each(|p| e.add(p));
        e
    }

    #[cfg(feature = "parallel")]
    fn union(self, o: Self) -> Self {
        Self {
            geom: self.geom.union(o.geom),
            cent: self.cent.union(o.cent),
        }
    }
}

/// Centroid → bin, per axis.
#[derive(Clone, Copy, Debug)]
struct Mapping {
    origin: Vec4,
    scale: Vec4,
    top: Vec4,
    /// Bin only this axis (the longest), not all three.
    only: Option<usize>,
}

impl Mapping {
    fn new(cent: &Bounds, bins: usize, axes: BinAxes) -> Self {
        let extent = cent.hi - cent.lo;
        let s = Vec4::splat(bins as f32 * 0.999_99) / extent;
        // Axes without extent (or with so little that the scale overflows) put everything
        // in bin 0; the w lane is ignored.
        let usable = extent.cmpgt(Vec4::ZERO) & s.is_finite_mask();
        let scale = Vec4::select(usable, s, Vec4::ZERO) * Vec4::new(1.0, 1.0, 1.0, 0.0);
        Self {
            origin: cent.lo,
            scale,
            top: Vec4::splat((bins - 1) as f32),
            only: (axes == BinAxes::Longest).then(|| longest(extent)),
        }
    }

    /// The bin of a (doubled) centroid on each axis.
    #[inline(always)]
    fn bins(&self, c2: Vec4) -> [usize; 3] {
        let f = ((c2 - self.origin) * self.scale)
            .max(Vec4::ZERO)
            .min(self.top);
        let i = truncate(f);
        [i[0] as usize, i[1] as usize, i[2] as usize]
    }

    /// True when the (doubled) centroid's bin on `axis` is below `split` (≥ 1): the same
    /// arithmetic as [`Mapping::bins`], compared before the clamp and the truncation, which
    /// leave `bin < split ⟺ f < split` unchanged. All four lanes at once, the answer read
    /// from the mask (an index into a vector's lanes by a run-time axis compiles to a jump
    /// table).
    #[inline(always)]
    fn below(&self, p: &PrimRef, axis: usize, split: f32) -> bool {
        let f = (p.centroid2() - self.origin) * self.scale;
        (f.cmplt(Vec4::splat(split)).bitmask() >> axis) & 1 != 0
    }
}

/// The lanes of `f` (in `[0, 2^31)`) truncated to integers, all at once.
#[inline(always)]
fn truncate(f: Vec4) -> [u32; 4] {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{__m128, _mm_cvttps_epi32};
        // SAFETY: SSE2 is part of the x86_64 baseline.
        let i = unsafe { _mm_cvttps_epi32(__m128::from(f)) };
        // SAFETY: an __m128i is four u32s.
        unsafe { std::mem::transmute::<std::arch::x86_64::__m128i, [u32; 4]>(i) }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        f.to_array().map(|x| x as u32)
    }
}

/// The axis of largest extent (the first of equals).
fn longest(d: Vec4) -> usize {
    if d.x >= d.y && d.x >= d.z {
        0
    } else if d.y >= d.z {
        1
    } else {
        2
    }
}

/// Per axis and bin: the box of its primitives and their number.
#[derive(Clone, Debug)]
struct Bins {
    bounds: [[Bounds; MAX_BINS]; 3],
    count: [[u32; MAX_BINS]; 3],
}

impl Bins {
    fn new() -> Self {
        Self {
            bounds: [[Bounds::EMPTY; MAX_BINS]; 3],
            count: [[0; MAX_BINS]; 3],
        }
    }

    /// Empties the first `n` bins of every axis.
    fn clear(&mut self, n: usize) {
        for a in 0..3 {
            self.bounds[a][..n].fill(Bounds::EMPTY);
            self.count[a][..n].fill(0);
        }
    }

    /// Adds `p` to its bin on `axis`, or on every axis (`None`).
    #[inline(always)]
    fn add(&mut self, map: &Mapping, p: &PrimRef, axis: Option<usize>) {
        let b = map.bins(p.centroid2());
        let mut grow = |a: usize| {
            let i = b[a];
            debug_assert!(i < MAX_BINS);
            // SAFETY: `Mapping::bins` clamps every lane to `[0, bins − 1]` before the
            // truncation, and `bins ≤ MAX_BINS`; `a < 3`.
            unsafe {
                self.bounds
                    .get_unchecked_mut(a)
                    .get_unchecked_mut(i)
                    .grow(p.lo, p.hi);
                *self.count.get_unchecked_mut(a).get_unchecked_mut(i) += 1;
            }
        };
        match axis {
            Some(a) => grow(a),
            None => (0..3).for_each(grow),
        }
    }

    /// Adds every primitive of `prims`, in two bin sets (`self` and `two`, alternate
    /// primitives: neighbours often share a bin, and one set would chain their updates
    /// through memory), with the axis choice made once, outside the loop.
    #[inline(always)]
    fn add_all(&mut self, two: &mut Self, map: &Mapping, prims: &[PrimRef]) {
        #[inline(always)]
        fn run(
            one: &mut Bins,
            two: &mut Bins,
            map: &Mapping,
            prims: &[PrimRef],
            axis: Option<usize>,
        ) {
            let pairs = prims.chunks_exact(2);
            if let [last] = pairs.remainder() {
                one.add(map, last, axis);
            }
            for pair in pairs {
                one.add(map, &pair[0], axis);
                two.add(map, &pair[1], axis);
            }
        }
        match map.only {
            None => run(self, two, map, prims, None),
            Some(a) => run(self, two, map, prims, Some(a)),
        }
    }

    /// Adds every primitive of `prims` to these bins (the axis choice made once).
    #[cfg(feature = "parallel")]
    #[inline(always)]
    fn add_one_set(&mut self, map: &Mapping, prims: &[PrimRef]) {
        match map.only {
            None => prims.iter().for_each(|p| self.add(map, p, None)),
            Some(a) => prims.iter().for_each(|p| self.add(map, p, Some(a))),
        }
    }

    /// Adds the first `n` bins of `o` to these.
    fn merge(&mut self, o: &Self, n: usize) {
        for a in 0..3 {
            for i in 0..n {
                self.bounds[a][i] = self.bounds[a][i].union(o.bounds[a][i]);
                self.count[a][i] += o.count[a][i];
            }
        }
    }

    /// The cheapest split: (axis, first bin of the right side), or None when every axis
    /// holds all primitives in one bin. Ties go to the more even split, then to the first
    /// axis and bin. The three axes are swept together (three independent chains of
    /// unions, which overlap), each keeping its own best; those are then taken in axis
    /// order, which makes the same choice as one sweep axis after axis.
    fn best(&self, n: usize) -> Option<(usize, usize)> {
        // Right sides, swept from the last bin: area and count of bins i.. .
        let mut right = [[(0.0f32, 0u32); MAX_BINS]; 3];
        let (mut acc, mut cnt) = ([Bounds::EMPTY; 3], [0u32; 3]);
        for i in (1..n).rev() {
            for a in 0..3 {
                acc[a] = acc[a].union(self.bounds[a][i]);
                cnt[a] += self.count[a][i];
                right[a][i] = (acc[a].half_area(), cnt[a]);
            }
        }
        // Per axis, the best (cost, unevenness) as one key (see `split_key`) and its bin.
        let mut best = [(u64::MAX, 0usize); 3];
        let (mut acc, mut cnt) = ([Bounds::EMPTY; 3], [0u32; 3]);
        #[allow(clippy::needless_range_loop)] // bins i − 1 and i of three axes' arrays
        for i in 1..n {
            for a in 0..3 {
                acc[a] = acc[a].union(self.bounds[a][i - 1]);
                cnt[a] += self.count[a][i - 1];
                let (r_area, r_cnt) = right[a][i];
                if cnt[a] == 0 || r_cnt == 0 {
                    continue;
                }
                let cost = acc[a].half_area() * cnt[a] as f32 + r_area * r_cnt as f32;
                let key = split_key(cost, cnt[a].abs_diff(r_cnt));
                if key < best[a].0 {
                    best[a] = (key, i);
                }
            }
        }
        let mut pick: Option<(u64, usize, usize)> = None;
        for (a, &(key, i)) in best.iter().enumerate() {
            if key != u64::MAX && pick.is_none_or(|(k, _, _)| key < k) {
                pick = Some((key, a, i));
            }
        }
        pick.map(|(_, a, i)| (a, i))
    }
}

/// `(cost, uneven)` as one integer in their lexicographic order, the cost by
/// [`f32::total_cmp`]'s order (the same transform of its bits); below `u64::MAX` for any
/// `uneven` below `u32::MAX`.
#[inline(always)]
fn split_key(cost: f32, uneven: u32) -> u64 {
    let bits = cost.to_bits() as i32;
    let ordered = (bits ^ (((bits >> 31) as u32) >> 1) as i32) as u32 ^ 0x8000_0000;
    (u64::from(ordered) << 32) | u64::from(uneven)
}

/// Two bin sets for one thread's binning.
struct Scratch([Bins; 2]);

impl Scratch {
    fn new() -> Box<Self> {
        Box::new(Self([Bins::new(), Bins::new()]))
    }
}

/// One child of a node being built: a range of the node's primitives and its extent.
#[derive(Clone, Debug)]
struct Kid {
    range: Range<usize>,
    extent: Extent,
}

/// An inner child still to build: its primitives, their first slot, their extent and the
/// node index reserved for it.
type Task<'p> = (&'p mut [PrimRef], usize, Extent, usize);
type Tasks<'p> = SmallVec<[Task<'p>; 8]>;

/// Where the nodes go: reserved up front, handed out by an atomic counter, each index
/// written exactly once.
struct Sink<const W: usize> {
    ptr: *mut Node<W>,
    cap: usize,
    next: AtomicUsize,
}

// SAFETY: threads only write through `ptr` at indices reserved from `next`, which hands
// each index to exactly one of them.
unsafe impl<const W: usize> Sync for Sink<W> {}

impl<const W: usize> Sink<W> {
    fn reserve(&self, n: usize) -> usize {
        let first = self.next.fetch_add(n, Ordering::Relaxed);
        assert!(first + n <= self.cap, "BVH node bound exceeded");
        first
    }

    fn write(&self, i: usize, node: Node<W>) {
        assert!(i < self.next.load(Ordering::Relaxed) && i < self.cap);
        // SAFETY: `i` is inside the reserved capacity and was handed out by `reserve` to
        // this caller alone, so no other thread reads or writes it.
        unsafe { self.ptr.add(i).write(node) }
    }
}

struct BinnedBuild<'a, const W: usize> {
    sink: &'a Sink<W>,
    max_leaf: usize,
    max_bins: usize,
    axes: BinAxes,
}

/// A `W`-wide tree over the boxes `box_of(0..n)`, leaves of up to `max_leaf` primitives:
/// the nodes (root first), the leaf slots, and whether the node boxes are exact. Boxes the
/// builder cannot take as they are (see [`super::build_box`]) are clamped for the build; the
/// node boxes then need a refit from the true ones.
pub(super) fn build<const W: usize>(
    n: usize,
    box_of: impl Fn(usize) -> Aabb + Sync + Send,
    max_leaf: u32,
    (max_bins, axes): (u32, BinAxes),
) -> (Vec<Node<W>>, Vec<u32>, bool) {
    let clamped = AtomicBool::new(false);
    let mut prims = crate::map_indices(n, |i| {
        let b = box_of(i);
        if super::is_build_box(&b) {
            PrimRef::new(&b, i as u32)
        } else {
            clamped.store(true, Ordering::Relaxed);
            PrimRef::new(&super::build_box(&b), i as u32)
        }
    });
    let cap = node_bound::<W>(n, max_leaf.max(1) as usize);
    let mut nodes: Vec<Node<W>> = crate::hugepage::vec_with_capacity(cap);
    let sink = Sink {
        ptr: nodes.as_mut_ptr(),
        cap,
        next: AtomicUsize::new(0),
    };
    let builder = BinnedBuild {
        sink: &sink,
        max_leaf: max_leaf.max(1) as usize,
        max_bins: (max_bins as usize).clamp(2, MAX_BINS),
        axes,
    };
    let root = sink.reserve(1);
    let extent = extent_of(&prims);
    builder.node(&mut prims, 0, extent, root, 0, &mut Scratch::new());
    let len = sink.next.load(Ordering::Relaxed);
    // SAFETY: indices `0..len` were all reserved, and each reserved index was written by
    // the node that reserved it before `node` returned (the builds of all subtrees are
    // joined before that).
    unsafe { nodes.set_len(len) };
    // The capacity is a worst case, several times the nodes a tree has. Shrinking a small
    // vector is cheap; shrinking a large one is a copy (the nodes' alignment is above what
    // `realloc` keeps, so the standard library allocates anew and copies) on one thread,
    // 12 ms of a 1.2M-triangle build. A large allocation is mapped memory whose tail is
    // never touched, so it keeps its capacity: address space, not memory.
    if size_of_val(nodes.as_slice()) < SHRINK_BELOW {
        nodes.shrink_to_fit();
    }
    let slots = crate::map_indices(n, |i| prims[i].id());
    (nodes, slots, !clamped.into_inner())
}

/// The most nodes a tree over `n` primitives can have, leaves of up to `m`. A node holds
/// more than `m` primitives and has at least two children. Its inner children can always
/// be opened further, so a node with exactly one of them stopped opening because it was
/// full: its `W − 1` other children are leaves. So each node with no inner child holds at
/// least `m + 1` primitives in its own leaves, each node with one inner child at least
/// `W − 1`, and nodes with two or more inner children are fewer than those with none:
/// `nodes ≤ 2·L0 + S` with `(m + 1)·L0 + (W − 1)·S ≤ n`.
fn node_bound<const W: usize>(n: usize, m: usize) -> usize {
    (2 * n / (m + 1)).max(n / (W - 1)) + 1
}

#[cfg(feature = "parallel")]
fn extent_of(prims: &[PrimRef]) -> Extent {
    use rayon::prelude::*;
    prims
        .par_chunks(PARALLEL_BINNING)
        .map(Extent::of)
        .reduce(|| Extent::EMPTY, Extent::union)
}

#[cfg(not(feature = "parallel"))]
fn extent_of(prims: &[PrimRef]) -> Extent {
    Extent::of(prims)
}

impl<const W: usize> BinnedBuild<'_, W> {
    /// Builds the node at index `at` over `prims` (slots `base..`), whose extent is given.
    fn node(
        &self,
        prims: &mut [PrimRef],
        base: usize,
        extent: Extent,
        at: usize,
        depth: u32,
        bins: &mut Scratch,
    ) {
        let mut kids: SmallVec<[Kid; 8]> = SmallVec::new();
        kids.push(Kid {
            range: 0..prims.len(),
            extent,
        });
        let inner = |k: &Kid| k.range.len() > self.max_leaf;
        // A free child slot costs nothing: kids keep splitting down to one leaf group, and
        // only when the node is full do kids of up to `max_leaf` stay leaves instead of
        // becoming nodes of their own.
        let open = |k: &Kid| k.range.len() > self.max_leaf.min(GROUP);
        while kids.len() < W {
            let open = (0..kids.len())
                .filter(|&i| open(&kids[i]))
                .max_by(|&i, &j| {
                    let area = |k: usize| kids[k].extent.geom.half_area();
                    area(i).total_cmp(&area(j))
                });
            let Some(i) = open else { break };
            let Kid { range, extent } = kids[i].clone();
            let d = depth + kids.len() as u32;
            let (mid, left, right) = self.split(&mut prims[range.clone()], &extent, d, bins);
            kids[i] = Kid {
                range: range.start..range.start + mid,
                extent: left,
            };
            kids.push(Kid {
                range: range.start + mid..range.end,
                extent: right,
            });
        }
        kids.sort_by_key(|k| k.range.start);
        let mut node = Node::<W>::EMPTY;
        let mut next = self.sink.reserve(kids.iter().filter(|k| inner(k)).count());
        let mut todo = Tasks::new();
        let mut rest = prims;
        let mut offset = 0;
        for (j, k) in kids.iter().enumerate() {
            node.set_box(j, &k.extent.geom.aabb());
            let (mine, tail) =
                std::mem::take(&mut rest)[k.range.start - offset..].split_at_mut(k.range.len());
            (rest, offset) = (tail, k.range.end);
            if inner(k) {
                node.child[j] = next as u32;
                todo.push((mine, base + k.range.start, k.extent, next));
                next += 1;
            } else {
                node.child[j] = (base + k.range.start) as u32;
                node.count[j] = k.range.len() as u32;
            }
        }
        self.sink.write(at, node);
        let depth = depth + W.ilog2();
        self.children(todo, depth, bins);
    }

    /// Builds the inner children: those above [`PARALLEL_SUBTREE`] primitives as tasks of
    /// their own, the rest here.
    #[cfg(feature = "parallel")]
    fn children(&self, todo: Tasks<'_>, depth: u32, bins: &mut Scratch) {
        let big = |t: &Task<'_>| t.0.len() > PARALLEL_SUBTREE;
        if !todo.iter().any(big) {
            for (prims, base, extent, at) in todo {
                self.node(prims, base, extent, at, depth, bins);
            }
            return;
        }
        rayon::scope(|s| {
            for (prims, base, extent, at) in todo {
                if prims.len() > PARALLEL_SUBTREE {
                    s.spawn(move |_| {
                        self.node(prims, base, extent, at, depth, &mut Scratch::new())
                    });
                } else {
                    self.node(prims, base, extent, at, depth, bins);
                }
            }
        });
    }

    /// Builds the inner children.
    #[cfg(not(feature = "parallel"))]
    fn children(&self, todo: Tasks<'_>, depth: u32, bins: &mut Scratch) {
        for (prims, base, extent, at) in todo {
            self.node(prims, base, extent, at, depth, bins);
        }
    }

    /// Splits `prims` (more than one) in two non-empty parts, in place: the left part's
    /// length and both parts' extents.
    fn split(
        &self,
        prims: &mut [PrimRef],
        extent: &Extent,
        depth: u32,
        bins: &mut Scratch,
    ) -> (usize, Extent, Extent) {
        let n = prims.len();
        debug_assert!(n > 1);
        if depth < MEDIAN_DEPTH {
            let count = (4 + n / 20).min(self.max_bins);
            let map = Mapping::new(&extent.cent, count, self.axes);
            let bins = self.bin(prims, &map, count, bins);
            if let Some((axis, split)) = bins.best(count) {
                let split = split as f32;
                return partition_any(prims, &|p| map.below(p, axis, split));
            }
            // Every centroid in one bin on every axis: halve by position.
            if extent.cent.hi.truncate() == extent.cent.lo.truncate() {
                return sides(prims, n / 2);
            }
        }
        let axis = longest(extent.cent.hi - extent.cent.lo);
        prims.select_nth_unstable_by(n / 2, |a, b| {
            a.centroid2()[axis].total_cmp(&b.centroid2()[axis])
        });
        sides(prims, n / 2)
    }

    /// Bins `prims` into the first `count` bins of every axis.
    fn bin<'b>(
        &self,
        prims: &[PrimRef],
        map: &Mapping,
        count: usize,
        bins: &'b mut Scratch,
    ) -> std::borrow::Cow<'b, Bins> {
        #[cfg(feature = "parallel")]
        if prims.len() > PARALLEL_BINNING {
            use rayon::prelude::*;
            let chunk = PARALLEL_BINNING / 4;
            let all = prims
                .par_chunks(chunk)
                .fold(
                    || {
                        let mut b = Bins::new();
                        b.clear(count);
                        b
                    },
                    |mut b, c| {
                        b.add_one_set(map, c);
                        b
                    },
                )
                .reduce_with(|mut a, b| {
                    a.merge(&b, count);
                    a
                })
                .expect("a non-empty range");
            return std::borrow::Cow::Owned(all);
        }
        let [one, two] = &mut bins.0;
        one.clear(count);
        two.clear(count);
        one.add_all(two, map, prims);
        one.merge(two, count);
        std::borrow::Cow::Borrowed(one)
    }
}

/// [`partition`], halves of large ranges on rayon's threads: each half partitioned, then
/// the right part of the first half swapped with the left part of the second.
#[cfg(feature = "parallel")]
fn partition_any(
    prims: &mut [PrimRef],
    left: &(impl Fn(&PrimRef) -> bool + Sync),
) -> (usize, Extent, Extent) {
    if prims.len() <= PARALLEL_BINNING {
        return partition(prims, left);
    }
    let mid = prims.len() / 2;
    let (a, b) = prims.split_at_mut(mid);
    let ((la, a_l, a_r), (lb, b_l, b_r)) =
        rayon::join(|| partition_any(a, left), || partition_any(b, left));
    // [La Ra | Lb Rb]: swapping min(|Ra|, |Lb|) items at the ends of Ra and Lb leaves every
    // left item in front.
    let m = (mid - la).min(lb);
    a[la..la + m].swap_with_slice(&mut b[lb - m..lb]);
    (la + lb, a_l.union(b_l), a_r.union(b_r))
}

#[cfg(not(feature = "parallel"))]
fn partition_any(
    prims: &mut [PrimRef],
    left: &impl Fn(&PrimRef) -> bool,
) -> (usize, Extent, Extent) {
    partition(prims, left)
}

/// Moves the primitives that satisfy `left` to the front: their number and both sides'
/// extents. Branch-free (Lomuto's scheme with an unconditional swap): the side of a
/// primitive is as unpredictable as a coin toss near the top of the tree.
fn partition(prims: &mut [PrimRef], left: impl Fn(&PrimRef) -> bool) -> (usize, Extent, Extent) {
    let mut lo = 0;
    for i in 0..prims.len() {
        let p = prims[i];
        let go = left(&p);
        // SAFETY: `lo ≤ i < len` (`lo` grows by at most one a step).
        unsafe {
            *prims.get_unchecked_mut(i) = *prims.get_unchecked(lo);
            *prims.get_unchecked_mut(lo) = p;
        }
        lo += usize::from(go);
    }
    sides(prims, lo)
}

/// The split of `prims` after the first `mid`: `mid` and both sides' extents.
fn sides(prims: &[PrimRef], mid: usize) -> (usize, Extent, Extent) {
    let (l, r) = prims.split_at(mid);
    (mid, Extent::of(l), Extent::of(r))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bvh::node::EMPTY_CHILD;
    use glam::Vec3A;

    #[test]
    fn prim_refs_keep_every_index_bit() {
        let b = Aabb::new(Vec3A::splat(-1.0), Vec3A::ONE);
        for id in [0, 1, LOW_BITS, LOW_BITS + 1, 0x1234_5678, u32::MAX] {
            let p = PrimRef::new(&b, id);
            assert_eq!(p.id(), id);
            assert!(p.lo.w.is_normal() && p.hi.w.is_normal());
        }
    }

    /// Checks the tree below `node` against the boxes: every child box is exactly the union
    /// of its primitives' boxes, children follow their parent, leaves hold 1 to `max_leaf`
    /// primitives. Pushes each leaf's slot range; returns the subtree's box and depth.
    fn check<const W: usize>(
        nodes: &[Node<W>],
        slots: &[u32],
        boxes: &[Aabb],
        node: usize,
        max_leaf: u32,
        leaves: &mut Vec<(u32, u32)>,
    ) -> (Aabb, usize) {
        let (mut all, mut depth) = (Aabb::EMPTY, 0);
        for k in 0..W {
            let (child, count) = (nodes[node].child[k], nodes[node].count[k]);
            if child == EMPTY_CHILD {
                continue;
            }
            let (b, d) = if count > 0 {
                assert!(count <= max_leaf, "leaf of {count}");
                leaves.push((child, count));
                let slots = &slots[child as usize..(child + count) as usize];
                let b = slots
                    .iter()
                    .fold(Aabb::EMPTY, |b, &s| b.union(boxes[s as usize]));
                (b, 0)
            } else {
                assert!(child as usize > node, "a child before its parent");
                check(nodes, slots, boxes, child as usize, max_leaf, leaves)
            };
            let got = nodes[node].child_box(k);
            assert_eq!((got.min, got.max), (b.min, b.max), "child box not exact");
            all = all.union(b);
            depth = depth.max(d + 1);
        }
        (all, depth)
    }

    /// Builds over `boxes` in both widths (wide: binning all axes and the longest only) and
    /// checks every invariant: the slots are a permutation, the leaves tile them, the boxes
    /// are exact. Returns the depths.
    fn build_and_check(boxes: &[Aabb]) -> (usize, usize) {
        fn one<const W: usize>(boxes: &[Aabb], max_leaf: u32, axes: BinAxes) -> usize {
            let bins = (32, axes);
            let (nodes, slots, exact) = build::<W>(boxes.len(), |i| boxes[i], max_leaf, bins);
            assert!(exact);
            let mut seen = slots.clone();
            seen.sort_unstable();
            assert!(
                seen.iter().copied().eq(0..boxes.len() as u32),
                "not a permutation"
            );
            let mut leaves = Vec::new();
            let (b, depth) = check(&nodes, &slots, boxes, 0, max_leaf, &mut leaves);
            let want = boxes.iter().fold(Aabb::EMPTY, |a, b| a.union(*b));
            assert_eq!((b.min, b.max), (want.min, want.max));
            leaves.sort_unstable();
            let end = leaves
                .iter()
                .try_fold(0, |next, &(first, n)| (first == next).then_some(first + n));
            assert_eq!(
                end,
                Some(boxes.len() as u32),
                "leaves do not tile the slots"
            );
            assert!(nodes.len() <= node_bound::<W>(boxes.len(), max_leaf as usize));
            depth
        }
        let wide = one::<8>(boxes, 8, BinAxes::All).max(one::<8>(boxes, 8, BinAxes::Longest));
        (wide, one::<2>(boxes, 4, BinAxes::All))
    }

    #[test]
    fn trees_are_exact_and_tile_their_slots() {
        let mut next = crate::test_stream(11);
        let mut f = move || (next() >> 40) as f32 / (1u64 << 24) as f32;
        for n in [2usize, 3, 9, 64, 1000, 20_000] {
            let boxes: Vec<Aabb> = (0..n)
                .map(|_| {
                    let c = Vec3A::new(f(), f(), f()) * 100.0;
                    Aabb::new(c, c + Vec3A::new(f(), f(), f()) * 5.0)
                })
                .collect();
            let (wide, binary) = build_and_check(&boxes);
            // Balanced enough: a random set is about log(n) deep.
            let log = (n as f32).log2().ceil() as usize;
            assert!(
                wide <= log && binary <= 3 * log,
                "n {n}: depths {wide}, {binary}"
            );
        }
    }

    /// Sets that defeat the surface area heuristic stay shallow: points on a line (every
    /// box has zero area), identical boxes (every centroid in one bin) and sizes growing
    /// geometrically (each split peels off the largest box).
    #[test]
    fn degenerate_and_skewed_sets_stay_shallow() {
        let n = 20_000;
        let line: Vec<Aabb> = (0..n)
            .map(|i| Aabb::new(Vec3A::X * i as f32, Vec3A::X * i as f32))
            .collect();
        let same = vec![Aabb::new(Vec3A::ZERO, Vec3A::ONE); n];
        let skewed: Vec<Aabb> = (0..n)
            .map(|i| {
                let s = 1.001f32.powi(i as i32);
                Aabb::new(Vec3A::splat(s), Vec3A::splat(2.0 * s))
            })
            .collect();
        let log = (n as f32).log2().ceil() as usize;
        // Halving: logarithmic. Peeling: cut off by the median splits past MEDIAN_DEPTH.
        let skew = MEDIAN_DEPTH as usize + log;
        for (name, boxes, bound) in [
            ("line", &line, log),
            ("same", &same, log),
            ("skewed", &skewed, skew),
        ] {
            let (wide, binary) = build_and_check(boxes);
            assert!(
                wide <= bound && binary <= bound,
                "{name}: depths {wide}, {binary}"
            );
        }
    }
}
