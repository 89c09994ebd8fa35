//! 3D-DDA over a unit lattice (Amanatides & Woo, "A fast voxel traversal algorithm for ray
//! tracing", Eurographics 1987).
//!
//! The ray is given in lattice units (cell `c` is `[c, c + 1)³`); the walk visits, in
//! order, every cell `floor(o + t·d)` takes for `t` in the segment, each with the `t`
//! interval it spends there, the intervals abutting exactly (the exit of one is the entry
//! of the next, the same f64 number). Zero direction components never step (their boundary
//! time is infinite, no division by zero reaches a comparison as NaN); on a boundary plane
//! the cell on the side the ray moves into is taken, and for an axis the ray does not move
//! along, the cell on the `+` side (the floor rule). Each boundary time is computed afresh
//! as `(boundary − o)/d` rather than accumulated, so there is no drift.

use glam::{DVec3, I64Vec3};

/// Walks the cells of `[lo, hi)` (cell coordinates) along `o + t·d` for `t ∈ [t0, t1]`,
/// calling `visit(cell, t_in, t_out)` until it returns `true` (stop) or the segment ends.
/// Returns whether `visit` stopped the walk.
pub fn walk(
    o: DVec3,
    d: DVec3,
    t0: f64,
    t1: f64,
    lo: I64Vec3,
    hi: I64Vec3,
    mut visit: impl FnMut(I64Vec3, f64, f64) -> bool,
) -> bool {
    // Clip the segment to the box.
    let (mut ta, mut tb) = (t0, t1);
    for i in 0..3 {
        let (l, h) = (lo[i] as f64, hi[i] as f64);
        if d[i] == 0.0 {
            if !(o[i] >= l && o[i] < h) {
                return false;
            }
        } else {
            let (a, b) = ((l - o[i]) / d[i], (h - o[i]) / d[i]);
            ta = ta.max(a.min(b));
            tb = tb.min(a.max(b));
        }
    }
    if !(ta <= tb) {
        return false;
    }
    // The entry cell: the one the ray moves into at ta.
    let p = o + ta * d;
    let mut c = I64Vec3::ZERO;
    let mut step = I64Vec3::ZERO;
    for i in 0..3 {
        let f = if d[i] < 0.0 {
            p[i].ceil() - 1.0
        } else {
            p[i].floor()
        };
        c[i] = (f as i64).clamp(lo[i], hi[i] - 1);
        step[i] = if d[i] > 0.0 {
            1
        } else if d[i] < 0.0 {
            -1
        } else {
            0
        };
    }
    let next = |c: I64Vec3, i: usize| -> f64 {
        if step[i] == 0 {
            f64::INFINITY
        } else {
            let b = if step[i] > 0 { c[i] + 1 } else { c[i] };
            (b as f64 - o[i]) / d[i]
        }
    };
    let mut tn = DVec3::new(next(c, 0), next(c, 1), next(c, 2));
    let mut t_in = ta;
    let limit = (hi - lo).element_sum() + 3;
    for _ in 0..limit {
        let m = tn.min_element();
        let t_out = m.min(tb).max(t_in);
        if visit(c, t_in, t_out) {
            return true;
        }
        if m >= tb {
            return false;
        }
        // Step the axis (axes, at a tie) whose boundary comes first.
        for i in 0..3 {
            if tn[i] == m {
                c[i] += step[i];
                if c[i] < lo[i] || c[i] >= hi[i] {
                    return false;
                }
                tn[i] = next(c, i);
            }
        }
        t_in = t_out;
    }
    false
}
