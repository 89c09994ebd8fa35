//! The traversal layout shared by both tree shapes: a node holds `W` child boxes in
//! structure-of-arrays form (so the slab test of all children runs lane-parallel), and per
//! child either a node index or a leaf range of primitive slots. `W = 2` is the binary
//! layout, `W = 8` the wide one (topology from obvhs's CWBVH conversion, Ylitie et al. 2017).
//!
//! The slab test is Williams et al. 2005 with Ize 2013's robustness fix (the far bound
//! widened by `2γ(3)` of its magnitude, and so the range's end: see [`SlabRay`]), written
//! so that `0·inf = NaN` leaves the interval unchanged and
//! `1/±0 = ±inf` is used as is (no clamping of `1/d`). The near and far plane rows per axis
//! are chosen once per ray from the direction's signs ([`SlabRay`]). On x86_64 the test runs
//! eight children at once in AVX2 (given the [`Avx2`] token that run-time detection
//! creates) or four at once in SSE, with the same operations in the same order as the
//! scalar form (no FMA): the results are bit-identical.
use glam::Vec3A;
#[cfg(target_arch = "x86_64")]
use raycast_core::simd::Avx2;
use raycast_core::simd::Simd;
use raycast_core::{Aabb, Interval, gamma};

/// Ize 2013: a positive far bound widened by the rounding of both bounds.
pub(crate) const FAR_SCALE: f32 = 1.0 + 2.0 * gamma(3);

/// [`FAR_SCALE`] for a negative bound: the same widening by magnitude, `t·(1 − 2γ(3))`.
const NEG_FAR_SCALE: f32 = 1.0 - 2.0 * gamma(3);

/// A child slot that holds nothing.
pub(crate) const EMPTY_CHILD: u32 = u32::MAX;

/// A ray ready for the slab tests: origin, `1/d`, the range's start, and which plane
/// rows of a node it enters and leaves through per axis: the minimum row `a` and maximum
/// row `a + 3` swap where the direction is negative (Williams et al. 2005). The sign of
/// `±0` counts, so `1/-0 = -inf` enters through the maximum as it must.
///
/// It also carries `inv·(1 + 2γ(3))`, the reciprocal the far planes are scaled by: the far
/// distance `(h − o)·(inv·(1 + 2γ(3)))` has the same four rounded factors as Ize's
/// `((h − o)·inv)·(1 + 2γ(3))`, hence the same bound, one multiplication fewer per plane.
/// The factor widens a far distance only where it is positive (a negative one it
/// tightens). The sign of `(h − o)·inv` is exact, so for a range that starts at 0 or above
/// a negative far distance is a miss whatever its factor; a range that starts below 0 is
/// walked in parts ([`SlabRay::split`]), the part at or below 0 with the factor
/// `1 − 2γ(3)` (the same widening by magnitude; a positive far distance is then beyond the
/// part's end whatever its factor).
///
/// The box tests end at the range's end times the same factor: widened by `2γ(3)` of its
/// magnitude, since a hit on the face through which the ray enters a box, at exactly the
/// range's end, has an entry distance that may round past it (a flat box in the plane of
/// its triangles). A walk that finds a hit ends its box tests at the hit's `t` as it is: a
/// box entered there can only tie.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SlabRay {
    pub o: Vec3A,
    pub inv: Vec3A,
    pub inv_far: Vec3A,
    /// The ray's entry of [`ROWS`] (a reference, so making the ray copies no rows).
    rows: &'static [[usize; 3]; 4],
    pub t_min: f32,
    /// The range's end for the box tests: the caller's, widened (see above).
    pub t_max: f32,
}

impl SlabRay {
    /// The slab-test form of the ray `o + t·d` with `inv = 1/d`, for `t` in `range`, which
    /// does not start below 0.
    #[inline(always)]
    pub fn new(o: Vec3A, inv: Vec3A, range: Interval) -> Self {
        Self::scaled(o, inv, range, FAR_SCALE)
    }

    /// [`SlabRay::new`] with the far factor `scale`.
    #[inline(always)]
    fn scaled(o: Vec3A, inv: Vec3A, range: Interval, scale: f32) -> Self {
        Self {
            o,
            inv,
            inv_far: inv * scale,
            rows: &ROWS[inv.is_negative_bitmask() as usize & 7],
            t_min: range.min,
            t_max: range.max * scale,
        }
    }

    /// The parts of a range that starts below 0: the range itself when it ends at or below
    /// 0, else its parts `[min, 0]` and `[0, max]`; each with its far factor.
    #[inline(always)]
    pub fn split(o: Vec3A, inv: Vec3A, range: Interval) -> (Self, Option<Self>) {
        if range.max > 0.0 {
            (
                Self::scaled(o, inv, range.with_max(0.0), NEG_FAR_SCALE),
                Some(Self::scaled(
                    o,
                    inv,
                    Interval::new(0.0, range.max),
                    FAR_SCALE,
                )),
            )
        } else {
            (Self::scaled(o, inv, range, NEG_FAR_SCALE), None)
        }
    }

    /// The row the ray enters through, per axis.
    #[inline(always)]
    pub fn near(&self) -> &[usize; 3] {
        &self.rows[0]
    }

    /// The row the ray leaves through, per axis.
    #[inline(always)]
    pub fn far(&self) -> &[usize; 3] {
        &self.rows[1]
    }

    /// [`SlabRay::near`] as byte offsets into the planes of an eight-wide [`Node`] (rows of
    /// 32 bytes), so its kernels add them to the node's address as they are.
    #[inline(always)]
    pub fn near8(&self) -> &[usize; 3] {
        &self.rows[2]
    }

    /// [`SlabRay::far`] as byte offsets (see [`SlabRay::near8`]).
    #[inline(always)]
    pub fn far8(&self) -> &[usize; 3] {
        &self.rows[3]
    }
}

/// A ray's slab constants broadcast to eight lanes, for the AVX2 kernel: origin, `1/d` and
/// the far planes' reciprocal per axis, then the range's start. A walk builds it once and
/// the kernel reads it through [`opaque`] at each node, so it takes every constant but the
/// origin straight from memory as an operand of its arithmetic, where a copy hoisted into
/// registers is spilled around the leaf tests and reloaded, every row, at every node
/// (BENCHMARKS.md, "Where the instructions go").
#[derive(Clone, Copy, Debug)]
#[repr(C, align(32))]
#[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))] // read by the AVX2 kernel only
pub(crate) struct Splat8 {
    rows: [[f32; 8]; 10],
}

impl Splat8 {
    /// The broadcasts of `r`.
    #[inline(always)]
    pub fn new(r: &SlabRay) -> Self {
        let (o, inv, far) = (r.o, r.inv, r.inv_far);
        Self {
            rows: [
                [o.x; 8],
                [o.y; 8],
                [o.z; 8],
                [inv.x; 8],
                [inv.y; 8],
                [inv.z; 8],
                [far.x; 8],
                [far.y; 8],
                [far.z; 8],
                [r.t_min; 8],
            ],
        }
    }
}

/// `p` as a reference the optimiser cannot see through: an empty `asm!` block hands back the
/// same address, so loads through it stay where they are written (in the walk's loop, one
/// per use, each folded into the instruction that uses it) instead of being hoisted out of
/// the loop into registers. The block reads and writes no memory (`nomem`), so nothing else
/// is reloaded around it.
#[inline(always)]
pub(crate) fn opaque<T>(p: &T) -> &T {
    #[cfg(target_arch = "x86_64")]
    {
        let mut q = std::ptr::from_ref(p);
        // SAFETY: the block is empty: `q` comes back unchanged, a valid reference's address
        // for the same lifetime as `p`.
        #[allow(clippy::pointers_in_nomem_asm_block)] // the block never dereferences `q`
        unsafe {
            std::arch::asm!("/* {0} */", inout(reg) q, options(nomem, nostack, preserves_flags));
            &*q
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    p
}

impl SlabRay {
    /// The slab test of the one box `b` within `[t_min, t_max]`, the same operations as
    /// [`Node::intersect_scalar`] per child (in SSE on x86_64: the same roundings).
    #[inline(always)]
    pub fn enters(&self, b: &Aabb, t_max: f32) -> bool {
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::x86_64::{
                __m128, _mm_and_ps, _mm_andnot_ps, _mm_castps_si128, _mm_castsi128_ps,
                _mm_cmple_ss, _mm_max_ss, _mm_min_ss, _mm_movemask_ps, _mm_mul_ps, _mm_or_ps,
                _mm_set_ss, _mm_shuffle_ps, _mm_srai_epi32, _mm_sub_ps,
            };
            let (lo, hi, o) = (
                __m128::from(b.min),
                __m128::from(b.max),
                __m128::from(self.o),
            );
            let (inv, inv_far) = (__m128::from(self.inv), __m128::from(self.inv_far));
            // SAFETY: SSE and SSE2 are part of the x86_64 baseline.
            unsafe {
                // All ones in the lanes whose direction is negative (the sign bit: −0 too),
                // where the near plane is the maximum, as in `ROWS`.
                let neg = _mm_castsi128_ps(_mm_srai_epi32::<31>(_mm_castps_si128(inv)));
                let near_pl = _mm_or_ps(_mm_and_ps(neg, hi), _mm_andnot_ps(neg, lo));
                let far_pl = _mm_or_ps(_mm_and_ps(neg, lo), _mm_andnot_ps(neg, hi));
                let n = _mm_mul_ps(_mm_sub_ps(near_pl, o), inv);
                let f = _mm_mul_ps(_mm_sub_ps(far_pl, o), inv_far);
                // `max_ss(a, b)` is `a > b ? a : b` and `min_ss(a, b)` is `a < b ? a : b`:
                // the NaN-neutral selects of the scalar form, axis by axis.
                let mut t0 = _mm_max_ss(n, _mm_set_ss(self.t_min));
                let mut t1 = _mm_min_ss(f, _mm_set_ss(t_max));
                t0 = _mm_max_ss(_mm_shuffle_ps::<0b01>(n, n), t0);
                t1 = _mm_min_ss(_mm_shuffle_ps::<0b01>(f, f), t1);
                t0 = _mm_max_ss(_mm_shuffle_ps::<0b10>(n, n), t0);
                t1 = _mm_min_ss(_mm_shuffle_ps::<0b10>(f, f), t1);
                // `a <= b` is false on NaN.
                _mm_movemask_ps(_mm_cmple_ss(t0, t1)) & 1 != 0
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            let planes = [b.min.x, b.min.y, b.min.z, b.max.x, b.max.y, b.max.z];
            let (o, inv, inv_far) = (
                self.o.to_array(),
                self.inv.to_array(),
                self.inv_far.to_array(),
            );
            let (mut t0, mut t1) = (self.t_min, t_max);
            for a in 0..3 {
                let near = (planes[self.near()[a]] - o[a]) * inv[a];
                let far = (planes[self.far()[a]] - o[a]) * inv_far[a];
                // NaN-neutral selects, as in the node kernels.
                t0 = if near > t0 { near } else { t0 };
                t1 = if far < t1 { far } else { t1 };
            }
            t0 <= t1
        }
    }
}

/// [`SlabRay`]'s near and far rows per axis, then the same as byte offsets in an eight-wide
/// node, indexed by the direction's sign bits (bit `a` set: axis `a` negative): a table, so
/// a ray looks them up instead of computing them.
const ROWS: [[[usize; 3]; 4]; 8] = {
    let mut t = [[[0; 3]; 4]; 8];
    let mut neg = 0;
    while neg < 8 {
        let mut a = 0;
        while a < 3 {
            let near = a + 3 * ((neg >> a) & 1);
            let far = (near + 3) % 6;
            t[neg][0][a] = near;
            t[neg][1][a] = far;
            t[neg][2][a] = near * size_of::<[f32; 8]>();
            t[neg][3][a] = far * size_of::<[f32; 8]>();
            a += 1;
        }
        neg += 1;
    }
    t
};

/// What the walks and queries need of a node with `W` children.
pub(crate) trait WideNode<const W: usize> {
    /// The robust slab test of every child: the entry distance per child and the mask of
    /// children hit. With an [`Avx2`] proof from `simd` the kernels run eight lanes in AVX2
    /// (one 256-bit operation each when inlined into code compiled with AVX2, as under
    /// [`dispatch!`](raycast_core::dispatch)); otherwise four lanes at a time in SSE (the
    /// x86_64 baseline). Both perform the scalar form's operations in the same order, so the
    /// results are bit-identical to it.
    fn intersect<S: Simd>(&self, simd: S, r: &SlabRay, t_max: f32) -> ([f32; W], u32);
    /// [`WideNode::intersect`] with the ray's eight-lane broadcasts `s` (of the same ray),
    /// for kernels that read them from memory; the same answers.
    #[inline(always)]
    fn intersect_splat<S: Simd>(
        &self,
        simd: S,
        r: &SlabRay,
        s: &Splat8,
        t_max: f32,
    ) -> ([f32; W], u32) {
        let _ = s;
        self.intersect(simd, r, t_max)
    }
    /// Per child: node index, first primitive slot of a leaf, or [`EMPTY_CHILD`]; and 0
    /// for inner or empty children, else the leaf's primitive count.
    fn refs(&self) -> (&[u32; W], &[u32; W]);
    /// Child `k`'s reference (see [`WideNode::refs`]).
    #[inline(always)]
    fn child(&self, k: usize) -> u32 {
        self.refs().0[k]
    }
    /// Child `k`'s primitive count (see [`WideNode::refs`]).
    #[inline(always)]
    fn count(&self, k: usize) -> u32 {
        self.refs().1[k]
    }
    /// The mask of leaf children (bit `k`: child `k` holds primitives), computed without a
    /// branch per child.
    #[inline(always)]
    fn leaf_mask(&self) -> u32 {
        let counts = self.refs().1;
        let mut bits = 0;
        #[cfg(target_arch = "x86_64")]
        if W.is_multiple_of(4) {
            use std::arch::x86_64::{
                __m128i, _mm_castsi128_ps, _mm_cmpgt_epi32, _mm_loadu_si128, _mm_movemask_ps,
                _mm_setzero_si128,
            };
            let p = counts.as_ptr().cast::<__m128i>();
            for c in 0..W / 4 {
                // SAFETY: SSE2 is part of the x86_64 baseline; `4c + 3 < W`, so the four
                // counts loaded are inside the array (an unaligned load has no alignment
                // requirement). Counts are below 2^31, so the signed compare is `n > 0`.
                let m = unsafe {
                    let v = _mm_loadu_si128(p.add(c));
                    _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpgt_epi32(v, _mm_setzero_si128())))
                };
                bits |= (m as u32) << (4 * c);
            }
            return bits;
        }
        for (k, &n) in counts.iter().enumerate() {
            bits |= u32::from(n > 0) << k;
        }
        bits
    }
    /// Child `k`'s box (at least the exact box).
    fn child_box(&self, k: usize) -> Aabb;
}

impl<const W: usize> WideNode<W> for Node<W> {
    #[inline(always)]
    fn intersect<S: Simd>(&self, simd: S, r: &SlabRay, t_max: f32) -> ([f32; W], u32) {
        #[cfg(target_arch = "x86_64")]
        {
            if let Some(avx2) = simd.avx2()
                && W.is_multiple_of(8)
            {
                return self.intersect_avx2(avx2, r, &Splat8::new(r), t_max);
            }
            if W.is_multiple_of(4) {
                return self.intersect_sse(r, t_max);
            }
        }
        let _ = simd;
        self.intersect_scalar(r, t_max)
    }
    #[inline(always)]
    fn intersect_splat<S: Simd>(
        &self,
        simd: S,
        r: &SlabRay,
        s: &Splat8,
        t_max: f32,
    ) -> ([f32; W], u32) {
        #[cfg(target_arch = "x86_64")]
        if let Some(avx2) = simd.avx2()
            && W.is_multiple_of(8)
        {
            return self.intersect_avx2(avx2, r, opaque(s), t_max);
        }
        let _ = s;
        self.intersect(simd, r, t_max)
    }
    #[inline(always)]
    fn refs(&self) -> (&[u32; W], &[u32; W]) {
        (&self.child, &self.count)
    }
    #[inline(always)]
    fn child_box(&self, k: usize) -> Aabb {
        Node::child_box(self, k)
    }
}

/// A node with `W` children.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(32))]
pub(crate) struct Node<const W: usize> {
    /// Child box planes: minima per axis (rows 0–2), then maxima (rows 3–5).
    pub planes: [[f32; W]; 6],
    /// Inner child: node index. Leaf child: first primitive slot. Empty: `EMPTY_CHILD`.
    pub child: [u32; W],
    /// 0 for inner or empty children, else the number of primitives in the leaf.
    pub count: [u32; W],
}

impl<const W: usize> Node<W> {
    /// A node whose children are all empty.
    pub const EMPTY: Self = Self {
        planes: [
            [f32::INFINITY; W],
            [f32::INFINITY; W],
            [f32::INFINITY; W],
            [f32::NEG_INFINITY; W],
            [f32::NEG_INFINITY; W],
            [f32::NEG_INFINITY; W],
        ],
        child: [EMPTY_CHILD; W],
        count: [0; W],
    };

    /// Sets child `i`'s box.
    #[inline]
    pub fn set_box(&mut self, i: usize, b: &Aabb) {
        for a in 0..3 {
            self.planes[a][i] = b.min[a];
            self.planes[a + 3][i] = b.max[a];
        }
    }

    /// Child `i`'s box.
    #[inline]
    pub fn child_box(&self, i: usize) -> Aabb {
        Aabb::new(
            Vec3A::new(self.planes[0][i], self.planes[1][i], self.planes[2][i]),
            Vec3A::new(self.planes[3][i], self.planes[4][i], self.planes[5][i]),
        )
    }

    /// The union of the child boxes.
    #[inline]
    pub fn bounds(&self) -> Aabb {
        (0..W).fold(Aabb::EMPTY, |b, i| {
            if self.child[i] == EMPTY_CHILD {
                b
            } else {
                b.union(self.child_box(i))
            }
        })
    }

    /// [`WideNode::intersect`], one child at a time.
    #[inline(always)]
    pub fn intersect_scalar(&self, r: &SlabRay, t_max: f32) -> ([f32; W], u32) {
        let (o, inv, t_min) = (r.o, r.inv, r.t_min);
        let mut t0 = [t_min; W];
        let mut t1 = [t_max; W];
        for a in 0..3 {
            let (lo, hi) = (&self.planes[r.near()[a]], &self.planes[r.far()[a]]);
            let (oa, ia, fa) = (o[a], inv[a], r.inv_far[a]);
            for i in 0..W {
                let near = (lo[i] - oa) * ia;
                let far = (hi[i] - oa) * fa;
                // NaN-neutral selects: a NaN bound keeps the interval as it was.
                t0[i] = if near > t0[i] { near } else { t0[i] };
                t1[i] = if far < t1[i] { far } else { t1[i] };
            }
        }
        let mut mask = 0;
        for i in 0..W {
            mask |= u32::from(t0[i] <= t1[i]) << i;
        }
        (t0, mask)
    }

    /// [`WideNode::intersect`] in AVX, eight children per step (`W` a multiple of 8), the ray's
    /// constants taken from its broadcasts `s`, with the same operations as
    /// [`Node::intersect_sse`] (no FMA), hence the same results. The
    /// token proves the CPU has AVX2; the intrinsics become single instructions where this
    /// is inlined into code compiled with AVX2 ([`dispatch!`](raycast_core::dispatch)).
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn intersect_avx2(&self, _avx2: Avx2, r: &SlabRay, s: &Splat8, t_max: f32) -> ([f32; W], u32) {
        use std::arch::x86_64::{
            _CMP_LE_OQ, _mm256_cmp_ps, _mm256_load_ps, _mm256_loadu_ps, _mm256_max_ps,
            _mm256_min_ps, _mm256_movemask_ps, _mm256_mul_ps, _mm256_set1_ps, _mm256_storeu_ps,
            _mm256_sub_ps,
        };
        let mut t_near = [r.t_min; W];
        let mut mask = 0;
        let planes = self.planes.as_ptr();
        // SAFETY: the `Avx2` token proves the CPU has AVX2. The ray's rows are below 6 and
        // `c + 7 < W`, so the eight lanes each load and store touches are inside their
        // arrays; unaligned loads and stores have no alignment requirement, and the rows of
        // `s` are 32-byte aligned (`Splat8` is).
        unsafe {
            let row = |i: usize| _mm256_load_ps(s.rows[i].as_ptr());
            for c in (0..W).step_by(8) {
                let mut t0 = row(9);
                let mut t1 = _mm256_set1_ps(t_max);
                for a in 0..3 {
                    let (lo, hi) = rows(planes, r, a);
                    let (l, h) = (_mm256_loadu_ps(lo.add(c)), _mm256_loadu_ps(hi.add(c)));
                    let o = row(a);
                    let near = _mm256_mul_ps(_mm256_sub_ps(l, o), row(3 + a));
                    let far = _mm256_mul_ps(_mm256_sub_ps(h, o), row(6 + a));
                    t0 = _mm256_max_ps(near, t0);
                    t1 = _mm256_min_ps(far, t1);
                }
                _mm256_storeu_ps(t_near.as_mut_ptr().add(c), t0);
                mask |= (_mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(t0, t1)) as u32) << c;
            }
        }
        (t_near, mask)
    }

    /// [`WideNode::intersect`] in SSE, four children per step (`W` a multiple of 4).
    /// `max(a, b)` and `min(a, b)` return `b` when either is NaN, which is exactly the
    /// NaN-neutral select of the scalar form; `a <= b` is false on NaN in both.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn intersect_sse(&self, r: &SlabRay, t_max: f32) -> ([f32; W], u32) {
        let (o, inv, t_min) = (r.o, r.inv, r.t_min);
        use std::arch::x86_64::{
            _mm_cmple_ps, _mm_loadu_ps, _mm_max_ps, _mm_min_ps, _mm_movemask_ps, _mm_mul_ps,
            _mm_set1_ps, _mm_storeu_ps, _mm_sub_ps,
        };
        let mut t_near = [t_min; W];
        let mut mask = 0;
        let planes = self.planes.as_ptr();
        // SAFETY: SSE is part of the x86_64 baseline. the ray's rows are below 6 (its only
        // constructor makes them so) and `c + 3 < W` (W is a multiple of 4), so the four
        // lanes each load and store touches are inside their arrays, and the unaligned
        // forms have no alignment requirement.
        unsafe {
            let f = r.inv_far;
            let ff = [_mm_set1_ps(f.x), _mm_set1_ps(f.y), _mm_set1_ps(f.z)];
            let oo = [_mm_set1_ps(o.x), _mm_set1_ps(o.y), _mm_set1_ps(o.z)];
            let ii = [_mm_set1_ps(inv.x), _mm_set1_ps(inv.y), _mm_set1_ps(inv.z)];
            for c in (0..W).step_by(4) {
                let mut t0 = _mm_set1_ps(t_min);
                let mut t1 = _mm_set1_ps(t_max);
                for a in 0..3 {
                    let (lo, hi) = rows(planes, r, a);
                    let l = _mm_loadu_ps(lo.add(c));
                    let h = _mm_loadu_ps(hi.add(c));
                    let near = _mm_mul_ps(_mm_sub_ps(l, oo[a]), ii[a]);
                    let far = _mm_mul_ps(_mm_sub_ps(h, oo[a]), ff[a]);
                    t0 = _mm_max_ps(near, t0);
                    t1 = _mm_min_ps(far, t1);
                }
                _mm_storeu_ps(t_near.as_mut_ptr().add(c), t0);
                mask |= (_mm_movemask_ps(_mm_cmple_ps(t0, t1)) as u32) << c;
            }
        }
        (t_near, mask)
    }
}

/// The near and far plane rows of axis `a` for the ray `r`, in the planes at `planes`.
///
/// # Safety
/// `planes` must point to the six rows of a node's planes.
#[inline(always)]
unsafe fn rows<const W: usize>(
    planes: *const [f32; W],
    r: &SlabRay,
    a: usize,
) -> (*const f32, *const f32) {
    // SAFETY: the rows are below 6 (the ray's only constructor makes them so), so both
    // offsets stay inside the six rows; for eight-wide rows the byte offsets are the same
    // rows times the row size, added as they are.
    unsafe {
        if W == 8 {
            let p = planes.cast::<u8>();
            (
                p.add(r.near8()[a]).cast::<f32>(),
                p.add(r.far8()[a]).cast::<f32>(),
            )
        } else {
            (
                planes.add(r.near()[a]).cast::<f32>(),
                planes.add(r.far()[a]).cast::<f32>(),
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The SSE and AVX2 slab kernels (the AVX2 one with its broadcasts made per call and
    /// made once, as the walk does) give bit-identical distances and the same masks as the
    /// scalar one, and the one-box test the same answers (boxes with a corner on the ray
    /// among them, where the far planes' widening decides the hit), for boxes and rays with zeros,
    /// infinities and NaNs in them.
    #[test]
    fn simd_slab_kernels_match_scalar() {
        let mut stream = crate::test_stream(7);
        let mut next = || (stream() >> 33) as u32;
        let specials = [0.0, -0.0, f32::INFINITY, f32::NEG_INFINITY, f32::NAN, 1.0];
        let value = |next: &mut dyn FnMut() -> u32| {
            let r = next();
            if r.is_multiple_of(8) {
                specials[(r / 8) as usize % specials.len()]
            } else {
                (r % 2001) as f32 / 1000.0 - 1.0
            }
        };
        let (mut hits, mut lanes) = (0, 0);
        for _ in 0..4000 {
            let o = Vec3A::new(value(&mut next), value(&mut next), value(&mut next));
            let d = Vec3A::new(value(&mut next), value(&mut next), value(&mut next));
            let mut node = Node::<8>::EMPTY;
            for i in 0..8 {
                // A third of the boxes have a corner on the ray (rounded), where its entry
                // and exit distances meet within roundings: the far planes' widening
                // decides those lanes.
                let p = if next().is_multiple_of(3) {
                    o + d * ((next() % 1000 + 1) as f32 / 500.0)
                } else {
                    Vec3A::new(value(&mut next), value(&mut next), value(&mut next))
                };
                let q = Vec3A::new(value(&mut next), value(&mut next), value(&mut next));
                node.set_box(i, &Aabb::new(p.min(q), p.max(q)));
            }
            let inv = d.recip();
            let (t_min, t_max) = (
                0.0,
                if next().is_multiple_of(2) {
                    f32::INFINITY
                } else {
                    2.0
                },
            );
            let r = SlabRay::new(o, inv, Interval::new(t_min, t_max));
            let (t, mask) = node.intersect_scalar(&r, t_max);
            let bits = |t: [f32; 8]| t.map(f32::to_bits);
            #[cfg(target_arch = "x86_64")]
            {
                let (ts, ms) = node.intersect_sse(&r, t_max);
                assert_eq!((bits(ts), ms), (bits(t), mask), "SSE, o {o}, d {d}");
                if let Some(avx2) = Avx2::detect() {
                    let (ta, ma) =
                        raycast_core::dispatch!(Some(avx2), |s| node.intersect(s, &r, t_max));
                    assert_eq!((bits(ta), ma), (bits(t), mask), "AVX2, o {o}, d {d}");
                    // The walk's form, with the broadcasts made once per ray.
                    let s = Splat8::new(&r);
                    let (tb, mb) = raycast_core::dispatch!(Some(avx2), |simd| {
                        node.intersect_splat(simd, &r, &s, t_max)
                    });
                    assert_eq!((bits(tb), mb), (bits(t), mask), "AVX2 splat, o {o}, d {d}");
                }
            }
            // The one-box test the walk starts with gives each child's answer.
            for i in 0..8 {
                let b = node.child_box(i);
                assert_eq!(
                    r.enters(&b, t_max),
                    mask >> i & 1 == 1,
                    "box {b:?}, o {o}, d {d}"
                );
            }
            hits += mask.count_ones();
            lanes += 8;
        }
        assert!(
            hits > lanes / 20 && hits < lanes * 19 / 20,
            "{hits} of {lanes} hit"
        );
    }
}
