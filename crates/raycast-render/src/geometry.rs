//! What the renderer asks of a scene's geometry: the closest hit with the object it belongs
//! to, and an occlusion test for shadow rays (the any-hit query of
//! [`Intersect::intersect_any`]). [`ObjectList`] answers both by testing every object whose
//! bounds the ray crosses (slab test of Williams et al. 2005 with Ize 2013's far-bound
//! widening, from `raycast-core`); an acceleration structure over the same objects can
//! implement [`SceneGeometry`] instead.

use glam::Vec3A;
use raycast_core::{Aabb, Intersect, Interval, Ray, SurfaceHit};

/// Index of an object in scene order (the `object_id` AOV).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ObjectId(pub u32);

/// Ray queries over a whole scene. Implementations must be shareable across render threads.
pub trait SceneGeometry: Send + Sync {
    /// The closest hit with `t` in `range` and the object it lies on. The surface record is
    /// built only for that hit.
    fn closest(&self, ray: &Ray, range: Interval) -> Option<(SurfaceHit, ObjectId)>;

    /// True when anything blocks `ray` within `range` (shadow rays; may stop at the first hit).
    fn occluded(&self, ray: &Ray, range: Interval) -> bool;

    /// A box holding every bounded object, and the number of unbounded ones (planes).
    fn bounds(&self) -> (Aabb, usize);
}

/// A shape the renderer can hold: any [`Intersect`] that can be shared between threads.
pub type DynShape = Box<dyn Intersect + Send + Sync>;

struct Entry {
    shape: DynShape,
    bounds: Aabb,
    /// False for unbounded shapes, which skip the box test.
    finite: bool,
}

/// Objects in a flat list, each culled by its bounding box before its own test.
#[derive(Default)]
pub struct ObjectList {
    entries: Vec<Entry>,
}

impl std::fmt::Debug for ObjectList {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ObjectList")
            .field("len", &self.entries.len())
            .finish()
    }
}

impl ObjectList {
    /// An empty list.
    #[must_use]
    pub const fn new() -> Self {
        Self {
            entries: Vec::new(),
        }
    }

    /// Appends a shape; its id is its position in the list.
    pub fn push(&mut self, shape: DynShape) -> ObjectId {
        let bounds = shape.bounds();
        let id = ObjectId(self.entries.len() as u32);
        self.entries.push(Entry {
            shape,
            bounds,
            finite: bounds.is_finite(),
        });
        id
    }

    /// The number of objects.
    #[inline]
    #[must_use]
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// True when the list holds no object.
    #[inline]
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The shape with id `id`.
    #[must_use]
    pub fn get(&self, id: ObjectId) -> Option<&(dyn Intersect + Send + Sync)> {
        self.entries.get(id.0 as usize).map(|e| &*e.shape)
    }

    /// True when the entry's box may hold a hit within `range` (unbounded shapes always may).
    #[inline]
    fn may_hit(e: &Entry, origin: Vec3A, inv_dir: Vec3A, range: Interval) -> bool {
        !e.finite || e.bounds.intersect_inv(origin, inv_dir, range).is_some()
    }
}

impl SceneGeometry for ObjectList {
    fn closest(&self, ray: &Ray, range: Interval) -> Option<(SurfaceHit, ObjectId)> {
        if !ray.is_valid() {
            return None;
        }
        let (origin, inv) = (ray.origin, ray.inv_dir());
        let mut best = None;
        let mut range = range;
        for (k, e) in self.entries.iter().enumerate() {
            // Test the box against the range shrunk by the hits so far.
            if Self::may_hit(e, origin, inv, range)
                && let Some(hit) = e.shape.intersect(ray, range)
            {
                range = range.with_max(hit.t);
                best = Some((k, hit));
            }
        }
        best.map(|(k, hit)| (self.entries[k].shape.surface(ray, &hit), ObjectId(k as u32)))
    }

    fn occluded(&self, ray: &Ray, range: Interval) -> bool {
        let (origin, inv) = (ray.origin, ray.inv_dir());
        ray.is_valid()
            && self
                .entries
                .iter()
                .any(|e| Self::may_hit(e, origin, inv, range) && e.shape.intersect_any(ray, range))
    }

    fn bounds(&self) -> (Aabb, usize) {
        self.entries.iter().fold((Aabb::EMPTY, 0), |(b, n), e| {
            if e.finite {
                (b.union(e.bounds), n)
            } else {
                (b, n + 1)
            }
        })
    }
}
