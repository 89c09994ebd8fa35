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
    Aabb, Accuracy, Crossing, Crossings, Hit, Intersect, Interval, MAX_CROSSINGS, Ray, SurfaceHit,
    gamma,
};

use crate::bvh::{BuildConfig, Bvh};
use crate::triangle::{
    PreparedRay, barycentric_point, geometric_normal, intersect_moller_trumbore,
    intersect_triangle, intersect_watertight,
};
use crate::{MeshData, MeshError};

/// How a mesh is intersected and its BVH built.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MeshOptions {
    /// `Fast` = Möller–Trumbore; `Robust` (default) and `Exact` = watertight.
    pub accuracy: Accuracy,
    /// BVH preset and layout.
    pub build: BuildConfig,
}

/// A triangle mesh with its BVH. `Send + Sync`; place it many times as
/// `Transformed<Arc<Mesh>>` or through [`crate::InstanceSet`].
#[derive(Clone, Debug)]
pub struct Mesh {
    data: MeshData,
    /// Triangle vertices in BVH leaf-slot order.
    tris: Vec<[Vec3A; 3]>,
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
        let boxes: Vec<Aabb> = (0..data.indices.len())
            .map(|i| Aabb::from_points(tri_of(&data, i)))
            .collect();
        let bvh = Bvh::build(&boxes, &options.build);
        let tris = bvh
            .slots()
            .iter()
            .map(|&i| tri_of(&data, i as usize))
            .collect();
        Ok(Self {
            data,
            tris,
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
        self.bvh.memory_bytes() + std::mem::size_of_val(self.tris.as_slice())
    }

    /// Moves the vertices (same count, finite) and refits the BVH without rebuilding it.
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
        let boxes: Vec<Aabb> = (0..data.indices.len())
            .map(|i| Aabb::from_points(tri_of(data, i)))
            .collect();
        self.bvh
            .refit(&boxes)
            .expect("same triangle count as at build time");
        for (slot, &i) in self.tris.iter_mut().zip(self.bvh.slots()) {
            *slot = tri_of(data, i as usize);
        }
        Ok(())
    }

    /// The closest hit for a prepared ray.
    #[inline]
    fn closest(&self, r: &PreparedRay, range: Interval) -> Option<Hit> {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2, checked just above.
            return unsafe { self.closest_avx2(r, range) };
        }
        self.closest_portable(r, range)
    }

    /// [`Mesh::closest`] compiled with AVX2, so the eight child boxes of a wide node are
    /// tested in single 256-bit operations. No FMA: every rounding is the same as in the
    /// portable build, so the answers are bit-identical.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn closest_avx2(&self, r: &PreparedRay, range: Interval) -> Option<Hit> {
        self.closest_portable(r, range)
    }

    #[inline(always)]
    fn closest_portable(&self, r: &PreparedRay, range: Interval) -> Option<Hit> {
        // One branch per ray, not per triangle: each test gets its own monomorphised walk.
        match self.options.accuracy {
            Accuracy::Fast => {
                self.closest_with(r, range, |r, p, i| intersect_moller_trumbore(&r.ray, p, i))
            }
            Accuracy::Robust | Accuracy::Exact => self.closest_with(r, range, intersect_watertight),
        }
    }

    #[inline(always)]
    fn closest_with(
        &self,
        r: &PreparedRay,
        range: Interval,
        test: impl Fn(&PreparedRay, &[Vec3A; 3], Interval) -> Option<(f32, Vec2)>,
    ) -> Option<Hit> {
        let mut best = None;
        let mut best_slot = 0;
        self.bvh.traverse::<true>(r, range, |first, count, t_max| {
            for s in first as usize..(first + count) as usize {
                if let Some((t, uv)) = test(r, &self.tris[s], Interval::new(range.min, *t_max)) {
                    *t_max = t;
                    best = Some((t, uv));
                    best_slot = s;
                }
            }
            false
        });
        best.map(|(t, uv)| Hit {
            t,
            uv,
            prim: self.bvh.slots()[best_slot],
        })
    }

    /// [`Mesh::any_portable`] compiled with AVX2 (see [`Mesh::closest_avx2`]).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn any_avx2(&self, r: &PreparedRay, range: Interval) -> bool {
        self.any_portable(r, range)
    }

    #[inline(always)]
    fn any_portable(&self, r: &PreparedRay, range: Interval) -> bool {
        match self.options.accuracy {
            Accuracy::Fast => {
                self.any_with(r, range, |r, p, i| intersect_moller_trumbore(&r.ray, p, i))
            }
            Accuracy::Robust | Accuracy::Exact => self.any_with(r, range, intersect_watertight),
        }
    }

    /// True when any triangle is hit in `range` (early exit).
    #[inline(always)]
    fn any_with(
        &self,
        r: &PreparedRay,
        range: Interval,
        test: impl Fn(&PreparedRay, &[Vec3A; 3], Interval) -> Option<(f32, Vec2)>,
    ) -> bool {
        let mut found = false;
        self.bvh.traverse::<false>(r, range, |first, count, _| {
            found = self.tris[first as usize..(first + count) as usize]
                .iter()
                .any(|tri| test(r, tri, range).is_some());
            found
        });
        found
    }

    /// Every hit along the ray with its triangle's orientation, sorted by `t`.
    fn all_hits(&self, r: &PreparedRay, range: Interval, out: &mut Vec<(Hit, bool)>) {
        let acc = self.options.accuracy;
        let slots = self.bvh.slots();
        self.bvh.traverse::<false>(r, range, |first, count, _| {
            let (a, b) = (first as usize, (first + count) as usize);
            for (tri, &prim) in self.tris[a..b].iter().zip(&slots[a..b]) {
                if let Some((t, uv)) = intersect_triangle(r, tri, range, acc) {
                    let n = (tri[1] - tri[0]).cross(tri[2] - tri[0]);
                    out.push((Hit { t, uv, prim }, n.dot(r.ray.dir) < 0.0));
                }
            }
            false
        });
        out.sort_by(|a, b| a.0.t.total_cmp(&b.0.t).then(a.0.prim.cmp(&b.0.prim)));
        // A ray through a shared edge or vertex hits every triangle there at the same t.
        out.dedup_by(|b, a| a.0.t == b.0.t && a.1 == b.1);
    }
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

    #[inline]
    fn intersect(&self, ray: &Ray, range: Interval) -> Option<Hit> {
        self.closest(&PreparedRay::new(ray), range)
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
        }
    }

    #[inline]
    fn intersect_any(&self, ray: &Ray, range: Interval) -> bool {
        let r = PreparedRay::new(ray);
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2, checked just above.
            return unsafe { self.any_avx2(&r, range) };
        }
        self.any_portable(&r, range)
    }

    #[inline]
    fn is_closed(&self) -> bool {
        *self.closed.get_or_init(|| edges_manifold(&self.data))
    }

    fn contains(&self, p: Vec3A) -> bool {
        if !self.is_closed() || !self.bounds().contains(p) {
            return false;
        }
        let mut hits = Vec::new();
        let inside = PARITY_DIRS
            .iter()
            .filter(|&&d| {
                hits.clear();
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

    fn crossings(&self, ray: &Ray, range: Interval, out: &mut Crossings) {
        let mut hits = Vec::new();
        self.all_hits(&PreparedRay::new(ray), range, &mut hits);
        // A ray through a shared edge or vertex crosses the surface once but hits every
        // triangle there, at `t` values equal up to their rounding. Keep one crossing of each
        // such run of same-direction hits, so a closed mesh's crossings alternate. The
        // tolerance covers the watertight t computation's rounding, in units of `d`.
        let b = self.bounds();
        let scale = (ray.origin.abs() + b.min.abs().max(b.max.abs())).max_element();
        let slack = gamma(16) * scale / ray.dir.length();
        hits.dedup_by(|(later, l_in), (kept, k_in)| {
            l_in == k_in && later.t - kept.t <= slack + gamma(16) * later.t.abs()
        });
        let room = MAX_CROSSINGS.saturating_sub(out.len());
        out.extend(
            hits.into_iter()
                .take(room)
                .map(|(hit, entering)| Crossing { hit, entering }),
        );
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
            let mut seed = 1u32;
            let mut f = || {
                seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                (seed >> 8) as f32 / (1u32 << 24) as f32 * 2.0 - 1.0
            };
            let mut hits = 0;
            for _ in 0..2000 {
                let o = Vec3A::new(f(), f(), f()) * 2.0;
                let target = Vec3A::new(f(), f(), f()).abs() * 0.3;
                let ray = Ray::new(o, target - o);
                let r = PreparedRay::new(&ray);
                let range = Interval::new(0.0, 1.0 + f().abs() * 3.0);
                let h = m.closest(&r, range);
                hits += usize::from(h.is_some());
                assert_eq!(h, m.closest_portable(&r, range));
                assert_eq!(m.intersect_any(&ray, range), m.any_portable(&r, range));
            }
            assert!(
                hits > 200,
                "only {hits} hits: the comparison would prove little"
            );
        }
    }
}
