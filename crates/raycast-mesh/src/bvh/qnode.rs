//! Quantised eight-wide nodes: half the size of [`Node<8>`] (128 bytes, two cache lines,
//! the first holding everything the slab test reads), with boxes that are never smaller
//! than the exact ones.
//!
//! Each plane is a byte `q` that decodes as `origin[a] + q·2^e[a]`, with the node's union
//! box minimum as origin and a power-of-two step per axis (the idea of Ylitie et al. 2017's
//! compressed wide BVH). The product `q·2^e` is exact, so a decoded plane carries the single
//! rounding of the addition, and the same f32 operations run at build time and in the
//! traversal. At build time every plane is checked against the exact box with those
//! operations and moved one step outward until it lies outside it: a decoded box always
//! contains the exact box, so the robust slab test of [`Node`] (Ize 2013) run on decoded
//! planes keeps every hit; it can only visit a little more. A node whose boxes cannot be
//! encoded (infinite or NaN extents) makes the whole tree keep exact nodes.
use glam::Vec3A;
use raycast_core::Aabb;
#[cfg(target_arch = "x86_64")]
use raycast_core::simd::Avx2;
use raycast_core::simd::{Portable, Simd};

use super::node::{EMPTY_CHILD, Node, SlabRay, WideNode};

/// A quantised node with eight children.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub(crate) struct QNode {
    /// Quantised planes: minima per axis (rows 0–2), then maxima (rows 3–5).
    q: [[u8; 8]; 6],
    /// The decoding origin per axis.
    origin: [f32; 3],
    /// The decoding step per axis is `2^exp`.
    exp: [i8; 3],
    /// Bit `k` set when child `k` holds something (empty children may decode to a point).
    valid: u8,
    /// As in [`Node`]: node index, or first primitive slot of a leaf.
    pub child: [u32; 8],
    /// As in [`Node`]: 0 for inner or empty children, else the leaf's primitive count.
    pub count: [u32; 8],
}

/// `2^e` for `e` in the normal range.
#[inline(always)]
fn step(e: i8) -> f32 {
    f32::from_bits(((i32::from(e) + 127) as u32) << 23)
}

/// One decoded plane: the same two operations as the traversal's.
#[inline(always)]
fn decode(q: u8, origin: f32, step: f32) -> f32 {
    f32::from(q) * step + origin
}

impl QNode {
    /// Encodes `exact` (same children), or `None` when a box cannot be encoded.
    pub fn encode(exact: &Node<8>) -> Option<Self> {
        let mut out = Self {
            q: [
                [u8::MAX; 8],
                [u8::MAX; 8],
                [u8::MAX; 8],
                [0; 8],
                [0; 8],
                [0; 8],
            ],
            origin: [0.0; 3],
            exp: [0; 3],
            valid: 0,
            child: exact.child,
            count: exact.count,
        };
        let boxes: [Aabb; 8] = std::array::from_fn(|k| exact.child_box(k));
        let mut union = Aabb::EMPTY;
        for (k, b) in boxes.iter().enumerate() {
            if exact.child[k] != EMPTY_CHILD && b.min.cmple(b.max).all() {
                out.valid |= 1 << k;
                union = union.union(*b);
            }
        }
        if out.valid == 0 {
            return Some(out);
        }
        if !(union.min.is_finite() && union.max.is_finite()) {
            return None;
        }
        for a in 0..3 {
            let (lo, hi) = (union.min[a], union.max[a]);
            let e = exponent(lo, hi)?;
            let s = step(e);
            (out.origin[a], out.exp[a]) = (lo, e);
            for (k, b) in boxes.iter().enumerate() {
                if out.valid & (1 << k) == 0 {
                    continue;
                }
                let (m, big_m) = (b.min[a], b.max[a]);
                let cells = |x: f32| (f64::from(x) - f64::from(lo)) / f64::from(s);
                // Round down (minimum) and up (maximum), then step outward until the
                // decoded plane is outside the exact one.
                let mut ql = cells(m).floor().clamp(0.0, 255.0) as u8;
                while ql > 0 && decode(ql, lo, s) > m {
                    ql -= 1;
                }
                let mut qh = cells(big_m).ceil().clamp(0.0, 255.0) as u8;
                while qh < u8::MAX && decode(qh, lo, s) < big_m {
                    qh += 1;
                }
                if !(decode(ql, lo, s) <= m && decode(qh, lo, s) >= big_m) {
                    return None;
                }
                (out.q[a][k], out.q[a + 3][k]) = (ql, qh);
            }
        }
        Some(out)
    }

    /// The decoded planes (each at least as far out as the exact one).
    #[inline(always)]
    fn planes(&self) -> [[f32; 8]; 6] {
        std::array::from_fn(|r| {
            let a = r % 3;
            let s = step(self.exp[a]);
            self.q[r].map(|q| decode(q, self.origin[a], s))
        })
    }

    /// Child `k`'s decoded box (empty for an empty child).
    pub fn child_box(&self, k: usize) -> Aabb {
        if self.valid & (1 << k) == 0 {
            return Aabb::EMPTY;
        }
        let p = self.planes();
        Aabb::new(
            Vec3A::new(p[0][k], p[1][k], p[2][k]),
            Vec3A::new(p[3][k], p[4][k], p[5][k]),
        )
    }

    /// The same children with exact-node storage and empty boxes (for a refit).
    pub fn topology(&self) -> Node<8> {
        let mut n = Node::<8>::EMPTY;
        (n.child, n.count) = (self.child, self.count);
        n
    }

    /// The slab test through a decoded exact node (the portable path of [`WideNode::intersect`]).
    #[inline(always)]
    fn intersect_decoded(&self, r: &SlabRay, t_max: f32) -> ([f32; 8], u32) {
        let mut n = Node::<8>::EMPTY;
        n.planes = self.planes();
        let (t, mask) = n.intersect(Portable, r, t_max);
        (t, mask & u32::from(self.valid))
    }

    /// The AVX2 slab test with the planes decoded in registers: the same operations as
    /// [`QNode::planes`] followed by [`WideNode::intersect`]'s kernel (no FMA). The token
    /// proves the CPU has AVX2; the intrinsics become single instructions where this is
    /// inlined into code compiled with AVX2 ([`dispatch!`](raycast_core::dispatch)).
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn intersect_avx2(&self, _avx2: Avx2, r: &SlabRay, t_max: f32) -> ([f32; 8], u32) {
        let (o, inv, t_min) = (r.o, r.inv, r.t_min);
        use std::arch::x86_64::{
            __m128i, _CMP_LE_OQ, _mm_loadl_epi64, _mm256_add_ps, _mm256_cmp_ps, _mm256_cvtepi32_ps,
            _mm256_cvtepu8_epi32, _mm256_max_ps, _mm256_min_ps, _mm256_movemask_ps, _mm256_mul_ps,
            _mm256_set1_ps, _mm256_storeu_ps, _mm256_sub_ps,
        };
        let mut t_near = [t_min; 8];
        // SAFETY: the `Avx2` token proves the CPU has AVX2. Each row is 8 bytes, read by one 8-byte load;
        // the store writes the 8 lanes of `t_near`.
        unsafe {
            let row = |r: usize| {
                let q = _mm_loadl_epi64(self.q[r].as_ptr().cast::<__m128i>());
                _mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(q))
            };
            let mut t0 = _mm256_set1_ps(t_min);
            let mut t1 = _mm256_set1_ps(t_max);
            for a in 0..3 {
                let (org, s) = (
                    _mm256_set1_ps(self.origin[a]),
                    _mm256_set1_ps(step(self.exp[a])),
                );
                let l = _mm256_add_ps(_mm256_mul_ps(row(r.near()[a]), s), org);
                let h = _mm256_add_ps(_mm256_mul_ps(row(r.far()[a]), s), org);
                let (oa, ia) = (_mm256_set1_ps(o[a]), _mm256_set1_ps(inv[a]));
                let fa = _mm256_set1_ps(r.inv_far[a]);
                let near = _mm256_mul_ps(_mm256_sub_ps(l, oa), ia);
                let far = _mm256_mul_ps(_mm256_sub_ps(h, oa), fa);
                t0 = _mm256_max_ps(near, t0);
                t1 = _mm256_min_ps(far, t1);
            }
            _mm256_storeu_ps(t_near.as_mut_ptr(), t0);
            let mask = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(t0, t1)) as u32;
            (t_near, mask)
        }
    }
}

impl WideNode<8> for QNode {
    /// On the decoded boxes, with the mask limited to valid children: with `AVX2` the
    /// planes are decoded in registers, otherwise to an exact node first; both give the
    /// same answers.
    #[inline(always)]
    fn intersect<S: Simd>(&self, simd: S, r: &SlabRay, t_max: f32) -> ([f32; 8], u32) {
        #[cfg(target_arch = "x86_64")]
        if let Some(avx2) = simd.avx2() {
            let (t, mask) = self.intersect_avx2(avx2, r, t_max);
            return (t, mask & u32::from(self.valid));
        }
        let _ = simd;
        self.intersect_decoded(r, t_max)
    }
    #[inline(always)]
    fn refs(&self) -> (&[u32; 8], &[u32; 8]) {
        (&self.child, &self.count)
    }
    #[inline(always)]
    fn child_box(&self, k: usize) -> Aabb {
        QNode::child_box(self, k)
    }
}

/// The smallest step exponent with which 255 steps from `lo` reach `hi` (in the f32
/// arithmetic of [`decode`]), or `None` when none does.
fn exponent(lo: f32, hi: f32) -> Option<i8> {
    let ext = f64::from(hi) - f64::from(lo);
    let guess = if ext > 0.0 {
        (ext / 255.0).log2().ceil() as i32
    } else {
        -126
    };
    (guess.clamp(-126, 127)..=127)
        .map(|e| e as i8)
        .find(|&e| decode(u8::MAX, lo, step(e)) >= hi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use raycast_core::simd::Avx2;

    /// Decoded boxes contain the exact ones; the AVX2 kernel, the decoded-node kernel and
    /// the exact slab test on the decoded planes agree bit for bit; every ray that hits an
    /// exact box hits its decoded box.
    #[test]
    fn quantised_boxes_are_conservative_and_kernels_agree() {
        let mut stream = crate::test_stream(11);
        let mut next = || (stream() >> 40) as f32 / (1u64 << 24) as f32;
        let (mut exact_hits, mut checked) = (0, 0);
        for case in 0..3000 {
            // Scales from 1e-30 to 1e30, centres far from the origin.
            let scale = 10f32.powi((case % 13) * 5 - 30);
            let centre = Vec3A::new(next(), next(), next()) * scale * 1e3 * (case % 2) as f32;
            let mut exact = Node::<8>::EMPTY;
            for k in 0..8 {
                if k == 5 && case % 3 == 0 {
                    continue; // an empty slot
                }
                let p = centre + Vec3A::new(next(), next(), next()) * scale;
                let q = p + Vec3A::new(next(), next(), next()) * scale * 0.3;
                exact.set_box(k, &Aabb::new(p, q));
                exact.child[k] = k as u32;
            }
            let node = QNode::encode(&exact).expect("finite boxes encode");
            for k in 0..8 {
                let (e, d) = (exact.child_box(k), node.child_box(k));
                if exact.child[k] == EMPTY_CHILD {
                    assert!(node.valid & (1 << k) == 0);
                    continue;
                }
                assert!(
                    d.min.cmple(e.min).all() && d.max.cmpge(e.max).all(),
                    "{e:?} {d:?}"
                );
            }
            for _ in 0..4 {
                let o = centre + (Vec3A::new(next(), next(), next()) * 3.0 - 1.0) * scale;
                let target = centre + Vec3A::new(next(), next(), next()) * scale;
                let d = target - o;
                let r = SlabRay::new(o, d.recip(), raycast_core::Interval::POSITIVE);
                let (t_exact, m_exact) = exact.intersect(Portable, &r, f32::MAX);
                let (t, mask) = node.intersect_decoded(&r, f32::MAX);
                assert_eq!(m_exact & !mask, 0, "an exact hit lost");
                exact_hits += m_exact.count_ones();
                for k in 0..8 {
                    if m_exact & (1 << k) != 0 {
                        assert!(t[k] <= t_exact[k]);
                    }
                }
                if let Some(avx2) = Avx2::detect() {
                    let (ta, ma) =
                        raycast_core::dispatch!(Some(avx2), |s| node.intersect(s, &r, f32::MAX));
                    assert_eq!((ta.map(f32::to_bits), ma), (t.map(f32::to_bits), mask));
                }
                checked += 1;
            }
        }
        assert!(
            exact_hits > checked / 8,
            "{exact_hits} hits in {checked} rays"
        );
        // Boxes that cannot be encoded keep the tree exact.
        let mut inf = Node::<8>::EMPTY;
        inf.set_box(0, &Aabb::INFINITE);
        inf.child[0] = 0;
        assert!(QNode::encode(&inf).is_none());
    }
}
