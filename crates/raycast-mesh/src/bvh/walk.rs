//! The ray walk: a stack walk over any node type with the robust slab test, handing the
//! leaves it reaches to a [`Leaves`] visitor; closest, any and all hits on top of it.

use std::mem::MaybeUninit;

use glam::Vec3A;

use raycast_core::simd::{Portable, Simd};
use raycast_core::{Hit, Interval, Ray, dispatch};

use super::node::{SlabRay, Splat8, WideNode};
use super::{Bvh, Nodes};

impl Bvh {
    /// Walks the leaves the ray reaches in `range`, handing each to `leaves`, with the slab
    /// kernels of `simd` (see [`WideNode::intersect`]). `ORDERED` visits the nearest box
    /// first and skips boxes beyond `t_max` (closest hit); without it the walk takes boxes
    /// in storage order (any hit, all hits). `BELOW_ZERO` admits ranges that start below 0
    /// ([`Bvh::walk_below_zero`]); without it the caller has sent those elsewhere.
    #[inline(always)]
    pub(crate) fn traverse<const ORDERED: bool, const BELOW_ZERO: bool, S: Simd>(
        &self,
        simd: S,
        ray: &Ray,
        inv_dir: Vec3A,
        range: Interval,
        leaves: &mut impl Leaves,
    ) {
        if !(ray.origin.is_finite() && ray.dir.is_finite()) {
            return;
        }
        if BELOW_ZERO && range.min < 0.0 {
            return self.walk_below_zero::<ORDERED, S>(simd, ray.origin, inv_dir, range, leaves);
        }
        debug_assert!(!(range.min < 0.0), "{range:?} starts below 0");
        if let Some(slab) = self.entry_ray(ray.origin, inv_dir, range) {
            self.walk::<ORDERED, S>(simd, &slab, leaves);
        }
    }

    /// The slab-test form of the ray `o + t·d` (`inv_dir = 1/d`, `o` and `d` finite) when it
    /// enters the root's box in `range` (which does not start below 0); `None` when it
    /// cannot reach any leaf (an empty or NaN range included), before any of the walk's
    /// set-up.
    #[inline(always)]
    pub(crate) fn entry_ray(&self, o: Vec3A, inv_dir: Vec3A, range: Interval) -> Option<SlabRay> {
        let ray = SlabRay::new(o, inv_dir, range);
        ray.enters(&self.entry, ray.t_max).then_some(ray)
    }

    /// [`Bvh::traverse`] for a ray from [`Bvh::entry_ray`]. Its box tests end at the ray's
    /// widened end ([`SlabRay`]), then at the closest hit found; the visitor keeps the
    /// range's exact end for its own tests.
    #[inline(always)]
    pub(crate) fn walk<const ORDERED: bool, S: Simd>(
        &self,
        simd: S,
        ray: &SlabRay,
        leaves: &mut impl Leaves,
    ) {
        if let Some((first, count)) = self.lone_leaf {
            // The root's one child is a leaf whose box the ray was found to enter (with the
            // same roundings as the root node's kernel): the leaf the walk would reach, and
            // the only one (the invariant of `Bvh::lone_leaf`).
            leaves.visit(first, count, &mut ray.t_max.clone());
            return;
        }
        self.walk_part::<ORDERED, S>(simd, ray, &mut ray.t_max.clone(), leaves);
    }

    /// [`Bvh::traverse`] of a range that starts below 0 (rare: a renderer's queries start at
    /// 0 or above, so its walks leave this out). A range across 0 is walked as its part
    /// below 0, then its part above (see [`SlabRay::split`]): a leaf in both is visited
    /// twice.
    #[inline(always)]
    fn walk_below_zero<const ORDERED: bool, S: Simd>(
        &self,
        simd: S,
        o: Vec3A,
        inv_dir: Vec3A,
        range: Interval,
        leaves: &mut impl Leaves,
    ) {
        let both;
        let parts = match SlabRay::split(o, inv_dir, range) {
            (whole, None) => &[whole][..],
            (lower, Some(upper)) => {
                both = [lower, upper];
                &both[..]
            }
        };
        if !parts.iter().any(|p| p.enters(&self.entry, p.t_max)) {
            return;
        }
        if let Some((first, count)) = self.lone_leaf {
            leaves.visit(first, count, &mut parts[parts.len() - 1].t_max.clone());
            return;
        }
        let mut t_max = parts[0].t_max;
        for (i, part) in parts.iter().enumerate() {
            if i > 0 && t_max == parts[i - 1].t_max {
                // No hit below 0: the lower part's end (0) does not bound the upper one.
                t_max = part.t_max;
            }
            if self.walk_part::<ORDERED, S>(simd, part, &mut t_max, leaves) {
                return;
            }
        }
    }

    /// The walk of one range (within `t ≥ 0` or `t ≤ 0`) with the box tests' end `t_max`:
    /// true when the visitor stopped it.
    #[inline(always)]
    fn walk_part<const ORDERED: bool, S: Simd>(
        &self,
        simd: S,
        ray: &SlabRay,
        t_max: &mut f32,
        leaves: &mut impl Leaves,
    ) -> bool {
        if self.flat {
            // Every child of the root is a leaf (the invariant of `Bvh::flat`): the root's
            // test and its leaves are the whole walk.
            return match &self.nodes {
                Nodes::Empty => false,
                Nodes::Bvh2(nodes) => {
                    root_only::<2, ORDERED, S>(simd, &nodes[0], ray, t_max, leaves)
                }
                Nodes::Wide(nodes) => {
                    root_only::<8, ORDERED, S>(simd, &nodes[0], ray, t_max, leaves)
                }
                Nodes::WideQ(nodes) => {
                    root_only::<8, ORDERED, S>(simd, &nodes[0], ray, t_max, leaves)
                }
            };
        }
        let walk = Walk { ray: *ray };
        match &self.nodes {
            Nodes::Empty => false,
            Nodes::Bvh2(nodes) => walk.run::<2, ORDERED, S>(simd, nodes, t_max, leaves),
            Nodes::Wide(nodes) => walk.run::<8, ORDERED, S>(simd, nodes, t_max, leaves),
            Nodes::WideQ(nodes) => walk.run::<8, ORDERED, S>(simd, nodes, t_max, leaves),
        }
    }

    /// The closest hit: `test(i, range)` intersects primitive `i` within `range` (which
    /// shrinks as hits are found). The walk runs the eight-lane AVX2 slab kernel where the
    /// tree was built on a CPU that has it ([`Bvh::simd`]; bit-identical to the portable
    /// one; `test` is compiled into it).
    pub fn closest(
        &self,
        ray: &Ray,
        range: Interval,
        test: impl FnMut(u32, Interval) -> Option<Hit>,
    ) -> Option<Hit> {
        if range.min < 0.0 {
            return self.closest_below_zero(ray, range, test);
        }
        dispatch!(self.simd, |s| self
            .closest_with::<false, _>(s, ray, range, test))
    }

    /// [`Bvh::closest`] of a range that starts below 0, out of line with the portable
    /// kernels (bit-identical to the others): rare, and kept out of the common walk.
    #[cold]
    #[inline(never)]
    fn closest_below_zero(
        &self,
        ray: &Ray,
        range: Interval,
        test: impl FnMut(u32, Interval) -> Option<Hit>,
    ) -> Option<Hit> {
        self.closest_with::<true, _>(Portable, ray, range, test)
    }

    /// [`Bvh::closest`] with the kernels of `simd` (`BELOW_ZERO` as for [`Bvh::traverse`]).
    #[inline(always)]
    fn closest_with<const BELOW_ZERO: bool, S: Simd>(
        &self,
        simd: S,
        ray: &Ray,
        range: Interval,
        mut test: impl FnMut(u32, Interval) -> Option<Hit>,
    ) -> Option<Hit> {
        let mut best = None;
        // The tests' exact end (the walk's box tests end at a widened one until a hit).
        let mut max = range.max;
        self.traverse::<true, BELOW_ZERO, S>(
            simd,
            ray,
            ray.inv_dir(),
            range,
            &mut fn_leaves(|first, count, t_max| {
                for s in first..first + count {
                    if let Some(h) = test(self.slots[s as usize], Interval::new(range.min, max))
                        && h.t <= max
                    {
                        (max, *t_max) = (h.t, h.t);
                        best = Some(h);
                    }
                }
                false
            }),
        );
        best
    }

    /// True when `test(i, range)` holds for some primitive; stops at the first one. AVX2
    /// where the tree was built on a CPU that has it, as [`Bvh::closest`].
    pub fn any(&self, ray: &Ray, range: Interval, test: impl FnMut(u32, Interval) -> bool) -> bool {
        if range.min < 0.0 {
            return self.any_below_zero(ray, range, test);
        }
        dispatch!(self.simd, |s| self
            .any_with::<false, _>(s, ray, range, test))
    }

    /// [`Bvh::any`] of a range that starts below 0 (see [`Bvh::closest_below_zero`]).
    #[cold]
    #[inline(never)]
    fn any_below_zero(
        &self,
        ray: &Ray,
        range: Interval,
        test: impl FnMut(u32, Interval) -> bool,
    ) -> bool {
        self.any_with::<true, _>(Portable, ray, range, test)
    }

    /// [`Bvh::any`] with the kernels of `simd` (`BELOW_ZERO` as for [`Bvh::traverse`]).
    #[inline(always)]
    fn any_with<const BELOW_ZERO: bool, S: Simd>(
        &self,
        simd: S,
        ray: &Ray,
        range: Interval,
        mut test: impl FnMut(u32, Interval) -> bool,
    ) -> bool {
        let mut found = false;
        self.traverse::<false, BELOW_ZERO, S>(
            simd,
            ray,
            ray.inv_dir(),
            range,
            &mut fn_leaves(|first, count, _| {
                found = (first..first + count).any(|s| test(self.slots[s as usize], range));
                found
            }),
        );
        found
    }

    /// Every hit along the ray, sorted by `t` (then primitive): `test(i, range, out)`
    /// appends primitive `i`'s hits in `range` to `out`. A primitive in several leaves (a
    /// pre-split tree, or a leaf reached from both sides of 0 by a range across it, see
    /// [`Bvh::traverse`]) is tested once per visit and its identical hits kept once.
    pub fn all_hits(
        &self,
        ray: &Ray,
        range: Interval,
        out: &mut Vec<Hit>,
        mut test: impl FnMut(u32, Interval, &mut Vec<Hit>),
    ) {
        let start = out.len();
        self.traverse::<false, true, Portable>(
            Portable,
            ray,
            ray.inv_dir(),
            range,
            &mut fn_leaves(|first, count, _| {
                for s in first..first + count {
                    test(self.slots[s as usize], range, out);
                }
                false
            }),
        );
        out[start..].sort_by(|a, b| a.t.total_cmp(&b.t).then(a.prim.cmp(&b.prim)));
        if self.is_pre_split() || (range.min < 0.0 && range.max > 0.0) {
            let mut hits = out.split_off(start);
            hits.dedup();
            out.append(&mut hits);
        }
    }
}

/// What a walk does with the leaves it reaches.
pub(crate) trait Leaves {
    /// Leaf `(first_slot, count)` is about to be visited.
    #[inline(always)]
    fn prefetch(&self, _first: u32, _count: u32) {}

    /// Visits leaf `(first_slot, count)`; may shrink `t_max`, the end of the walk's box tests
    /// (closest hit: to a hit's `t`; it may start beyond the range's end, see [`SlabRay`], so
    /// the visitor's own tests keep the exact end), and returns true to stop the walk (any
    /// hit).
    fn visit(&mut self, first: u32, count: u32, t_max: &mut f32) -> bool;
}

/// A closure as [`Leaves`] (no prefetch).
pub(crate) struct FnLeaves<F>(pub F);

impl<F: FnMut(u32, u32, &mut f32) -> bool> Leaves for FnLeaves<F> {
    #[inline(always)]
    fn visit(&mut self, first: u32, count: u32, t_max: &mut f32) -> bool {
        (self.0)(first, count, t_max)
    }
}

/// Wraps a closure as [`Leaves`] (the bound fixes the closure's signature).
pub(crate) fn fn_leaves<F: FnMut(u32, u32, &mut f32) -> bool>(f: F) -> FnLeaves<F> {
    FnLeaves(f)
}

/// The walk of a tree that is one node whose children are all leaves: the node's slab
/// test, then the leaves it hits. `ORDERED` (closest hit) visits them nearest first and
/// stops at the first one entered beyond the shrinking `t_max` (every leaf left starts
/// farther, so none holds a closer hit: the closest `t` is the stack walk's, though of two
/// hits at the same `t` in two leaves either may be the one kept); unordered, in storage
/// order until the visitor stops, as the stack walk does. No stack, no sorting network: a
/// top level over a handful of objects costs one node test.
#[inline(always)]
fn root_only<const W: usize, const ORDERED: bool, S: Simd>(
    simd: S,
    root: &impl WideNode<W>,
    ray: &SlabRay,
    t_max: &mut f32,
    leaves: &mut impl Leaves,
) -> bool {
    let (t, mut mask) = root.intersect(simd, ray, *t_max);
    while mask != 0 {
        let mut k = mask.trailing_zeros() as usize;
        if ORDERED {
            let mut rest = mask & (mask - 1);
            while rest != 0 {
                let j = rest.trailing_zeros() as usize;
                rest &= rest - 1;
                if t[j] < t[k] {
                    k = j;
                }
            }
            if t[k] > *t_max {
                return false;
            }
        }
        mask &= !(1 << k);
        if leaves.visit(root.child(k), root.count(k), t_max) {
            return true;
        }
    }
    false
}

/// One stack entry: a node index and its entry distance.
type Entry = (u32, f32);

/// Node arrays at least this large have their inner children prefetched during the walk:
/// a quarter of the 32 MiB L3 of the machine BENCHMARKS.md was measured on, where smaller
/// trees stay cached between rays.
const PREFETCH_NODES_MIN_BYTES: usize = 8 << 20;

/// Trees with a node array smaller than this (a handful of nodes: meshes of a few hundred
/// triangles at most, whose leaves stay in L1 between rays) skip the leaf prefetches too.
const PREFETCH_LEAVES_MIN_BYTES: usize = 16 << 10;

/// The walk's stack: 64 entries in place (enough for any tree of depth 9 or less), more
/// on the heap. Entries are never initialised before they are pushed. A push onto a full
/// stack moves its older half to the heap, and a pop from an empty one brings entries back,
/// so the common pop tests one length and the heap is looked at only when the entries in
/// place run out.
struct Stack {
    items: [MaybeUninit<Entry>; STACK],
    len: usize,
    /// Entries moved out of `items`: always older than every entry in it, oldest first.
    spill: Vec<Entry>,
}

/// Entries in place in [`Stack`].
const STACK: usize = 64;

impl Stack {
    #[inline(always)]
    fn new() -> Self {
        Self {
            items: [const { MaybeUninit::uninit() }; STACK],
            len: 0,
            spill: Vec::new(),
        }
    }

    #[inline(always)]
    fn push(&mut self, e: Entry) {
        if self.len == STACK {
            self.spill_half();
        }
        // SAFETY: `len < STACK`: it never exceeds `STACK`, and a full stack was just halved.
        unsafe { self.items.get_unchecked_mut(self.len) }.write(e);
        self.len += 1;
    }

    #[inline(always)]
    fn pop(&mut self) -> Option<Entry> {
        if self.len == 0 {
            return if self.spill.is_empty() {
                None
            } else {
                self.refill()
            };
        }
        self.len -= 1;
        // SAFETY: every slot below `len` was written by `push` (or `refill`) before `len`
        // passed it.
        Some(unsafe { self.items.get_unchecked(self.len).assume_init() })
    }

    /// Moves the older half of the full stack to the heap.
    #[cold]
    #[inline(never)]
    fn spill_half(&mut self) {
        const HALF: usize = STACK / 2;
        // SAFETY: the stack is full, so every slot was written.
        let read = |e: &MaybeUninit<_>| unsafe { e.assume_init() };
        self.spill.extend(self.items[..HALF].iter().map(read));
        self.items.copy_within(HALF.., 0);
        self.len = STACK - HALF;
    }

    /// Brings the newest heap entries back into the empty stack and pops the newest (`None`
    /// when the heap is empty too).
    #[cold]
    #[inline(never)]
    fn refill(&mut self) -> Option<Entry> {
        let back = self.spill.len().min(STACK / 2);
        let from = self.spill.len() - back;
        for (slot, &e) in self.items.iter_mut().zip(&self.spill[from..]) {
            slot.write(e);
        }
        self.spill.truncate(from);
        self.len = back;
        if back == 0 {
            return None;
        }
        self.len -= 1;
        // SAFETY: slots below `back` were just written.
        Some(unsafe { self.items[self.len].assume_init() })
    }
}

/// A walk's ray.
struct Walk {
    ray: SlabRay,
}

impl Walk {
    /// The stack walk. `ORDERED` (closest hit): children are visited nearest first and
    /// skipped once they start beyond the shrinking `t_max`. Unordered (any hit, all hits):
    /// `t_max` never shrinks, so the children are neither sorted nor rechecked. Only nodes
    /// go on the stack: leaf children are tested as soon as their box is hit, after every
    /// leaf child hit (and, in large trees, every inner child hit) has been prefetched (so
    /// their loads overlap). `simd` picks the slab kernel (see [`WideNode::intersect`]).
    /// The box tests end at `t_max` (see [`Leaves::visit`]); true when the visitor stopped
    /// the walk.
    #[inline(always)]
    fn run<const W: usize, const ORDERED: bool, S: Simd>(
        &self,
        simd: S,
        nodes: &[impl WideNode<W>],
        t_end: &mut f32,
        leaves_of: &mut impl Leaves,
    ) -> bool {
        let mut t_max = *t_end;
        // Prefetching inner nodes pays only when the tree is far from cache
        // (docs/benchmarks-history.md, "Every change, with what it gained": −21 % throughput
        // without it on the 1.2M bunny, +9 % on the 75k bunny's primary rays, whose nodes the
        // cache already holds).
        let prefetch_nodes = size_of_val(nodes) >= PREFETCH_NODES_MIN_BYTES;
        // A mask rather than a flag: one `and` per node instead of a branch.
        let prefetch_leaves = if size_of_val(nodes) >= PREFETCH_LEAVES_MIN_BYTES {
            u32::MAX
        } else {
            0
        };
        // The unordered walk's eight-lane kernel reads its broadcasts from memory at each
        // node (see `Splat8`): that walk keeps its state in fewer registers, and the
        // optimiser would hold the broadcasts in registers and reload every one at every
        // node. The ordered walk's optimiser folds them from the frame as they are; with
        // `Splat8` that walk runs 1.3–1.5 % more instructions a ray, from the register
        // allocation around the kernel (BENCHMARKS.md, "Where the instructions go"). Walks
        // that run another kernel never read the block, and the optimiser drops it.
        let splat = Splat8::new(&self.ray);
        let mut stack = Stack::new();
        let mut cur: Entry = (0, self.ray.t_min);
        loop {
            let (index, t_near) = cur;
            // Entered beyond the closest hit so far: nothing in it can be closer.
            if !(ORDERED && t_near > t_max) {
                let node = &nodes[index as usize];
                let (t, mask) = if ORDERED {
                    node.intersect(simd, &self.ray, t_max)
                } else {
                    node.intersect_splat(simd, &self.ray, &splat, t_max)
                };
                // Leaf and inner children hit, split by masks rather than by a branch per
                // child (whose count varies from node to node and mispredicts).
                let leaf_bits = node.leaf_mask();
                let (mut leaves, mut inner) = (mask & leaf_bits, mask & !leaf_bits);
                // Prefetch every leaf child hit but the first, which is tested at once (and
                // inner nodes whole in large trees), so their loads overlap, then test the
                // leaves.
                let mut bits = leaves & leaves.wrapping_sub(1) & prefetch_leaves;
                while bits != 0 {
                    let k = bits.trailing_zeros() as usize;
                    bits &= bits - 1;
                    leaves_of.prefetch(node.child(k), node.count(k));
                }
                if prefetch_nodes {
                    let mut bits = inner;
                    while bits != 0 {
                        let k = bits.trailing_zeros() as usize;
                        bits &= bits - 1;
                        prefetch_all(&nodes[node.child(k) as usize]);
                    }
                }
                while leaves != 0 {
                    let k = leaves.trailing_zeros() as usize;
                    leaves &= leaves - 1;
                    if leaves_of.visit(node.child(k), node.count(k), &mut t_max) {
                        *t_end = t_max;
                        return true;
                    }
                }
                // The inner children: none, one (visited next without a push and a pop),
                // two (the farther one pushed), or more (sorted, the farthest pushed first).
                // An unordered walk pushes all but the first as they come.
                if inner != 0 {
                    let k = inner.trailing_zeros() as usize;
                    inner &= inner - 1;
                    let first = (node.child(k), t[k]);
                    if inner == 0 {
                        cur = first;
                        continue;
                    }
                    if !ORDERED {
                        while inner != 0 {
                            let k = inner.trailing_zeros() as usize;
                            inner &= inner - 1;
                            stack.push((node.child(k), t[k]));
                        }
                        cur = first;
                        continue;
                    }
                    let k = inner.trailing_zeros() as usize;
                    inner &= inner - 1;
                    let second = (node.child(k), t[k]);
                    if inner == 0 {
                        // Ties as in the general case: the later child first.
                        let (near, far) = if first.1 < second.1 {
                            (first, second)
                        } else {
                            (second, first)
                        };
                        stack.push(far);
                        cur = near;
                        continue;
                    }
                    let mut sorted = [(0u32, 0f32); W];
                    sorted[0] = first;
                    sorted[1] = second;
                    let mut n = 2;
                    while inner != 0 {
                        let k = inner.trailing_zeros() as usize;
                        inner &= inner - 1;
                        sorted[n] = (node.child(k), t[k]);
                        n += 1;
                    }
                    // Farthest first (stable: among equal distances the earlier child is
                    // pushed first, so the later one is visited first).
                    let sorted = &mut sorted[..n];
                    for i in 1..sorted.len() {
                        let e = sorted[i];
                        let mut j = i;
                        while j > 0 && sorted[j - 1].1 < e.1 {
                            sorted[j] = sorted[j - 1];
                            j -= 1;
                        }
                        sorted[j] = e;
                    }
                    if let Some((&nearest, rest)) = sorted.split_last() {
                        for &e in rest {
                            stack.push(e);
                        }
                        cur = nearest;
                        continue;
                    }
                }
            }
            match stack.pop() {
                Some(e) => cur = e,
                None => {
                    *t_end = t_max;
                    return false;
                }
            }
        }
    }
}

/// Hints the cache to fetch every cache line of `p`.
#[inline(always)]
fn prefetch_all<T>(p: &T) {
    let base = std::ptr::from_ref(p).cast::<u8>();
    for line in (0..size_of::<T>()).step_by(64) {
        // A prefetch never faults, so the address needs no validity (`wrapping_add`).
        prefetch_ptr(base.wrapping_add(line));
    }
}

/// Hints the cache to fetch the line holding `p`.
#[inline(always)]
pub(crate) fn prefetch<T>(p: &T) {
    prefetch_ptr(std::ptr::from_ref(p).cast());
}

#[inline(always)]
fn prefetch_ptr(p: *const u8) {
    // SAFETY: a prefetch is only a hint: it never faults, whatever the address, and SSE
    // (which provides it) is part of the x86_64 baseline.
    #[cfg(target_arch = "x86_64")]
    unsafe {
        std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(p.cast());
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = p;
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The stack pops in last-in first-out order across its spills to the heap and its
    /// refills, against a `Vec` model, for runs of pushes and pops of every size around
    /// its capacity.
    #[test]
    fn stack_is_lifo_across_spills() {
        let mut rng = raycast_testkit::Rng::new(3);
        let (mut stack, mut model) = (Stack::new(), Vec::new());
        let mut next = 0u32;
        for _ in 0..2000 {
            let pushes = (rng.f32() * 3.0 * STACK as f32) as usize;
            for _ in 0..pushes {
                stack.push((next, next as f32));
                model.push((next, next as f32));
                next += 1;
            }
            let pops = (rng.f32() * 3.0 * STACK as f32) as usize;
            for _ in 0..pops {
                assert_eq!(stack.pop(), model.pop());
            }
        }
        while let Some(e) = model.pop() {
            assert_eq!(stack.pop(), Some(e));
        }
        assert_eq!(stack.pop(), None);
        assert!(next > 10 * STACK as u32);
    }
}
