//! The interval algebra of `merge` as properties over random sorted interval lists: the
//! set identities, and the pointwise truth of every result. End points are small integers,
//! so coincident ends (the case the coincident-face rule decides) are frequent.

use proptest::prelude::*;
use raycast_core::{Crossing, Crossings, Hit};
use raycast_csg::{Op, Tolerance, merge};

/// A crossing list and whether it is inside before its first crossing.
type List = (Crossings, bool);

/// A sorted list of crossings from strictly increasing integer end points; `inside` makes
/// the list start by leaving (the ray began inside).
fn list(points: &[i32], inside: bool) -> List {
    let l = points
        .iter()
        .enumerate()
        .map(|(i, &t)| Crossing {
            hit: Hit::at(t as f32),
            entering: (i % 2 == 0) != inside,
        })
        .collect();
    (l, inside)
}

fn arb_list() -> impl Strategy<Value = List> {
    (
        proptest::collection::btree_set(-20i32..20, 0..12),
        any::<bool>(),
    )
        .prop_map(|(s, inside)| {
            let v: Vec<i32> = s.into_iter().collect();
            list(&v, inside)
        })
}

fn op(o: Op, a: &List, b: &List) -> List {
    let mut out = Crossings::new();
    let inside = merge(o, (&a.0, a.1), (&b.0, b.1), Tolerance::EXACT, &mut out);
    (out, inside)
}

/// Inside the list's solid at `t` (not on a boundary): the state after the last crossing
/// before `t`, or the state before the first.
fn inside_at(l: &List, t: f32) -> bool {
    match l.0.iter().rev().find(|c| c.hit.t < t) {
        Some(c) => c.entering,
        None => l.1,
    }
}

/// The list as its start state and (t, entering) pairs, for comparisons.
fn key(l: &List) -> (bool, Vec<(f32, bool)>) {
    (l.1, l.0.iter().map(|c| (c.hit.t, c.entering)).collect())
}

/// Sorted by strictly increasing t and alternating from the start state: disjoint intervals.
fn well_formed(l: &List) -> bool {
    l.0.first().is_none_or(|c| c.entering != l.1)
        && l.0
            .windows(2)
            .all(|w| w[0].hit.t < w[1].hit.t && w[0].entering != w[1].entering)
}

/// The box [-30, 30] (the universe for De Morgan).
fn universe() -> List {
    list(&[-30, 30], false)
}

const OPS: [Op; 3] = [Op::Union, Op::Intersection, Op::Difference];

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn results_are_sorted_disjoint_and_pointwise_true(a in arb_list(), b in arb_list()) {
        for o in OPS {
            let r = op(o, &a, &b);
            prop_assert!(well_formed(&r), "{o:?}: {:?}", key(&r));
            // Between and beyond all end points (half-integers), the result is the Boolean.
            for k in -42..42 {
                let t = k as f32 * 0.5 + 0.25;
                prop_assert_eq!(
                    inside_at(&r, t),
                    o.apply(inside_at(&a, t), inside_at(&b, t)),
                    "{:?} at {}: {:?} vs {:?} → {:?}", o, t, key(&a), key(&b), key(&r)
                );
            }
        }
    }

    #[test]
    fn union_and_intersection_commute(a in arb_list(), b in arb_list()) {
        for o in [Op::Union, Op::Intersection] {
            prop_assert_eq!(key(&op(o, &a, &b)), key(&op(o, &b, &a)));
        }
    }

    #[test]
    fn union_and_intersection_associate(a in arb_list(), b in arb_list(), c in arb_list()) {
        for o in [Op::Union, Op::Intersection] {
            let left = op(o, &op(o, &a, &b), &c);
            let right = op(o, &a, &op(o, &b, &c));
            prop_assert_eq!(key(&left), key(&right));
        }
    }

    #[test]
    fn self_identities(a in arb_list()) {
        let d = op(Op::Difference, &a, &a);
        prop_assert!(d.0.is_empty() && !d.1);
        prop_assert_eq!(key(&op(Op::Intersection, &a, &a)), key(&a));
        prop_assert_eq!(key(&op(Op::Union, &a, &a)), key(&a));
    }

    #[test]
    fn de_morgan_inside_a_box(a in arb_list(), b in arb_list()) {
        let u = universe();
        let not = |x: &List| op(Op::Difference, &u, x);
        // U − (A ∪ B) = (U − A) ∩ (U − B), U − (A ∩ B) = (U − A) ∪ (U − B).
        prop_assert_eq!(
            key(&not(&op(Op::Union, &a, &b))),
            key(&op(Op::Intersection, &not(&a), &not(&b)))
        );
        prop_assert_eq!(
            key(&not(&op(Op::Intersection, &a, &b))),
            key(&op(Op::Union, &not(&a), &not(&b)))
        );
    }
}

/// The coincident-face rule on its three named cases.
#[test]
fn touching_union_has_no_seam_and_a_flush_cut_removes_the_face() {
    // [0, 1] ∪ [1, 2] = [0, 2]: no crossing at 1.
    let r = op(Op::Union, &list(&[0, 1], false), &list(&[1, 2], false));
    assert_eq!(key(&r).1, [(0.0, true), (2.0, false)]);
    // [0, 2] − [0, 1] = [1, 2]: the shared face at 0 is gone.
    let r = op(Op::Difference, &list(&[0, 2], false), &list(&[0, 1], false));
    assert_eq!(key(&r).1, [(1.0, true), (2.0, false)]);
    // [0, 2] − [1, 2] = [0, 1].
    let r = op(Op::Difference, &list(&[0, 2], false), &list(&[1, 2], false));
    assert_eq!(key(&r).1, [(0.0, true), (1.0, false)]);
    // Touching intersection [0, 1] ∩ [1, 2]: a single point, no interval, no crossing.
    let r = op(
        Op::Intersection,
        &list(&[0, 1], false),
        &list(&[1, 2], false),
    );
    assert!(r.0.is_empty() && !r.1);
    // A half-line ending where another starts: everywhere, no crossing at all.
    let r = op(Op::Union, &list(&[0], true), &list(&[0], false));
    assert!(r.0.is_empty() && r.1);
}

/// Within the tolerance, near-equal ends are one event, in either order of rounding.
#[test]
fn near_coincident_ends_are_one_event_whichever_rounds_lower() {
    let tol = Tolerance {
        rel: 1e-6,
        scale: 1.0,
    };
    let at = |ts: [f32; 2]| -> List {
        let l = ts
            .iter()
            .enumerate()
            .map(|(i, &t)| Crossing {
                hit: Hit::at(t),
                entering: i == 0,
            })
            .collect();
        (l, false)
    };
    let run = |o: Op, a: List, b: List| {
        let mut out = Crossings::new();
        let inside = merge(o, (&a.0, a.1), (&b.0, b.1), tol, &mut out);
        (out, inside)
    };
    for eps in [-1e-7f32, 0.0, 1e-7] {
        let r = run(Op::Difference, at([0.0, 2.0]), at([1.0, 2.0 + eps]));
        assert_eq!(key(&r).1, [(0.0, true), (1.0, false)], "eps {eps}");
        let r = run(Op::Union, at([0.0, 1.0]), at([1.0 + eps, 2.0]));
        assert_eq!(key(&r).1, [(0.0, true), (2.0, false)], "eps {eps}");
    }
    // Beyond the tolerance the sliver is real.
    let r = run(Op::Difference, at([0.0, 2.0]), at([1.0, 2.0 - 1e-3]));
    assert_eq!(r.0.len(), 4);
}
