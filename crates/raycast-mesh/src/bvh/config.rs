//! Build configuration: the layout, the builder and its options, the named presets.

use obvhs::ploc::PlocSearchDistance;
/// How the tree is stored for traversal.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Layout {
    /// Binary tree, leaves of up to the builder's `max_leaf_size` primitives.
    Bvh2,
    /// Eight-wide tree (see [`WideConversion`] for how PLOC's is made) with exact f32 child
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

/// Which algorithm builds the tree, with the options only that algorithm reads.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Builder {
    /// obvhs's PLOC with reinsertion, then a collapse or wide conversion.
    Ploc(PlocOptions),
    /// Our binned SAH builder, writing binary or eight-wide nodes directly (Wald 2007,
    /// as Embree builds at its default quality): the `binned` preset (the default).
    BinnedSah(BinnedOptions),
}

impl Default for Builder {
    fn default() -> Self {
        Self::BinnedSah(BinnedOptions::default())
    }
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

/// The binned SAH builder's options.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct BinnedOptions {
    /// Most bins per axis (2 to 32; small ranges use fewer).
    pub max_bins: u32,
    /// Which axes are binned.
    pub axes: BinAxes,
    /// Largest leaf (binary layout up to 255, wide up to 8).
    pub max_leaf_size: u32,
}

impl Default for BinnedOptions {
    /// The `binned` preset: 32 bins on every axis, leaves of up to 8. Children split down
    /// to one leaf group (4 primitives) while their node has room, and stay leaves of up to
    /// 8 when it is full.
    fn default() -> Self {
        Self {
            max_bins: 32,
            axes: BinAxes::All,
            max_leaf_size: 8,
        }
    }
}

/// obvhs's PLOC builder's options (its `BvhBuildParams`, without spatial pre-splits so
/// that every primitive sits in exactly one leaf and refits stay exact).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlocOptions {
    /// Neighbour search radius: 1, 2, 6, 14, 24 or 32 (others round up to the next).
    pub search_distance: u32,
    /// Below this tree depth PLOC searches with radius 1.
    pub search_depth_threshold: usize,
    /// Fraction of nodes considered for reinsertion (0 disables it).
    pub reinsertion_ratio: f32,
    /// Second reinsertion pass after the leaf collapse (binary layout), relative to the first.
    pub post_collapse_reinsertion: f32,
    /// Largest leaf (binary layout up to 255; wide: 3 with the optimal conversion, 4 with
    /// the greedy one).
    pub max_leaf_size: u32,
    /// Traversal cost relative to a primitive test in the leaf collapse (higher: bigger leaves).
    pub collapse_traversal_cost: f32,
    /// How the wide layout is made from the binary tree.
    pub wide: WideConversion,
}

/// Build parameters: the builder with its options and the storage layout, with named
/// presets: `binned`, `binned_fast` and `high_quality` (our binned SAH builder) and, from
/// `fastest` to `very_slow`, obvhs's PLOC presets.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BuildConfig {
    /// The algorithm and its options.
    pub builder: Builder,
    /// Storage for traversal.
    pub layout: Layout,
    /// Pre-split large triangles before the build (triangle meshes only: a tree built by
    /// [`super::Bvh::build`] over boxes ignores it). Each triangle whose box is large
    /// against the mesh's average gets several tight boxes, cut by obvhs's
    /// `splits::split_aabbs_preset` (Embree's triangle splitter, `kernels/builders/splitter.h`;
    /// pre-splitting as in Ernst and Greiner 2007, "Early Split Clipping for Bounding Volume
    /// Hierarchies"), padded outward by the clip's rounding bound and
    /// kept inside the triangle's own box, so a triangle can sit in several leaves. Every
    /// query reports such a triangle once. A pre-split tree refuses [`super::Bvh::refit`]
    /// ([`super::RefitError::PreSplit`]), since its boxes come from the triangles, not from
    /// their boxes; `Mesh::refit` of such a mesh recomputes the splits (a build).
    pub pre_split: bool,
}

/// How PLOC's binary tree becomes the eight-wide one.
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
    pub const NAMES: [&'static str; 9] = [
        "binned",
        "binned_fast",
        "high_quality",
        "fastest",
        "very_fast",
        "fast",
        "medium",
        "slow",
        "very_slow",
    ];

    /// Binned SAH with up to 32 bins ([`BinnedOptions::default`]), wide layout.
    #[must_use]
    pub const fn binned() -> Self {
        Self {
            builder: Builder::BinnedSah(BinnedOptions {
                max_bins: 32,
                axes: BinAxes::All,
                max_leaf_size: 8,
            }),
            layout: Layout::Wide,
            pre_split: false,
        }
    }

    /// [`BuildConfig::binned`] over pre-split triangles ([`BuildConfig::pre_split`]).
    #[must_use]
    pub const fn high_quality() -> Self {
        Self {
            pre_split: true,
            ..Self::binned()
        }
    }

    /// [`BuildConfig::binned`] binning only the longest axis at each split.
    #[must_use]
    pub const fn binned_fast() -> Self {
        Self {
            builder: Builder::BinnedSah(BinnedOptions {
                max_bins: 32,
                axes: BinAxes::Longest,
                max_leaf_size: 8,
            }),
            layout: Layout::Wide,
            pre_split: false,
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
            builder: Builder::Ploc(PlocOptions {
                search_distance: search,
                search_depth_threshold: depth,
                reinsertion_ratio: reinsert,
                post_collapse_reinsertion: post,
                max_leaf_size: leaf,
                collapse_traversal_cost: cost,
                wide: WideConversion::Greedy,
            }),
            layout: Layout::Wide,
            pre_split: false,
        }
    }

    /// The preset with that name (see [`BuildConfig::NAMES`]).
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Some(match name {
            "binned" => Self::binned(),
            "binned_fast" => Self::binned_fast(),
            "high_quality" => Self::high_quality(),
            "fastest" => Self::fastest(),
            "very_fast" => Self::very_fast(),
            "fast" => Self::fast(),
            "medium" => Self::medium(),
            "slow" => Self::slow(),
            "very_slow" => Self::very_slow(),
            _ => return None,
        })
    }

    /// The same parameters with another wide conversion (PLOC only: the binned builder
    /// writes wide nodes directly and is returned unchanged).
    #[must_use]
    pub const fn with_wide(self, wide: WideConversion) -> Self {
        match self.builder {
            Builder::Ploc(o) => Self {
                builder: Builder::Ploc(PlocOptions { wide, ..o }),
                ..self
            },
            Builder::BinnedSah(_) => self,
        }
    }

    /// The wide conversion, for PLOC builds (`None` for the binned builder).
    #[must_use]
    pub const fn wide(&self) -> Option<WideConversion> {
        match self.builder {
            Builder::Ploc(o) => Some(o.wide),
            Builder::BinnedSah(_) => None,
        }
    }

    /// The same parameters with another layout.
    #[must_use]
    pub const fn with_layout(self, layout: Layout) -> Self {
        Self { layout, ..self }
    }
}

impl BuildConfig {
    /// The preset of an [`raycast_core::Accuracy`] preset. A BVH never changes which hit a
    /// ray finds (every layout's boxes are conservative), so the knob only trades build
    /// time against trace time: `Fast` is [`BuildConfig::binned_fast`], `Robust` and
    /// `Exact` are [`BuildConfig::binned`] (the default).
    #[must_use]
    pub const fn from_accuracy(accuracy: raycast_core::Accuracy) -> Self {
        match accuracy {
            raycast_core::Accuracy::Fast => Self::binned_fast(),
            raycast_core::Accuracy::Robust | raycast_core::Accuracy::Exact => Self::binned(),
        }
    }
}

impl Default for BuildConfig {
    /// [`BuildConfig::binned`]: the fastest build, and its trees traverse fastest too,
    /// except on meshes of long thin triangles, where [`BuildConfig::high_quality`]'s
    /// traverse 27–29 % cheaper for a build a third dearer; on uniform triangles that
    /// preset splits none and builds the same tree 5–10 % slower (BENCHMARKS.md).
    fn default() -> Self {
        Self::binned()
    }
}

impl PlocOptions {
    pub(super) fn ploc_distance(&self) -> PlocSearchDistance {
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
