//! Trees from obvhs: PLOC with reinsertion, then a copy of its binary tree, our greedy
//! eight-wide collapse or a copy of its CWBVH conversion (topology only; the boxes come
//! from the refit).

use obvhs::bvh2::{Bvh2, leaf_collapser::collapse, reinsertion::ReinsertionOptimizer};
use obvhs::cwbvh::{CwBvh, bvh2_to_cwbvh::bvh2_to_cwbvh};
use obvhs::ploc::{PlocBuilder, SortPrecision};
use raycast_core::Aabb;

use super::node::Node;
use super::{Bvh, Layout, Nodes, PlocOptions, WideConversion, build_boxes};

impl Bvh {
    /// obvhs's PLOC and reinsertion, then the layout's collapse or conversion (topology only).
    pub(super) fn build_ploc(boxes: &[Aabb], o: &PlocOptions, layout: Layout) -> Self {
        let prims = build_boxes(boxes);
        let mut bvh2 = PlocBuilder::with_capacity(boxes.len()).build(
            o.ploc_distance(),
            &prims,
            (0..boxes.len() as u32).collect(),
            SortPrecision::U64,
            o.search_depth_threshold,
        );
        let mut reinsertion = ReinsertionOptimizer::default();
        reinsertion.run(&mut bvh2, o.reinsertion_ratio, None);
        match layout {
            Layout::Bvh2 => {
                collapse(
                    &mut bvh2,
                    o.max_leaf_size.clamp(1, 255),
                    o.collapse_traversal_cost,
                );
                let post = o.reinsertion_ratio * o.post_collapse_reinsertion;
                reinsertion.run(&mut bvh2, post, None);
                Self::from_bvh2(&bvh2)
            }
            Layout::Wide | Layout::WideCompact => match o.wide {
                WideConversion::Optimal => Self::from_cwbvh(&bvh2_to_cwbvh(
                    &bvh2,
                    o.max_leaf_size.clamp(1, 3),
                    true,
                    false,
                )),
                WideConversion::Greedy => Self::widen(&bvh2, o.max_leaf_size.clamp(1, 4)),
            },
        }
    }

    /// Copies obvhs's binary tree in depth-first preorder (children after parents).
    pub(super) fn from_bvh2(src: &Bvh2) -> Self {
        let slots = src.primitive_indices.clone();
        let root = &src.nodes[0];
        if root.is_leaf() {
            let mut node = Node::<2>::EMPTY;
            node.child[0] = root.first_index;
            node.count[0] = root.prim_count;
            return Self::new(Nodes::Bvh2(vec![node]), slots);
        }
        let mut nodes = crate::hugepage::vec_with_capacity(src.nodes.len());
        nodes.push(Node::<2>::EMPTY);
        let mut todo = vec![(0usize, 0usize)];
        while let Some((s, d)) = todo.pop() {
            let first = src.nodes[s].first_index as usize;
            for k in 0..2 {
                let c = &src.nodes[first + k];
                if c.is_leaf() {
                    nodes[d].child[k] = c.first_index;
                    nodes[d].count[k] = c.prim_count;
                } else {
                    nodes[d].child[k] = nodes.len() as u32;
                    todo.push((first + k, nodes.len()));
                    nodes.push(Node::EMPTY);
                }
            }
        }
        Self::new(Nodes::Bvh2(nodes), slots)
    }

    /// Collapses obvhs's binary tree into an eight-wide one in linear time (topology only;
    /// boxes come from the refit). Every subtree of at most `max_leaf` primitives becomes a
    /// leaf (its primitives renumbered into consecutive slots). Each wide node starts from a
    /// binary node's two children and keeps opening the inner child of largest surface
    /// area, replacing it by its two children, until it has eight children or only leaves
    /// (the collapse of Wald et al. 2008, "Getting Rid of Packets", as in Embree's wide
    /// builders).
    pub(super) fn widen(src: &Bvh2, max_leaf: u32) -> Self {
        let nodes_in = &src.nodes;
        let kids_of = |i: usize| {
            let f = nodes_in[i].first_index as usize;
            (f, f + 1)
        };
        // Primitives under each binary node, children before parents: a reverse sweep when
        // every child is stored after its parent (PLOC's order), else a depth-first order.
        let children_after = (0..nodes_in.len()).all(|i| nodes_in[i].is_leaf() || kids_of(i).0 > i);
        let order: Vec<usize> = if children_after {
            (0..nodes_in.len()).collect()
        } else {
            let mut order = Vec::with_capacity(nodes_in.len());
            let mut todo = vec![0usize];
            while let Some(i) = todo.pop() {
                order.push(i);
                if !nodes_in[i].is_leaf() {
                    let (l, r) = kids_of(i);
                    todo.extend([l, r]);
                }
            }
            order
        };
        let mut under = vec![0u32; nodes_in.len()];
        for &i in order.iter().rev() {
            under[i] = if nodes_in[i].is_leaf() {
                nodes_in[i].prim_count
            } else {
                let (l, r) = kids_of(i);
                under[l] + under[r]
            };
        }
        let is_leaf = |i: usize| nodes_in[i].is_leaf() || under[i] <= max_leaf;
        // A leaf's primitives, appended to `slots`: its (first slot, count).
        let mut slots = Vec::with_capacity(src.primitive_indices.len());
        let mut below = Vec::new();
        let mut emit = |i: usize, slots: &mut Vec<u32>| {
            let start = slots.len() as u32;
            let todo = &mut below;
            todo.push(i);
            while let Some(j) = todo.pop() {
                let node = &nodes_in[j];
                if node.is_leaf() {
                    let f = node.first_index as usize;
                    slots
                        .extend_from_slice(&src.primitive_indices[f..f + node.prim_count as usize]);
                } else {
                    let (l, r) = kids_of(j);
                    todo.extend([r, l]);
                }
            }
            (start, slots.len() as u32 - start)
        };
        let mut nodes = crate::hugepage::vec_with_capacity(nodes_in.len() / 2 + 1);
        nodes.push(Node::<8>::EMPTY);
        if is_leaf(0) {
            (nodes[0].child[0], nodes[0].count[0]) = emit(0, &mut slots);
            return Self::new(Nodes::Wide(nodes), slots);
        }
        let mut todo = vec![(0usize, 0usize)];
        while let Some((s, d)) = todo.pop() {
            let (l, r) = kids_of(s);
            let mut kids = [l, r, 0, 0, 0, 0, 0, 0];
            let mut n = 2;
            while n < 8 {
                let area = |i: usize| nodes_in[kids[i]].aabb().half_area();
                let open = (0..n)
                    .filter(|&i| !is_leaf(kids[i]))
                    .max_by(|&i, &j| area(i).total_cmp(&area(j)));
                let Some(i) = open else { break };
                (kids[i], kids[n]) = kids_of(kids[i]);
                n += 1;
            }
            for (j, &k) in kids[..n].iter().enumerate() {
                if is_leaf(k) {
                    (nodes[d].child[j], nodes[d].count[j]) = emit(k, &mut slots);
                } else {
                    nodes[d].child[j] = nodes.len() as u32;
                    todo.push((k, nodes.len()));
                    nodes.push(Node::EMPTY);
                }
            }
        }
        Self::new(Nodes::Wide(nodes), slots)
    }

    /// Copies obvhs's eight-wide tree (topology only; boxes come from the refit), keeping
    /// its child order.
    pub(super) fn from_cwbvh(src: &CwBvh) -> Self {
        let slots = src.primitive_indices.clone();
        let mut nodes = crate::hugepage::vec_with_capacity(src.nodes.len());
        nodes.push(Node::<8>::EMPTY);
        let mut todo = vec![(0usize, 0usize)];
        while let Some((s, d)) = todo.pop() {
            let sn = &src.nodes[s];
            for k in 0..8 {
                if sn.is_child_empty(k) {
                    continue;
                }
                if sn.is_leaf(k) {
                    let (start, count) = sn.child_primitives(k);
                    nodes[d].child[k] = start;
                    nodes[d].count[k] = count;
                } else {
                    nodes[d].child[k] = nodes.len() as u32;
                    todo.push((sn.child_node_index(k) as usize, nodes.len()));
                    nodes.push(Node::EMPTY);
                }
            }
        }
        Self::new(Nodes::Wide(nodes), slots)
    }
}
