//! Bounding volume hierarchies over any bounded primitive, built by our binned SAH builder
//! or by obvhs, and traversed by our own robust kernel.
//!
//! The default builder is ours (`binned.rs`): binned SAH (Wald 2007) writing binary or
//! eight-wide nodes directly, with exact boxes, on rayon with the `parallel` feature. The
//! other presets use obvhs's PLOC builder (Meister and Bittner 2018, "Parallel
//! Locally-Ordered Clustering for Bounding Volume Hierarchy Construction") with its
//! reinsertion optimiser (Meister and Bittner 2017), then one of: its SAH leaf collapser
//! (binary layout); our linear-time greedy collapse to an eight-wide tree with leaves of up
//! to four primitives; or obvhs's SAH-optimal conversion to an eight-wide tree (Ylitie et
//! al. 2017, "Efficient Incoherent Ray Traversal on GPUs Through Compressed Wide BVHs").
//! PLOC's tree is then copied into `node::Node`s holding exact f32 child boxes, recomputed
//! from the primitives' own boxes (a refit). Either tree can be stored as quantised
//! `qnode::QNode`s whose boxes are verified to contain the exact ones: the traversal never
//! sees a box smaller than the true one.
//!
//! Traversal is a stack walk with a precomputed `1/d` and the slab test of Ize 2013 ("Robust
//! BVH Ray Traversal"): the far bound times `1 + 2γ(3)`. Only nodes go on the stack (a fixed
//! array of 64 entries, spilling to the heap beyond); leaf children are tested the moment
//! their box is hit, after every other leaf child hit (in trees of 16 KiB of nodes or more)
//! and every inner child hit (in trees of 8 MiB or more) has been prefetched. A ray is
//! first tested against the root's box, before any of the walk's set-up, and a tree whose
//! root holds a single leaf hands that leaf over at once. Closest-hit walks visit
//! inner children nearest first and go straight to a lone hit child; any-hit and all-hits
//! walks take the children in storage order, stopping at the first hit for any-hit
//! (Embree's occlusion walk does the same). Primitive ids are always mapped back to the
//! caller's order before a closure sees them.
//!
//! A mesh built with [`BuildConfig::pre_split`] (the `high_quality` preset) hands the
//! builder several tight boxes for each large triangle (`split.rs`), so the leaf slots
//! repeat a triangle; the walks that enumerate every hit keep it once.
//!
//! Primitive boxes may be empty, NaN, infinite or `f32::MAX` wide: the builders see them
//! clamped to `±1e15` (so Morton codes and surface areas stay finite) and a refit restores
//! the true boxes.
mod binned;
mod config;
mod convert;
pub(crate) mod node;
mod qnode;
mod query;
mod split;
mod stats;
mod walk;

use std::borrow::Cow;
use std::fmt;

use glam::Vec3A;
use node::{EMPTY_CHILD, Node, WideNode};
use qnode::QNode;
use raycast_core::Aabb;
use raycast_core::simd::Avx2;

pub use config::{
    BinAxes, BinnedOptions, BuildConfig, Builder, Layout, PlocOptions, WideConversion,
};
pub(crate) use node::SlabRay;
pub(crate) use walk::{Leaves, fn_leaves, prefetch};

/// A refit that cannot keep the tree's boxes exact.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum RefitError {
    /// Another number of boxes than the tree was built over.
    #[error("BVH refit with {got} boxes, but the tree holds {expected} primitives")]
    Count {
        /// Primitives in the tree.
        expected: usize,
        /// Boxes given.
        got: usize,
    },
    /// The tree was built over pre-split triangles ([`BuildConfig::pre_split`]): its leaf
    /// boxes are pieces of the triangles, which the primitives' boxes cannot give; rebuild.
    #[error(
        "BVH refit of a tree over pre-split triangles (its {references} leaf references hold {primitives} primitives): rebuild it"
    )]
    PreSplit {
        /// Primitives in the tree.
        primitives: usize,
        /// Leaf references (more than primitives).
        references: usize,
    },
}

#[derive(Clone, Debug)]
enum Nodes {
    Empty,
    Bvh2(Vec<Node<2>>),
    Wide(Vec<Node<8>>),
    WideQ(Vec<QNode>),
}

/// A bounding volume hierarchy over primitives known only by their boxes. Queries take
/// closures that test one primitive, given by its index in the slice the tree was built
/// from.
#[derive(Clone)]
pub struct Bvh {
    nodes: Nodes,
    /// Wide nodes are quantised after every refit (when their boxes can be encoded).
    quantised: bool,
    /// The exact box of everything (quantised nodes only bound it).
    bounds: Aabb,
    /// The union of the root's child boxes as the walk tests them (decoded when
    /// quantised): by the monotonicity of rounding, a ray whose slab test misses it misses
    /// every child of the root, so a walk can stop before its set-up.
    entry: Aabb,
    /// `(first slot, count)` when the root's only child is a leaf (a mesh of a few
    /// triangles, a top level over one object). Invariant (set by `finish` after every
    /// build and refit, from the nodes as stored): the root has exactly one non-empty
    /// child, a leaf, so `entry` is that child's box as the root's kernel decodes it, and
    /// a ray that `Bvh::entry_ray` lets in is one the root's test would send to that
    /// leaf and nowhere else: the walk hands the leaf over without testing the root.
    lone_leaf: Option<(u32, u32)>,
    /// True when the root's children are all leaves (a top level over a handful of
    /// objects, a mesh of a few dozen triangles). Invariant (set by `finish` with
    /// `lone_leaf`): no child of the root is an inner node, so the stack walk would never
    /// push one, and the walk is the root's test and its leaves, with no stack.
    flat: bool,
    /// The slab kernels the queries run, chosen once when the tree is built: the proof that
    /// the CPU has AVX2, or `None` for the portable kernels (always for a lone leaf, whose
    /// walk tests no node).
    simd: Option<Avx2>,
    /// Leaf slot → the caller's primitive index. A pre-split tree
    /// ([`BuildConfig::pre_split`]) has more slots than primitives, a primitive in several
    /// leaves.
    slots: Vec<u32>,
    /// Number of primitives (`slots.len()` unless pre-split).
    prims: usize,
}

impl fmt::Debug for Bvh {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Bvh")
            .field("layout", &self.layout())
            .field("nodes", &self.node_count())
            .field("primitives", &self.prims)
            .field("references", &self.slots.len())
            .finish()
    }
}

/// The largest coordinate the builder sees (keeps PLOC's arithmetic finite).
const BUILD_LIMIT: f32 = 1e15;

fn build_box(b: &Aabb) -> Aabb {
    let c = |x: f32| {
        if x.is_nan() {
            0.0
        } else {
            x.clamp(-BUILD_LIMIT, BUILD_LIMIT)
        }
    };
    let (min, max) = (b.min.to_array().map(c), b.max.to_array().map(c));
    let (min, max) = (Vec3A::from(min), Vec3A::from(max));
    if min.cmple(max).all() {
        Aabb::new(min, max)
    } else {
        // Empty (or NaN) boxes: a point, so centroids stay defined.
        let p = min.min(max);
        Aabb::new(p, p)
    }
}

/// True for a box the builder sees as it is (see [`build_box`]).
fn is_build_box(b: &Aabb) -> bool {
    let limit = Vec3A::splat(BUILD_LIMIT);
    b.min.cmple(b.max).all() && b.min.abs().cmple(limit).all() && b.max.abs().cmple(limit).all()
}

/// The boxes PLOC sees: clamped (see [`build_box`]) and each moved by a tiny deterministic
/// offset (`2^-16` of the scene size at most), so that identical boxes get distinct Morton
/// codes and distances. Without it PLOC finds few mutual nearest neighbours among identical
/// boxes and its build time grows quadratically. The refit restores the true boxes.
fn build_boxes(boxes: &[Aabb]) -> Vec<obvhs::aabb::Aabb> {
    let (lo, hi) = boxes
        .iter()
        .fold((Vec3A::INFINITY, Vec3A::NEG_INFINITY), |(lo, hi), b| {
            let b = build_box(b);
            (lo.min(b.min), hi.max(b.max))
        });
    let size = (hi - lo)
        .max_element()
        .max(lo.abs().max(hi.abs()).max_element() * 1e-3)
        .max(1e-30);
    let step = size * f32::powi(2.0, -16);
    crate::map_indices(boxes.len(), |i| {
        // Three well-mixed fractions of the index.
        let z = raycast_core::splitmix64(i as u64);
        let f = |k: u32| ((z >> (k * 21)) & 0x1F_FFFF) as f32 / (1u32 << 21) as f32;
        let offset = Vec3A::new(f(0), f(1), f(2)) * step;
        let b = build_box(&boxes[i]);
        obvhs::aabb::Aabb::new(b.min + offset, b.max + offset)
    })
}

impl Bvh {
    /// Builds a tree over `boxes` (any number, any values: empty, NaN and infinite boxes
    /// are accepted; a NaN or empty box is never hit).
    #[must_use]
    pub fn build(boxes: &[Aabb], config: &BuildConfig) -> Self {
        Self::build_from(boxes.len(), |i| boxes[i], || Cow::Borrowed(boxes), config)
    }

    /// [`Bvh::build`] over the boxes `box_of(0..n)`, made as needed: the binned builder
    /// takes each one as it makes its primitive records, and the boxes are collected only
    /// when a refit or PLOC needs them all.
    pub(crate) fn build_with(
        n: usize,
        box_of: impl Fn(usize) -> Aabb + Sync + Send,
        config: &BuildConfig,
    ) -> Self {
        let all = || Cow::Owned(crate::map_indices(n, &box_of));
        Self::build_from(n, &box_of, all, config)
    }

    fn build_from<'a>(
        n: usize,
        box_of: impl Fn(usize) -> Aabb + Sync + Send,
        all: impl FnOnce() -> Cow<'a, [Aabb]>,
        config: &BuildConfig,
    ) -> Self {
        if n == 0 {
            return Self::new(Nodes::Empty, Vec::new());
        }
        if let (true, Builder::BinnedSah(options)) = (n > 1, &config.builder) {
            let (mut bvh, exact) = Self::build_binned(n, box_of, options, config.layout);
            if !exact {
                // Built over clamped boxes: the refit restores the true ones.
                bvh.refit(&all())
                    .expect("the tree was built over these boxes");
            }
            return bvh;
        }
        let boxes = all();
        let mut bvh = match &config.builder {
            Builder::Ploc(options) if n > 1 => Self::build_ploc(&boxes, options, config.layout),
            _ => Self::single(config.layout),
        };
        bvh.quantised = config.layout == Layout::WideCompact;
        bvh.refit(&boxes)
            .expect("the tree was built over these boxes");
        bvh
    }

    /// The binned SAH build over `box_of(0..n)` (`n ≥ 2`), and whether its boxes are exact
    /// (else it needs a refit from the true boxes).
    fn build_binned(
        n: usize,
        box_of: impl Fn(usize) -> Aabb + Sync + Send,
        options: &BinnedOptions,
        layout: Layout,
    ) -> (Self, bool) {
        let (leaf, bins) = (options.max_leaf_size, (options.max_bins, options.axes));
        let (mut bvh, exact) = match layout {
            Layout::Bvh2 => {
                let (nodes, slots, exact) = binned::build::<2>(n, box_of, leaf.clamp(1, 255), bins);
                (Self::new(Nodes::Bvh2(nodes), slots), exact)
            }
            Layout::Wide | Layout::WideCompact => {
                let (nodes, slots, exact) = binned::build::<8>(n, box_of, leaf.clamp(1, 8), bins);
                (Self::new(Nodes::Wide(nodes), slots), exact)
            }
        };
        bvh.quantised = layout == Layout::WideCompact;
        if exact {
            bvh.finish();
        }
        (bvh, exact)
    }

    fn new(nodes: Nodes, slots: Vec<u32>) -> Self {
        Self {
            nodes,
            quantised: false,
            bounds: Aabb::EMPTY,
            entry: Aabb::EMPTY,
            lone_leaf: None,
            flat: false,
            simd: Avx2::detect(),
            prims: slots.len(),
            slots,
        }
    }

    fn single(layout: Layout) -> Self {
        let nodes = match layout {
            Layout::Bvh2 => Nodes::Bvh2(vec![Self::one_leaf()]),
            Layout::Wide | Layout::WideCompact => Nodes::Wide(vec![Self::one_leaf()]),
        };
        Self::new(nodes, vec![0])
    }

    fn one_leaf<const W: usize>() -> Node<W> {
        let mut node = Node::<W>::EMPTY;
        node.child[0] = 0;
        node.count[0] = 1;
        node
    }

    /// Recomputes every box from the primitives' new boxes (`boxes[i]` for primitive `i`,
    /// the same count as at build time) without changing the tree: for animation.
    /// A pre-split tree refuses ([`RefitError::PreSplit`]).
    pub fn refit(&mut self, boxes: &[Aabb]) -> Result<(), RefitError> {
        if self.is_pre_split() {
            return Err(RefitError::PreSplit {
                primitives: self.prims,
                references: self.slots.len(),
            });
        }
        if boxes.len() != self.prims {
            return Err(RefitError::Count {
                expected: self.prims,
                got: boxes.len(),
            });
        }
        // A box with a NaN corner is never hit (the slab test would treat NaN as unbounded).
        let slot_box = |s: u32| {
            let b = boxes[self.slots[s as usize] as usize];
            if b.min.is_nan_mask().any() || b.max.is_nan_mask().any() {
                Aabb::EMPTY
            } else {
                b
            }
        };
        if let Nodes::WideQ(q) = &self.nodes {
            // Refit exact boxes on the same topology, then encode them again.
            self.nodes = Nodes::Wide(q.iter().map(QNode::topology).collect());
        }
        match &mut self.nodes {
            Nodes::Empty | Nodes::WideQ(_) => {}
            Nodes::Bvh2(nodes) => refit_nodes(nodes, slot_box),
            Nodes::Wide(nodes) => refit_nodes(nodes, slot_box),
        }
        self.finish();
        Ok(())
    }

    /// Takes the root box from exact node boxes and quantises them if asked to.
    fn finish(&mut self) {
        self.bounds = match &self.nodes {
            Nodes::Bvh2(n) => n[0].bounds(),
            Nodes::Wide(n) => n[0].bounds(),
            Nodes::Empty | Nodes::WideQ(_) => Aabb::EMPTY,
        };
        if let (true, Nodes::Wide(exact)) = (self.quantised, &self.nodes) {
            // Every node encoded (on rayon's threads with the `parallel` feature), or none.
            let q = crate::map_indices(exact.len(), |i| QNode::encode(&exact[i]));
            if let Some(q) = q.into_iter().collect::<Option<Vec<_>>>() {
                self.nodes = Nodes::WideQ(q);
            }
        }
        fn union<const W: usize>(root: &impl WideNode<W>) -> Aabb {
            (0..W)
                .filter(|&k| root.child(k) != EMPTY_CHILD)
                .fold(Aabb::EMPTY, |b, k| b.union(root.child_box(k)))
        }
        self.entry = match &self.nodes {
            Nodes::Empty => Aabb::EMPTY,
            Nodes::Bvh2(n) => union(&n[0]),
            Nodes::Wide(n) => union(&n[0]),
            Nodes::WideQ(n) => union(&n[0]),
        };
        fn lone_leaf<const W: usize>(root: &impl WideNode<W>) -> Option<(u32, u32)> {
            let mut kids = (0..W).filter(|&k| root.child(k) != EMPTY_CHILD);
            match (kids.next(), kids.next()) {
                (Some(k), None) if root.count(k) > 0 => Some((root.child(k), root.count(k))),
                _ => None,
            }
        }
        self.lone_leaf = match &self.nodes {
            Nodes::Empty => None,
            Nodes::Bvh2(n) => lone_leaf(&n[0]),
            Nodes::Wide(n) => lone_leaf(&n[0]),
            Nodes::WideQ(n) => lone_leaf(&n[0]),
        };
        fn flat<const W: usize>(root: &impl WideNode<W>) -> bool {
            (0..W).all(|k| root.child(k) == EMPTY_CHILD || root.count(k) > 0)
        }
        self.flat = match &self.nodes {
            Nodes::Empty => false,
            Nodes::Bvh2(n) => flat(&n[0]),
            Nodes::Wide(n) => flat(&n[0]),
            Nodes::WideQ(n) => flat(&n[0]),
        };
        if self.lone_leaf.is_some() {
            // The walk of a lone leaf runs no node kernel (the root-box test is the same
            // in both), so the eight-lane build of the walk has nothing to offer it: it
            // takes the portable one (a top level over one mesh, a mesh of a few
            // triangles).
            self.simd = None;
        }
    }

    /// The slab kernels its queries run, chosen when the tree was built: `Some` (the proof
    /// that the CPU has AVX2) for the eight-lane AVX2 kernels, `None` for the portable ones.
    /// Both give bit-identical answers.
    #[must_use]
    #[inline]
    pub const fn simd(&self) -> Option<Avx2> {
        self.simd
    }

    /// The layout the tree is stored in.
    #[must_use]
    pub fn layout(&self) -> Option<Layout> {
        match self.nodes {
            Nodes::Empty => None,
            Nodes::Bvh2(_) => Some(Layout::Bvh2),
            Nodes::Wide(_) => Some(Layout::Wide),
            Nodes::WideQ(_) => Some(Layout::WideCompact),
        }
    }

    /// Number of primitives.
    #[inline]
    #[must_use]
    pub fn len(&self) -> usize {
        self.prims
    }

    /// Number of leaf references: [`Bvh::len`], or more for a pre-split tree (a primitive
    /// in several leaves).
    #[inline]
    #[must_use]
    pub fn references(&self) -> usize {
        self.slots.len()
    }

    /// True when some primitive sits in more than one leaf ([`BuildConfig::pre_split`]
    /// split at least one triangle).
    #[inline]
    #[must_use]
    pub fn is_pre_split(&self) -> bool {
        self.slots.len() > self.prims
    }

    /// True for a tree over no primitives.
    #[inline]
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.prims == 0
    }

    /// The box of everything in the tree.
    #[must_use]
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// Leaf slot → primitive index (the order primitives are packed in by specialised trees).
    #[inline]
    #[must_use]
    pub(crate) fn slots(&self) -> &[u32] {
        &self.slots
    }
}

fn refit_nodes<const W: usize>(nodes: &mut [Node<W>], slot_box: impl Fn(u32) -> Aabb) {
    // Children always come after their parent, so a reverse sweep sees children first.
    for i in (0..nodes.len()).rev() {
        for k in 0..W {
            let (child, count) = (nodes[i].child[k], nodes[i].count[k]);
            let b = if child == EMPTY_CHILD {
                continue;
            } else if count > 0 {
                (child..child + count).fold(Aabb::EMPTY, |b, s| b.union(slot_box(s)))
            } else {
                nodes[child as usize].bounds()
            };
            nodes[i].set_box(k, &b);
        }
    }
}
