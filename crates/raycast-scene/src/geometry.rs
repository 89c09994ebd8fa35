//! The compiled world geometry: every object of a scene stored by kind ([`Object`]: analytic
//! shapes as [`Analytic`] values, meshes as their shared BVH, composites boxed), with a
//! top-level BVH over the bounded objects (`raycast-mesh`'s [`Bvh`], binned SAH) and the
//! unbounded ones (planes) kept aside and tested on every ray. This is the two-level layout
//! of pbrt-v4's aggregates (a BVH over objects whose leaves are objects with structures of
//! their own); the renderer sees it only as a
//! [`SceneGeometry`].

use raycast_core::Solid;
use raycast_core::{Aabb, Hit, Intersect, Interval, NO_PRIM, Ray, SurfaceHit};
use raycast_core::{Transform, Transformed};
use raycast_mesh::{BinAxes, BinnedOptions, BuildConfig, Builder, Bvh, InstanceSet, Layout, Mesh};
use raycast_render::{ObjectId, SceneGeometry};
use raycast_shapes::{Analytic, Quad, Sphere};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// What one part of a compiled scene costs (`raycast info`).
#[derive(Clone, Debug, PartialEq)]
pub struct Component {
    /// What it is: `top level`, `mesh file PATH`, `fluid object[3]`, …
    pub name: String,
    /// Its sizes: triangles, nodes, SAH cost, blocks, …
    pub detail: String,
    /// Bytes it holds (acceleration structures and the data they need).
    pub bytes: usize,
    /// How long reading and building it took.
    pub build: Duration,
}

impl std::fmt::Display for Component {
    /// `name: detail, N KiB, built in T ms`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}: {}, {:.1} KiB, built in {:.2} ms",
            self.name,
            self.detail,
            self.bytes as f64 / 1024.0,
            self.build.as_secs_f64() * 1e3
        )
    }
}

/// One compiled object. Spheres and meshes are stored by value or shared handle, so the
/// common case of a large scene (many spheres, or instances of one file) stays small: 56
/// bytes an object, against 368 for a transformed [`Analytic`]. Other analytic shapes and
/// transformed objects are boxed once at compile time; CSG trees and fluids, which have
/// structures of their own, are trait objects.
pub enum Object {
    /// A sphere in world space.
    Sphere(Sphere),
    /// A quad in world space (walls and area lights: its test is inlined into the object
    /// dispatch rather than reached through [`Analytic`]'s).
    Quad(Box<Quad>),
    /// Another analytic shape in world space.
    Shape(Box<Analytic>),
    /// An analytic shape placed by a transform.
    PlacedShape(Box<Transformed<Analytic>>),
    /// A mesh as its file gives it (shared by every object that names the file).
    Mesh(Arc<Mesh>),
    /// A mesh placed by a transform.
    PlacedMesh(Box<Transformed<Arc<Mesh>>>),
    /// A file's meshes under their placements (a two-level BVH of its own).
    Instances(Arc<InstanceSet>),
    /// A file's meshes under their placements, placed by a transform.
    PlacedInstances(Box<Transformed<Arc<InstanceSet>>>),
    /// Anything else that intersects (CSG trees, fluids).
    Other(Solid),
}

impl std::fmt::Debug for Object {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.storage())
    }
}

macro_rules! dispatch {
    ($self:expr, $s:ident => $e:expr) => {
        match $self {
            Object::Sphere($s) => $e,
            Object::Quad($s) => $e,
            Object::Shape($s) => $e,
            Object::PlacedShape($s) => $e,
            Object::Mesh($s) => $e,
            Object::PlacedMesh($s) => $e,
            Object::Instances($s) => $e,
            Object::PlacedInstances($s) => $e,
            Object::Other($s) => $e,
        }
    };
}

impl Object {
    /// `shape` placed by `transform` (none: as it is).
    #[must_use]
    pub fn shape(shape: impl Into<Analytic>, transform: Option<Transform>) -> Self {
        match (shape.into(), transform) {
            (s, Some(t)) => Self::PlacedShape(Box::new(s.transformed(t))),
            (Analytic::Sphere(s), None) => Self::Sphere(s),
            (Analytic::Quad(q), None) => Self::Quad(Box::new(q)),
            (s, None) => Self::Shape(Box::new(s)),
        }
    }

    /// `mesh` placed by `transform` (none: as it is).
    #[must_use]
    pub fn mesh(mesh: Arc<Mesh>, transform: Option<Transform>) -> Self {
        match transform {
            Some(t) => Self::PlacedMesh(Box::new(mesh.transformed(t))),
            None => Self::Mesh(mesh),
        }
    }

    /// `set` placed by `transform` (none: as it is).
    #[must_use]
    pub fn instances(set: Arc<InstanceSet>, transform: Option<Transform>) -> Self {
        match transform {
            Some(t) => Self::PlacedInstances(Box::new(set.transformed(t))),
            None => Self::Instances(set),
        }
    }

    /// How the object is stored, for `raycast info`.
    #[must_use]
    pub const fn storage(&self) -> &'static str {
        match self {
            Self::Sphere(_) => "sphere",
            Self::Quad(_) => "quad",
            Self::Shape(_) => "analytic",
            Self::PlacedShape(_) => "analytic+transform",
            Self::Mesh(_) => "mesh",
            Self::PlacedMesh(_) => "mesh+transform",
            Self::Instances(_) => "instances",
            Self::PlacedInstances(_) => "instances+transform",
            Self::Other(_) => "boxed",
        }
    }
}

raycast_core::intersect_by_dispatch!(Object, dispatch);

impl Object {
    // The queries of `Geometry` dispatch through these rather than through `Intersect`,
    // whose dispatch (nine kinds) the inliner leaves out of line in the top-level walk:
    // there the call cost a scene of 100 spheres 1.6 % of its instructions.

    /// [`Intersect::intersect`], the dispatch inlined into the caller.
    #[inline(always)]
    fn closest(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        dispatch!(self, s => s.intersect(ray, range))
    }

    /// [`Intersect::intersect_any`], the dispatch inlined into the caller.
    #[inline(always)]
    fn any(&self, ray: &Ray, range: Interval) -> bool {
        dispatch!(self, s => s.intersect_any(ray, range))
    }

    /// [`Intersect::surface`], the dispatch inlined into the caller.
    #[inline(always)]
    fn record(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        dispatch!(self, s => s.surface(ray, hit))
    }
}

/// One entry of the top level: an object, the id of the scene object it belongs to, and,
/// for the members of a placed group, the first primitive id of the member (the group's
/// members number their primitives one after another, so materials can be found by id).
pub struct Placed {
    /// The scene object (`object_id`).
    pub id: ObjectId,
    /// For a group member, its first primitive id within the group; `None` for an object of
    /// its own.
    pub first_prim: Option<u32>,
    /// The geometry.
    pub object: Object,
}

impl Object {
    /// Bytes the object owns on the heap besides its entry (the box of a boxed variant;
    /// shared meshes are counted once, by their file, and CSG trees and fluids by their
    /// own components).
    #[must_use]
    pub const fn heap_bytes(&self) -> usize {
        use std::mem::size_of;
        match self {
            Self::Shape(_) => size_of::<Analytic>(),
            Self::Quad(_) => size_of::<Quad>(),
            Self::PlacedShape(_) => size_of::<Transformed<Analytic>>(),
            Self::PlacedMesh(_) => size_of::<Transformed<Arc<Mesh>>>(),
            Self::PlacedInstances(_) => size_of::<Transformed<Arc<InstanceSet>>>(),
            Self::Sphere(_) | Self::Mesh(_) | Self::Instances(_) | Self::Other(_) => 0,
        }
    }

    /// The primitive ids the object numbers: triangles of meshes, leaves of CSG trees, one
    /// for other shapes.
    #[must_use]
    pub fn prim_count(&self) -> u32 {
        let triangles = |m: &Mesh| u32::try_from(m.triangle_count()).unwrap_or(u32::MAX);
        let set = |s: &InstanceSet| {
            let n = s.instances().len();
            n.checked_sub(1).map_or(0, |last| {
                s.first_prim(last) + triangles(&s.meshes()[s.instances()[last].mesh])
            })
        };
        match self {
            Self::Mesh(m) => triangles(m),
            Self::PlacedMesh(m) => triangles(&m.shape),
            Self::Instances(s) => set(s),
            Self::PlacedInstances(s) => set(&s.shape),
            Self::Other(s) => s.parts(),
            Self::Sphere(_) | Self::Quad(_) | Self::Shape(_) | Self::PlacedShape(_) => 1,
        }
    }
}

/// A scene's objects under one top-level BVH. Object ids are positions in file order; a
/// placed group is one object of several entries, its members' transforms composed with the
/// placement's at compile time, so a ray meets each member through one transform.
pub struct Geometry {
    entries: Vec<Placed>,
    /// The entries of object `k` are `first[k]..first[k + 1]`.
    first: Vec<u32>,
    /// The bounded entries, in the top-level BVH's primitive order.
    bounded: Vec<u32>,
    /// The unbounded entries (planes), tested on every ray.
    unbounded: Vec<u32>,
    top: Bvh,
    /// Which query code runs, chosen from the entries when the geometry is built.
    route: Route,
    build_time: Duration,
}

/// The query code a geometry runs, chosen when it is built so that the common layouts run
/// straight-line code: a scene of one plain mesh queries the mesh as a caller holding the
/// mesh would, one bounded object skips the top level, and a scene without planes skips
/// their loop and the bounded-entry table.
enum Route {
    /// One mesh as its file gives it, object 0, nothing else: the mesh's own closest hit and
    /// surface record.
    Mesh(Arc<Mesh>),
    /// One bounded entry (this one) and no unbounded one.
    One(u32),
    /// The top level over bounded entries that are all the entries, in order (no plane).
    Bounded,
    /// The unbounded entries, then the top level through the bounded-entry table.
    Top,
}

impl Route {
    /// The variant's name (`Debug` of the geometry).
    const fn name(&self) -> &'static str {
        match self {
            Self::Mesh(_) => "Mesh",
            Self::One(_) => "One",
            Self::Bounded => "Bounded",
            Self::Top => "Top",
        }
    }
}

impl std::fmt::Debug for Geometry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Geometry")
            .field("objects", &self.len())
            .field("entries", &self.entries.len())
            .field("unbounded", &self.unbounded.len())
            .field("top_nodes", &self.top.node_count())
            .field("route", &self.route.name())
            .finish_non_exhaustive()
    }
}

impl Default for Geometry {
    fn default() -> Self {
        Self::new(Vec::new())
    }
}

impl Geometry {
    /// How the top level is built: binned SAH, one object a leaf (an object's own test is
    /// dearer than a box test, so the walk should reach only the objects whose boxes the ray
    /// crosses).
    pub const TOP_LEVEL: BuildConfig = BuildConfig {
        builder: Builder::BinnedSah(BinnedOptions {
            max_bins: 32,
            axes: BinAxes::All,
            max_leaf_size: 1,
        }),
        layout: Layout::Wide,
    };

    /// The top level over `objects`, one entry each (ids are their positions).
    #[must_use]
    pub fn new(objects: Vec<Object>) -> Self {
        let entries = objects.into_iter().enumerate().map(|(k, object)| Placed {
            id: ObjectId(k as u32),
            first_prim: None,
            object,
        });
        Self::from_entries(entries.collect())
    }

    /// The top level over `entries`, sorted by id (the ids must run from 0 without gaps;
    /// an id may own several entries). An entry whose box is not finite is unbounded and
    /// kept aside.
    ///
    /// # Panics
    /// When the ids are not sorted or skip a value.
    #[must_use]
    pub fn from_entries(entries: Vec<Placed>) -> Self {
        let start = Instant::now();
        let mut first = Vec::new();
        let (mut bounded, mut unbounded, mut boxes) = (Vec::new(), Vec::new(), Vec::new());
        for (e, p) in entries.iter().enumerate() {
            let id = p.id.0 as usize;
            if id == first.len() {
                first.push(e as u32);
            } else {
                assert_eq!(id + 1, first.len(), "object ids must be sorted and dense");
            }
            let b = p.object.bounds();
            if b.is_finite() {
                bounded.push(e as u32);
                boxes.push(b);
            } else {
                unbounded.push(e as u32);
            }
        }
        first.push(entries.len() as u32);
        let top = Bvh::build(&boxes, &Self::TOP_LEVEL);
        let route = match (&entries[..], &bounded[..]) {
            (
                [
                    Placed {
                        id: ObjectId(0),
                        first_prim: None,
                        object: Object::Mesh(mesh),
                    },
                ],
                [_],
            ) => Route::Mesh(Arc::clone(mesh)),
            (_, &[e]) if unbounded.is_empty() => Route::One(e),
            _ if unbounded.is_empty() => Route::Bounded,
            _ => Route::Top,
        };
        Self {
            entries,
            first,
            bounded,
            unbounded,
            top,
            route,
            build_time: start.elapsed(),
        }
    }

    /// The number of objects.
    #[must_use]
    pub fn len(&self) -> usize {
        self.first.len() - 1
    }

    /// True when the scene has no object.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The geometry of object `id` when it is one entry (not a placed group).
    #[must_use]
    pub fn get(&self, id: ObjectId) -> Option<&Object> {
        match self.entries_of(id) {
            [one] => Some(&one.object),
            _ => None,
        }
    }

    /// The entries of object `id` (several for a placed group; empty for an unknown id).
    #[must_use]
    pub fn entries_of(&self, id: ObjectId) -> &[Placed] {
        let k = id.0 as usize;
        if k + 1 >= self.first.len() {
            return &[];
        }
        &self.entries[self.first[k] as usize..self.first[k + 1] as usize]
    }

    /// Every entry, in id order.
    #[must_use]
    pub fn entries(&self) -> &[Placed] {
        &self.entries
    }

    /// The top-level BVH (over the bounded entries).
    #[must_use]
    pub const fn top(&self) -> &Bvh {
        &self.top
    }

    /// How long building the top level took.
    #[must_use]
    pub const fn build_time(&self) -> Duration {
        self.build_time
    }

    /// What the top level costs: its node count and SAH cost (node 1, object 1), and bytes of
    /// the entries and the tree.
    #[must_use]
    pub fn component(&self) -> Component {
        let mut kinds: std::collections::BTreeMap<&str, usize> = Default::default();
        for p in &self.entries {
            *kinds.entry(p.object.storage()).or_default() += 1;
        }
        let mut kinds: Vec<String> = kinds.iter().map(|(k, n)| format!("{k} {n}")).collect();
        kinds.push(format!("{} unbounded", self.unbounded.len()));
        Component {
            name: "top level".into(),
            detail: format!(
                "{} objects in {} entries ({}), {} BVH nodes, SAH cost {:.3}",
                self.len(),
                self.entries.len(),
                kinds.join(", "),
                self.top.node_count(),
                self.top.sah_cost(1.0, 1.0)
            ),
            bytes: std::mem::size_of_val(&self.entries[..])
                + self
                    .entries
                    .iter()
                    .map(|p| p.object.heap_bytes())
                    .sum::<usize>()
                + 4 * (self.first.len() + self.bounded.len() + self.unbounded.len())
                + self.top.memory_bytes(),
            build: self.build_time,
        }
    }

    /// The closest hit in `range` among the unbounded entries and then the bounded ones
    /// through the top level, and the entry it lies on.
    #[inline]
    fn closest_hit(&self, ray: &Ray, mut range: Interval) -> Option<(u32, Hit)> {
        let mut best = None;
        for &e in &self.unbounded {
            if let Some(h) = self.entries[e as usize].object.closest(ray, range) {
                range = range.with_max(h.t);
                best = Some((e, h));
            }
        }
        if let [e] = self.bounded[..] {
            // One bounded entry: its own structure culls by its box.
            let h = self.entries[e as usize].object.closest(ray, range);
            return h.map(|h| (e, h)).or(best);
        }
        let mut which = 0;
        let top = self.top.closest(ray, range, |i, r| {
            let e = self.bounded[i as usize];
            let h = self.entries[e as usize].object.closest(ray, r)?;
            which = e;
            Some(h)
        });
        top.map(|h| (which, h)).or(best)
    }

    /// The surface record of `hit` on entry `e`, its primitive numbered within the entry's
    /// object, and the object.
    #[inline(always)]
    fn surface(&self, e: u32, ray: &Ray, hit: &Hit) -> (SurfaceHit, ObjectId) {
        let p = &self.entries[e as usize];
        let mut s = p.object.record(ray, hit);
        if let Some(first) = p.first_prim {
            s.prim = if s.prim == NO_PRIM {
                first
            } else {
                first.saturating_add(s.prim)
            };
        }
        (s, p.id)
    }
}

// Every object kind reports a miss for an invalid ray (a NaN or infinite origin or
// direction, or a zero direction: `Ray::is_valid`) on its own, so the queries below do
// not test the ray again; `invalid_rays_miss_every_object_kind` checks each kind.
impl SceneGeometry for Geometry {
    // Inlined into the caller's loop (the integrator, a bench), so that a miss costs no
    // call frame of its own: with four routes the function is past the inliner's size
    // threshold, and out of line it cost a one-mesh scene 11 % of its instructions.
    #[inline(always)]
    fn closest(&self, ray: &Ray, range: Interval) -> Option<(SurfaceHit, ObjectId)> {
        match self.route {
            Route::Mesh(ref mesh) => {
                let hit = mesh.intersect(ray, range)?;
                Some((mesh.surface(ray, &hit), ObjectId(0)))
            }
            Route::One(e) => {
                let hit = self.entries[e as usize].object.closest(ray, range)?;
                Some(self.surface(e, ray, &hit))
            }
            Route::Bounded => {
                let mut which = 0;
                let hit = self.top.closest(ray, range, |i, r| {
                    let h = self.entries[i as usize].object.closest(ray, r)?;
                    which = i;
                    Some(h)
                })?;
                Some(self.surface(which, ray, &hit))
            }
            Route::Top => {
                let (e, hit) = self.closest_hit(ray, range)?;
                Some(self.surface(e, ray, &hit))
            }
        }
    }

    #[inline]
    fn occluded(&self, ray: &Ray, range: Interval) -> bool {
        let object = |e: u32| &self.entries[e as usize].object;
        match self.route {
            Route::Mesh(ref mesh) => mesh.intersect_any(ray, range),
            Route::One(e) => object(e).any(ray, range),
            Route::Bounded => (self.top).any(ray, range, |i, r| object(i).any(ray, r)),
            Route::Top => {
                (self.unbounded.iter()).any(|&e| object(e).any(ray, range))
                    || match self.bounded[..] {
                        [e] => object(e).any(ray, range),
                        _ => (self.top).any(ray, range, |i, r| {
                            object(self.bounded[i as usize]).any(ray, r)
                        }),
                    }
            }
        }
    }

    fn bounds(&self) -> (Aabb, usize) {
        (self.top.bounds(), self.unbounded.len())
    }
}
