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
//! their box is hit, after every child hit has been prefetched. Closest-hit walks visit
//! inner children nearest first and go straight to a lone hit child; any-hit and all-hits
//! walks take the children in storage order, stopping at the first hit for any-hit
//! (Embree's occlusion walk does the same). Primitive ids are always mapped back to the
//! caller's order before a closure sees them.
//!
//! Primitive boxes may be empty, NaN, infinite or `f32::MAX` wide: the builders see them
//! clamped to `±1e15` (so Morton codes and surface areas stay finite) and a refit restores
//! the true boxes.
mod binned;
pub(crate) mod node;
mod qnode;

use std::borrow::Cow;
use std::fmt;
use std::mem::MaybeUninit;

use smallvec::SmallVec;

use glam::Vec3A;
use node::{EMPTY_CHILD, Node, SlabRay, WideNode};
use obvhs::bvh2::{Bvh2, leaf_collapser::collapse, reinsertion::ReinsertionOptimizer};
use obvhs::cwbvh::{CwBvh, bvh2_to_cwbvh::bvh2_to_cwbvh};
use obvhs::ploc::{PlocBuilder, PlocSearchDistance, SortPrecision};
use qnode::QNode;
use raycast_core::{Aabb, Hit, Interval, Ray};

/// How the tree is stored for traversal.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Layout {
    /// Binary tree, leaves of up to [`BuildConfig::max_leaf_size`] primitives.
    Bvh2,
    /// Eight-wide tree (see [`BuildConfig::wide`] for how it is made) with exact f32 child
    /// boxes: 256-byte nodes (default).
    #[default]
    Wide,
    /// The same eight-wide tree with quantised child boxes, rounded outward so no hit is
    /// lost: 128-byte nodes, about a fifth less memory per triangle, a few cycles more per
    /// node to decode (see BENCHMARKS.md). Trees with infinite boxes keep exact ones.
    WideCompact,
}

impl Layout {
    /// Every layout.
    pub const ALL: [Self; 3] = [Self::Bvh2, Self::Wide, Self::WideCompact];

    /// `bvh2`, `wide` or `wide-compact`.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Bvh2 => "bvh2",
            Self::Wide => "wide",
            Self::WideCompact => "wide-compact",
        }
    }

    /// The layout with that name.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|l| l.name() == name)
    }
}

/// Which algorithm builds the tree.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Builder {
    /// obvhs's PLOC with reinsertion, then a collapse or wide conversion.
    Ploc,
    /// Our binned SAH builder, writing binary or eight-wide nodes directly (Wald 2007,
    /// as Embree builds at its default quality): the `binned` preset (the default).
    #[default]
    BinnedSah,
}

/// Which axes the binned SAH builder bins at each split.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum BinAxes {
    /// All three, keeping the cheapest split of any (the default).
    #[default]
    All,
    /// Only the axis of largest centroid extent: 10–20 % faster to build, 0–3 % slower to
    /// trace (BENCHMARKS.md): the `binned_fast` preset.
    Longest,
}

/// Build parameters: a plain struct with named presets: `binned` (our binned SAH builder)
/// and, from `fastest` to `very_slow`, obvhs's PLOC presets (its `BvhBuildParams`,
/// without spatial pre-splits so that every primitive sits in exactly one leaf and refits
/// stay exact).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BuildConfig {
    /// The algorithm; the PLOC fields below are ignored by the binned builder.
    pub builder: Builder,
    /// Binned SAH: most bins per axis (2 to 32; small ranges use fewer).
    pub sah_bins: u32,
    /// Binned SAH: which axes are binned.
    pub bin_axes: BinAxes,
    /// PLOC neighbour search radius: 1, 2, 6, 14, 24 or 32 (others round up to the next).
    pub search_distance: u32,
    /// Below this tree depth PLOC searches with radius 1.
    pub search_depth_threshold: usize,
    /// Fraction of nodes considered for reinsertion (0 disables it).
    pub reinsertion_ratio: f32,
    /// Second reinsertion pass after the leaf collapse (binary layout), relative to the first.
    pub post_collapse_reinsertion: f32,
    /// Largest leaf (binary layout up to 255; wide: 3 with the optimal conversion, 4 with
    /// the greedy one, 8 with the binned builder).
    pub max_leaf_size: u32,
    /// Traversal cost relative to a primitive test in the leaf collapse (higher: bigger leaves).
    pub collapse_traversal_cost: f32,
    /// Storage for traversal.
    pub layout: Layout,
    /// How the wide layout is made from the binary tree.
    pub wide: WideConversion,
}

/// How the binary tree becomes the eight-wide one.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum WideConversion {
    /// obvhs's CWBVH conversion (Ylitie et al. 2017): the surface-area-optimal choice of
    /// which nodes to merge and which subtrees to make leaves (up to 3 primitives). On large
    /// meshes it costs more than the PLOC build itself, and its trees traverse no faster
    /// here than the greedy ones (BENCHMARKS.md).
    Optimal,
    /// Every subtree of up to `max_leaf_size` (at most 4: one four-wide leaf test)
    /// primitives becomes a leaf, and each wide node opens its largest inner child until it
    /// has eight: linear time (the default).
    #[default]
    Greedy,
}

impl BuildConfig {
    /// Preset names: `binned` (the default), then the PLOC presets, fastest build first.
    pub const NAMES: [&'static str; 8] = [
        "binned",
        "binned_fast",
        "fastest",
        "very_fast",
        "fast",
        "medium",
        "slow",
        "very_slow",
    ];

    /// Binned SAH with up to 32 bins. Children split down to one leaf group (4
    /// primitives) while their node has room, and stay leaves of up to 8 when it is full.
    #[must_use]
    pub const fn binned() -> Self {
        Self {
            builder: Builder::BinnedSah,
            ..Self::preset(1, 0, 0.0, 0.0, 8, 1.0)
        }
    }

    /// [`BuildConfig::binned`] binning only the longest axis at each split.
    #[must_use]
    pub const fn binned_fast() -> Self {
        Self {
            bin_axes: BinAxes::Longest,
            ..Self::binned()
        }
    }

    /// PLOC with radius 1, no reinsertion.
    #[must_use]
    pub const fn fastest() -> Self {
        Self::preset(1, 0, 0.0, 0.0, 4, 1.0)
    }

    /// Radius 1, 1 % reinsertion.
    #[must_use]
    pub const fn very_fast() -> Self {
        Self::preset(1, 0, 0.01, 0.0, 8, 3.0)
    }

    /// Radius 6, 2 % reinsertion.
    #[must_use]
    pub const fn fast() -> Self {
        Self::preset(6, 2, 0.02, 0.0, 8, 3.0)
    }

    /// Radius 14, 5 % reinsertion.
    #[must_use]
    pub const fn medium() -> Self {
        Self::preset(14, 3, 0.05, 2.0, 8, 3.0)
    }

    /// Radius 24, 20 % reinsertion.
    #[must_use]
    pub const fn slow() -> Self {
        Self::preset(24, 2, 0.2, 2.0, 8, 3.0)
    }

    /// Radius 14, full reinsertion pass.
    #[must_use]
    pub const fn very_slow() -> Self {
        Self::preset(14, 1, 1.0, 1.0, 8, 3.0)
    }

    const fn preset(
        search: u32,
        depth: usize,
        reinsert: f32,
        post: f32,
        leaf: u32,
        cost: f32,
    ) -> Self {
        Self {
            builder: Builder::Ploc,
            sah_bins: 32,
            bin_axes: BinAxes::All,
            search_distance: search,
            search_depth_threshold: depth,
            reinsertion_ratio: reinsert,
            post_collapse_reinsertion: post,
            max_leaf_size: leaf,
            collapse_traversal_cost: cost,
            layout: Layout::Wide,
            wide: WideConversion::Greedy,
        }
    }

    /// The preset with that name (see [`BuildConfig::NAMES`]).
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Some(match name {
            "binned" => Self::binned(),
            "binned_fast" => Self::binned_fast(),
            "fastest" => Self::fastest(),
            "very_fast" => Self::very_fast(),
            "fast" => Self::fast(),
            "medium" => Self::medium(),
            "slow" => Self::slow(),
            "very_slow" => Self::very_slow(),
            _ => return None,
        })
    }

    /// The same parameters with another wide conversion.
    #[must_use]
    pub const fn with_wide(self, wide: WideConversion) -> Self {
        Self { wide, ..self }
    }

    /// The same parameters with another layout.
    #[must_use]
    pub const fn with_layout(self, layout: Layout) -> Self {
        Self { layout, ..self }
    }

    fn ploc_distance(&self) -> PlocSearchDistance {
        match self.search_distance {
            0..=1 => PlocSearchDistance::Minimum,
            2 => PlocSearchDistance::VeryLow,
            3..=6 => PlocSearchDistance::Low,
            7..=14 => PlocSearchDistance::Medium,
            15..=24 => PlocSearchDistance::High,
            _ => PlocSearchDistance::VeryHigh,
        }
    }
}

impl Default for BuildConfig {
    /// [`BuildConfig::binned`]: the fastest build, and its trees traverse fastest too
    /// (BENCHMARKS.md).
    fn default() -> Self {
        Self::binned()
    }
}

/// A refit was given another number of boxes than the tree was built over.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("BVH refit with {got} boxes, but the tree holds {expected} primitives")]
pub struct RefitError {
    /// Primitives in the tree.
    pub expected: usize,
    /// Boxes given.
    pub got: usize,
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
    /// Leaf slot → the caller's primitive index.
    slots: Vec<u32>,
}

impl fmt::Debug for Bvh {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Bvh")
            .field("layout", &self.layout())
            .field("nodes", &self.node_count())
            .field("primitives", &self.slots.len())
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
        // Three well-mixed fractions of the index (SplitMix64 finaliser).
        let mut z = (i as u64).wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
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
        if n > 1 && config.builder == Builder::BinnedSah {
            let (mut bvh, exact) = Self::build_binned(n, box_of, config);
            if !exact {
                // Built over clamped boxes: the refit restores the true ones.
                bvh.refit(&all())
                    .expect("the tree was built over these boxes");
            }
            return bvh;
        }
        let boxes = all();
        let mut bvh = if n == 1 {
            Self::single(config.layout)
        } else {
            Self::build_ploc(&boxes, config)
        };
        bvh.quantised = config.layout == Layout::WideCompact;
        bvh.refit(&boxes)
            .expect("the tree was built over these boxes");
        bvh
    }

    /// obvhs's PLOC and reinsertion, then the layout's collapse or conversion (topology only).
    fn build_ploc(boxes: &[Aabb], config: &BuildConfig) -> Self {
        let prims = build_boxes(boxes);
        let mut bvh2 = PlocBuilder::with_capacity(boxes.len()).build(
            config.ploc_distance(),
            &prims,
            (0..boxes.len() as u32).collect(),
            SortPrecision::U64,
            config.search_depth_threshold,
        );
        let mut reinsertion = ReinsertionOptimizer::default();
        reinsertion.run(&mut bvh2, config.reinsertion_ratio, None);
        match config.layout {
            Layout::Bvh2 => {
                collapse(
                    &mut bvh2,
                    config.max_leaf_size.clamp(1, 255),
                    config.collapse_traversal_cost,
                );
                let post = config.reinsertion_ratio * config.post_collapse_reinsertion;
                reinsertion.run(&mut bvh2, post, None);
                Self::from_bvh2(&bvh2)
            }
            Layout::Wide | Layout::WideCompact => match config.wide {
                WideConversion::Optimal => Self::from_cwbvh(&bvh2_to_cwbvh(
                    &bvh2,
                    config.max_leaf_size.clamp(1, 3),
                    true,
                    false,
                )),
                WideConversion::Greedy => Self::widen(&bvh2, config.max_leaf_size.clamp(1, 4)),
            },
        }
    }

    /// The binned SAH build over `box_of(0..n)` (`n ≥ 2`), and whether its boxes are exact
    /// (else it needs a refit from the true boxes).
    fn build_binned(
        n: usize,
        box_of: impl Fn(usize) -> Aabb + Sync + Send,
        config: &BuildConfig,
    ) -> (Self, bool) {
        let (leaf, bins) = (config.max_leaf_size, (config.sah_bins, config.bin_axes));
        let (mut bvh, exact) = match config.layout {
            Layout::Bvh2 => {
                let (nodes, slots, exact) = binned::build::<2>(n, box_of, leaf.clamp(1, 255), bins);
                (Self::new(Nodes::Bvh2(nodes), slots), exact)
            }
            Layout::Wide | Layout::WideCompact => {
                let (nodes, slots, exact) = binned::build::<8>(n, box_of, leaf.clamp(1, 8), bins);
                (Self::new(Nodes::Wide(nodes), slots), exact)
            }
        };
        bvh.quantised = config.layout == Layout::WideCompact;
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

    /// Copies obvhs's binary tree in depth-first preorder (children after parents).
    fn from_bvh2(src: &Bvh2) -> Self {
        let slots = src.primitive_indices.clone();
        let root = &src.nodes[0];
        if root.is_leaf() {
            let mut node = Node::<2>::EMPTY;
            node.child[0] = root.first_index;
            node.count[0] = root.prim_count;
            return Self::new(Nodes::Bvh2(vec![node]), slots);
        }
        let mut nodes = crate::hugepage::vec_with_capacity(src.nodes.len());
        nodes.push(Node::<2>::EMPTY);
        let mut todo = vec![(0usize, 0usize)];
        while let Some((s, d)) = todo.pop() {
            let first = src.nodes[s].first_index as usize;
            for k in 0..2 {
                let c = &src.nodes[first + k];
                if c.is_leaf() {
                    nodes[d].child[k] = c.first_index;
                    nodes[d].count[k] = c.prim_count;
                } else {
                    nodes[d].child[k] = nodes.len() as u32;
                    todo.push((first + k, nodes.len()));
                    nodes.push(Node::EMPTY);
                }
            }
        }
        Self::new(Nodes::Bvh2(nodes), slots)
    }

    /// Collapses obvhs's binary tree into an eight-wide one in linear time (topology only;
    /// boxes come from the refit). Every subtree of at most `max_leaf` primitives becomes a
    /// leaf (its primitives renumbered into consecutive slots). Each wide node starts from a
    /// binary node's two children and keeps opening the inner child of largest surface
    /// area, replacing it by its two children, until it has eight children or only leaves
    /// (the collapse of Wald et al. 2008, "Getting Rid of Packets", as in Embree's wide
    /// builders).
    fn widen(src: &Bvh2, max_leaf: u32) -> Self {
        let nodes_in = &src.nodes;
        let kids_of = |i: usize| {
            let f = nodes_in[i].first_index as usize;
            (f, f + 1)
        };
        // Primitives under each binary node, children before parents: a reverse sweep when
        // every child is stored after its parent (PLOC's order), else a depth-first order.
        let children_after = (0..nodes_in.len()).all(|i| nodes_in[i].is_leaf() || kids_of(i).0 > i);
        let order: Vec<usize> = if children_after {
            (0..nodes_in.len()).collect()
        } else {
            let mut order = Vec::with_capacity(nodes_in.len());
            let mut todo = vec![0usize];
            while let Some(i) = todo.pop() {
                order.push(i);
                if !nodes_in[i].is_leaf() {
                    let (l, r) = kids_of(i);
                    todo.extend([l, r]);
                }
            }
            order
        };
        let mut under = vec![0u32; nodes_in.len()];
        for &i in order.iter().rev() {
            under[i] = if nodes_in[i].is_leaf() {
                nodes_in[i].prim_count
            } else {
                let (l, r) = kids_of(i);
                under[l] + under[r]
            };
        }
        let is_leaf = |i: usize| nodes_in[i].is_leaf() || under[i] <= max_leaf;
        // A leaf's primitives, appended to `slots`: its (first slot, count).
        let mut slots = Vec::with_capacity(src.primitive_indices.len());
        let mut below = Vec::new();
        let mut emit = |i: usize, slots: &mut Vec<u32>| {
            let start = slots.len() as u32;
            let todo = &mut below;
            todo.push(i);
            while let Some(j) = todo.pop() {
                let node = &nodes_in[j];
                if node.is_leaf() {
                    let f = node.first_index as usize;
                    slots
                        .extend_from_slice(&src.primitive_indices[f..f + node.prim_count as usize]);
                } else {
                    let (l, r) = kids_of(j);
                    todo.extend([r, l]);
                }
            }
            (start, slots.len() as u32 - start)
        };
        let mut nodes = crate::hugepage::vec_with_capacity(nodes_in.len() / 2 + 1);
        nodes.push(Node::<8>::EMPTY);
        if is_leaf(0) {
            (nodes[0].child[0], nodes[0].count[0]) = emit(0, &mut slots);
            return Self::new(Nodes::Wide(nodes), slots);
        }
        let mut todo = vec![(0usize, 0usize)];
        while let Some((s, d)) = todo.pop() {
            let (l, r) = kids_of(s);
            let mut kids = [l, r, 0, 0, 0, 0, 0, 0];
            let mut n = 2;
            while n < 8 {
                let area = |i: usize| nodes_in[kids[i]].aabb().half_area();
                let open = (0..n)
                    .filter(|&i| !is_leaf(kids[i]))
                    .max_by(|&i, &j| area(i).total_cmp(&area(j)));
                let Some(i) = open else { break };
                (kids[i], kids[n]) = kids_of(kids[i]);
                n += 1;
            }
            for (j, &k) in kids[..n].iter().enumerate() {
                if is_leaf(k) {
                    (nodes[d].child[j], nodes[d].count[j]) = emit(k, &mut slots);
                } else {
                    nodes[d].child[j] = nodes.len() as u32;
                    todo.push((k, nodes.len()));
                    nodes.push(Node::EMPTY);
                }
            }
        }
        Self::new(Nodes::Wide(nodes), slots)
    }

    /// Copies obvhs's eight-wide tree (topology only; boxes come from the refit), keeping
    /// its child order.
    fn from_cwbvh(src: &CwBvh) -> Self {
        let slots = src.primitive_indices.clone();
        let mut nodes = crate::hugepage::vec_with_capacity(src.nodes.len());
        nodes.push(Node::<8>::EMPTY);
        let mut todo = vec![(0usize, 0usize)];
        while let Some((s, d)) = todo.pop() {
            let sn = &src.nodes[s];
            for k in 0..8 {
                if sn.is_child_empty(k) {
                    continue;
                }
                if sn.is_leaf(k) {
                    let (start, count) = sn.child_primitives(k);
                    nodes[d].child[k] = start;
                    nodes[d].count[k] = count;
                } else {
                    nodes[d].child[k] = nodes.len() as u32;
                    todo.push((sn.child_node_index(k) as usize, nodes.len()));
                    nodes.push(Node::EMPTY);
                }
            }
        }
        Self::new(Nodes::Wide(nodes), slots)
    }

    /// Recomputes every box from the primitives' new boxes (`boxes[i]` for primitive `i`,
    /// the same count as at build time) without changing the tree: for animation.
    pub fn refit(&mut self, boxes: &[Aabb]) -> Result<(), RefitError> {
        if boxes.len() != self.slots.len() {
            return Err(RefitError {
                expected: self.slots.len(),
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
        self.slots.len()
    }

    /// True for a tree over no primitives.
    #[inline]
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }

    /// Number of nodes.
    #[must_use]
    pub fn node_count(&self) -> usize {
        match &self.nodes {
            Nodes::Empty => 0,
            Nodes::Bvh2(n) => n.len(),
            Nodes::Wide(n) => n.len(),
            Nodes::WideQ(n) => n.len(),
        }
    }

    /// The tree's surface area cost: the expected work for a ray that crosses the root's
    /// box, each node's visit costing `node_cost` and each primitive test `prim_cost`,
    /// with a box crossed in proportion to its surface area (MacDonald and Booth 1990).
    /// Lower is a better tree for the same primitives; 0 for an empty tree.
    #[must_use]
    pub fn sah_cost(&self, node_cost: f32, prim_cost: f32) -> f32 {
        fn of<const W: usize>(nodes: &[impl WideNode<W>], (node, prim): (f32, f32)) -> f64 {
            let area = |b: Aabb| {
                let d = (b.max - b.min).as_dvec3();
                d.x * (d.y + d.z) + d.y * d.z
            };
            // Every non-empty child: its box, and its cost once its box is crossed.
            let children = |i: usize| {
                let n = &nodes[i];
                (0..W).filter(|&k| n.child(k) != EMPTY_CHILD).map(|k| {
                    let count = n.count(k);
                    let cost = if count > 0 { prim * count as f32 } else { node };
                    (n.child_box(k), f64::from(cost))
                })
            };
            let root = children(0).fold(Aabb::EMPTY, |b, (c, _)| b.union(c));
            let root = area(root).max(f64::MIN_POSITIVE);
            let below: f64 = (0..nodes.len())
                .flat_map(children)
                .map(|(b, cost)| area(b) / root * cost)
                .sum();
            f64::from(node) + below
        }
        let costs = (node_cost, prim_cost);
        let cost = match &self.nodes {
            Nodes::Empty => 0.0,
            Nodes::Bvh2(n) => of(n, costs),
            Nodes::Wide(n) => of(n, costs),
            Nodes::WideQ(n) => of(n, costs),
        };
        cost as f32
    }

    /// Bytes of node and index storage.
    #[must_use]
    pub fn memory_bytes(&self) -> usize {
        let nodes = match &self.nodes {
            Nodes::Empty => 0,
            Nodes::Bvh2(n) => std::mem::size_of_val(n.as_slice()),
            Nodes::Wide(n) => std::mem::size_of_val(n.as_slice()),
            Nodes::WideQ(n) => std::mem::size_of_val(n.as_slice()),
        };
        nodes + std::mem::size_of_val(self.slots.as_slice())
    }

    /// The box of everything in the tree.
    #[must_use]
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// Leaf slot → primitive index (the order primitives are packed in by specialised trees).
    #[inline]
    #[must_use]
    pub fn slots(&self) -> &[u32] {
        &self.slots
    }

    /// Every leaf as `(first_slot, count)`, in no particular order.
    pub(crate) fn leaves(&self) -> Vec<(u32, u32)> {
        fn of<const W: usize>(nodes: &[impl WideNode<W>]) -> Vec<(u32, u32)> {
            let children = nodes
                .iter()
                .flat_map(|n| (0..W).map(|k| (n.child(k), n.count(k))));
            children
                .filter(|&(c, n)| c != EMPTY_CHILD && n > 0)
                .collect()
        }
        match &self.nodes {
            Nodes::Empty => Vec::new(),
            Nodes::Bvh2(n) => of(n),
            Nodes::Wide(n) => of(n),
            Nodes::WideQ(n) => of(n),
        }
    }

    /// Walks the leaves the ray reaches in `range`, handing each to `leaves`. `AVX2` selects the eight-lane slab
    /// kernel: pass true only from functions compiled with AVX2 enabled. `ORDERED` visits the nearest box
    /// first and skips boxes beyond `t_max` (closest hit); without it the walk takes boxes
    /// in storage order (any hit, all hits).
    #[inline(always)]
    pub(crate) fn traverse<const ORDERED: bool, const AVX2: bool>(
        &self,
        ray: &Ray,
        inv_dir: Vec3A,
        range: Interval,
        leaves: &mut impl Leaves,
    ) {
        if !(range.min <= range.max && ray.origin.is_finite() && ray.dir.is_finite()) {
            return;
        }
        let walk = Walk {
            ray: SlabRay::new(ray.origin, inv_dir, range.min),
            range,
        };
        match &self.nodes {
            Nodes::Empty => {}
            Nodes::Bvh2(nodes) => walk.run::<2, ORDERED, AVX2>(nodes, leaves),
            Nodes::Wide(nodes) => walk.run::<8, ORDERED, AVX2>(nodes, leaves),
            Nodes::WideQ(nodes) => walk.run::<8, ORDERED, AVX2>(nodes, leaves),
        }
    }

    /// The closest hit: `test(i, range)` intersects primitive `i` within `range` (which
    /// shrinks as hits are found).
    pub fn closest(
        &self,
        ray: &Ray,
        range: Interval,
        mut test: impl FnMut(u32, Interval) -> Option<Hit>,
    ) -> Option<Hit> {
        let mut best = None;
        self.traverse::<true, false>(
            ray,
            ray.inv_dir(),
            range,
            &mut fn_leaves(|first, count, t_max| {
                for s in first..first + count {
                    if let Some(h) = test(self.slots[s as usize], Interval::new(range.min, *t_max))
                        && h.t <= *t_max
                    {
                        *t_max = h.t;
                        best = Some(h);
                    }
                }
                false
            }),
        );
        best
    }

    /// True when `test(i, range)` holds for some primitive; stops at the first one.
    pub fn any(
        &self,
        ray: &Ray,
        range: Interval,
        mut test: impl FnMut(u32, Interval) -> bool,
    ) -> bool {
        let mut found = false;
        self.traverse::<false, false>(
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
    /// appends primitive `i`'s hits in `range` to `out`.
    pub fn all_hits(
        &self,
        ray: &Ray,
        range: Interval,
        out: &mut Vec<Hit>,
        mut test: impl FnMut(u32, Interval, &mut Vec<Hit>),
    ) {
        let start = out.len();
        self.traverse::<false, false>(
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
    }

    /// Calls `f(i)` for every primitive in a leaf whose box overlaps `query`: a superset of
    /// the primitives whose own boxes overlap (the tree does not store those); test them.
    pub fn query_box(&self, query: &Aabb, mut f: impl FnMut(u32)) {
        let slots = &self.slots;
        let mut visit =
            |first: u32, count: u32| (first..first + count).for_each(|s| f(slots[s as usize]));
        match &self.nodes {
            Nodes::Empty => {}
            Nodes::Bvh2(nodes) => query_nodes(nodes, query, &mut visit),
            Nodes::Wide(nodes) => query_nodes(nodes, query, &mut visit),
            Nodes::WideQ(nodes) => query_nodes(nodes, query, &mut visit),
        }
    }

    /// Calls `f(i)` for every primitive in a leaf whose box contains `p` (a superset, as for
    /// [`Bvh::query_box`]).
    pub fn query_point(&self, p: Vec3A, f: impl FnMut(u32)) {
        self.query_box(&Aabb::new(p, p), f);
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

/// What a walk does with the leaves it reaches.
pub(crate) trait Leaves {
    /// Leaf `(first_slot, count)` is about to be visited.
    #[inline(always)]
    fn prefetch(&self, _first: u32, _count: u32) {}

    /// Visits leaf `(first_slot, count)`; may shrink `t_max` (closest hit) and returns
    /// true to stop the walk (any hit).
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

/// One stack entry: a node index and its entry distance.
type Entry = (u32, f32);

/// The walk's stack: 64 entries in place (enough for any tree of depth 9 or less), more
/// on the heap. Entries are never initialised before they are pushed.
struct Stack {
    items: [MaybeUninit<Entry>; 64],
    len: usize,
    /// Entries pushed while `items` was full: always newer than every entry in it.
    spill: Vec<Entry>,
}

impl Stack {
    #[inline(always)]
    fn new() -> Self {
        Self {
            items: [const { MaybeUninit::uninit() }; 64],
            len: 0,
            spill: Vec::new(),
        }
    }

    #[inline(always)]
    fn push(&mut self, e: Entry) {
        if let Some(slot) = self.items.get_mut(self.len) {
            slot.write(e);
            self.len += 1;
        } else {
            self.spill.push(e);
        }
    }

    #[inline(always)]
    fn pop(&mut self) -> Option<Entry> {
        if !self.spill.is_empty() {
            return self.spill.pop();
        }
        if self.len == 0 {
            return None;
        }
        self.len -= 1;
        // SAFETY: every slot below `len` was written by `push` before `len` passed it.
        Some(unsafe { self.items[self.len].assume_init() })
    }
}

/// A walk's ray and range.
struct Walk {
    ray: SlabRay,
    range: Interval,
}

impl Walk {
    /// The stack walk. `ORDERED` (closest hit): children are visited nearest first and
    /// skipped once they start beyond the shrinking `t_max`. Unordered (any hit, all hits):
    /// `t_max` never shrinks, so the children are neither sorted nor rechecked. Only nodes
    /// go on the stack: leaf children are tested as soon as their box is hit, after every
    /// child hit has been prefetched (so their loads overlap). `AVX2` selects the eight-lane
    /// slab kernel; only functions compiled with AVX2 pass true.
    #[inline(always)]
    fn run<const W: usize, const ORDERED: bool, const AVX2: bool>(
        &self,
        nodes: &[impl WideNode<W>],
        leaves_of: &mut impl Leaves,
    ) {
        let mut t_max = self.range.max;
        let mut stack = Stack::new();
        let mut cur: Entry = (0, self.range.min);
        loop {
            let (index, t_near) = cur;
            // Entered beyond the closest hit so far: nothing in it can be closer.
            if !(ORDERED && t_near > t_max) {
                let node = &nodes[index as usize];
                let (t, mask) = node.intersect::<AVX2>(&self.ray, t_max);
                if ORDERED && mask != 0 && mask & (mask - 1) == 0 {
                    let k = mask.trailing_zeros() as usize;
                    if node.count(k) == 0 {
                        // One inner child hit: visit it next without a push and a pop.
                        cur = (node.child(k), t[k]);
                        continue;
                    }
                }
                // Prefetch every child hit (inner nodes whole) and collect the inner ones,
                // then test the leaves. An unordered walk pushes all but the first inner child
                // at once; an ordered one sorts them first.
                let mut inner = [(0u32, 0f32); W];
                let (mut n_inner, mut leaves, mut next) = (0, 0u32, None);
                let mut bits = mask;
                while bits != 0 {
                    let k = bits.trailing_zeros() as usize;
                    bits &= bits - 1;
                    let (c, n) = (node.child(k), node.count(k));
                    if n > 0 {
                        leaves_of.prefetch(c, n);
                        leaves |= 1 << k;
                    } else {
                        prefetch_all(&nodes[c as usize]);
                        if ORDERED {
                            inner[n_inner] = (c, t[k]);
                            n_inner += 1;
                        } else if next.is_none() {
                            next = Some((c, t[k]));
                        } else {
                            stack.push((c, t[k]));
                        }
                    }
                }
                while leaves != 0 {
                    let k = leaves.trailing_zeros() as usize;
                    leaves &= leaves - 1;
                    if leaves_of.visit(node.child(k), node.count(k), &mut t_max) {
                        return;
                    }
                }
                if ORDERED {
                    // Farthest first; the nearest is visited next without a trip through the
                    // stack.
                    let inner = &mut inner[..n_inner];
                    for i in 1..inner.len() {
                        let e = inner[i];
                        let mut j = i;
                        while j > 0 && inner[j - 1].1 < e.1 {
                            inner[j] = inner[j - 1];
                            j -= 1;
                        }
                        inner[j] = e;
                    }
                    if let Some((&nearest, rest)) = inner.split_last() {
                        for &e in rest {
                            stack.push(e);
                        }
                        next = Some(nearest);
                    }
                }
                if let Some(e) = next {
                    cur = e;
                    continue;
                }
            }
            match stack.pop() {
                Some(e) => cur = e,
                None => return,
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

fn query_nodes<const W: usize>(
    nodes: &[impl WideNode<W>],
    query: &Aabb,
    visit: &mut impl FnMut(u32, u32),
) {
    let mut stack: SmallVec<[u32; 64]> = SmallVec::new();
    stack.push(0);
    while let Some(i) = stack.pop() {
        let node = &nodes[i as usize];
        for k in 0..W {
            let (c, n) = (node.child(k), node.count(k));
            if c != EMPTY_CHILD && node.child_box(k).overlaps(query) {
                if n > 0 {
                    visit(c, n);
                } else {
                    stack.push(c);
                }
            }
        }
    }
}
