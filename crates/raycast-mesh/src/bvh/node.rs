//! The traversal layout shared by both tree shapes: a node holds `W` child boxes in
//! structure-of-arrays form (so the slab test of all children runs lane-parallel), and per
//! child either a node index or a leaf range of primitive slots. `W = 2` is the binary
//! layout, `W = 8` the wide one (topology from obvhs's CWBVH conversion, Ylitie et al. 2017).
//!
//! The slab test is Williams et al. 2005 with Ize 2013's robustness fix (the far bound
//! times `1 + 2γ(3)`), written so that `0·inf = NaN` leaves the interval unchanged and
//! `1/±0 = ±inf` is used as is (no clamping of `1/d`).
use glam::Vec3A;
use raycast_core::{Aabb, gamma};

/// Ize 2013: the far bound widened by the rounding of both bounds.
pub(crate) const FAR_SCALE: f32 = 1.0 + 2.0 * gamma(3);

/// A child slot that holds nothing.
pub(crate) const EMPTY_CHILD: u32 = u32::MAX;

/// A node with `W` children.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(32))]
pub(crate) struct Node<const W: usize> {
    /// Child box minima per axis.
    pub min: [[f32; W]; 3],
    /// Child box maxima per axis.
    pub max: [[f32; W]; 3],
    /// Inner child: node index. Leaf child: first primitive slot. Empty: `EMPTY_CHILD`.
    pub child: [u32; W],
    /// 0 for inner or empty children, else the number of primitives in the leaf.
    pub count: [u32; W],
}

impl<const W: usize> Node<W> {
    /// A node whose children are all empty.
    pub const EMPTY: Self = Self {
        min: [[f32::INFINITY; W]; 3],
        max: [[f32::NEG_INFINITY; W]; 3],
        child: [EMPTY_CHILD; W],
        count: [0; W],
    };

    /// Sets child `i`'s box.
    #[inline]
    pub fn set_box(&mut self, i: usize, b: &Aabb) {
        for a in 0..3 {
            self.min[a][i] = b.min[a];
            self.max[a][i] = b.max[a];
        }
    }

    /// Child `i`'s box.
    #[inline]
    pub fn child_box(&self, i: usize) -> Aabb {
        Aabb::new(
            Vec3A::new(self.min[0][i], self.min[1][i], self.min[2][i]),
            Vec3A::new(self.max[0][i], self.max[1][i], self.max[2][i]),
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

    /// The robust slab test of every child: the entry distance per child and the mask of
    /// children hit.
    #[inline(always)]
    pub fn intersect(
        &self,
        o: Vec3A,
        inv: Vec3A,
        neg: [bool; 3],
        t_min: f32,
        t_max: f32,
    ) -> ([f32; W], u32) {
        let mut t0 = [t_min; W];
        let mut t1 = [t_max; W];
        for a in 0..3 {
            let (lo, hi) = if neg[a] {
                (&self.max[a], &self.min[a])
            } else {
                (&self.min[a], &self.max[a])
            };
            let (oa, ia) = (o[a], inv[a]);
            for i in 0..W {
                let near = (lo[i] - oa) * ia;
                let far = (hi[i] - oa) * ia * FAR_SCALE;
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
}
