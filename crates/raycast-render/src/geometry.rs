//! What the renderer asks of a scene's geometry: the closest hit with the object it belongs
//! to, and an occlusion test for shadow rays (the any-hit query of
//! [`Intersect::intersect_any`]). [`ObjectList`] answers both through `raycast-mesh`'s
//! [`TopLevel`] (a BVH over the objects' boxes, planes tested on every ray); any other
//! structure over the same objects can implement [`SceneGeometry`] instead.

use raycast_core::{Aabb, Intersect, Interval, Ray, SurfaceHit};
use raycast_mesh::TopLevel;
use std::sync::{Arc, OnceLock};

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

/// A shape as the list holds it: shared between the list and its top level.
type Shared = Arc<dyn Intersect + Send + Sync>;

/// Objects added one at a time, each with the id of its position, under a [`TopLevel`]
/// built at the first query after the last [`ObjectList::push`] (so a list filled by `n`
/// pushes builds its tree once, not `n` times).
#[derive(Default)]
pub struct ObjectList {
    shapes: Vec<Shared>,
    /// The running total of the shapes' parts (their top level numbers them).
    parts: u32,
    /// Over `shapes`, in their order; empty after a push until a query builds it.
    top: OnceLock<TopLevel<Shared>>,
}

impl std::fmt::Debug for ObjectList {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ObjectList")
            .field("len", &self.shapes.len())
            .finish()
    }
}

impl ObjectList {
    /// An empty list.
    #[must_use]
    pub const fn new() -> Self {
        Self {
            shapes: Vec::new(),
            parts: 0,
            top: OnceLock::new(),
        }
    }

    /// Appends a shape; its id is its position in the list.
    ///
    /// # Panics
    /// When the shapes' [`parts`](Intersect::parts) add up to more than `u32::MAX`, which a
    /// hit's `part` could not name (no shape of this workspace reports more parts than it
    /// has leaves or instances).
    pub fn push(&mut self, shape: impl Intersect + Send + Sync + 'static) -> ObjectId {
        self.parts = (self.parts.checked_add(shape.parts()))
            .expect("an object list's shapes own at most u32::MAX parts");
        let id = ObjectId(self.shapes.len() as u32);
        self.shapes.push(Arc::new(shape));
        self.top.take();
        id
    }

    /// The number of objects.
    #[inline]
    #[must_use]
    pub fn len(&self) -> usize {
        self.shapes.len()
    }

    /// True when the list holds no object.
    #[inline]
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.shapes.is_empty()
    }

    /// The shape with id `id`.
    #[must_use]
    pub fn get(&self, id: ObjectId) -> Option<&(dyn Intersect + Send + Sync)> {
        self.shapes.get(id.0 as usize).map(|s| &**s)
    }

    /// The top level over the shapes, built on first use.
    #[inline]
    fn top(&self) -> &TopLevel<Shared> {
        self.top.get_or_init(|| {
            TopLevel::new(self.shapes.clone()).expect("`push` keeps the parts within u32")
        })
    }
}

// The shapes are the user's own: an invalid ray (`Ray::is_valid`) is turned away here
// rather than handed to shapes that may not check it.
impl SceneGeometry for ObjectList {
    fn closest(&self, ray: &Ray, range: Interval) -> Option<(SurfaceHit, ObjectId)> {
        if !ray.is_valid() {
            return None;
        }
        let top = self.top();
        let (k, hit) = top.closest(ray, range)?;
        Some((top.items()[k].surface(ray, &hit), ObjectId(k as u32)))
    }

    fn occluded(&self, ray: &Ray, range: Interval) -> bool {
        ray.is_valid() && self.top().any(ray, range)
    }

    fn bounds(&self) -> (Aabb, usize) {
        let top = self.top();
        (top.bounded_bounds(), top.unbounded().len())
    }
}
