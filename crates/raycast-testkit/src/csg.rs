//! CSG trees as plain parameters: leaves (spheres and boxes) with their transforms, inner
//! nodes with an operator and a transform of their subtree, and the f64 implicit function
//! of the result by the min/max composition (Ricci 1973; Pasko et al. 1995, "Function
//! representation in geometric modeling"): union = `min(a, b)`, intersection = `max(a, b)`,
//! difference = `max(a, −b)`. The zero set of the composition is the boundary of the
//! Boolean result and its sign is the inside test, whatever the scales of the leaves.
//!
//! The testkit cannot depend on `raycast-csg`; a test builds the real tree from these
//! parameters (leaves first, depth-first, the order `leaves` gives) and checks it with
//! [`crate::check_conformance`] against [`CsgParams::implicit`].

use crate::params::{SphereParams, unit_from_uv};
use crate::strategy::{arb_transform_within, arb_unit_vec3};
use glam::{DAffine3, DVec3, Vec2, Vec3A};
use proptest::prelude::*;
use raycast_core::{Aabb, Transform};
use std::fmt;

/// A Boolean operator on solids.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CsgOp {
    /// Inside either.
    Union,
    /// Inside both.
    Intersection,
    /// Inside the left and not the right.
    Difference,
}

/// A leaf solid in its own frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CsgLeaf {
    /// A sphere.
    Sphere(SphereParams),
    /// An axis-aligned box from `min` to `max`.
    Cuboid {
        /// Lowest corner.
        min: Vec3A,
        /// Highest corner.
        max: Vec3A,
    },
}

impl CsgLeaf {
    /// Negative inside: the sphere's `|p − c|² − r²`, the box's largest signed slab distance.
    #[must_use]
    pub fn implicit(&self, p: DVec3) -> f64 {
        match self {
            Self::Sphere(s) => s.implicit(p),
            Self::Cuboid { min, max } => {
                let (lo, hi) = (min.as_dvec3(), max.as_dvec3());
                (lo - p).max(p - hi).max_element()
            }
        }
    }

    /// `∇f(p)` of [`CsgLeaf::implicit`]: the sphere's `2(p − c)`, the box's outward axis of
    /// its largest slab term.
    #[must_use]
    pub fn gradient(&self, p: DVec3) -> DVec3 {
        match self {
            Self::Sphere(s) => s.gradient(p),
            Self::Cuboid { min, max } => {
                let d = (min.as_dvec3() - p).max(p - max.as_dvec3());
                let axis = if d.x >= d.y && d.x >= d.z {
                    0
                } else if d.y >= d.z {
                    1
                } else {
                    2
                };
                let mut g = DVec3::ZERO;
                g[axis] = if p[axis] - f64::from(max[axis]) >= f64::from(min[axis]) - p[axis] {
                    1.0
                } else {
                    -1.0
                };
                g
            }
        }
    }

    /// A point on the surface for `uv ∈ [0, 1]²`.
    #[must_use]
    pub fn surface_point(&self, uv: Vec2) -> DVec3 {
        match self {
            Self::Sphere(s) => s.center.as_dvec3() + f64::from(s.radius) * unit_from_uv(uv),
            Self::Cuboid { min, max } => {
                // Project the sphere direction onto the box: a point of the face it meets.
                let (lo, hi) = (min.as_dvec3(), max.as_dvec3());
                let (c, h) = ((lo + hi) * 0.5, (hi - lo) * 0.5);
                let d = unit_from_uv(uv) / h;
                c + unit_from_uv(uv) / d.abs().max_element()
            }
        }
    }

    /// The leaf's own bounds.
    #[must_use]
    pub fn bounds(&self) -> Aabb {
        match self {
            Self::Sphere(s) => Aabb::new(s.center - s.radius, s.center + s.radius),
            Self::Cuboid { min, max } => Aabb::new(*min, *max),
        }
    }
}

/// A CSG tree: leaves and binary nodes, each placed in its parent's frame by `transform`
/// (local → parent).
#[derive(Clone, PartialEq)]
pub enum CsgParams {
    /// A leaf solid.
    Leaf {
        /// The solid in its frame.
        leaf: CsgLeaf,
        /// Its frame in the parent's.
        transform: Transform,
    },
    /// `left op right`.
    Node {
        /// The operator.
        op: CsgOp,
        /// The left operand (the one cut, for a difference).
        left: Box<CsgParams>,
        /// The right operand.
        right: Box<CsgParams>,
        /// The subtree's frame in the parent's.
        transform: Transform,
    },
}

/// The f64 inverse of `t` (parent → local), from its f32 matrix.
fn inverse_f64(t: &Transform) -> DAffine3 {
    let m = t.matrix();
    DAffine3::from_cols(
        m.matrix3.x_axis.as_dvec3(),
        m.matrix3.y_axis.as_dvec3(),
        m.matrix3.z_axis.as_dvec3(),
        m.translation.as_dvec3(),
    )
    .inverse()
}

impl CsgParams {
    /// The frame of this node in its parent's.
    #[must_use]
    pub fn transform(&self) -> &Transform {
        match self {
            Self::Leaf { transform, .. } | Self::Node { transform, .. } => transform,
        }
    }

    /// The min/max composition at `p` (in the parent's frame): negative inside the result.
    #[must_use]
    pub fn implicit(&self, p: DVec3) -> f64 {
        let q = inverse_f64(self.transform()).transform_point3(p);
        match self {
            Self::Leaf { leaf, .. } => leaf.implicit(q),
            Self::Node {
                op, left, right, ..
            } => {
                let (a, b) = (left.implicit(q), right.implicit(q));
                match op {
                    CsgOp::Union => a.min(b),
                    CsgOp::Intersection => a.max(b),
                    CsgOp::Difference => a.max(-b),
                }
            }
        }
    }

    /// `∇f(p)` of [`CsgParams::implicit`] (in the parent's frame): the gradient of the leaf
    /// whose value the min/max composition takes (ties to the left), carried through each
    /// frame by `M⁻ᵀ`, negated where a difference takes `−b`. At a seam this is one leaf's
    /// gradient, not the average central differences would give.
    #[must_use]
    pub fn gradient(&self, p: DVec3) -> DVec3 {
        let inv = inverse_f64(self.transform());
        let q = inv.transform_point3(p);
        let local = match self {
            Self::Leaf { leaf, .. } => leaf.gradient(q),
            Self::Node {
                op, left, right, ..
            } => {
                let (a, b) = (left.implicit(q), right.implicit(q));
                match op {
                    CsgOp::Union if a <= b => left.gradient(q),
                    CsgOp::Intersection if a >= b => left.gradient(q),
                    CsgOp::Union | CsgOp::Intersection => right.gradient(q),
                    CsgOp::Difference if a >= -b => left.gradient(q),
                    CsgOp::Difference => -right.gradient(q),
                }
            }
        };
        inv.matrix3.transpose() * local
    }

    /// The leaves in depth-first order, each with its frame in this node's parent's frame.
    #[must_use]
    pub fn leaves(&self) -> Vec<(CsgLeaf, Transform)> {
        let mut out = Vec::new();
        self.collect_leaves(&Transform::IDENTITY, &mut out);
        out
    }

    fn collect_leaves(&self, outer: &Transform, out: &mut Vec<(CsgLeaf, Transform)>) {
        let here = outer.then_after(self.transform());
        match self {
            Self::Leaf { leaf, .. } => out.push((*leaf, here)),
            Self::Node { left, right, .. } => {
                left.collect_leaves(&here, out);
                right.collect_leaves(&here, out);
            }
        }
    }

    /// The distance from `p` (in this node's parent's frame) to each leaf's surface, in
    /// [`CsgParams::leaves`] order, to first order: `|f|/|∇f|` of the leaf's implicit
    /// function, its gradient carried out of the leaf's frame by `M⁻ᵀ`.
    #[must_use]
    pub fn leaf_distances(&self, p: DVec3) -> Vec<f64> {
        self.leaves()
            .iter()
            .map(|(leaf, xf)| {
                let inv = inverse_f64(xf);
                let q = inv.transform_point3(p);
                let g = inv.matrix3.transpose() * leaf.gradient(q);
                leaf.implicit(q).abs() / g.length()
            })
            .collect()
    }

    /// Whether `p` lies within `reach` of the surfaces of two leaves: next to a seam where
    /// one leaf's surface meets another's (what [`crate::Waiver::Crease`] may excuse).
    #[must_use]
    pub fn near_seam(&self, p: DVec3, reach: f64) -> bool {
        self.leaf_distances(p)
            .iter()
            .filter(|&&d| d <= reach)
            .count()
            >= 2
    }

    /// Depth of the tree (a leaf is 1).
    #[must_use]
    pub fn depth(&self) -> usize {
        match self {
            Self::Leaf { .. } => 1,
            Self::Node { left, right, .. } => 1 + left.depth().max(right.depth()),
        }
    }

    /// A point on the result's surface for `uv ∈ [0, 1]²`, for aiming rays: leaf surface
    /// points tried in a sequence fixed by `uv` until one lies on the result's boundary
    /// (its composed value is the leaf's own, to `1e-9` relative; up to 128 tries, so a sliver
    /// left by a difference is found too), else the first tried.
    #[must_use]
    pub fn sample_surface(&self, uv: Vec2) -> Vec3A {
        let leaves = self.leaves();
        let mut first = None;
        let mut s = (f64::from(uv.x) * 7919.0 + f64::from(uv.y) * 104_729.0) as u64;
        for i in 0..128 {
            s = s
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            let k = ((s >> 33) as usize + i) % leaves.len();
            let w = Vec2::new(
                ((s >> 11) & 0xffff) as f32 / 65536.0,
                ((s >> 27) & 0xffff) as f32 / 65536.0,
            );
            let w = if i == 0 { uv } else { w };
            let (leaf, xf) = &leaves[k];
            let local = leaf.surface_point(w);
            let m = xf.matrix();
            let p = DAffine3::from_cols(
                m.matrix3.x_axis.as_dvec3(),
                m.matrix3.y_axis.as_dvec3(),
                m.matrix3.z_axis.as_dvec3(),
                m.translation.as_dvec3(),
            )
            .transform_point3(local);
            first.get_or_insert(p);
            let f = self.implicit(p);
            if f.abs() <= 1e-9 * (1.0 + p.length_squared()) {
                return p.as_vec3a();
            }
        }
        first.unwrap_or_default().as_vec3a()
    }
}

impl fmt::Debug for CsgParams {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Leaf { leaf, transform } => write!(f, "{leaf:?} @ {:?}", transform.matrix()),
            Self::Node {
                op,
                left,
                right,
                transform,
            } => write!(f, "{op:?}({left:?}, {right:?}) @ {:?}", transform.matrix()),
        }
    }
}

/// A leaf: a sphere of radius `0.3..1.2` centred in `[−0.8, 0.8]³`, or a box with sides
/// `0.3..2` centred there, under a rotation with mild scales (`10^±0.3`).
pub fn arb_csg_leaf() -> impl Strategy<Value = CsgParams> + Clone {
    let c = || -0.8f32..0.8;
    let sphere = (c(), c(), c(), 0.3f32..1.2).prop_map(|(x, y, z, radius)| {
        CsgLeaf::Sphere(SphereParams {
            center: Vec3A::new(x, y, z),
            radius,
        })
    });
    let cuboid =
        (c(), c(), c(), 0.15f32..1.0, 0.15f32..1.0, 0.15f32..1.0).prop_map(|(x, y, z, a, b, h)| {
            let (c, e) = (Vec3A::new(x, y, z), Vec3A::new(a, b, h));
            CsgLeaf::Cuboid {
                min: c - e,
                max: c + e,
            }
        });
    (prop_oneof![sphere, cuboid], arb_transform_within(0.3, -0.5))
        .prop_map(|(leaf, transform)| CsgParams::Leaf { leaf, transform })
}

/// A random tree of up to `depth` levels (`depth ≥ 1`) of spheres and boxes; every node
/// carries a random rotation (inner nodes: about a random axis, no scale), and the root
/// also a random placement `arb_transform_within(1, 3)` (scales `10^±1`, shifts to `10^3`).
pub fn arb_csg(depth: u32) -> impl Strategy<Value = CsgParams> {
    let tree = arb_csg_leaf().prop_recursive(depth.saturating_sub(1), 1 << depth, 2, |inner| {
        (
            prop_oneof![
                Just(CsgOp::Union),
                Just(CsgOp::Intersection),
                Just(CsgOp::Difference)
            ],
            inner.clone(),
            inner,
            arb_unit_vec3(),
            -180.0f32..180.0,
        )
            .prop_map(|(op, left, right, axis, deg)| CsgParams::Node {
                op,
                left: Box::new(left),
                right: Box::new(right),
                // `arb_unit_vec3` is unit to f32 rounding and the angle finite.
                transform: Transform::rotate(axis, deg).expect("a finite unit axis"),
            })
    });
    (tree, arb_transform_within(1.0, 3.0)).prop_map(|(tree, outer)| match tree {
        CsgParams::Leaf { leaf, transform } => CsgParams::Leaf {
            leaf,
            transform: outer.then_after(&transform),
        },
        CsgParams::Node {
            op,
            left,
            right,
            transform,
        } => CsgParams::Node {
            op,
            left,
            right,
            transform: outer.then_after(&transform),
        },
    })
}
