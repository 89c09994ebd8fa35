//! What a built tree costs: node count, surface area cost, memory, its leaves.

use raycast_core::Aabb;

use super::node::{EMPTY_CHILD, WideNode};
use super::{Bvh, Nodes};

impl Bvh {
    /// Number of nodes.
    #[must_use]
    pub fn node_count(&self) -> usize {
        match &self.nodes {
            Nodes::Empty => 0,
            Nodes::Bvh2(n) => n.len(),
            Nodes::Wide(n) => n.len(),
            Nodes::WideQ(n) => n.len(),
        }
    }

    /// The tree's surface area cost: the expected work for a ray that crosses the root's
    /// box, each node's visit costing `node_cost` and each primitive test `prim_cost`,
    /// with a box crossed in proportion to its surface area (MacDonald and Booth 1990).
    /// Lower is a better tree for the same primitives; 0 for an empty tree. A child with an
    /// empty box costs nothing (no ray crosses it).
    #[must_use]
    pub fn sah_cost(&self, node_cost: f32, prim_cost: f32) -> f32 {
        fn of<const W: usize>(nodes: &[impl WideNode<W>], (node, prim): (f32, f32)) -> f64 {
            // An empty box (a primitive the tree holds but no ray reaches) is never crossed.
            let area = |b: Aabb| {
                let d = (b.max - b.min).as_dvec3();
                if b.is_empty() {
                    0.0
                } else {
                    d.x * (d.y + d.z) + d.y * d.z
                }
            };
            // Every non-empty child: its box, and its cost once its box is crossed.
            let children = |i: usize| {
                let n = &nodes[i];
                (0..W).filter(|&k| n.child(k) != EMPTY_CHILD).map(|k| {
                    let count = n.count(k);
                    let cost = if count > 0 { prim * count as f32 } else { node };
                    (n.child_box(k), f64::from(cost))
                })
            };
            let root = children(0).fold(Aabb::EMPTY, |b, (c, _)| b.union(c));
            let root = area(root).max(f64::MIN_POSITIVE);
            let below: f64 = (0..nodes.len())
                .flat_map(children)
                .map(|(b, cost)| area(b) / root * cost)
                .sum();
            f64::from(node) + below
        }
        let costs = (node_cost, prim_cost);
        let cost = match &self.nodes {
            Nodes::Empty => 0.0,
            Nodes::Bvh2(n) => of(n, costs),
            Nodes::Wide(n) => of(n, costs),
            Nodes::WideQ(n) => of(n, costs),
        };
        cost as f32
    }

    /// Bytes of node and index storage.
    #[must_use]
    pub fn memory_bytes(&self) -> usize {
        let nodes = match &self.nodes {
            Nodes::Empty => 0,
            Nodes::Bvh2(n) => std::mem::size_of_val(n.as_slice()),
            Nodes::Wide(n) => std::mem::size_of_val(n.as_slice()),
            Nodes::WideQ(n) => std::mem::size_of_val(n.as_slice()),
        };
        nodes + std::mem::size_of_val(self.slots.as_slice())
    }

    /// How many leaves hold each primitive count: entry `n` is the number of leaves of `n`
    /// primitives (entry 0 is always 0; the vector ends at the largest leaf). The sizes
    /// count leaf slots, so over a pre-split tree they add up to [`Bvh::references`], not
    /// to [`Bvh::len`].
    #[must_use]
    pub fn leaf_histogram(&self) -> Vec<usize> {
        let mut h = Vec::new();
        for (_, n) in self.leaves() {
            let n = n as usize;
            if h.len() <= n {
                h.resize(n + 1, 0);
            }
            h[n] += 1;
        }
        h
    }

    /// Every leaf as `(first_slot, count)`, in no particular order.
    pub(crate) fn leaves(&self) -> Vec<(u32, u32)> {
        fn of<const W: usize>(nodes: &[impl WideNode<W>]) -> Vec<(u32, u32)> {
            let children = nodes
                .iter()
                .flat_map(|n| (0..W).map(|k| (n.child(k), n.count(k))));
            children
                .filter(|&(c, n)| c != EMPTY_CHILD && n > 0)
                .collect()
        }
        match &self.nodes {
            Nodes::Empty => Vec::new(),
            Nodes::Bvh2(n) => of(n),
            Nodes::Wide(n) => of(n),
            Nodes::WideQ(n) => of(n),
        }
    }
}
