//! Box and point queries: every leaf whose box overlaps a query box.

use glam::Vec3A;
use raycast_core::Aabb;
use smallvec::SmallVec;

use super::node::{EMPTY_CHILD, WideNode};
use super::{Bvh, Nodes};

impl Bvh {
    /// Calls `f(i)` for every primitive in a leaf whose box overlaps `query`: a superset of
    /// the primitives whose own boxes overlap (the tree does not store those); test them.
    /// Each primitive once, also when it sits in several leaves (a pre-split tree: the
    /// primitives are then collected and called in increasing order).
    pub fn query_box(&self, query: &Aabb, f: impl FnMut(u32)) {
        if self.is_pre_split() {
            let mut found = Vec::new();
            self.query_slots(query, |i| found.push(i));
            found.sort_unstable();
            found.dedup();
            return found.into_iter().for_each(f);
        }
        self.query_slots(query, f);
    }

    /// Calls `f(i)` for the primitive of every slot in a leaf whose box overlaps `query`.
    fn query_slots(&self, query: &Aabb, mut f: impl FnMut(u32)) {
        let slots = &self.slots;
        let mut visit =
            |first: u32, count: u32| (first..first + count).for_each(|s| f(slots[s as usize]));
        match &self.nodes {
            Nodes::Empty => {}
            Nodes::Bvh2(nodes) => query_nodes(nodes, query, &mut visit),
            Nodes::Wide(nodes) => query_nodes(nodes, query, &mut visit),
            Nodes::WideQ(nodes) => query_nodes(nodes, query, &mut visit),
        }
    }

    /// Calls `f(i)` for every primitive in a leaf whose box contains `p` (a superset, as for
    /// [`Bvh::query_box`]).
    pub fn query_point(&self, p: Vec3A, f: impl FnMut(u32)) {
        self.query_box(&Aabb::new(p, p), f);
    }
}

fn query_nodes<const W: usize>(
    nodes: &[impl WideNode<W>],
    query: &Aabb,
    visit: &mut impl FnMut(u32, u32),
) {
    let mut stack: SmallVec<[u32; 64]> = SmallVec::new();
    stack.push(0);
    while let Some(i) = stack.pop() {
        let node = &nodes[i as usize];
        for k in 0..W {
            let (c, n) = (node.child(k), node.count(k));
            if c != EMPTY_CHILD && node.child_box(k).overlaps(query) {
                if n > 0 {
                    visit(c, n);
                } else {
                    stack.push(c);
                }
            }
        }
    }
}
