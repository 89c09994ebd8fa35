//! The compiled world geometry: every object of a scene stored by kind ([`Object`]: analytic
//! shapes as [`Analytic`] values, meshes as their shared BVH, composites boxed) under
//! `raycast-mesh`'s [`TopLevel`] (a binned-SAH BVH over the bounded objects, the unbounded
//! ones, planes, tested on every ray). This is the two-level layout of pbrt-v4's aggregates
//! (a BVH over objects whose leaves are objects with structures of their own); the renderer
//! sees it only as a [`SceneGeometry`].

use raycast_core::{Aabb, Crossings, CrossingsError, Hit, Intersect, Interval, NO_PRIM, Ray};
use raycast_core::{SampleShape, Solid, SurfaceHit, Transform, Transformed};
use raycast_mesh::{BuildConfig, InstanceSet, Mesh, TopLevel, TriangleLight};
use raycast_render::{ObjectId, SceneGeometry};
use raycast_shapes::{Analytic, Sphere};
use std::ops::Range;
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

/// How a compiled object is stored: by kind, so the top level's walk dispatches on a small
/// enum rather than through a box (see [`Object`]). The tag is a byte of its own: left to
/// the niche in a sphere's fields, every dispatch decodes it first (four more
/// instructions a ray on one mesh, BENCHMARKS.md, "The scene compiler").
#[repr(u8)]
pub(crate) enum Kind {
    /// A sphere in world space, by value (a 48-byte [`Sphere`] in the entry, against a box
    /// of a 240-byte [`Analytic`]): [`Object::shape`] puts every sphere without a transform
    /// here, never in `Kind::Shape`. Through `Shape` a sphere costs a box to follow and the
    /// `Analytic` dispatch out of line: 2.4 % more instructions a ray on 10,000 spheres
    /// (BENCHMARKS.md, "The scene compiler").
    Sphere(Sphere),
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

/// One compiled object: an analytic shape, a mesh, a file's meshes under their placements, or
/// any other shape (a CSG tree, a fluid: a [`Solid`]), each placed by a transform or not.
/// Build it with [`Object::shape`], [`Object::mesh`], [`Object::instances`] or `From` (an
/// analytic shape, an `Arc<Mesh>`, a [`Solid`], a CSG tree, a fluid) and
/// [`Object::placed`]. How it is stored is the geometry's business:
/// spheres by value, the other analytic shapes and transformed objects boxed once, meshes
/// by shared handle (so instances of one file stay small), other shapes as trait objects.
pub struct Object(pub(crate) Kind);

impl std::fmt::Debug for Object {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.storage())
    }
}

macro_rules! dispatch {
    ($self:expr, $s:ident => $e:expr) => {
        match $self {
            Object(Kind::Sphere($s)) => $e,
            Object(Kind::Shape($s)) => $e,
            Object(Kind::PlacedShape($s)) => $e,
            Object(Kind::Mesh($s)) => $e,
            Object(Kind::PlacedMesh($s)) => $e,
            Object(Kind::Instances($s)) => $e,
            Object(Kind::PlacedInstances($s)) => $e,
            Object(Kind::Other($s)) => $e,
        }
    };
}

impl Object {
    /// `shape` placed by `transform` (none: as it is).
    #[must_use]
    pub fn shape(shape: impl Into<Analytic>, transform: Option<Transform>) -> Self {
        match (shape.into(), transform) {
            (s, Some(t)) => Self(Kind::PlacedShape(Box::new(s.transformed(t)))),
            (Analytic::Sphere(s), None) => Self(Kind::Sphere(s)),
            (s, None) => Self(Kind::Shape(Box::new(s))),
        }
    }

    /// `mesh` placed by `transform` (none: as it is).
    #[must_use]
    pub fn mesh(mesh: Arc<Mesh>, transform: Option<Transform>) -> Self {
        match transform {
            Some(t) => Self(Kind::PlacedMesh(Box::new(mesh.transformed(t)))),
            None => Self(Kind::Mesh(mesh)),
        }
    }

    /// `set` placed by `transform` (none: as it is).
    #[must_use]
    pub fn instances(set: Arc<InstanceSet>, transform: Option<Transform>) -> Self {
        match transform {
            Some(t) => Self(Kind::PlacedInstances(Box::new(set.transformed(t)))),
            None => Self(Kind::Instances(set)),
        }
    }

    /// How the object is stored, for `raycast info`.
    #[must_use]
    pub const fn storage(&self) -> &'static str {
        match &self.0 {
            Kind::Sphere(_) => "sphere",
            Kind::Shape(_) => "analytic",
            Kind::PlacedShape(_) => "analytic+transform",
            Kind::Mesh(_) => "mesh",
            Kind::PlacedMesh(_) => "mesh+transform",
            Kind::Instances(_) => "instances",
            Kind::PlacedInstances(_) => "instances+transform",
            Kind::Other(_) => "boxed",
        }
    }
}

// The per-ray methods always inlined: the top level's walk calls them for every object it
// reaches, and left to the inliner the eight-way dispatch stays out of line there (callgrind
// shows it as a function of its own, called once per object the walk reaches).
raycast_core::intersect_by_dispatch!(Object, dispatch, #[inline(always)]);

/// One entry of the top level: an object, the id of the scene object it belongs to, and,
/// for the members of a placed group, the first primitive id of the member (the group's
/// members number their primitives one after another, so materials can be found by id).
pub(crate) struct Placed {
    /// The scene object (`object_id`).
    pub id: ObjectId,
    /// For a group member, its first primitive id within the group; `None` for an object of
    /// its own.
    pub first_prim: Option<u32>,
    /// The geometry.
    pub object: Object,
}

/// An entry intersects as its object does (the top level's items are entries, so a hit's
/// item carries its id and numbering with it). The per-ray methods are always inlined, as
/// [`Object`]'s are.
impl Intersect for Placed {
    #[inline]
    fn bounds(&self) -> Aabb {
        self.object.bounds()
    }
    #[inline(always)]
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        self.object.intersect(ray, range)
    }
    #[inline(always)]
    fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceHit {
        self.object.surface(ray, hit)
    }
    #[inline(always)]
    fn intersect_any(&self, ray: &Ray, range: Interval) -> bool {
        self.object.intersect_any(ray, range)
    }
    #[inline]
    fn is_closed(&self) -> bool {
        self.object.is_closed()
    }
    #[inline]
    fn contains(&self, p: glam::Vec3A) -> bool {
        self.object.contains(p)
    }
    #[inline]
    fn crossings(
        &self,
        ray: &Ray,
        range: Interval,
        out: &mut Crossings,
    ) -> Result<(), CrossingsError> {
        self.object.crossings(ray, range, out)
    }
    #[inline]
    fn parts(&self) -> u32 {
        self.object.parts()
    }
}

impl Placed {
    /// The surface record of `hit` on this entry and the scene object it belongs to.
    #[inline(always)]
    fn record(&self, ray: &Ray, hit: &Hit) -> (SurfaceHit, ObjectId) {
        let mut s = self.object.surface(ray, hit);
        // A group member's primitives are numbered after the members before it.
        if let Some(first) = self.first_prim {
            s.prim = if s.prim == NO_PRIM {
                first
            } else {
                first.saturating_add(s.prim)
            };
        }
        (s, self.id)
    }
}

impl Object {
    /// Bytes the object owns on the heap besides its entry (the box of a boxed variant;
    /// shared meshes are counted once, by their file, and CSG trees and fluids by their
    /// own components).
    #[must_use]
    pub(crate) const fn heap_bytes(&self) -> usize {
        use std::mem::size_of;
        match &self.0 {
            Kind::Shape(_) => size_of::<Analytic>(),
            Kind::PlacedShape(_) => size_of::<Transformed<Analytic>>(),
            Kind::PlacedMesh(_) => size_of::<Transformed<Arc<Mesh>>>(),
            Kind::PlacedInstances(_) => size_of::<Transformed<Arc<InstanceSet>>>(),
            Kind::Sphere(_) | Kind::Mesh(_) | Kind::Instances(_) | Kind::Other(_) => 0,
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
        match &self.0 {
            Kind::Mesh(m) => triangles(m),
            Kind::PlacedMesh(m) => triangles(&m.shape),
            Kind::Instances(s) => set(s),
            Kind::PlacedInstances(s) => set(&s.shape),
            Kind::Other(s) => s.parts(),
            Kind::Sphere(_) | Kind::Shape(_) | Kind::PlacedShape(_) => 1,
        }
    }
}

/// A scene's objects under one top-level BVH (a [`TopLevel`] whose items are the entries).
/// Object ids are positions in file order; a placed group is one object of several
/// entries, its members' transforms composed with the placement's at compile time, so a
/// ray meets each member through one transform.
pub struct Geometry {
    top: TopLevel<Placed>,
    /// The entries of object `k` are `first[k]..first[k + 1]`.
    first: Vec<u32>,
    build_time: Duration,
}

impl std::fmt::Debug for Geometry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Geometry")
            .field("objects", &self.len())
            .field("entries", &self.top.len())
            .field("unbounded", &self.top.unbounded().len())
            .field("top_nodes", &self.top.bvh().node_count())
            .finish_non_exhaustive()
    }
}

impl Default for Geometry {
    fn default() -> Self {
        Self::new(Vec::new())
    }
}

impl Geometry {
    /// How the top level is built ([`TopLevel::CONFIG`]: binned SAH, one object a leaf).
    pub const TOP_LEVEL: BuildConfig = TopLevel::<Placed>::CONFIG;

    /// The top level over `objects`, one entry each (ids are their positions).
    ///
    /// # Panics
    /// As [`Geometry::from_entries`].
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
    /// tested on every ray.
    ///
    /// # Panics
    /// When the ids are not sorted or skip a value, or when the entries' parts add up to
    /// more than `u32::MAX` (every object kind of a scene owns one part but CSG trees, one
    /// a leaf, and instance sets, one an instance).
    #[must_use]
    pub(crate) fn from_entries(entries: Vec<Placed>) -> Self {
        let start = Instant::now();
        let mut first = Vec::new();
        for (e, p) in entries.iter().enumerate() {
            let id = p.id.0 as usize;
            if id == first.len() {
                first.push(e as u32);
            } else {
                assert_eq!(id + 1, first.len(), "object ids must be sorted and dense");
            }
        }
        first.push(entries.len() as u32);
        let top = TopLevel::new(entries).expect("a scene's entries own at most u32::MAX parts");
        Self {
            top,
            first,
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
    pub(crate) fn entries_of(&self, id: ObjectId) -> &[Placed] {
        let k = id.0 as usize;
        if k + 1 >= self.first.len() {
            return &[];
        }
        &self.entries()[self.first[k] as usize..self.first[k + 1] as usize]
    }

    /// Every entry, in id order.
    #[must_use]
    pub(crate) fn entries(&self) -> &[Placed] {
        self.top.items()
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
        let entries = self.entries();
        let mut kinds: std::collections::BTreeMap<&str, usize> = Default::default();
        for p in entries {
            *kinds.entry(p.object.storage()).or_default() += 1;
        }
        let mut kinds: Vec<String> = kinds.iter().map(|(k, n)| format!("{k} {n}")).collect();
        let unbounded = self.top.unbounded().len();
        kinds.push(format!("{unbounded} unbounded"));
        Component {
            name: "top level".into(),
            detail: format!(
                "{} objects in {} entries ({}), {} BVH nodes, SAH cost {:.3}",
                self.len(),
                entries.len(),
                kinds.join(", "),
                self.top.bvh().node_count(),
                self.top.bvh().sah_cost(1.0, 1.0)
            ),
            bytes: std::mem::size_of_val(entries)
                + entries.iter().map(|p| p.object.heap_bytes()).sum::<usize>()
                + 4 * (self.first.len() + unbounded + self.top.len() + 1)
                + self.top.bvh().memory_bytes(),
            build: self.build_time,
        }
    }
}

// Every object kind reports a miss for an invalid ray (a NaN or infinite origin or
// direction, or a zero direction: `Ray::is_valid`) on its own, so the queries below do
// not test the ray again; `invalid_rays_miss_every_object_kind` checks each kind.
impl SceneGeometry for Geometry {
    // Always inlined into the caller's loop (the integrator, a bench), so that a ray that
    // misses costs no call frame: out of line, the frame cost a scene of one mesh 16 % more
    // instructions a ray (BENCHMARKS.md, "The scene compiler").
    #[inline(always)]
    fn closest(&self, ray: &Ray, range: Interval) -> Option<(SurfaceHit, ObjectId)> {
        let (k, hit) = self.top.closest(ray, range)?;
        let p = &self.entries()[k];
        Some(p.record(ray, &hit))
    }

    #[inline]
    fn occluded(&self, ray: &Ray, range: Interval) -> bool {
        self.top.any(ray, range)
    }

    fn bounds(&self) -> (Aabb, usize) {
        (self.top.bounded_bounds(), self.top.unbounded().len())
    }
}

impl Object {
    /// This object placed by `transform` after its own placement.
    #[must_use]
    pub fn placed(self, transform: Transform) -> Self {
        match self.0 {
            Kind::Sphere(s) => Self::shape(s, Some(transform)),
            Kind::Shape(s) => Self::shape(*s, Some(transform)),
            Kind::PlacedShape(s) => Self::shape(s.shape, Some(transform.then_after(&s.transform))),
            Kind::Mesh(m) => Self::mesh(m, Some(transform)),
            Kind::PlacedMesh(m) => Self::mesh(m.shape, Some(transform.then_after(&m.transform))),
            Kind::Instances(s) => Self::instances(s, Some(transform)),
            Kind::PlacedInstances(s) => {
                Self::instances(s.shape, Some(transform.then_after(&s.transform)))
            }
            Kind::Other(s) => Self(Kind::Other(Solid::new(s.transformed(transform)))),
        }
    }

    /// True for the analytic kinds (one primitive, hits without a primitive id).
    pub(crate) const fn is_analytic(&self) -> bool {
        matches!(
            self.0,
            Kind::Sphere(_) | Kind::Shape(_) | Kind::PlacedShape(_)
        )
    }

    /// What light sampling aims at for primitives `prims` of this object (in world space),
    /// when its kind can be sampled: see [`Analytic::light_sampler`] for the analytic
    /// kinds; a mesh's triangles `prims`; none for CSG trees and fluids.
    pub(crate) fn light_sampler(
        &self,
        prims: Range<u32>,
    ) -> Option<Arc<dyn SampleShape + Send + Sync>> {
        let placed = |shape: Arc<dyn SampleShape + Send + Sync>, t: &Transform| {
            Arc::new(raycast_core::Transformed {
                shape,
                transform: *t,
            }) as Arc<dyn SampleShape + Send + Sync>
        };
        match &self.0 {
            Kind::Sphere(s) => Analytic::Sphere(*s).light_sampler(),
            Kind::Shape(s) => s.light_sampler(),
            Kind::PlacedShape(s) => (s.shape.light_sampler()).map(|l| placed(l, &s.transform)),
            Kind::Mesh(m) => triangles(&[(m, Transform::IDENTITY, 0)], prims),
            Kind::PlacedMesh(m) => triangles(&[(&m.shape, m.transform, 0)], prims),
            Kind::Instances(s) => triangles(&placements(s, &Transform::IDENTITY), prims),
            Kind::PlacedInstances(s) => triangles(&placements(&s.shape, &s.transform), prims),
            Kind::Other(_) => None,
        }
    }
}

/// The placements of `set` after `outer`: each mesh, its world transform, its first
/// primitive id.
fn placements<'s>(set: &'s InstanceSet, outer: &Transform) -> Vec<(&'s Arc<Mesh>, Transform, u32)> {
    (set.instances().iter().enumerate())
        .map(|(i, inst)| {
            let mesh = &set.meshes()[inst.mesh];
            (mesh, outer.then_after(&inst.transform), set.first_prim(i))
        })
        .collect()
}

/// The triangles `prims` of `meshes` (each placed, numbered on from its first primitive)
/// as one light.
fn triangles(
    meshes: &[(&Arc<Mesh>, Transform, u32)],
    prims: Range<u32>,
) -> Option<Arc<dyn SampleShape + Send + Sync>> {
    let mut tris = Vec::new();
    for &(mesh, transform, first) in meshes {
        let n = u32::try_from(mesh.triangle_count()).unwrap_or(u32::MAX);
        let (lo, hi) = (
            prims.start.max(first),
            prims.end.min(first.saturating_add(n)),
        );
        if lo >= hi {
            continue;
        }
        let local: Vec<u32> = (lo - first..hi - first).collect();
        let whole = local.len() == n as usize;
        let light = TriangleLight::from_mesh(mesh, &transform, (!whole).then_some(&local[..]));
        tris.extend_from_slice(light.triangles());
    }
    (!tris.is_empty()).then(|| Arc::new(TriangleLight::new(tris)) as _)
}

impl From<Analytic> for Object {
    fn from(shape: Analytic) -> Self {
        Self::shape(shape, None)
    }
}

macro_rules! object_from_shape {
    ($($kind:ident),*) => {$(
        impl From<raycast_shapes::$kind> for Object {
            fn from(shape: raycast_shapes::$kind) -> Self {
                Self::shape(shape, None)
            }
        }
    )*};
}
raycast_shapes::with_analytic_kinds!(object_from_shape);

impl From<Arc<Mesh>> for Object {
    fn from(mesh: Arc<Mesh>) -> Self {
        Self::mesh(mesh, None)
    }
}

impl From<Mesh> for Object {
    fn from(mesh: Mesh) -> Self {
        Self::mesh(Arc::new(mesh), None)
    }
}

impl From<Arc<InstanceSet>> for Object {
    fn from(set: Arc<InstanceSet>) -> Self {
        Self::instances(set, None)
    }
}

impl From<Solid> for Object {
    fn from(shape: Solid) -> Self {
        Self(Kind::Other(shape))
    }
}

#[cfg(feature = "csg")]
impl From<raycast_csg::Csg<Solid>> for Object {
    fn from(tree: raycast_csg::Csg<Solid>) -> Self {
        Self(Kind::Other(Solid::new(tree)))
    }
}

#[cfg(feature = "fluid")]
impl From<raycast_fluid::Fluid> for Object {
    fn from(fluid: raycast_fluid::Fluid) -> Self {
        Self(Kind::Other(Solid::new(fluid)))
    }
}
