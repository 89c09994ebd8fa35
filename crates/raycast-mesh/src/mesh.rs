//! Triangle meshes: validated [`MeshData`], a BVH specialised for triangles (vertices packed
//! in leaf order, so a leaf test reads contiguous memory) and the [`Intersect`] queries.
//!
//! - Closest/any hit: the BVH walk of [`crate::bvh`] with the triangle test
//!   [`MeshOptions::accuracy`] selects ([`crate::triangle`]).
//! - Crossings (for CSG): every hit along the ray from the all-hits walk, sorted, each
//!   classified by `dot(d, n) < 0` (entering) with `n = (p1 − p0) × (p2 − p0)`; hits of two
//!   triangles at the same `t` with the same classification (a ray through a shared edge,
//!   which the watertight test reports for both) count once.
//! - `is_closed`: every edge is shared by exactly two triangles (vertices welded by
//!   position, so seams that duplicate vertices for uvs do not open a mesh).
//! - `contains`: ray parity (Jordan curve theorem), the majority of three fixed directions.
use std::collections::HashMap;
use std::sync::OnceLock;

use glam::{Vec2, Vec3A};
use raycast_core::{
    Aabb, Accuracy, Crossing, Crossings, CrossingsError, Hit, Intersect, Interval, Ray, SurfaceHit,
    gamma,
};

use raycast_core::simd::{Avx2, Portable, Simd, Vectorize};

use crate::bvh::{BuildConfig, Bvh, Leaves, SlabRay, fn_leaves, prefetch};
use crate::packed::{LeafRay, Packed, groups};
use crate::triangle::{PreparedRay, barycentric_point, geometric_normal};
use crate::{MeshData, MeshError};

/// How a mesh is intersected and its BVH built.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MeshOptions {
    /// `Fast` = Möller–Trumbore; `Robust` (default) and `Exact` = watertight.
    pub accuracy: Accuracy,
    /// BVH preset and layout.
    pub build: BuildConfig,
}

impl MeshOptions {
    /// The triangle test and BVH preset of `accuracy` ([`BuildConfig::from_accuracy`]).
    #[must_use]
    pub const fn from_accuracy(accuracy: Accuracy) -> Self {
        Self {
            accuracy,
            build: BuildConfig::from_accuracy(accuracy),
        }
    }
}

/// A triangle mesh with its BVH. `Send + Sync`; place it many times as
/// `Transformed<Arc<Mesh>>` or through [`crate::InstanceSet`].
#[derive(Clone, Debug)]
pub struct Mesh {
    data: MeshData,
    /// Triangle vertices in BVH leaf-slot order, packed for the four-wide leaf tests.
    packed: Packed,
    bvh: Bvh,
    options: MeshOptions,
    /// Edge manifoldness, computed on the first `is_closed` (it hashes every edge, which
    /// would dominate the build time of large meshes).
    closed: OnceLock<bool>,
}

/// Directions for the parity test: irrational-looking so they rarely run along an edge.
const PARITY_DIRS: [Vec3A; 3] = [
    Vec3A::new(0.577_215_7, 0.643_796_3, 0.502_874_1),
    Vec3A::new(-0.662_743_4, 0.312_467_1, -0.680_534_2),
    Vec3A::new(0.101_321_2, -0.831_907_4, 0.545_674_6),
];

impl Mesh {
    /// Validates `data` (see [`MeshData::validate`]) and builds the BVH.
    pub fn new(data: MeshData, options: MeshOptions) -> Result<Self, MeshError> {
        data.validate("<memory>")?;
        let bvh = build_bvh(&data, &options.build);
        let packed = pack(&data, &bvh);
        Ok(Self {
            data,
            packed,
            bvh,
            options,
            closed: OnceLock::new(),
        })
    }

    /// The mesh data as given.
    #[inline]
    #[must_use]
    pub const fn data(&self) -> &MeshData {
        &self.data
    }

    /// The options it was built with.
    #[inline]
    #[must_use]
    pub const fn options(&self) -> &MeshOptions {
        &self.options
    }

    /// The BVH (primitive `i` is triangle `i`).
    #[inline]
    #[must_use]
    pub const fn bvh(&self) -> &Bvh {
        &self.bvh
    }

    /// Number of triangles.
    #[inline]
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.data.indices.len()
    }

    /// The same mesh intersected with another test (the BVH is kept).
    #[must_use]
    pub fn with_accuracy(mut self, accuracy: Accuracy) -> Self {
        self.options.accuracy = accuracy;
        self
    }

    /// Bytes used by the acceleration structure and the packed triangles (not the source data).
    #[must_use]
    pub fn accel_memory_bytes(&self) -> usize {
        self.bvh.memory_bytes() + self.packed.memory_bytes()
    }

    /// Moves the vertices (same count, finite) and refits the BVH without rebuilding it.
    /// A mesh built with [`BuildConfig::pre_split`] recomputes its splits instead, which is
    /// a build of the tree over the moved triangles (the pieces' boxes are cuts of the
    /// triangles, which their new boxes alone cannot give; [`Bvh::refit`] refuses such a
    /// tree).
    pub fn refit(&mut self, positions: Vec<Vec3A>) -> Result<(), MeshError> {
        let file = "<refit>".to_owned();
        let name = self.data.name.clone();
        if positions.len() != self.data.positions.len() {
            let (got, expected) = (positions.len(), self.data.positions.len());
            return Err(MeshError::AttributeLength {
                file,
                name,
                attribute: "positions",
                got,
                expected,
            });
        }
        if let Some((vertex, p)) = positions.iter().enumerate().find(|(_, p)| !p.is_finite()) {
            return Err(MeshError::NonFiniteVertex {
                file,
                name,
                vertex,
                value: p.to_array(),
            });
        }
        self.data.positions = positions;
        let data = &self.data;
        if self.options.build.pre_split {
            self.bvh = build_bvh(data, &self.options.build);
        } else {
            self.bvh
                .refit(&boxes_of(data))
                .expect("same triangle count as at build time");
        }
        self.packed = pack(data, &self.bvh);
        Ok(())
    }

    /// The ray's slab form when it enters the root's box in `range` (which does not start
    /// below 0; `None` otherwise, and for NaN ranges), and the rest of the per-ray set-up (the watertight test's
    /// permutation and shear) after it, so rays that miss the mesh's box pay for `1/d` and
    /// one box test only. Inlined into the function the kernels of the query are compiled
    /// in (AVX2 or portable), so the prepared ray stays in registers on its way to the walk.
    #[inline(always)]
    fn enter(&self, ray: &Ray, range: Interval) -> Option<(PreparedRay, SlabRay)> {
        let inv_dir = ray.inv_dir();
        let slab = self.bvh.entry_ray(ray.origin, inv_dir, range)?;
        let r = PreparedRay::with_inv_dir(ray, inv_dir);
        r.is_valid().then_some((r, slab))
    }

    /// The closest hit (see [`Mesh::enter`]): the AVX2 query where the tree was built on a
    /// CPU that has it, the portable one otherwise. Always inlined, so that a caller
    /// dispatching over shapes (a scene's object enum) tests the kernel choice in its own
    /// frame.
    #[inline(always)]
    fn closest(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        match self.bvh.simd() {
            Some(avx2) => self.closest_avx2(avx2, ray, range),
            None => self.closest_portable(ray, range),
        }
    }

    /// [`Mesh::closest_with`] with the portable kernels, out of line so that the callers of
    /// [`Mesh::closest`] stay small (one frame setup per ray, in the walk that runs).
    #[inline(never)]
    fn closest_portable(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        if range.min < 0.0 {
            return self.closest_below_zero(ray, range);
        }
        let (r, slab) = self.enter(ray, range)?;
        self.closest_with(Portable, &r, &slab, range)
    }

    /// [`Mesh::any_with`] with the portable kernels, out of line (see
    /// [`Mesh::closest_portable`]).
    #[inline(never)]
    fn any_portable(&self, ray: &Ray, range: Interval) -> bool {
        if range.min < 0.0 {
            return self.any_below_zero(ray, range);
        }
        self.enter(ray, range)
            .is_some_and(|(r, slab)| self.any_with(Portable, &r, &slab, range))
    }

    /// [`Mesh::enter`] and [`Mesh::closest_with`] compiled with AVX2 (out of line, as the
    /// portable one: [`Vectorize::vectorize`] runs it in a function of its own), so the
    /// eight child boxes of a wide node are tested in single 256-bit operations. No FMA:
    /// every rounding is the same as in the portable build, so the answers are
    /// bit-identical.
    #[inline(always)]
    fn closest_avx2(&self, avx2: Avx2, ray: &Ray, range: Interval) -> Option<Hit> {
        avx2.vectorize(
            #[inline(always)]
            |s| {
                if range.min < 0.0 {
                    return self.closest_below_zero(ray, range);
                }
                let (r, slab) = self.enter(ray, range)?;
                self.closest_with(s, &r, &slab, range)
            },
        )
    }

    /// The closest hit of a range that starts below 0, out of line with the portable
    /// kernels (bit-identical to the others): rare, and kept out of the common walk (see
    /// [`SlabRay`] for why it is walked in parts).
    #[cold]
    #[inline(never)]
    fn closest_below_zero(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        let r = PreparedRay::new(ray);
        if !r.is_valid() {
            return None;
        }
        let mut walk = Closest {
            q: LeafRay::new(&r, self.options.accuracy),
            packed: &self.packed,
            min: range.min,
            max: range.max,
            best: None,
        };
        (self.bvh).traverse::<true, true, Portable>(Portable, ray, r.inv_dir, range, &mut walk);
        walk.best.map(|(prim, t, uv)| Hit::on_prim(t, uv, prim))
    }

    /// Whether any triangle is hit in a range that starts below 0 (see
    /// [`Mesh::closest_below_zero`]).
    #[cold]
    #[inline(never)]
    fn any_below_zero(&self, ray: &Ray, range: Interval) -> bool {
        let r = PreparedRay::new(ray);
        if !r.is_valid() {
            return false;
        }
        let mut walk = Any {
            q: LeafRay::new(&r, self.options.accuracy),
            packed: &self.packed,
            range,
            found: false,
        };
        (self.bvh).traverse::<false, true, Portable>(Portable, ray, r.inv_dir, range, &mut walk);
        walk.found
    }

    /// The closest-hit walk for a ray from [`Mesh::enter`], with the kernels of `simd`.
    #[inline(always)]
    fn closest_with<S: Simd>(
        &self,
        simd: S,
        r: &PreparedRay,
        slab: &SlabRay,
        range: Interval,
    ) -> Option<Hit> {
        let mut walk = Closest {
            q: LeafRay::new(r, self.options.accuracy),
            packed: &self.packed,
            min: range.min,
            max: range.max,
            best: None,
        };
        self.bvh.walk::<true, S>(simd, slab, &mut walk);
        walk.best.map(|(prim, t, uv)| Hit::on_prim(t, uv, prim))
    }

    /// [`Mesh::enter`] and [`Mesh::any_with`] compiled with AVX2 (see
    /// [`Mesh::closest_avx2`]).
    #[inline(always)]
    fn any_avx2(&self, avx2: Avx2, ray: &Ray, range: Interval) -> bool {
        avx2.vectorize(
            #[inline(always)]
            |s| {
                if range.min < 0.0 {
                    return self.any_below_zero(ray, range);
                }
                self.enter(ray, range)
                    .is_some_and(|(r, slab)| self.any_with(s, &r, &slab, range))
            },
        )
    }

    /// True when any triangle is hit in `range` (early exit), for a ray from
    /// [`Mesh::enter`], with the kernels of `simd`.
    #[inline(always)]
    fn any_with<S: Simd>(&self, simd: S, r: &PreparedRay, slab: &SlabRay, range: Interval) -> bool {
        let mut walk = Any {
            q: LeafRay::new(r, self.options.accuracy),
            packed: &self.packed,
            range,
            found: false,
        };
        self.bvh.walk::<false, S>(simd, slab, &mut walk);
        walk.found
    }

    /// Every hit along the ray with its triangle's orientation, sorted by `t`.
    /// Every triangle hit in `range`, sorted, into `out` (cleared first; an inline list that
    /// spills to the heap only past eight hits, so no allocation per ray in the common case).
    fn all_hits(&self, r: &PreparedRay, range: Interval, out: &mut Crossings) {
        out.clear();
        if !r.is_valid() {
            return;
        }
        let q = LeafRay::new(r, self.options.accuracy);
        let packed = &self.packed;
        self.bvh.traverse::<false, true, Portable>(
            Portable,
            &r.ray,
            r.inv_dir,
            range,
            &mut fn_leaves(|first, count, _| {
                for g in groups(first, count) {
                    let h = packed.hits(&q, g, range.min, range.max);
                    let mut bits = h.mask;
                    while bits != 0 {
                        let l = bits.trailing_zeros();
                        bits &= bits - 1;
                        let tri = packed.triangle(g, l);
                        let n = (tri[1] - tri[0]).cross(tri[2] - tri[0]);
                        let i = l as usize;
                        let hit =
                            Hit::on_prim(h.t[i], Vec2::new(h.b1[i], h.b2[i]), packed.id(g, l));
                        out.push(Crossing {
                            hit,
                            entering: n.dot(r.ray.dir) < 0.0,
                        });
                    }
                }
                false
            }),
        );
        out.sort_by(|a, b| {
            a.hit
                .t
                .total_cmp(&b.hit.t)
                .then(a.hit.prim.cmp(&b.hit.prim))
        });
        // A ray through a shared edge or vertex hits every triangle there at the same t. The
        // same rule keeps one hit of a triangle tested more than once (in several leaves of a
        // pre-split tree, or in a leaf a range across 0 reaches from both sides): each test
        // of it gives the same t, bit for bit, and the same side.
        out.dedup_by(|b, a| a.hit.t == b.hit.t && a.entering == b.entering);
    }
}

/// The closest-hit leaf visitor: the best `(triangle, t, uv)` so far, and the exact end of
/// the triangle tests' range (the range's, then the best hit's `t`; the walk's box tests
/// end at a widened one until a hit, see [`Leaves::visit`]).
struct Closest<'a> {
    q: LeafRay<'a>,
    packed: &'a Packed,
    min: f32,
    max: f32,
    best: Option<(u32, f32, Vec2)>,
}

impl Leaves for Closest<'_> {
    #[inline(always)]
    fn prefetch(&self, first: u32, count: u32) {
        self.packed.prefetch(first, count);
    }

    #[inline(always)]
    fn visit(&mut self, first: u32, count: u32, t_max: &mut f32) -> bool {
        for g in groups(first, count) {
            let h = self.packed.hits(&self.q, g, self.min, self.max);
            let mut bits = h.mask;
            while bits != 0 {
                let l = bits.trailing_zeros();
                bits &= bits - 1;
                let i = l as usize;
                // Ties go to the later triangle, as in a one-at-a-time loop.
                if h.t[i] <= self.max {
                    (self.max, *t_max) = (h.t[i], h.t[i]);
                    self.best = Some((self.packed.id(g, l), h.t[i], Vec2::new(h.b1[i], h.b2[i])));
                }
            }
        }
        false
    }
}

/// The any-hit leaf visitor: stops at the first hit.
struct Any<'a> {
    q: LeafRay<'a>,
    packed: &'a Packed,
    range: Interval,
    found: bool,
}

impl Leaves for Any<'_> {
    #[inline(always)]
    fn prefetch(&self, first: u32, count: u32) {
        self.packed.prefetch(first, count);
    }

    #[inline(always)]
    fn visit(&mut self, first: u32, count: u32, _: &mut f32) -> bool {
        let (min, max) = (self.range.min, self.range.max);
        for g in groups(first, count) {
            if self.packed.hits(&self.q, g, min, max).mask != 0 {
                self.found = true;
                return true;
            }
        }
        false
    }
}

/// The tree over the triangles of `data` (validated).
fn build_bvh(data: &MeshData, build: &BuildConfig) -> Bvh {
    let n = data.indices.len();
    if build.pre_split {
        Bvh::build_pre_split(n, |i| tri_ahead(data, i), build)
    } else {
        Bvh::build_with(n, |i| Aabb::from_points(tri_ahead(data, i)), build)
    }
}

/// The triangles in leaf-slot order, packed for the leaf tests.
fn pack(data: &MeshData, bvh: &Bvh) -> Packed {
    let slots = bvh.slots();
    let (idx, pos) = (&data.indices, &data.positions);
    Packed::new(
        slots.len(),
        &bvh.leaves(),
        |s| {
            // The reads are random: fetch the indices two strides ahead along the slots,
            // and the vertices of the triangle one stride ahead.
            let s = s as usize;
            if let Some(&far) = slots.get(s + 32) {
                prefetch(&idx[far as usize]);
            }
            if let Some(&near) = slots.get(s + 16) {
                idx[near as usize]
                    .iter()
                    .for_each(|&v| prefetch(&pos[v as usize]));
            }
            tri_of(data, slots[s] as usize)
        },
        |s| slots[s as usize],
    )
}

/// Triangle `i`'s vertices, fetching those of triangle `i + 8` (shared vertices are
/// scattered): for passes in index order.
#[inline]
fn tri_ahead(data: &MeshData, i: usize) -> [Vec3A; 3] {
    if let Some(ahead) = data.indices.get(i + 8) {
        ahead
            .iter()
            .for_each(|&v| prefetch(&data.positions[v as usize]));
    }
    tri_of(data, i)
}

/// The triangles' boxes.
fn boxes_of(data: &MeshData) -> Vec<Aabb> {
    crate::map_indices(data.indices.len(), |i| {
        Aabb::from_points(tri_ahead(data, i))
    })
}

#[inline]
fn tri_of(data: &MeshData, i: usize) -> [Vec3A; 3] {
    data.indices[i].map(|v| data.positions[v as usize])
}

/// True when every edge (vertices welded by exact position) borders exactly two triangles.
fn edges_manifold(data: &MeshData) -> bool {
    let mut weld: HashMap<[u32; 3], u32> = HashMap::with_capacity(data.positions.len());
    let ids: Vec<u32> = data
        .positions
        .iter()
        .map(|p| {
            let key = p.to_array().map(|c| (c + 0.0).to_bits());
            let next = weld.len() as u32;
            *weld.entry(key).or_insert(next)
        })
        .collect();
    let mut edges: HashMap<(u32, u32), u32> = HashMap::with_capacity(data.indices.len() * 3 / 2);
    for t in &data.indices {
        let v = t.map(|i| ids[i as usize]);
        for (a, b) in [(v[0], v[1]), (v[1], v[2]), (v[2], v[0])] {
            *edges.entry((a.min(b), a.max(b))).or_insert(0) += 1;
        }
    }
    edges.values().all(|&c| c == 2)
}

impl Intersect for Mesh {
    #[inline]
    fn bounds(&self) -> Aabb {
        self.bvh.bounds()
    }

    #[inline(always)]
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        self.closest(ray, range)
    }

    fn surface(&self, _ray: &Ray, hit: &Hit) -> SurfaceHit {
        let idx = self.data.indices[hit.prim as usize];
        let p = idx.map(|v| self.data.positions[v as usize]);
        let (point, p_error) = barycentric_point(&p, hit.uv);
        let normal = geometric_normal(&p);
        let b = [1.0 - hit.uv.x - hit.uv.y, hit.uv.x, hit.uv.y];
        let shading_normal = self.data.normals.as_ref().map_or(normal, |ns| {
            (b[0] * ns[idx[0] as usize] + b[1] * ns[idx[1] as usize] + b[2] * ns[idx[2] as usize])
                .normalize_or(normal)
        });
        let uv = self.data.uvs.as_ref().map_or(hit.uv, |uvs| {
            b[0] * uvs[idx[0] as usize] + b[1] * uvs[idx[1] as usize] + b[2] * uvs[idx[2] as usize]
        });
        SurfaceHit {
            t: hit.t,
            p: point,
            p_error,
            normal,
            shading_normal,
            uv,
            prim: hit.prim,
            part: 0,
        }
    }

    #[inline]
    fn intersect_any(&self, ray: &Ray, range: Interval) -> bool {
        match self.bvh.simd() {
            Some(avx2) => self.any_avx2(avx2, ray, range),
            None => self.any_portable(ray, range),
        }
    }

    #[inline]
    fn is_closed(&self) -> bool {
        *self.closed.get_or_init(|| edges_manifold(&self.data))
    }

    fn contains(&self, p: Vec3A) -> bool {
        if !self.is_closed() || !self.bounds().contains(p) {
            return false;
        }
        let mut hits = Crossings::new();
        let inside = PARITY_DIRS
            .iter()
            .filter(|&&d| {
                self.all_hits(
                    &PreparedRay::new(&Ray::new(p, d)),
                    Interval::POSITIVE,
                    &mut hits,
                );
                hits.len() % 2 == 1
            })
            .count();
        inside >= 2
    }

    fn crossings(
        &self,
        ray: &Ray,
        range: Interval,
        out: &mut Crossings,
    ) -> Result<(), CrossingsError> {
        let mut hits = Crossings::new();
        self.all_hits(&PreparedRay::new(ray), range, &mut hits);
        // A ray through a shared edge or vertex crosses the surface once but hits every
        // triangle there, at `t` values equal up to their rounding. Keep one crossing of each
        // such run of same-direction hits, so a closed mesh's crossings alternate. The
        // tolerance covers the watertight t computation's rounding, in units of `d`.
        let b = self.bounds();
        let scale = (ray.origin.abs() + b.min.abs().max(b.max.abs())).max_element();
        let slack = gamma(16) * scale / ray.dir.length();
        hits.dedup_by(|later, kept| {
            later.entering == kept.entering
                && later.hit.t - kept.hit.t <= slack + gamma(16) * later.hit.t.abs()
        });
        CrossingsError::check(out.len() + hits.len())?;
        out.extend(hits);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::subdivide;

    /// The AVX2 build of the walk (taken on CPUs that have it) and the portable one give
    /// bit-identical answers.
    #[test]
    fn avx2_and_portable_walks_agree() {
        let data = MeshData {
            positions: vec![Vec3A::ZERO, Vec3A::X, Vec3A::Y, Vec3A::Z],
            indices: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
            ..MeshData::default()
        };
        for accuracy in Accuracy::ALL {
            let build = BuildConfig::fast();
            let m = Mesh::new(subdivide(&data, 3), MeshOptions { accuracy, build }).unwrap();
            let mut rng = raycast_testkit::Rng::new(1);
            let mut f = || rng.range(-1.0, 1.0);
            let mut hits = 0;
            for _ in 0..2000 {
                let o = Vec3A::new(f(), f(), f()) * 2.0;
                let target = Vec3A::new(f(), f(), f()).abs() * 0.3;
                let ray = Ray::new(o, target - o);
                let range = Interval::new(0.0, 1.0 + f().abs() * 3.0);
                let h = m.closest(&ray, range);
                hits += usize::from(h.is_some());
                let portable = m.enter(&ray, range);
                let walk = |(r, slab)| m.closest_with(Portable, &r, &slab, range);
                assert_eq!(h, portable.and_then(walk));
                let any = |(r, slab)| m.any_with(Portable, &r, &slab, range);
                assert_eq!(m.intersect_any(&ray, range), portable.is_some_and(any));
            }
            assert!(
                hits > 200,
                "only {hits} hits: the comparison would prove little"
            );
        }
    }
}
