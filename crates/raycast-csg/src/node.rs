//! The CSG node: operator, children, part table and bounds, and its `Intersect` impl.

use crate::merge::{Tolerance, merge_until, starts_inside};
use raycast_core::glam::Vec3A;
use raycast_core::{
    Aabb, Crossing, Crossings, CrossingsError, Hit, Intersect, Interval, PartTable, Ray,
    SurfaceHit, gamma,
};
use std::fmt;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

/// A Boolean operator on solids.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Op {
    /// Inside any operand.
    Union,
    /// Inside every operand.
    Intersection,
    /// Inside the first operand and no other.
    Difference,
}

impl Op {
    /// The operator on two inside states (for [`Op::Difference`]: `a` and not `b`).
    #[inline]
    #[must_use]
    pub const fn apply(self, a: bool, b: bool) -> bool {
        match self {
            Self::Union => a || b,
            Self::Intersection => a && b,
            Self::Difference => a && !b,
        }
    }

    /// The operator's name as scene files write it.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Union => "union",
            Self::Intersection => "intersection",
            Self::Difference => "difference",
        }
    }

    /// Every operator, in the order scene-file messages list them.
    pub const ALL: [Self; 3] = [Self::Union, Self::Intersection, Self::Difference];

    /// The operator [`Op::name`] calls `name`.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|op| op.name() == name)
    }
}

impl fmt::Display for Op {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Why a CSG node could not be built.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum CsgError {
    /// An operand is not a closed solid ([`Intersect::is_closed`] is false): it has no
    /// inside to combine.
    #[error("operand {index} of the {op} is not a closed solid")]
    OpenOperand {
        /// The operator.
        op: Op,
        /// The operand's position (0 = left).
        index: usize,
    },
    /// No operands.
    #[error("a {op} needs at least one operand")]
    NoOperands {
        /// The operator.
        op: Op,
    },
    /// The operands' parts do not fit the `u32` numbering of [`raycast_core::Hit::part`].
    #[error("the {op} has more than 2³² parts")]
    TooManyParts {
        /// The operator.
        op: Op,
    },
}

/// A shared count of the queries a CSG tree could not answer (see
/// [`Csg::incomplete_rays`]): take it with [`Csg::incomplete_counter`] before the tree is
/// handed to a renderer, and read it after the frame.
#[derive(Clone, Debug, Default)]
pub struct IncompleteRays(Arc<AtomicU64>);

impl IncompleteRays {
    /// The queries counted so far.
    #[must_use]
    pub fn get(&self) -> u64 {
        self.0.load(Ordering::Relaxed)
    }

    fn add(&self) {
        self.0.fetch_add(1, Ordering::Relaxed);
    }
}

/// A child and its bounds padded for the ray's lower limit (see [`Csg::collect`]).
struct Child<S> {
    shape: S,
    padded: Aabb,
    /// How the child's crossings start along a ray (see [`Csg::collect`]).
    start: Start,
}

/// Where a child's crossing list starts along a ray.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Start {
    /// Where the ray enters the child's own padded box (its slab test also prunes it).
    OwnBox,
    /// The box is the node's own (a difference's first child, a lone child): the node's
    /// slab test answers for it.
    NodeBox,
    /// The box holds the node's: within the node's span its slab test can prune nothing,
    /// so the list starts at −∞ (a bounded solid is outside there; a shape clips an
    /// unbounded range to its own bounds, so this costs it nothing).
    Line,
}

/// A CSG node: `op` over its children, itself a closed [`Intersect`] solid (see the crate
/// docs for the algorithm and the coincident-face rule).
///
/// [`Op::Difference`] is the first child minus every other one. Parts: child `k` owns the
/// part range of [`PartTable`], so a tree whose leaves are plain shapes numbers its leaves
/// depth-first from 0, and `Hit::part` names the leaf that made a hit.
pub struct Csg<S> {
    op: Op,
    children: Vec<Child<S>>,
    parts: PartTable,
    bounds: Aabb,
    padded: Aabb,
    incomplete: IncompleteRays,
}

impl<S> fmt::Debug for Csg<S> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Csg")
            .field("op", &self.op)
            .field("children", &self.children.len())
            .field("parts", &self.parts.total())
            .field("bounds", &self.bounds)
            .finish_non_exhaustive()
    }
}

/// `b` grown by `γ(8)` of its magnitude on every side, so the slab test's rounding of the
/// near bound (not widened by [`Aabb::intersect_ray`]) cannot cut off a crossing on a face.
fn pad(b: Aabb) -> Aabb {
    if b.is_empty() || !b.is_finite() {
        return b;
    }
    let m = b.min.abs().max(b.max.abs()) * gamma(8) + Vec3A::splat(f32::MIN_POSITIVE);
    b.expand(m)
}

impl<S: Intersect> Csg<S> {
    /// `op` over `children` (in order: for a difference, the first is the one cut).
    ///
    /// # Errors
    /// [`CsgError::OpenOperand`] for a child that is not a closed solid,
    /// [`CsgError::NoOperands`] for none, [`CsgError::TooManyParts`] when the parts overflow.
    pub fn new(op: Op, children: impl IntoIterator<Item = S>) -> Result<Self, CsgError> {
        let children: Vec<S> = children.into_iter().collect();
        if children.is_empty() {
            return Err(CsgError::NoOperands { op });
        }
        if let Some(index) = children.iter().position(|c| !c.is_closed()) {
            return Err(CsgError::OpenOperand { op, index });
        }
        let parts = PartTable::new(children.iter().map(Intersect::parts))
            .ok_or(CsgError::TooManyParts { op })?;
        let boxes = children.iter().map(Intersect::bounds);
        let bounds = match op {
            Op::Union => boxes.fold(Aabb::EMPTY, Aabb::union),
            Op::Intersection => boxes.fold(Aabb::INFINITE, Aabb::intersection),
            Op::Difference => children[0].bounds(),
        };
        let bounds = if bounds.is_empty() {
            Aabb::EMPTY
        } else {
            bounds
        };
        let padded = pad(bounds);
        Ok(Self {
            op,
            children: children
                .into_iter()
                .map(|shape| {
                    let own = pad(shape.bounds());
                    let start = if own == padded {
                        Start::NodeBox
                    } else if own.is_finite() && own.union(padded) == own {
                        Start::Line
                    } else {
                        Start::OwnBox
                    };
                    Child {
                        padded: own,
                        start,
                        shape,
                    }
                })
                .collect(),
            parts,
            padded,
            bounds,
            incomplete: IncompleteRays::default(),
        })
    }

    /// `a ∪ b`.
    ///
    /// # Errors
    /// As [`Csg::new`].
    pub fn union(a: S, b: S) -> Result<Self, CsgError> {
        Self::new(Op::Union, [a, b])
    }

    /// `a ∩ b`.
    ///
    /// # Errors
    /// As [`Csg::new`].
    pub fn intersection(a: S, b: S) -> Result<Self, CsgError> {
        Self::new(Op::Intersection, [a, b])
    }

    /// `a − b`.
    ///
    /// # Errors
    /// As [`Csg::new`].
    pub fn difference(a: S, b: S) -> Result<Self, CsgError> {
        Self::new(Op::Difference, [a, b])
    }

    /// The union of every child.
    ///
    /// # Errors
    /// As [`Csg::new`].
    pub fn union_all(children: impl IntoIterator<Item = S>) -> Result<Self, CsgError> {
        Self::new(Op::Union, children)
    }

    /// The intersection of every child.
    ///
    /// # Errors
    /// As [`Csg::new`].
    pub fn intersection_all(children: impl IntoIterator<Item = S>) -> Result<Self, CsgError> {
        Self::new(Op::Intersection, children)
    }

    /// The operator.
    #[inline]
    #[must_use]
    pub fn op(&self) -> Op {
        self.op
    }

    /// The children, in order.
    pub fn children(&self) -> impl ExactSizeIterator<Item = &S> {
        self.children.iter().map(|c| &c.shape)
    }

    /// How many closest-hit or any-hit queries on this node could not be answered because a
    /// crossing list was longer than [`raycast_core::MAX_CROSSINGS`] (they reported a miss).
    /// `Intersect::intersect` has no error channel; a renderer reads this after a frame to
    /// tell the user. [`Intersect::crossings`] returns the error itself.
    #[must_use]
    pub fn incomplete_rays(&self) -> u64 {
        self.incomplete.get()
    }

    /// A handle on [`Csg::incomplete_rays`] that outlives the borrow of the tree (the
    /// count a renderer's caller reads after the frame). Only the root's count matters:
    /// a node below it passes the error up instead of counting it.
    #[must_use]
    pub fn incomplete_counter(&self) -> IncompleteRays {
        self.incomplete.clone()
    }

    /// The crossings of the result along the whole line of `ray` inside the children's
    /// bounds, up to `max` and the tolerance beyond, into one of `scratch`'s buffers;
    /// returns which (read it with [`Scratch::result`]) and whether the result is inside
    /// before the first of them (only for unbounded children).
    ///
    /// `node` is the node's own padded box along the line up to `hi` (from
    /// [`Csg::line_span`]), reused for the children whose box it is. A closest-hit query
    /// passes `stop = range.min`: the last merge ends at the first crossing from there on,
    /// the one the query reports; the list is complete (`stop = +∞`) for `crossings`.
    fn collect(
        &self,
        ray: &Ray,
        (node, hi): (Interval, f32),
        tol: Tolerance,
        stop: f32,
        scratch: &mut Scratch,
    ) -> Result<bool, CrossingsError> {
        let last = self.children.len() - 1;
        let Scratch { acc, list, result } = scratch;
        let mut acc_in = false;
        *result = 0;
        for (k, child) in self.children.iter().enumerate() {
            // The first child's crossings go straight into the result; the others' into
            // `list`, merged into the other result buffer (no copies of whole buffers).
            let out = if k == 0 { &mut acc[0] } else { &mut *list };
            out.clear();
            // The child's crossings from where the ray enters its box: before that the ray
            // is outside the child, so a list that starts by leaving is the one sign of an
            // unbounded child.
            let span = match child.start {
                Start::NodeBox => Some(node),
                Start::Line => Some(Interval::new(f32::NEG_INFINITY, hi)),
                Start::OwnBox => child
                    .padded
                    .intersect_ray(ray, Interval::new(f32::NEG_INFINITY, hi)),
            };
            if let Some(span) = span {
                let lo = span.min - tol.slack(span.min);
                child.shape.crossings(ray, Interval::new(lo, hi), out)?;
                let offset = self.parts.offset(k);
                if offset != 0 {
                    for c in out.iter_mut() {
                        c.hit = c.hit.in_part(offset);
                    }
                }
            }
            let list_in = starts_inside(out);
            if k == 0 {
                acc_in = list_in;
            } else if !list.is_empty() || list_in || self.op == Op::Intersection {
                let [a, b] = acc;
                let (from, to) = if *result == 0 { (&*a, b) } else { (&*b, a) };
                to.clear();
                let until = if k == last { stop } else { f32::INFINITY };
                acc_in = merge_until(self.op, (from, acc_in), (list, list_in), tol, to, until);
                *result ^= 1;
            }
            // An empty intersection or difference stays empty.
            if acc[*result].is_empty() && !acc_in && self.op != Op::Union {
                return Ok(false);
            }
        }
        Ok(acc_in)
    }

    /// Where the line of `ray` is inside the node's padded box, up to the end of `range`
    /// and the coincidence tolerance beyond it (so a group of coincident crossings that
    /// straddles `range.max` is complete and the answer does not depend on where the range
    /// was cut), with that end; `None` when the box and `range` do not meet.
    fn line_span(&self, ray: &Ray, range: Interval, tol: Tolerance) -> Option<(Interval, f32)> {
        if !ray.is_valid() || range.is_empty() {
            return None;
        }
        let hi = range.max + tol.slack(range.max);
        let span = self
            .padded
            .intersect_ray(ray, Interval::new(f32::NEG_INFINITY, hi))?;
        (span.max >= range.min).then_some((span, hi))
    }

    /// The first crossing of the result in `range`.
    fn first(&self, ray: &Ray, range: Interval) -> Option<Crossing> {
        let tol = Tolerance::for_ray(ray);
        let line = self.line_span(ray, range, tol)?;
        let mut scratch = Scratch::default();
        match self.collect(ray, line, tol, range.min, &mut scratch) {
            Ok(_) => scratch
                .result()
                .iter()
                .find(|c| range.contains(c.hit.t))
                .copied(),
            Err(_) => {
                self.incomplete.add();
                None
            }
        }
    }
}

impl<S: Intersect> Csg<S> {
    /// Whether a child other than `skip` crosses `ray` within the coincidence tolerance of
    /// `t` (a list it cannot complete counts as crossing: the wider bound is the safe one).
    fn coincides(&self, ray: &Ray, t: f32, tol: Tolerance, skip: usize) -> bool {
        let slack = tol.slack(t);
        let near = Interval::new(t - slack, t + slack);
        let mut list = Crossings::new();
        self.children.iter().enumerate().any(|(j, c)| {
            j != skip
                && c.padded.intersect_ray(ray, near).is_some()
                && (c.shape.crossings(ray, near, &mut list).is_err() || !list.is_empty())
        })
    }
}

/// The crossing buffers of one query: the running result in one of `acc` (which:
/// `result`), each child's list in `list`. Inline up to eight crossings each, so a query
/// allocates nothing unless a list is longer.
#[derive(Default)]
struct Scratch {
    acc: [Crossings; 2],
    list: Crossings,
    result: usize,
}

impl Scratch {
    /// The result of the last [`Csg::collect`].
    fn result(&self) -> &[Crossing] {
        &self.acc[self.result]
    }
}

impl<S: Intersect> Intersect for Csg<S> {
    #[inline]
    fn bounds(&self) -> Aabb {
        self.bounds
    }

    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        self.first(ray, range).map(|c| c.hit)
    }

    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        // A part no child owns cannot come from `intersect`; hand it to the first child.
        let (k, local) = self.parts.locate(hit).unwrap_or((0, *hit));
        let mut s = self.children[k].shape.surface(ray, &local);
        if self.op == Op::Difference && k > 0 {
            s.normal = -s.normal;
            s.shading_normal = -s.shading_normal;
        }
        // A CSG result's primitives are its leaves: `prim` is the leaf's part (depth-first).
        s.part = hit.part;
        s.prim = hit.part;
        // Where another child crosses the ray within the coincidence tolerance, the hit was
        // decided for a group of crossings (the crate docs' rule) and the result's true
        // boundary may be that child's point: the bound covers the tolerance. Elsewhere the
        // hit is the leaf's own point, within the leaf's own bound.
        let tol = Tolerance::for_ray(ray);
        if self.coincides(ray, hit.t, tol, k) {
            s.p_error += Vec3A::splat(tol.slack(hit.t) * ray.dir.abs().max_element());
        }
        s
    }

    #[inline]
    fn is_closed(&self) -> bool {
        true
    }

    fn contains(&self, p: Vec3A) -> bool {
        if !self.padded.contains(p) {
            return false;
        }
        let mut inside = self.children.iter().map(|c| c.shape.contains(p));
        match self.op {
            Op::Union => inside.any(|i| i),
            Op::Intersection => inside.all(|i| i),
            Op::Difference => inside.next().unwrap_or(false) && !inside.any(|i| i),
        }
    }

    fn crossings(
        &self,
        ray: &Ray,
        range: Interval,
        out: &mut Crossings,
    ) -> Result<(), CrossingsError> {
        let tol = Tolerance::for_ray(ray);
        let Some(line) = self.line_span(ray, range, tol) else {
            return Ok(());
        };
        let mut scratch = Scratch::default();
        self.collect(ray, line, tol, f32::INFINITY, &mut scratch)?;
        out.extend(
            scratch
                .result()
                .iter()
                .filter(|c| range.contains(c.hit.t))
                .copied(),
        );
        CrossingsError::check(out.len())
    }

    #[inline]
    fn parts(&self) -> u32 {
        self.parts.total()
    }
}

#[cfg(test)]
mod tests {
    use super::Op;

    #[test]
    fn operators_are_found_by_their_names() {
        for op in Op::ALL {
            assert_eq!(Op::from_name(op.name()), Some(op));
        }
        assert_eq!(Op::from_name("xor"), None);
        assert_eq!(Op::from_name("Union"), None);
    }
}
