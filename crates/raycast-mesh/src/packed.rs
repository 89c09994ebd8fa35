//! Triangles packed for the leaf tests, and the leaf tests themselves.
//!
//! The triangles are stored in BVH leaf-slot order; each leaf is cut into groups of up to
//! four triangles, and a group of `m` triangles is nine rows (vertex × axis) of `m` floats
//! followed by the `m` triangle indices: structure of arrays, so one unaligned four-float
//! load reads one coordinate of every triangle in the group. That is ten 4-byte words per
//! triangle with no padding inside a leaf (a leaf of three triangles is 120 bytes, the
//! index of a hit read from the lines just fetched); the lanes past `m` read the next row
//! and are masked off. Three words of padding at the end keep every load in bounds.
//!
//! A group is tested in one pass of [`crate::triangle`]'s lane kernels, the same
//! operations as the one-triangle tests, so each lane's answer is bit for bit the
//! one-triangle answer; lanes where the watertight test needs its f64 re-evaluation (an
//! edge function rounded to zero) are handed to the one-triangle test.
use glam::{Vec3A, Vec4};
use raycast_core::{Accuracy, Interval};

use crate::triangle::{
    LaneHits, PreparedRay, ShearedRay, V3, intersect_watertight, moller_trumbore_lanes,
    watertight_edges, watertight_finish, watertight_inside,
};

/// Triangle vertices in leaf-slot order, in groups of up to four (module docs).
#[derive(Clone, Debug, Default)]
pub(crate) struct Packed {
    f: Vec<f32>,
}

/// One group of a leaf: its first slot and its size (1–4).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Group {
    pub first: u32,
    m: u32,
}

impl Group {
    #[inline(always)]
    fn base(self) -> usize {
        WORDS * self.first as usize
    }
}

/// The groups of the leaf `(first, count)`: a counter stepped by four up to the leaf's
/// end, without the group count's division.
#[inline(always)]
pub(crate) fn groups(first: u32, count: u32) -> impl Iterator<Item = Group> {
    let (mut s, end) = (first, first + count);
    std::iter::from_fn(move || {
        (s < end).then(|| {
            let g = Group {
                first: s,
                m: (end - s).min(4),
            };
            s += 4;
            g
        })
    })
}

/// Words per triangle: nine coordinates and the index.
const WORDS: usize = 10;

impl Packed {
    /// Packs triangle `tri(slot)` of every slot with its index `id(slot)`, leaf by leaf. The
    /// leaves tile the slots `0..slots` (every slot in exactly one leaf). With the
    /// `parallel` feature, stretches of whole groups are written on rayon's threads.
    pub fn new(
        slots: usize,
        leaves: &[(u32, u32)],
        tri: impl Fn(u32) -> [Vec3A; 3] + Sync + Send,
        id: impl Fn(u32) -> u32 + Sync + Send,
    ) -> Self {
        // The size of the group starting at each slot (0 inside groups).
        let mut size = vec![0u8; slots];
        let mut count = 0;
        for g in leaves
            .iter()
            .flat_map(|&(first, count)| groups(first, count))
        {
            let at = size.get_mut(g.first as usize);
            let free = at.is_some_and(|m| std::mem::replace(m, g.m as u8) == 0);
            assert!(free, "the leaves do not tile the slots");
            count += 1;
        }
        // Walking group by group from slot 0 must meet every group and end at `slots`.
        let (mut s, mut met) = (0, 0);
        while s < slots && size[s] > 0 {
            (s, met) = (s + size[s] as usize, met + 1);
        }
        assert!(
            s == slots && met == count,
            "the leaves do not tile the slots"
        );
        // In slot order the groups are consecutive, each taking WORDS floats per slot:
        // stretches that start at a group can be written independently.
        // Written once, group by group, without zeroing first: the groups tile the slots,
        // so every word below `WORDS · slots` is written (the three words of padding after
        // them are pushed at the end).
        let mut f: Vec<f32> = crate::hugepage::vec_with_capacity(WORDS * slots + 3);
        // One stretch for a small mesh (written on this thread, see `crate::PARALLEL_MIN`).
        let stretch = if slots < crate::PARALLEL_MIN {
            slots.max(1)
        } else {
            slots.div_ceil(64).max(1024)
        };
        let mut cuts = vec![0];
        for s in (stretch..slots).step_by(stretch) {
            let start = (s..slots).find(|&s| size[s] > 0).unwrap_or(slots);
            if start > *cuts.last().unwrap_or(&0) {
                cuts.push(start);
            }
        }
        cuts.push(slots);
        cuts.dedup();
        let mut parts = Vec::with_capacity(cuts.len());
        let mut rest = &mut f.spare_capacity_mut()[..WORDS * slots];
        for w in cuts.windows(2) {
            let (part, tail) = std::mem::take(&mut rest).split_at_mut(WORDS * (w[1] - w[0]));
            parts.push((w[0], part));
            rest = tail;
        }
        crate::for_each(parts, |(mut s, mut out)| {
            while !out.is_empty() {
                let m = size[s] as usize;
                let (g, tail) = std::mem::take(&mut out).split_at_mut(WORDS * m);
                let tris: [[Vec3A; 3]; 4] = std::array::from_fn(|lane| {
                    if lane < m {
                        tri((s + lane) as u32)
                    } else {
                        [Vec3A::ZERO; 3]
                    }
                });
                if let Ok(g) = <&mut [_; WORDS * 4]>::try_from(&mut *g) {
                    // A full group (the common one): its words built at fixed places, then
                    // written in one pass, with no index to check.
                    let mut words = [0f32; WORDS * 4];
                    for k in 0..3 {
                        for a in 0..3 {
                            for lane in 0..4 {
                                words[(3 * k + a) * 4 + lane] = tris[lane][k][a];
                            }
                        }
                    }
                    for lane in 0..4 {
                        words[36 + lane] = f32::from_bits(id((s + lane) as u32));
                    }
                    for (w, &v) in g.iter_mut().zip(&words) {
                        w.write(v);
                    }
                } else {
                    for k in 0..3 {
                        for a in 0..3 {
                            for lane in 0..m {
                                g[(3 * k + a) * m + lane].write(tris[lane][k][a]);
                            }
                        }
                    }
                    for lane in 0..m {
                        g[9 * m + lane].write(f32::from_bits(id((s + lane) as u32)));
                    }
                }
                (s, out) = (s + m, tail);
            }
        });
        // SAFETY: the parts cover `0..WORDS · slots` of the capacity (the cuts run from 0 to
        // `slots`), and within a part the groups, met one after another from its first slot
        // (the tiling was checked above), write all `WORDS · m` words of each group.
        unsafe { f.set_len(WORDS * slots) };
        f.extend([0.0; 3]);
        Self { f }
    }

    /// Bytes used.
    pub fn memory_bytes(&self) -> usize {
        std::mem::size_of_val(self.f.as_slice())
    }

    /// The group's vertices, axes in the order `perm`: `[k][j]` holds coordinate `perm[j]`
    /// of vertex `k` of every triangle in the group (one bounds check for all nine rows).
    #[inline(always)]
    fn lanes(&self, g: Group, perm: [usize; 3]) -> [V3<Vec4>; 3] {
        let m = g.m as usize;
        let rows = &self.f[g.base()..g.base() + 9 * m + 3];
        // Row (k, a) starts at (3k + a)·m: three products a·m and the vertex stride 3m,
        // so the nine loads need no product of their own.
        let (stride, at) = (3 * m, perm.map(|a| a * m));
        let row = |k: usize, j: usize| {
            let i = k * stride + at[j];
            debug_assert!(k < 3 && perm[j] < 3 && i + 4 <= rows.len());
            // SAFETY: k, perm[j] < 3 and 1 <= m <= 4, so i + 4 <= 8m + 4 <= 9m + 3 =
            // rows.len().
            Vec4::from_slice(unsafe { rows.get_unchecked(i..i + 4) })
        };
        let v = |k| [row(k, 0), row(k, 1), row(k, 2)];
        [v(0), v(1), v(2)]
    }

    /// The index of triangle `lane` of a group.
    #[inline(always)]
    pub fn id(&self, g: Group, lane: u32) -> u32 {
        self.f[g.base() + 9 * g.m as usize + lane as usize].to_bits()
    }

    /// Triangle `lane` of a group.
    pub fn triangle(&self, g: Group, lane: u32) -> [Vec3A; 3] {
        let (b, m, l) = (g.base(), g.m as usize, lane as usize);
        [0, 1, 2].map(|k| Vec3A::from_array([0, 1, 2].map(|a| self.f[b + (3 * k + a) * m + l])))
    }

    /// Prefetches the leaf `(first, count)`.
    #[inline(always)]
    pub fn prefetch(&self, first: u32, count: u32) {
        let (a, b) = (WORDS * first as usize, WORDS * (first + count) as usize - 1);
        for i in [a, a + 16, b] {
            if let Some(x) = self.f.get(i) {
                crate::bvh::prefetch(x);
            }
        }
    }

    /// The hits of a group's triangles with `t` in `[min, max]`: the lane mask and each
    /// lane's `t` and barycentrics.
    #[inline(always)]
    pub fn hits(&self, r: &LeafRay, g: Group, min: f32, max: f32) -> GroupHits {
        // The lanes past the group's size read the next rows: their answers are masked off.
        let lanes = (1 << g.m) - 1;
        let bounds = || (Vec4::splat(min), Vec4::splat(max));
        let (h, redo) = match &r.test {
            LeafTest::MollerTrumbore { o, d } => {
                let p = self.lanes(g, [0, 1, 2]);
                let (lo, hi) = bounds();
                (moller_trumbore_lanes(*o, *d, p, lo, hi), 0)
            }
            LeafTest::Watertight(sheared) => {
                let x = watertight_edges(sheared, self.lanes(g, r.prepared.perm));
                let z = Vec4::ZERO;
                let zero = x.e[0].cmpeq(z) | x.e[1].cmpeq(z) | x.e[2].cmpeq(z);
                let redo = zero.bitmask() & lanes;
                let inside = watertight_inside(&x);
                // Most groups a ray reaches have no triangle it passes inside of: skip the
                // division and the rest (the lanes' answers are misses either way).
                if redo == 0 && inside.bitmask() & lanes == 0 {
                    return GroupHits::NONE;
                }
                let (lo, hi) = bounds();
                (
                    watertight_finish(sheared, &x, inside, lo, hi, min >= 0.0),
                    redo,
                )
            }
        };
        let mut out = GroupHits::from(h);
        out.mask &= lanes & !redo;
        if redo != 0 {
            self.redo_exact(r, g, Interval::new(min, max), redo, &mut out);
        }
        out
    }

    /// Lanes whose edge functions rounded to zero: the one-triangle test (with its f64
    /// re-evaluation).
    #[cold]
    #[inline(never)]
    fn redo_exact(&self, r: &LeafRay, g: Group, range: Interval, lanes: u32, out: &mut GroupHits) {
        let mut bits = lanes;
        while bits != 0 {
            let l = bits.trailing_zeros();
            bits &= bits - 1;
            if let Some((t, uv)) = intersect_watertight(r.prepared, &self.triangle(g, l), range) {
                out.mask |= 1 << l;
                let l = l as usize;
                (out.t[l], out.b1[l], out.b2[l]) = (t, uv.x, uv.y);
            }
        }
    }
}

/// A ray ready for the leaf tests.
#[derive(Clone, Copy)]
pub(crate) struct LeafRay<'a> {
    pub prepared: &'a PreparedRay,
    test: LeafTest,
}

/// The leaf test and the ray constants it broadcasts (only those: a ray sets up one test).
#[derive(Clone, Copy)]
enum LeafTest {
    /// [`Accuracy::Fast`]: the origin and direction.
    MollerTrumbore { o: V3<Vec4>, d: V3<Vec4> },
    /// [`Accuracy::Robust`] and [`Accuracy::Exact`]: the sheared ray.
    Watertight(ShearedRay<Vec4>),
}

impl<'a> LeafRay<'a> {
    #[inline(always)]
    pub fn new(prepared: &'a PreparedRay, accuracy: Accuracy) -> Self {
        let splat = |v: Vec3A| [Vec4::splat(v.x), Vec4::splat(v.y), Vec4::splat(v.z)];
        let test = match accuracy {
            Accuracy::Fast => LeafTest::MollerTrumbore {
                o: splat(prepared.ray.origin),
                d: splat(prepared.ray.dir),
            },
            Accuracy::Robust | Accuracy::Exact => LeafTest::Watertight(prepared.sheared()),
        };
        Self { prepared, test }
    }
}

/// The hits of one group: bit `l` of `mask` for lane `l`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct GroupHits {
    pub mask: u32,
    pub t: [f32; 4],
    pub b1: [f32; 4],
    pub b2: [f32; 4],
}

impl GroupHits {
    /// No lane hit.
    const NONE: Self = Self {
        mask: 0,
        t: [0.0; 4],
        b1: [0.0; 4],
        b2: [0.0; 4],
    };
}

impl From<LaneHits<Vec4>> for GroupHits {
    #[inline(always)]
    fn from(h: LaneHits<Vec4>) -> Self {
        Self {
            mask: h.mask.bitmask(),
            t: h.t.to_array(),
            b1: h.b1.to_array(),
            b2: h.b2.to_array(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::triangle::intersect_triangle;
    use raycast_core::Ray;

    /// Every lane of the four-wide leaf test gives exactly the one-triangle answer (hit or
    /// miss, `t`, barycentrics), for both tests and every group size, on grid-aligned
    /// triangles and rays where edge functions are often exactly zero (the f64 path).
    #[test]
    fn group_lanes_match_one_triangle_tests() {
        let mut stream = crate::test_stream(3);
        let mut next = |n: u64| (stream() >> 33) % n;
        let grid = |n: &mut dyn FnMut(u64) -> u64| {
            Vec3A::new(n(9) as f32, n(9) as f32, n(9) as f32) * 0.25 - 1.0
        };
        let (mut hits, mut zero_edges, mut cases) = (0, 0, 0);
        for _ in 0..3000 {
            let m = 1 + next(4) as u32;
            let tris: Vec<[Vec3A; 3]> = (0..m)
                .map(|_| [grid(&mut next), grid(&mut next), grid(&mut next)])
                .collect();
            let packed = Packed::new(m as usize, &[(0, m)], |s| tris[s as usize], |s| 7 * s);
            let o = grid(&mut next) * 3.0;
            let d = grid(&mut next) - o;
            let ray = Ray::new(o, if next(7) == 0 { d * 1e-3 } else { d });
            let prepared = PreparedRay::new(&ray);
            let range = if next(2) == 0 {
                Interval::POSITIVE
            } else {
                Interval::new(0.0, 0.5 + next(3) as f32)
            };
            let g = groups(0, m).next().unwrap();
            for accuracy in [Accuracy::Fast, Accuracy::Robust] {
                let q = LeafRay::new(&prepared, accuracy);
                let h = packed.hits(&q, g, range.min, range.max);
                assert_eq!(h.mask >> m, 0, "lanes past the group never hit");
                for (l, tri) in tris.iter().enumerate() {
                    assert_eq!(packed.id(g, l as u32), 7 * l as u32);
                    cases += 1;
                    let want = intersect_triangle(&prepared, tri, range, accuracy);
                    let got =
                        (h.mask >> l & 1 == 1).then(|| (h.t[l], glam::Vec2::new(h.b1[l], h.b2[l])));
                    assert_eq!(got, want, "{accuracy:?}, lane {l} of {m}, {ray:?}, {tri:?}");
                    hits += usize::from(want.is_some());
                    let e = |a: Vec3A, b: Vec3A| (a - o).cross(b - o).dot(d) == 0.0;
                    zero_edges +=
                        usize::from(e(tri[0], tri[1]) || e(tri[1], tri[2]) || e(tri[2], tri[0]));
                }
            }
        }
        assert!(hits > cases / 20, "{hits} hits of {cases}");
        assert!(
            zero_edges > cases / 50,
            "{zero_edges} rays along edges of {cases}"
        );
    }
}
