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

/// `⌊x⌋`, saturating beyond the range of `i64` (and 0 for NaN, as `f64::floor` then `as`
/// gives). `f64::floor` is a call into libm on x86-64 builds without SSE4.1; a truncation
/// and a compare are not.
#[inline(always)]
pub(crate) fn floor_i64(x: f64) -> i64 {
    let t = x as i64;
    t.saturating_sub(i64::from(t as f64 > x))
}

/// `⌈x⌉`, as [`floor_i64`].
#[inline(always)]
pub(crate) fn ceil_i64(x: f64) -> i64 {
    let t = x as i64;
    t.saturating_add(i64::from((t as f64) < x))
}

/// The cell of one axis at time `te`, from cell `a` (where the walk is) towards `b` (one
/// step beyond the cube it skips), stepping by `step`: the first cell from `a` on whose
/// exit time (`exit`, monotone along the axis) is past `te`, or `b`. Found from `guess`
/// (any cell from `a` to `b`) by moving forward while the exit is not past `te`, then back
/// while the previous cell's exit is.
#[inline]
fn settle(guess: i64, a: i64, b: i64, step: i64, te: f64, exit: impl Fn(i64) -> f64) -> i64 {
    let mut k = guess.clamp(a.min(b), a.max(b));
    while k != b && exit(k) <= te {
        k += step;
    }
    while k != a && exit(k - step) > te {
        k -= step;
    }
    k
}

/// What a [`walk_skip`] visitor asks for next.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Step {
    /// Stop the walk.
    Stop,
    /// The next cell.
    Next,
    /// No cell within Chebyshev distance `r − 1` of this one needs a visit: go on from the
    /// first cell beyond the cube of those cells (`Skip(1)` is [`Step::Next`]).
    Skip(u32),
}

/// Walks the cells of `[lo, hi)` (cell coordinates) along `o + t·d` for `t ∈ [t0, t1]`,
/// calling `visit(cell, t_in, t_out)` until it returns `true` (stop) or the segment ends.
/// Returns whether `visit` stopped the walk.
#[inline]
pub fn walk(
    o: DVec3,
    d: DVec3,
    t0: f64,
    t1: f64,
    lo: I64Vec3,
    hi: I64Vec3,
    mut visit: impl FnMut(I64Vec3, f64, f64) -> bool,
) -> bool {
    walk_skip(o, d, t0, t1, lo, hi, |c, a, b| {
        if visit(c, a, b) {
            Step::Stop
        } else {
            Step::Next
        }
    })
}

/// [`walk`] whose visitor may skip a cube of cells around the one it is given
/// ([`Step::Skip`]), as a distance field over the cells allows (empty-space skipping by
/// proximity, Cohen & Sheffer, "Proximity clouds", The Visual Computer 10(1), 1994). The
/// walk resumes where the plain walk would be at the cube's exit, bit for bit: the exit
/// time is the first of the cube's far boundary planes, computed by the same formula, and
/// on each axis the cell is the one whose boundary planes (by that formula, which is
/// monotone along an axis) bracket it, ties stepped as the plain walk steps them. So the
/// cells visited after a skip, their `t` intervals and the result are the plain walk's,
/// the skipped cells left out.
#[inline]
pub fn walk_skip(
    o: DVec3,
    d: DVec3,
    t0: f64,
    t1: f64,
    lo: I64Vec3,
    hi: I64Vec3,
    visit: impl FnMut(I64Vec3, f64, f64) -> Step,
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
    walk_inside(o, d, ta, tb, lo, hi, visit)
}

/// [`walk_skip`] of a segment `[ta, tb]` already inside the box `[lo, hi)`: the interval of
/// a cell of a coarser walk of the same ray over the same lattice scaled by a power of two,
/// whose box this is. Its ends are boundary times of that box by the same formula (a
/// power-of-two scaling changes no rounding), so clipping would give them back; the clip's
/// six divisions are left out.
#[inline]
pub fn walk_inside(
    o: DVec3,
    d: DVec3,
    ta: f64,
    tb: f64,
    lo: I64Vec3,
    hi: I64Vec3,
    mut visit: impl FnMut(I64Vec3, f64, f64) -> Step,
) -> bool {
    // The entry cell: the one the ray moves into at ta.
    let p = o + ta * d;
    let mut c = I64Vec3::ZERO;
    let mut step = I64Vec3::ZERO;
    for i in 0..3 {
        let f = if d[i] < 0.0 {
            ceil_i64(p[i]).saturating_sub(1)
        } else {
            floor_i64(p[i])
        };
        c[i] = f.clamp(lo[i], hi[i] - 1);
        step[i] = if d[i] > 0.0 {
            1
        } else if d[i] < 0.0 {
            -1
        } else {
            0
        };
    }
    // The time of the plane through which the ray leaves cell `k` of axis `i`.
    let exit = |k: i64, i: usize| -> f64 {
        if step[i] == 0 {
            f64::INFINITY
        } else {
            let b = if step[i] > 0 { k + 1 } else { k };
            (b as f64 - o[i]) / d[i]
        }
    };
    let next = |c: I64Vec3, i: usize| exit(c[i], i);
    let mut tn = DVec3::new(next(c, 0), next(c, 1), next(c, 2));
    let mut t_in = ta;
    let limit = (hi - lo).element_sum() + 3;
    for _ in 0..limit {
        let m = tn.min_element();
        let t_out = m.min(tb).max(t_in);
        let skip = match visit(c, t_in, t_out) {
            Step::Stop => return true,
            Step::Next => 1,
            Step::Skip(r) => i64::from(r.max(1)),
        };
        if skip > 1 {
            // The cube of cells within `skip − 1` of `c`: its exit is the first of its far
            // planes, one per moving axis.
            let far = c + step * (skip - 1);
            let te = (0..3)
                .map(|i| exit(far[i], i))
                .fold(f64::INFINITY, f64::min);
            if te >= tb {
                return false;
            }
            for i in 0..3 {
                if step[i] == 0 {
                    continue;
                }
                // The cell of axis i at te: every boundary plane of the axis whose time is at
                // most te is crossed (at a tie, with the exit axis, as the plain walk steps
                // both). Guessed from the point, then moved until its planes bracket te.
                let x = o[i] + te * d[i];
                let guess = if d[i] < 0.0 {
                    ceil_i64(x).saturating_sub(1)
                } else {
                    floor_i64(x)
                };
                c[i] = settle(guess, c[i], far[i] + step[i], step[i], te, |k| exit(k, i));
                if c[i] < lo[i] || c[i] >= hi[i] {
                    return false;
                }
            }
            tn = DVec3::new(next(c, 0), next(c, 1), next(c, 2));
            t_in = te;
            continue;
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

#[cfg(test)]
mod tests {
    use super::*;

    /// `settle` finds, from any guess, the cell a scan from the walk's cell finds: the
    /// first whose exit time is past `te`, ties (an exit exactly at `te`) crossed.
    #[test]
    fn settle_finds_the_scanned_cell_from_any_guess() {
        let mut rng = raycast_testkit::Rng::new(3);
        let mut moved = 0;
        for case in 0..3000 {
            let step = if case % 2 == 0 { 1 } else { -1 };
            let o = if case % 3 == 0 {
                rng.below(20) as f64
            } else {
                20.0 * rng.unit()
            };
            let d = step as f64 * (0.05 + rng.unit());
            let exit = |k: i64| {
                let b = if step > 0 { k + 1 } else { k };
                (b as f64 - o) / d
            };
            let a = if step > 0 {
                o.floor() as i64
            } else {
                o.ceil() as i64 - 1
            };
            let b = a + step * (1 + rng.below(9) as i64);
            // te at a cell's exit exactly, or anywhere up to the cube's end.
            let te = if case % 4 == 0 {
                exit(a + step * rng.below((b - a).unsigned_abs() as usize) as i64)
            } else {
                rng.unit() * exit(b - step)
            };
            let mut want = a;
            while want != b && exit(want) <= te {
                want += step;
            }
            for g in a.min(b) - 2..=a.max(b) + 2 {
                assert_eq!(
                    settle(g, a, b, step, te, exit),
                    want,
                    "case {case}, guess {g}"
                );
                moved += usize::from(g != want);
            }
        }
        assert!(moved > 10_000);
    }
}
