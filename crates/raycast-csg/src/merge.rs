//! The interval algebra: two sorted crossing lists combined by a Boolean operator into the
//! crossing list of the result (Roth 1982), with the coincident-face rule of the crate docs.

use crate::Op;
use raycast_core::{Crossing, Crossings, Ray, gamma};

/// How close two crossings' `t` must be to count as one event (the crate docs' coincident-face
/// rule): `t₁` and `t₂ ≥ t₁` coincide when `t₂ − t₁ ≤ rel · (scale + |t₁|)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerance {
    /// The relative part.
    pub rel: f32,
    /// The ray's own scale in units of `t`: `max|o| / max|d|`.
    pub scale: f32,
}

impl Tolerance {
    /// Only equal `t` coincide.
    pub const EXACT: Self = Self {
        rel: 0.0,
        scale: 0.0,
    };

    /// The tolerance for crossings along `ray`: `γ(8)` relative to the ray's magnitudes.
    /// A crossing's `t` is a root rounded to f32 after the ray went through the leaf's
    /// transform (`Transform::inverse_ray` rounds the origin by about `γ(3)·|o|`, the
    /// direction likewise), each a few ulps of `|o| + |t|·|d|` in position; eight of them
    /// cover both roundings with the f64 → f32 rounding of the root.
    #[inline]
    #[must_use]
    pub fn for_ray(ray: &Ray) -> Self {
        let d = ray.dir.abs().max_element();
        let scale = ray.origin.abs().max_element() / d;
        Self {
            rel: gamma(8),
            scale: if scale.is_finite() { scale } else { 0.0 },
        }
    }

    /// The largest `t₂ − t` for which a crossing at `t₂` coincides with one at `t`.
    #[inline]
    #[must_use]
    pub fn slack(&self, t: f32) -> f32 {
        self.rel * (self.scale + t.abs())
    }
}

/// The inside state before the first crossing of a list that is known only by its
/// crossings: inside when it starts by leaving (an empty list is outside everywhere).
#[inline]
#[must_use]
pub fn starts_inside(list: &[Crossing]) -> bool {
    list.first().is_some_and(|c| !c.entering)
}

/// Appends to `out` the crossings of `a op b`, given the sorted crossing lists of `a` and
/// `b` along one ray and whether each is inside before its first crossing (`a_in`, `b_in`),
/// and returns whether the result is inside before its first crossing. Crossings within
/// `tol` of the first of a group are applied together, and the result reports one crossing
/// for the group only when its state changes (see the crate docs for the rule and which hit
/// is reported).
pub fn merge(
    op: Op,
    a: (&[Crossing], bool),
    b: (&[Crossing], bool),
    tol: Tolerance,
    out: &mut Crossings,
) -> bool {
    merge_until(op, a, b, tol, out, f32::INFINITY)
}

/// [`merge`], stopping once it has appended a crossing at `t ≥ stop`: what a closest-hit
/// query needs of the last merge of a node (the first crossing in its range), and no more.
pub(crate) fn merge_until(
    op: Op,
    (a, a_in): (&[Crossing], bool),
    (b, b_in): (&[Crossing], bool),
    tol: Tolerance,
    out: &mut Crossings,
    stop: f32,
) -> bool {
    let (mut sa, mut sb) = (a_in, b_in);
    let start = op.apply(sa, sb);
    let mut state = start;
    // A crossing of b moves the result the way it moves b, or the other way when b is
    // subtracted.
    let b_flips = op == Op::Difference;
    let (mut i, mut j) = (0, 0);
    loop {
        // The group starts at the lowest pending t.
        let t0 = match (a.get(i), b.get(j)) {
            (Some(x), Some(y)) => x.hit.t.min(y.hit.t),
            (Some(x), None) => x.hit.t,
            (None, Some(y)) => y.hit.t,
            (None, None) => return start,
        };
        let lim = t0 + tol.slack(t0);
        let (gi, gj) = (i, j);
        // Apply the whole group (`!(t > lim)` so a NaN t cannot stall the loop).
        while i < a.len() && !(a[i].hit.t > lim) {
            sa = a[i].entering;
            i += 1;
        }
        while j < b.len() && !(b[j].hit.t > lim) {
            sb = b[j].entering;
            j += 1;
        }
        let next = op.apply(sa, sb);
        if next == state {
            continue;
        }
        state = next;
        // Report the first crossing of the group that moves the result this way.
        let ca = a[gi..i].iter().find(|c| c.entering == next);
        let cb = b[gj..j].iter().find(|c| (c.entering != b_flips) == next);
        let hit = match (ca, cb) {
            (Some(x), Some(y)) if y.hit.t < x.hit.t => y.hit,
            (Some(x), _) => x.hit,
            (None, Some(y)) => y.hit,
            // Unreachable for the monotone operators; kept total.
            (None, None) => a[gi..i].first().unwrap_or(&b[gj]).hit,
        };
        out.push(Crossing {
            hit,
            entering: next,
        });
        if hit.t >= stop {
            return start;
        }
    }
}
