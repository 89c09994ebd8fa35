//! The one top level of the workspace: items of any [`Intersect`] type under a [`Bvh`] over
//! their world boxes, the two-level layout of pbrt-v4's aggregates (§7.3, a BVH whose
//! leaves are shapes with structures of their own). Instance sets, the renderer's object
//! list and a compiled scene's geometry are each a [`TopLevel`] of their own item type.
//!
//! Items are numbered by their position. As a composite ([`Hit`]'s rule), item `k` owns
//! the parts [`PartTable::offset`]`(k) ..` of the table over the items' own
//! [`parts`](Intersect::parts), so a hit's `part` says which item it came from and the
//! item's own part within it. An item whose box is not finite (a plane) is unbounded: it
//! stays in the tree with an empty box, which no ray enters, so that the tree's primitive
//! `i` is item `i`, and is tested on every ray from a list of its own. A top level of one
//! bounded item (a scene of one mesh) hands every ray to that item, which culls by its own
//! box: the tree would repeat that test (BENCHMARKS.md, "The scene compiler", has the cost).

use glam::Vec3A;
use raycast_core::{
    Aabb, Crossing, Crossings, CrossingsError, Hit, Intersect, Interval, PartTable, Ray, SurfaceHit,
};

use crate::bvh::{BinAxes, BinnedOptions, BuildConfig, Builder, Bvh, Layout};

/// The items' parts add up to more than `u32::MAX`: a hit's `part` could not name them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("the items of a top level own more than 2^32 - 1 parts in total")]
pub struct TooManyParts;

/// Items under a BVH over their boxes (see the module docs for the numbering).
#[derive(Clone, Debug)]
pub struct TopLevel<T> {
    items: Vec<T>,
    /// Item `k` owns parts `parts.offset(k) .. parts.offset(k + 1)`.
    parts: PartTable,
    /// The items whose box is not finite, in item order (tested on every ray).
    unbounded: Vec<u32>,
    /// Over every item, unbounded ones with an empty box: primitive `i` is item `i`.
    bvh: Bvh,
    /// The union of every item's box (infinite when there is an unbounded item).
    bounds: Aabb,
    config: BuildConfig,
}

impl<T> Default for TopLevel<T> {
    fn default() -> Self {
        Self {
            items: Vec::new(),
            parts: PartTable::default(),
            unbounded: Vec::new(),
            bvh: Bvh::build(&[], &Self::CONFIG),
            bounds: Aabb::EMPTY,
            config: Self::CONFIG,
        }
    }
}

/// The box the tree holds for an item: its own when finite, else an empty one, which no
/// ray enters (the item is on the unbounded list instead).
fn tree_box(b: Aabb) -> Aabb {
    if b.is_finite() { b } else { Aabb::EMPTY }
}

impl<T> TopLevel<T> {
    /// The build [`TopLevel::new`] uses: binned SAH, one item a leaf (an item's own test
    /// is dearer than a box test, so the walk should reach only the items whose boxes the
    /// ray crosses), eight-wide nodes.
    pub const CONFIG: BuildConfig = BuildConfig {
        builder: Builder::BinnedSah(BinnedOptions {
            max_bins: 32,
            axes: BinAxes::All,
            max_leaf_size: 1,
        }),
        layout: Layout::Wide,
        pre_split: false,
    };

    /// The items, in their numbering.
    #[inline]
    #[must_use]
    pub fn items(&self) -> &[T] {
        &self.items
    }

    /// The items back, in their numbering.
    #[must_use]
    pub fn into_items(self) -> Vec<T> {
        self.items
    }

    /// The number of items.
    #[inline]
    #[must_use]
    pub fn len(&self) -> usize {
        self.items.len()
    }

    /// True when there is no item.
    #[inline]
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// The part numbering: item `k` owns parts `parts().offset(k) ..`.
    #[inline]
    #[must_use]
    pub const fn parts_table(&self) -> &PartTable {
        &self.parts
    }

    /// The unbounded items (box not finite), in item order.
    #[inline]
    #[must_use]
    pub fn unbounded(&self) -> &[u32] {
        &self.unbounded
    }

    /// The BVH over the items (primitive `i` is item `i`; unbounded items have an empty
    /// box in it).
    #[inline]
    #[must_use]
    pub const fn bvh(&self) -> &Bvh {
        &self.bvh
    }

    /// The box of the bounded items.
    #[inline]
    #[must_use]
    pub fn bounded_bounds(&self) -> Aabb {
        self.bvh.bounds()
    }
}

impl<T: Intersect> TopLevel<T> {
    /// The top level over `items`, built with [`TopLevel::CONFIG`].
    pub fn new(items: Vec<T>) -> Result<Self, TooManyParts> {
        Self::with_config(items, &Self::CONFIG)
    }

    /// The top level over `items`, its tree built with `config`.
    pub fn with_config(items: Vec<T>, config: &BuildConfig) -> Result<Self, TooManyParts> {
        let boxes: Vec<Aabb> = items.iter().map(Intersect::bounds).collect();
        let tree: Vec<Aabb> = boxes.iter().copied().map(tree_box).collect();
        let mut top = Self {
            items,
            parts: PartTable::default(),
            unbounded: Vec::new(),
            bvh: Bvh::build(&tree, config),
            bounds: Aabb::EMPTY,
            config: *config,
        };
        top.index(&boxes)?;
        Ok(top)
    }

    /// The part table, the unbounded list and the bounds, from the items and their boxes.
    fn index(&mut self, boxes: &[Aabb]) -> Result<(), TooManyParts> {
        self.parts = PartTable::new(self.items.iter().map(Intersect::parts)).ok_or(TooManyParts)?;
        self.unbounded = (boxes.iter().enumerate())
            .filter(|(_, b)| !b.is_finite())
            .map(|(k, _)| k as u32)
            .collect();
        self.bounds = boxes.iter().fold(Aabb::EMPTY, |a, &b| a.union(b));
        Ok(())
    }

    /// Lets `change` move or alter the items in place, then refits the tree to their new
    /// boxes (same topology: cheap, but the tree degrades under large motions, see
    /// [`TopLevel::rebuild`]) and renumbers their parts.
    pub fn modify(&mut self, change: impl FnOnce(&mut [T])) -> Result<(), TooManyParts> {
        change(&mut self.items);
        let boxes: Vec<Aabb> = self.items.iter().map(Intersect::bounds).collect();
        let tree: Vec<Aabb> = boxes.iter().copied().map(tree_box).collect();
        self.bvh
            .refit(&tree)
            .expect("one box per item, as at build time");
        self.index(&boxes)
    }

    /// Rebuilds the tree from the items' current boxes (after large motions, where a refit
    /// degrades).
    pub fn rebuild(&mut self) {
        let tree: Vec<Aabb> = self.items.iter().map(|i| tree_box(i.bounds())).collect();
        self.bvh = Bvh::build(&tree, &self.config);
    }

    /// The closest hit in `range` and the item it lies on: the item's own hit, its `part`
    /// the item's (add [`PartTable::offset`] for the top level's numbering, as
    /// [`Intersect::intersect`] does).
    ///
    /// One item (a scene of one mesh) is handed every ray: every [`Intersect`] misses
    /// outside its bounds, so the tree over its one box would only repeat the item's own
    /// culling, and an unbounded item is tested on every ray anyway. That test is inlined
    /// into the caller and the walk over several items is not, so each of the two keeps
    /// its own small frame (BENCHMARKS.md, "The scene compiler", has the cost of either).
    #[inline(always)]
    pub fn closest(&self, ray: &Ray, range: Interval) -> Option<(usize, Hit)> {
        match self.items.as_slice() {
            [item] => item.intersect(ray, range).map(|h| (0, h)),
            _ => self.closest_of_many(ray, range),
        }
    }

    /// [`TopLevel::closest`] over any number of items: the unbounded ones, then the tree.
    #[inline(never)]
    fn closest_of_many(&self, ray: &Ray, range: Interval) -> Option<(usize, Hit)> {
        if self.unbounded.is_empty() {
            self.closest_in_tree(ray, range)
        } else {
            self.closest_with_unbounded(ray, range)
        }
    }

    /// The closest hit on the items under the tree.
    #[inline(always)]
    fn closest_in_tree(&self, ray: &Ray, range: Interval) -> Option<(usize, Hit)> {
        let mut which = 0;
        let hit = self.bvh.closest(ray, range, |i, r| {
            let h = self.items[i as usize].intersect(ray, r)?;
            which = i as usize;
            Some(h)
        })?;
        Some((which, hit))
    }

    /// The closest hit on the unbounded items, then under the tree. Out of line: inlined,
    /// its dispatch on the items' kind would spill the tree walk's registers in scenes
    /// with no unbounded item too.
    #[inline(never)]
    fn closest_with_unbounded(&self, ray: &Ray, mut range: Interval) -> Option<(usize, Hit)> {
        let mut best = None;
        for &k in &self.unbounded {
            if let Some(h) = self.items[k as usize].intersect(ray, range) {
                range = range.with_max(h.t);
                best = Some((k as usize, h));
            }
        }
        self.closest_in_tree(ray, range).or(best)
    }

    /// True when some item is hit in `range` (stops at the first; one item is handed the
    /// ray, as by [`TopLevel::closest`]).
    #[inline(always)]
    pub fn any(&self, ray: &Ray, range: Interval) -> bool {
        match self.items.as_slice() {
            [item] => item.intersect_any(ray, range),
            _ => self.any_of_many(ray, range),
        }
    }

    /// [`TopLevel::any`] over any number of items: the unbounded ones (out of line, as
    /// for [`TopLevel::closest`]), then the tree.
    #[inline(never)]
    fn any_of_many(&self, ray: &Ray, range: Interval) -> bool {
        (!self.unbounded.is_empty() && self.any_unbounded(ray, range))
            || (self.bvh).any(ray, range, |i, r| {
                self.items[i as usize].intersect_any(ray, r)
            })
    }

    /// True when some unbounded item is hit in `range`.
    #[inline(never)]
    fn any_unbounded(&self, ray: &Ray, range: Interval) -> bool {
        (self.unbounded.iter()).any(|&k| self.items[k as usize].intersect_any(ray, range))
    }
}

impl<T: Intersect> Intersect for TopLevel<T> {
    #[inline]
    fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// The closest hit, its `part` in the top level's numbering.
    #[inline]
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        let (k, h) = self.closest(ray, range)?;
        Some(h.in_part(self.parts.offset(k)))
    }

    /// The record of the item that owns `hit.part`, with the top level's `part`.
    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        // A part no item owns cannot come from `intersect`; hand it to the first item.
        let (k, local) = self.parts.locate(hit).unwrap_or((0, *hit));
        SurfaceHit {
            part: hit.part,
            ..self.items[k].surface(ray, &local)
        }
    }

    #[inline]
    fn intersect_any(&self, ray: &Ray, range: Interval) -> bool {
        self.any(ray, range)
    }

    /// Closed when there is an item and every item is: the solid is the union of the items.
    fn is_closed(&self) -> bool {
        !self.items.is_empty() && self.items.iter().all(Intersect::is_closed)
    }

    /// Inside some item.
    fn contains(&self, p: Vec3A) -> bool {
        let mut inside = (self.unbounded.iter()).any(|&k| self.items[k as usize].contains(p));
        if !inside {
            self.bvh.query_point(p, |i| {
                inside = inside || self.items[i as usize].contains(p);
            });
        }
        inside
    }

    /// The crossings of the union of the items: every item's crossings (their `part` in the
    /// top level's numbering), sorted by `t` then part, kept where the count of items the
    /// ray is inside goes from 0 to 1 or from 1 to 0, so overlapping items merge.
    fn crossings(
        &self,
        ray: &Ray,
        range: Interval,
        out: &mut Crossings,
    ) -> Result<(), CrossingsError> {
        if !ray.is_valid() || range.is_empty() {
            return Ok(());
        }
        let mut all = Crossings::new();
        let mut one = Crossings::new();
        let mut result = Ok(());
        // Items the range starts inside: their lists start by leaving.
        let mut depth: i64 = 0;
        let mut gather = |k: u32, r: Interval| {
            one.clear();
            result = self.items[k as usize].crossings(ray, r, &mut one);
            depth += i64::from(one.first().is_some_and(|c| !c.entering));
            let offset = self.parts.offset(k as usize);
            all.extend(one.iter().map(|c| Crossing {
                hit: c.hit.in_part(offset),
                entering: c.entering,
            }));
            result.is_err()
        };
        let stopped = self.unbounded.iter().any(|&k| gather(k, range));
        if !stopped {
            self.bvh.any(ray, range, &mut gather);
        }
        result?;
        all.sort_by(|a, b| {
            a.hit
                .t
                .total_cmp(&b.hit.t)
                .then(a.hit.part.cmp(&b.hit.part))
        });
        for c in &all {
            let before = depth > 0;
            depth += if c.entering { 1 } else { -1 };
            if (depth > 0) != before {
                out.push(*c);
            }
        }
        CrossingsError::check(out.len())
    }

    #[inline]
    fn parts(&self) -> u32 {
        self.parts.total()
    }
}
